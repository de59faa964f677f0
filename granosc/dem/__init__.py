"""Discrete-element (DEM) runs of a granosc model's chute flow, in LAMMPS.

Owns the LAMMPS input ("deck") for the set-up a model describes
(:mod:`.deck`: grains, contact stiffness from the model's ``K``, damping from
its restitution, depth, inclination, a bumpy base, a preparation stage, the
outputs of a run) and the reader of what it writes (issue 11, item 1), and
the running of a deck in LAMMPS with progress, resumably (:mod:`.run`,
``granosc dem run``, item 2), the analysis of a run's series (:mod:`.analyse`,
``granosc dem analyse``, item 3) and its comparison with the model's
predictions (:mod:`.compare`, ``granosc dem compare``) and the fit of a
model's quantities to runs (:mod:`.fit`, ``granosc fit``), item 4; a
finished run thinned into the shipped reference data set (:mod:`.reference`,
``granosc dem reference``) and the paper's DEM claims checked against it
(:mod:`.claims`, for ``granosc reproduce``), item 5.  :mod:`.lammps_files` is
the one reader of LAMMPS's ``fix ave/time`` and ``fix ave/chunk`` files, for
the stitching of a resumed run and for the analysis alike.

May import: :mod:`granosc.output` (the output directory and its manifest),
:mod:`granosc.io` (model files, atomic writes), and everything below them.
Never the CLI, which calls it.  Only :mod:`.run` starts LAMMPS.
"""

from __future__ import annotations

from .deck import (
    ChuteSettings,
    ChuteSetup,
    ContactParameters,
    Deck,
    DeckReadback,
    bumpy_base,
    chute_setup,
    contact_duration,
    contact_parameters,
    dem_normal_stiffness,
    loose_packing,
    normal_damping,
    read_deck,
    restitution_of,
    write_deck,
)
from .run import RunState, RunStatus, RunSummary, find_lammps, run_deck, stitch

__all__ = [
    "ChuteSettings",
    "ChuteSetup",
    "ContactParameters",
    "Deck",
    "DeckReadback",
    "bumpy_base",
    "chute_setup",
    "contact_duration",
    "contact_parameters",
    "dem_normal_stiffness",
    "loose_packing",
    "normal_damping",
    "read_deck",
    "restitution_of",
    "write_deck",
    "RunState",
    "RunStatus",
    "RunSummary",
    "find_lammps",
    "run_deck",
    "stitch",
]
