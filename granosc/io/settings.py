"""The run settings a model file holds besides its model: one frozen dataclass
per table (``[initial]``, ``[solve]``, ``[experiment]``, ``[booming]``), SI
throughout, each with ``to_dict()`` for JSON.

They are plain data: the readers of :mod:`granosc.io.readers` check the values,
and :mod:`granosc.io.modelfile` re-exports the classes (import them from there).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["InitialState", "SolveSettings", "ExperimentSettings", "BoomingSettings"]


@dataclass(frozen=True)
class InitialState:
    """The ``[initial]`` table: start at ``nu`` (or ``nu0 + nu1``) with ``rate`` (1/s).

    ``nu`` and ``nu1`` are volume fractions (dimensionless); exactly one is set.
    """

    nu: float | None = None
    nu1: float | None = None
    rate: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"nu": self.nu, "nu1": self.nu1, "rate": self.rate}


@dataclass(frozen=True)
class SolveSettings:
    """The ``[solve]`` table: ``duration`` (s) or a number of ``periods``;
    ``rtol``, ``atol`` (dimensionless), ``max_step`` (s) and the integrator
    ``method`` (``None``: the solver's default); ``max_steps`` raises or
    lowers the solver's limit on integration steps (``None``: its default,
    :data:`granosc.analysis.oscillator.MAX_STEPS`)."""

    duration: float | None = None
    periods: float | None = None
    rtol: float | None = None
    atol: float | None = None
    max_step: float | None = None
    method: str | None = None
    max_steps: int | None = None

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("duration", "periods", "rtol", "atol", "max_step", "method", "max_steps")}


@dataclass(frozen=True)
class ExperimentSettings:
    """The ``[experiment]`` table: a family of runs of one model.

    Attributes
    ----------
    figure : str
        Name of the figure (``fig4``): ``granosc reproduce`` writes ``<figure>.png``.
    title : str
        What the experiment shows.
    vary : str
        What changes from curve to curve: a layer quantity (``"nu0"``) or a
        law parameter as ``"<law label>.<parameter>"`` (``"linear_contact.K"``).
    values : tuple of float
        Its values, SI.
    labels : tuple of str
        The values as written in the file (for legends).
    perturbations : tuple of float
        Starts ``nu1`` (about each curve's ``nu0``), one run each; empty: the
        ``[initial]`` table.
    assumptions : tuple of str
        What the paper leaves open and how this file reads it.
    """

    figure: str
    title: str
    vary: str
    values: tuple[float, ...]
    labels: tuple[str, ...]
    perturbations: tuple[float, ...] = ()
    assumptions: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "figure": self.figure,
            "title": self.title,
            "vary": self.vary,
            "values": list(self.values),
            "labels": list(self.labels),
            "perturbations": list(self.perturbations),
            "assumptions": list(self.assumptions),
        }


@dataclass(frozen=True)
class BoomingSettings:
    """The ``[booming]`` table: bulk grain material and the band to aim at.

    ``G`` (Pa) and ``psi`` (dimensionless) are the grain material's shear
    modulus and Poisson ratio, ``contacts`` the mean number of contacts per
    particle, ``band`` the frequency band (Hz) of booming sand.
    ``stiffness`` names the relation that turns them into a contact
    stiffness ``K`` (N/m); the reader always fills it (the file's
    ``stiffness`` key, or the one registered relation that gives ``K`` from
    ``G``, ``psi`` and ``k``, :data:`granosc.io.roles.CONTACT_STIFFNESS`);
    ``None`` (settings built in Python) asks the registry the same way.
    """

    G: float
    psi: float
    contacts: float
    band: tuple[float, float]
    stiffness: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "G": self.G,
            "psi": self.psi,
            "contacts": self.contacts,
            "band_hz": list(self.band),
            "stiffness": self.stiffness,
        }
