"""Bifurcation diagrams: the equilibria of a model against one quantity.

The quantity is left free and the model compiled once
(:class:`~granosc.analysis.parametric.ParametricModel`).  Where the model has
an array form (:attr:`ParametricModel.batch <granosc.analysis.parametric.ParametricModel.batch>`:
polynomial branches between fixed edges), the equilibria of every value are
found at once, vectorised over the values
(:func:`granosc.numeric.batch.batch_equilibria`), and the steady state's slope
``dp1/dnu`` at every value from the branches' Taylor coefficients; the values
the array engine leaves to the scalar root finder (a fold: a double root; an
equilibrium on or next to an edge) and every value of a model without an
array form go through :meth:`ParametricModel.equilibria
<granosc.analysis.parametric.ParametricModel.equilibria>` one by one, in their
place.  Both give the same equilibria, kinds and order, to rounding.

Where the number of equilibria (a double root counted twice) changes
between two neighbouring values, a fold (spinodal: ``p1 = 0`` and
``dp1/dnu = 0``) lies between them; it is located by Newton's method on both
equations in ``(nu, value)``, to machine precision, from the pair that
vanishes (and, where that reaches no fold inside the interval, from the
halves of the interval where the number changes).  Where the steady state's
slope changes sign, it passes a spinodal (an exchange), located by Brent's
method on that slope; the sign is scanned on the array form and decided on
the scalar one where the two could differ.
"""

from __future__ import annotations

import csv
import gc
import itertools
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from scipy import optimize

from ..errors import GranoscError
from ..io.atomic import atomic_open
from ..numeric.batch import batch_equilibria, branch_roots, derivative, horner
from ..numeric.roots import BRENT_RTOL, BRENT_XTOL, EDGE_TOL, FOLD_RTOL
from .columns import BIFURCATION_COLUMNS
from .results import EquilibriumKind, jsonable

if TYPE_CHECKING:
    from ..model.quantity import Quantity
    from ..numeric.batch import BatchModel
    from .parametric import EquilibriumPoint, ParametricModel

__all__ = ["Bifurcation", "Fold", "bifurcation"]

#: Two folds this close (relative in the value, absolute in nu) are one, found twice;
#: a refined fold this far (relative to the interval) outside its grid interval still belongs to it.
SAME_FOLD_TOL = 1e-9
#: A refined fold this close (in nu) to the steady state at its value is the
#: steady state on a spinodal, an exchange: there the Jacobian of the fold
#: equations is singular and Newton's method stops ~1e-8 from it (fig. 4 at nu0
#: = 0.598), while a fold (a centre and a saddle meeting) lies away from nu0.
EXCHANGE_TOL = 1e-6
#: A refined fold within this distance of the steady state (in nu) is taken for
#: an exchange where the steady state's slope changes sign within
#: EXCHANGE_BRACKET of its value (relative): Newton stops short of an exchange,
#: a singular solution of the fold equations, by more than EXCHANGE_TOL at times.
EXCHANGE_NEAR = 1e-4
EXCHANGE_BRACKET = 1e-4
#: Where Newton's method from the equilibria at the ends of an interval reaches
#: no fold inside it (a coarse grid: the pair has moved far from where it
#: vanishes; or a pair that vanishes through a kink, where no fold equation
#: holds), the interval is halved this many times on the side where the number
#: of equilibria changes (to 1e-6 of it), and Newton's method tried again there.
FOLD_BISECTIONS = 20
#: The steady state's slope ``dp1/dnu`` (Pa) from the array form is taken as
#: possibly of either sign where it is within this fraction of the rounding
#: scale of its Taylor sum (``sum k |c_k| |h|^(k-1)``): the scalar form the
#: exchanges are refined on (compiled from the formula, monomials at a free
#: ``nu0``) carries up to ~1e-11 of that scale, so such a neighbour pair is
#: decided by the scalar slopes, as the diagram of values one by one is.
STEADY_SLOPE_RTOL = 1e-9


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

    Made by :func:`bifurcation`.  The same equilibria as columns: :attr:`nu`,
    :attr:`slope` and :attr:`kind`, arrays ``(len(values), m)`` padded past each
    value's last.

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
    quantity : granosc.model.Quantity or None
        The quantity varied (SI unit, description), for the faces that show
        units (:meth:`to_xarray`).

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
    quantity: Quantity | None = None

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

    @cached_property
    def nu(self) -> np.ndarray:
        """The equilibria as columns: ``(len(values), m)``, each value's
        volume fractions in increasing order, NaN past its last (``m`` the
        largest count).

        Examples
        --------
        >>> import granosc
        >>> diagram = granosc.bifurcation(granosc.scenario_model("fig4").model, "nu0", [0.56, 0.61])
        >>> diagram.nu.round(4).tolist()
        [[0.56, nan, nan], [0.588, 0.61, 0.659]]
        """
        return self._column(lambda e: e.nu, np.nan)

    @cached_property
    def slope(self) -> np.ndarray:
        """``dp1/dnu`` (Pa) at each equilibrium, in the layout of :attr:`nu` (NaN past each row's last).

        Examples
        --------
        >>> import granosc
        >>> diagram = granosc.bifurcation(granosc.scenario_model("fig4").model, "nu0", [0.56, 0.61])
        >>> (diagram.slope > 0).tolist()
        [[True, False, False], [True, False, True]]
        """
        return self._column(lambda e: e.slope, np.nan)

    @cached_property
    def kind(self) -> np.ndarray:
        """The kind of each equilibrium (``"centre"``, ``"saddle"``, ``"degenerate"``,
        ``"boundary"``), in the layout of :attr:`nu`, ``""`` past each row's last.

        Examples
        --------
        >>> import granosc
        >>> granosc.bifurcation(granosc.scenario_model("fig4").model, "nu0", [0.56, 0.61]).kind.tolist()
        [['centre', '', ''], ['centre', 'saddle', 'centre']]
        """
        return self._column(lambda e: str(e.kind), "")

    def _column(self, field_of, missing) -> np.ndarray:
        counts = self.count()
        width = int(counts.max(initial=0))
        flat = [field_of(e) for eqs in self.equilibria for e in eqs]
        out = np.full((len(counts), width), missing, dtype=object if isinstance(missing, str) else float)
        out[np.arange(width) < counts[:, None]] = flat  # row by row, as the rows were flattened
        return out.astype(str) if isinstance(missing, str) else out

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
        return jsonable(
            {
                "name": self.name,
                "folds": [f.to_dict() for f in self.folds],
                "points": [
                    {"value": v, "equilibria": [e.to_dict() for e in eqs]}
                    for v, eqs in zip(self.values, self.equilibria, strict=False)
                ],
            }
        )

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
            w.writerow([self.name, *(c.name for c in BIFURCATION_COLUMNS)])
            for v, eqs in zip(self.values, self.equilibria, strict=False):
                for e in eqs:
                    w.writerow([f"{v:.17g}", f"{e.nu:.17g}", e.kind, f"{e.slope:.17g}"])

    def to_pandas(self, folds: bool = False):
        """The diagram as a :class:`pandas.DataFrame`: a row per equilibrium and
        value, as :meth:`write_csv` (``nu``, ``kind`` categorical, ``dp1_dnu_Pa``
        in Pa), indexed by the value (SI) and the equilibrium's place in order
        of ``nu``; or, with ``folds``, a row per fold (``fold_value``, ``fold_nu``,
        ``fold_kind``).  Units and descriptions in ``attrs``; see :mod:`granosc.analysis.frames`.

        Parameters
        ----------
        folds : bool
            The folds instead of the equilibria.

        Raises
        ------
        GranoscError
            pandas is not installed (``pip install 'granosc[pandas]'``).

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> frame = granosc.bifurcation(fig6, "nu0", [0.58, 0.62]).to_pandas()
        >>> frame["kind"].tolist(), frame.attrs["units"]["dp1_dnu_Pa"]
        (['centre', 'saddle', 'centre', 'centre'], 'Pa')
        """
        from .frames import bifurcation_frame

        return bifurcation_frame(self, folds)

    def to_xarray(self):
        """The diagram as an :class:`xarray.Dataset`: ``nu``, ``kind`` and
        ``dp1_dnu_Pa`` on dimensions (the quantity varied, ``equilibrium``: the
        layout of :attr:`nu`, NaN and ``""`` past each value's last),
        ``equilibria`` (their number at each value) and the folds on dimension
        ``fold``, with ``units`` and ``long_name``; see :mod:`granosc.analysis.frames`.

        Raises
        ------
        GranoscError
            xarray is not installed (``pip install 'granosc[xarray]'``).

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> ds = granosc.bifurcation(fig6, "K", [41.0, 410.9]).to_xarray()
        >>> ds["kind"].values.tolist(), ds["linear_contact.K"].attrs["units"]
        ([['centre', 'saddle', 'centre'], ['centre', 'saddle', 'centre']], 'N/m')
        """
        from .frames import bifurcation_dataset

        return bifurcation_dataset(self)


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

    quantity = model.quantity(name, role="quantity to vary")
    name = quantity.name
    values = values_of(name, values)
    for v in {float(values.min()), float(values.max())}:
        concrete(model, [name], [v])  # a clear error for a value out of range
    pm = ParametricModel(model, [name])
    bm = pm.batch
    eqs, scalar = _equilibria(pm, bm, values)
    folds: list[Fold] = []

    def known(v_f, nu_f):
        return any(
            abs(f.value - v_f) <= SAME_FOLD_TOL * (1 + abs(v_f)) and abs(f.nu - nu_f) <= SAME_FOLD_TOL for f in folds
        )

    def refine(nu_guess, v_guess, a, b) -> bool:
        """Newton from the guess; whether it reached a fold inside [a, b]."""
        try:
            found = pm.fold(nu_guess, v_guess)
        except GranoscError:
            return False
        if not _inside(found.value, a, b):
            return False
        if abs(found.nu - pm.nu0((found.value,))) <= EXCHANGE_TOL:
            return False  # the steady state on a spinodal: an exchange, found by its slope
        if abs(found.nu - pm.nu0((found.value,))) <= EXCHANGE_NEAR and exchange_near(found.value, a, b):
            return False  # Newton crept toward an exchange (two in one interval cancel in the slopes' signs)
        if not known(found.value, found.nu):
            folds.append(Fold(value=found.value, nu=found.nu))
        return True

    # the steady state nu0 is an equilibrium at every value (p1 = P - P(nu0));
    # where its slope changes sign it passes a spinodal and swaps stability
    # with the root it meets there
    def steady_slope(v):
        n0 = pm.nu0((v,))
        return float(pm.dp1(np.array([n0]), (v,))[0])

    def exchange_near(v, a, b) -> bool:
        """Whether the steady state's slope changes sign within EXCHANGE_BRACKET of
        ``v`` (inside [a, b]): then the fold equations' solution Newton went for is
        that exchange, singular for them (Newton converges linearly there and stops
        short of it, up to ~1e-6 away on fig. 4 at nu0 = 0.64), located here by
        Brent's method on the slope instead and kept as the exchange."""
        width = EXCHANGE_BRACKET * max(abs(v), 1.0)
        lo, hi = max(min(a, b), v - width), min(max(a, b), v + width)
        s_lo, s_hi = steady_slope(lo), steady_slope(hi)
        if not s_lo * s_hi < 0:
            return False
        v_f = optimize.brentq(steady_slope, lo, hi, xtol=BRENT_XTOL, rtol=BRENT_RTOL)
        if not known(v_f, pm.nu0((v_f,))):
            folds.append(Fold(value=v_f, nu=pm.nu0((v_f,)), kind="exchange"))
        return True

    for i in _sign_changes(pm, bm, values, steady_slope):
        v_f = optimize.brentq(steady_slope, float(values[i]), float(values[i + 1]), xtol=BRENT_XTOL, rtol=BRENT_RTOL)
        folds.append(Fold(value=v_f, nu=pm.nu0((v_f,)), kind="exchange"))
    # equilibria counted with multiplicity: a value on a spinodal holds a double
    # root (degenerate) that is a centre and a saddle met; where the steady state
    # passes a spinodal at a value, the count dips there without any fold
    counts = np.fromiter(map(len, eqs), dtype=int, count=len(eqs))
    for i in scalar:  # only the scalar root finder finds degenerate roots
        counts[i] = _count(eqs[i])

    def newton(va, vb, ea, eb, within=None) -> bool:
        """Newton's method toward a fold between the values va and vb, whose
        equilibria ea and eb differ in number; whether it reached one inside
        ``within`` (an interval of values; by default [va, vb])."""
        more, v_more, fewer, v_fewer = (ea, va, eb, vb) if _count(ea) > _count(eb) else (eb, vb, ea, va)
        # the pair that vanishes: adjacent centre and saddle (a double root at the
        # value standing for either, or for both met), the one farthest from every
        # root on the other side
        pairs = [(a, b) for a, b in itertools.pairwise(more) if _opposite(a.kind, b.kind)]
        pairs += [(e, e) for e in more if e.kind == EquilibriumKind.DEGENERATE]
        pairs.sort(key=lambda p: min(abs(p[0].nu - f.nu) for f in fewer) if fewer else 1.0, reverse=True)
        a_in, b_in = within or (va, vb)
        # from the value with the pair first; on a coarse grid Newton may reach
        # another solution of the fold equations (an exchange nearer in value),
        # so then from the middle of the interval and its other end, then the next pair
        return any(
            refine(0.5 * (a.nu + b.nu), v, a_in, b_in) for a, b in pairs for v in (v_more, 0.5 * (va + vb), v_fewer)
        )

    def seek(va, vb, ea, eb, depth=0, grid=None) -> None:
        """A fold between va and vb: Newton from the ends; where it reaches none
        (the pair has moved far from where it vanishes), again on the halves
        where the number changes, halved FOLD_BISECTIONS times.  There, the fold
        Newton reaches may lie just outside the last half (the root finder loses
        the vanishing pair a little before the fold, where the two are closer than
        it resolves: 3.5e-9 before it on a fold of fig. 4 with chains): it counts
        where it lies inside the grid interval ``grid`` the search began in."""
        grid = grid or (va, vb)
        if depth == 0 and newton(va, vb, ea, eb):
            return
        if depth == FOLD_BISECTIONS:
            newton(va, vb, ea, eb, within=grid)
            return
        vm = 0.5 * (va + vb)
        em = tuple(pm.equilibria((vm,)))
        if _count(em) != _count(ea):
            seek(va, vm, ea, em, depth + 1, grid)
        if _count(em) != _count(eb):
            seek(vm, vb, em, eb, depth + 1, grid)

    for i in np.nonzero(counts[:-1] != counts[1:])[0].tolist():
        seek(float(values[i]), float(values[i + 1]), eqs[i], eqs[i + 1])
    folds.sort(key=lambda f: f.value)
    return Bifurcation(name=name, values=tuple(values.tolist()), equilibria=eqs, folds=tuple(folds), quantity=quantity)


def _equilibria(pm: ParametricModel, bm: BatchModel | None, values: np.ndarray) -> tuple[tuple, list[int]]:
    """The equilibria at each value, in order: from the array engine where it
    vouches for the value, from :meth:`ParametricModel.equilibria` otherwise;
    and the indices of the values the latter took."""
    if bm is None:  # an edge that moves, or a branch that is not a polynomial
        return tuple(tuple(pm.equilibria((v,))) for v in values.tolist()), list(range(len(values)))
    found = batch_equilibria(bm, [values])
    scalar = (found.deferred != 0) | _doubtful(bm, found.nu, found.slope, values)
    rows = _rows(found.nu, found.slope)
    indices = np.nonzero(scalar)[0].tolist()
    for i in indices:
        rows[i] = tuple(pm.equilibria((float(values[i]),)))
    return tuple(rows), indices


def _doubtful(bm: BatchModel, nu: np.ndarray, slope: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The values whose equilibria the scalar root finder might classify or
    place otherwise than the array engine did, beyond the engine's own
    deferrals: a root whose slope is at most :data:`~granosc.numeric.roots.FOLD_RTOL`
    of the largest ``|dp1/dnu|`` on its branch (the scalar path calls a root
    ``degenerate`` below that fraction of the slope's scale on the branch's
    samples, which this largest value bounds), or a root within
    :data:`~granosc.numeric.roots.EDGE_TOL` of an end of the physical range
    (the scalar path samples the range a rounding inside its ends)."""
    n = len(values)
    coefficients = bm.coefficients([values], n)
    found = ~np.isnan(nu)
    branch = bm.branch_of(np.where(found, nu, bm.lower))
    out = np.any(found & ((nu - bm.lower <= EDGE_TOL) | (bm.upper - nu <= EDGE_TOL)), axis=1)
    last = len(bm.branches) - 1
    for j, b in enumerate(bm.branches):
        lo = (bm.lower if j == 0 else b.lower) - b.centre
        hi = (bm.upper if j == last else b.upper) - b.centre
        slope_coefficients = derivative(coefficients[j])
        # |dp1/dnu| is largest at an end of the branch or where d2p1/dnu2 vanishes inside
        inner, _ = branch_roots(derivative(slope_coefficients), lo, hi)
        at = np.concatenate([np.full((n, 1), lo), np.full((n, 1), hi), inner], axis=1)
        largest = np.nanmax(np.abs(horner(slope_coefficients, np.where(np.isnan(at), lo, at))), axis=1)
        out |= np.any(found & (branch == j) & (np.abs(slope) <= FOLD_RTOL * largest[:, None]), axis=1)
    return out


@contextmanager
def _collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector paused: building 1e5 rows of
    :class:`EquilibriumPoint` (no cycles among them) otherwise triggers full
    collections that scan every object alive, sympy's included, more than
    doubling the time (measured for 250,000 points with granosc imported:
    0.43-0.48 s paused, 1.1-1.2 s not)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _rows(nu: np.ndarray, slope: np.ndarray) -> list:
    """Rows of :class:`EquilibriumPoint` from the ``(n, m)`` columns (NaN past each
    row's last): a centre where the slope is positive, a saddle otherwise."""
    from .parametric import EquilibriumPoint

    counts = np.sum(~np.isnan(nu), axis=1).tolist()
    with _collector_paused():
        kinds = np.where(slope > 0, EquilibriumKind.CENTRE, EquilibriumKind.SADDLE).tolist()
        return [
            tuple(map(EquilibriumPoint, xs[:c], ks[:c], ss[:c]))
            for xs, ks, ss, c in zip(nu.tolist(), kinds, slope.tolist(), counts, strict=False)
        ]


def _sign_changes(pm: ParametricModel, bm: BatchModel | None, values: np.ndarray, steady_slope) -> list[int]:
    """The ``i`` where the steady state's slope ``dp1/dnu`` at ``nu0`` changes sign
    between ``values[i]`` and ``values[i + 1]``, decided on the scalar slopes
    (``steady_slope``, which the exchange is refined on); only neighbours whose
    slopes from the array form differ in sign or are within
    :data:`STEADY_SLOPE_RTOL` of their rounding scale of zero are asked."""
    if bm is None:
        slopes = np.array([steady_slope(v) for v in values.tolist()])
        return np.nonzero(slopes[:-1] * slopes[1:] < 0)[0].tolist()
    slope, scale = _steady_slopes(bm, values)
    near_zero = np.abs(slope) <= STEADY_SLOPE_RTOL * scale
    candidates = np.nonzero((slope[:-1] * slope[1:] < 0) | near_zero[:-1] | near_zero[1:])[0].tolist()
    scalar: dict[int, float] = {}

    def at(i):
        if i not in scalar:
            scalar[i] = steady_slope(float(values[i]))
        return scalar[i]

    return [i for i in candidates if at(i) * at(i + 1) < 0]


def _steady_slopes(bm: BatchModel, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``dp1/dnu`` (Pa) at the steady state of every value, on the branch above
    at an edge, from each branch's Taylor coefficients shifted to ``nu0``; and
    its rounding scale, the same sum of absolute terms (Pa)."""
    n = len(values)
    coefficients = bm.coefficients([values], n)
    nu0 = np.broadcast_to(np.asarray(bm.nu0_of(values), dtype=float), (n,))
    branch = bm.branch_of(nu0)
    slope, scale = np.empty(n), np.empty(n)
    for j, b in enumerate(bm.branches):
        mask = branch == j
        if not np.any(mask):
            continue
        slope_coefficients, h = derivative(coefficients[j][:, mask]), nu0[mask] - b.centre
        slope[mask] = horner(slope_coefficients, h)
        scale[mask] = horner(np.abs(slope_coefficients), np.abs(h))
    return slope, scale


def _count(equilibria) -> int:
    """The number of equilibria with multiplicity (a degenerate one is two)."""
    return len(equilibria) + sum(e.kind == EquilibriumKind.DEGENERATE for e in equilibria)


def _opposite(a: EquilibriumKind, b: EquilibriumKind) -> bool:
    """Whether two neighbouring equilibria may be a centre and a saddle that meet at a fold."""
    kinds = {a, b}
    return kinds == {EquilibriumKind.CENTRE, EquilibriumKind.SADDLE} or (
        EquilibriumKind.DEGENERATE in kinds
        and kinds <= {EquilibriumKind.CENTRE, EquilibriumKind.SADDLE, EquilibriumKind.DEGENERATE}
    )


def _inside(v, a, b) -> bool:
    lo, hi = sorted((float(a), float(b)))
    return lo - SAME_FOLD_TOL * (hi - lo) <= v <= hi + SAME_FOLD_TOL * (hi - lo)
