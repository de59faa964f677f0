"""Bifurcation diagrams: the equilibria of a model against one quantity.

The quantity is left free and the model compiled once
(:class:`~granosc.analysis.parametric.ParametricModel`); at every value the
equilibria are found by the shared root finder (:mod:`granosc.numeric.roots`).  Where the number of equilibria changes between
two values, a fold (spinodal: ``p1 = 0`` and ``dp1/dnu = 0``) lies between
them; it is located by Newton's method on both equations in ``(nu, value)``,
to machine precision.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy import optimize

from ..errors import GranoscError
from ..io.atomic import atomic_open
from ..numeric.roots import BRENT_RTOL, BRENT_XTOL
from .results import jsonable

if TYPE_CHECKING:
    from .parametric import EquilibriumPoint

__all__ = ["Bifurcation", "Fold", "bifurcation"]

#: Two folds this close (relative in the value, absolute in nu) are one, found twice;
#: a refined fold this far (relative to the interval) outside its grid interval still belongs to it.
SAME_FOLD_TOL = 1e-9


@dataclass(frozen=True)
class Fold:
    """Where ``p1 = 0`` and ``dp1/dnu = 0``: a spinodal.

    ``kind`` is ``fold`` where a centre and a saddle meet and vanish (the
    number of equilibria changes), ``exchange`` where two equilibria cross
    and swap stability without vanishing (the steady state ``nu0`` passing a
    spinodal, when ``nu0`` is the quantity varied).

    Parameters
    ----------
    value : float
        The value of the quantity varied at the fold, SI.
    nu : float
        The volume fraction of the fold.
    kind : {"fold", "exchange"}
        As above.

    Examples
    --------
    >>> Fold(value=0.5516591765, nu=0.6406704117)
    Fold(value=0.5516591765, nu=0.6406704117, kind='fold')
    """

    value: float
    nu: float
    kind: str = "fold"

    def to_dict(self) -> dict:
        """The fold as plain data for JSON.

        Examples
        --------
        >>> Fold(value=0.58, nu=0.58, kind="exchange").to_dict()
        {'value': 0.58, 'nu': 0.58, 'kind': 'exchange'}
        """
        return {"value": self.value, "nu": self.nu, "kind": self.kind}


@dataclass(frozen=True)
class Bifurcation:
    """The equilibria (:class:`~granosc.analysis.parametric.EquilibriumPoint`: ``nu``,
    ``kind``, ``slope = dp1/dnu`` in Pa) at each value of ``name`` (SI), and the folds.

    Made by :func:`bifurcation`.

    Parameters
    ----------
    name : str
        The full name of the quantity varied (``"nu0"``, ``"linear_contact.K"``).
    values : tuple of float
        Its values, SI.
    equilibria : tuple of tuple of EquilibriumPoint
        The equilibria at each value, in order of ``nu``.
    folds : tuple of Fold
        In order of value.

    Examples
    --------
    >>> import granosc, numpy as np
    >>> cubic = granosc.scenario_model("fig6").model.with_laws(granosc.scenario_model("fig6").model.laws[:1])
    >>> diagram = granosc.bifurcation(cubic, "nu0", np.linspace(0.55, 0.66, 12))
    >>> [(round(f.value, 4), f.kind) for f in diagram.folds]
    [(0.5517, 'fold'), (0.5813, 'exchange'), (0.6407, 'exchange')]
    """

    name: str
    values: tuple[float, ...]
    equilibria: tuple[tuple[EquilibriumPoint, ...], ...]
    folds: tuple[Fold, ...]

    def count(self) -> np.ndarray:
        """Number of equilibria at each value.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> granosc.bifurcation(fig6, "K", [41.0, 410.9, 4109.0]).count().tolist()  # K in N/m
        [3, 3, 3]
        """
        return np.array([len(e) for e in self.equilibria])

    def to_dict(self) -> dict:
        """The diagram as plain data for JSON: the name, the folds, and each
        value with its equilibria (``nu``, ``kind``, ``slope`` in Pa).

        Examples
        --------
        >>> import granosc
        >>> d = granosc.bifurcation(granosc.scenario_model("fig6").model, "K", [41.0, 410.9]).to_dict()
        >>> d["name"], d["folds"], d["points"][0]["value"], len(d["points"][0]["equilibria"])
        ('linear_contact.K', [], 41.0, 3)
        """
        return jsonable({
            "name": self.name,
            "folds": [f.to_dict() for f in self.folds],
            "points": [{"value": v, "equilibria": [e.to_dict() for e in eqs]}
                       for v, eqs in zip(self.values, self.equilibria)],
        })

    def write_csv(self, path) -> None:
        """One row per equilibrium and value: ``<name>, nu, kind, dp1_dnu_Pa`` (SI).

        Parameters
        ----------
        path : str or path-like
            The CSV file to write (parent folders made).

        Examples
        --------
        >>> import granosc, pathlib, tempfile
        >>> diagram = granosc.bifurcation(granosc.scenario_model("fig6").model, "K", [41.0, 410.9])
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "K.csv"
        >>> diagram.write_csv(path)
        >>> path.read_text().splitlines()[0]
        'linear_contact.K,nu,kind,dp1_dnu_Pa'
        """
        with atomic_open(path, newline="") as fh:  # complete or not at all
            w = csv.writer(fh, lineterminator="\n")
            w.writerow([self.name, "nu", "kind", "dp1_dnu_Pa"])
            for v, eqs in zip(self.values, self.equilibria):
                for e in eqs:
                    w.writerow([f"{v:.17g}", f"{e.nu:.17g}", e.kind, f"{e.slope:.17g}"])


def bifurcation(model, name: str, values) -> Bifurcation:
    """The equilibria of ``model`` as ``name`` takes ``values`` (SI), and its folds.

    ``name``: a layer quantity (``"nu0"``, ``"phi"``) or a law parameter
    (``"linear_contact.K"``, or ``"K"`` when one law has it).

    Parameters
    ----------
    model : granosc.Model
        The model; it is compiled once with ``name`` left free.
    name : str
        The quantity to vary.
    values : iterable of float
        Its values, SI (N/m for ``K``, rad for ``phi``).

    Returns
    -------
    Bifurcation

    Raises
    ------
    granosc.UnknownNameError
        An unknown quantity.
    granosc.ParameterError
        The smallest or largest value is out of range for the model.

    Examples
    --------
    >>> import granosc, numpy as np
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> diagram = granosc.bifurcation(fig6, "nu0", np.linspace(0.58, 0.62, 5))
    >>> diagram.name, diagram.count().tolist()
    ('nu0', [3, 3, 3, 1, 1])
    """
    from .parametric import ParametricModel, concrete, values_of

    name = model.quantity(name, role="quantity to vary").name
    values = values_of(name, values)
    for v in {float(values.min()), float(values.max())}:
        concrete(model, [name], [v])  # a clear error for a value out of range
    pm = ParametricModel(model, [name])
    eqs = [tuple(pm.equilibria((float(v),))) for v in values]
    folds: list[Fold] = []

    def known(v_f, nu_f):
        return any(abs(f.value - v_f) <= SAME_FOLD_TOL * (1 + abs(v_f)) and abs(f.nu - nu_f) <= SAME_FOLD_TOL
                   for f in folds)

    def refine(nu_guess, v_guess, a, b):
        try:
            found = pm.fold(nu_guess, v_guess)
        except GranoscError:
            return
        if _inside(found.value, a, b) and not known(found.value, found.nu):
            folds.append(Fold(value=found.value, nu=found.nu))

    # the steady state nu0 is an equilibrium at every value (p1 = P - P(nu0));
    # where its slope changes sign it passes a spinodal and swaps stability
    # with the root it meets there
    def steady_slope(v):
        n0 = pm.nu0((v,))
        return float(pm.dp1(np.array([n0]), (v,))[0])

    slopes = [steady_slope(float(v)) for v in values]
    for i in range(len(values) - 1):
        if slopes[i] * slopes[i + 1] < 0:
            v_f = optimize.brentq(steady_slope, float(values[i]), float(values[i + 1]), xtol=BRENT_XTOL,
                                  rtol=BRENT_RTOL)
            folds.append(Fold(value=v_f, nu=pm.nu0((v_f,)), kind="exchange"))
    for i in range(len(values) - 1):
        here, there = eqs[i], eqs[i + 1]
        if len(here) == len(there):
            continue
        more, v_more = (here, values[i]) if len(here) > len(there) else (there, values[i + 1])
        fewer = there if more is here else here
        # the pair that vanishes: adjacent centre and saddle, the one farthest
        # from every root on the other side
        pairs = [(a, b) for a, b in zip(more, more[1:]) if {a.kind, b.kind} == {"centre", "saddle"}]
        if not pairs:
            continue
        a, b = max(pairs, key=lambda p: min(abs(p[0].nu - f.nu) for f in fewer) if fewer else 1.0)
        refine(0.5 * (a.nu + b.nu), float(v_more), values[i], values[i + 1])
    folds.sort(key=lambda f: f.value)
    return Bifurcation(name=name, values=tuple(float(v) for v in values), equilibria=tuple(eqs), folds=tuple(folds))


def _inside(v, a, b) -> bool:
    lo, hi = sorted((float(a), float(b)))
    return lo - SAME_FOLD_TOL * (hi - lo) <= v <= hi + SAME_FOLD_TOL * (hi - lo)

