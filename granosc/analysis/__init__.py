"""Analyses of a model: equilibria and stability, orbits, the oscillator, sweeps.

Owns the equilibria of a model and their linear stability, symbolic or
numeric (:mod:`.equilibria`, with its result types in :mod:`.results`), the
exact energy-orbit analysis (:mod:`.orbits`), time integration of the
oscillator (:mod:`.oscillator`, its result in :mod:`.trajectory`), a model compiled once for many parameter
values (:mod:`.parametric`), bifurcation diagrams (:mod:`.bifurcation`),
parameter sweeps on any executor (:mod:`.sweep`), experiments and their
claims (:mod:`.experiment`) and the booming computation (:mod:`.booming`).
Results are frozen dataclasses with ``to_dict()`` and notebook faces.

May import: :mod:`granosc.numeric`, :mod:`granosc.model`,
:mod:`granosc.plugin`, :mod:`granosc.laws`, the foundation modules.  Never
:mod:`granosc.output` or the CLI.
"""
