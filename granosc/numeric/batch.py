"""Exact orbits over whole arrays of parameter values: the array engine.

A sweep asks for the orbit of one model at thousands to millions of values
of some of its quantities.  :func:`granosc.numeric.batch_compile.compile_batch` turns a model whose
branches are polynomials in ``nu`` (the coefficients any functions of the
free quantities) into a :class:`BatchModel`: per branch, the Taylor
coefficients of ``p1`` about a fixed centre as numpy functions of the
values, so that at every point

* the equilibria are the real roots of each branch's polynomial
  (:func:`branch_roots`: the roots of the derivative cut the branch into
  monotone pieces, each solved by bracketed Newton), vectorised over the
  points;
* ``int p1`` from any volume fraction is an exact polynomial in the offset
  (:meth:`BatchModel.integral`), so ``E - U`` near a turning point keeps its
  relative accuracy without an inner quadrature;
* the turning points are bracketed between the critical points of ``U`` and
  solved by Newton on that polynomial, in offsets from the critical point
  (or start) that brackets them, so a turning point 1e-9 past a kink is
  known to the digits of its distance from the kink;
* the period is fixed Gauss-Legendre quadrature of ``dt = dnu / sqrt(2 (E -
  U))`` on each smooth piece between the turning points, the kinks and the
  point where the orbit is cut into its halves (a kink inside it where one
  fits, else its middle: :func:`_split`), after ``nu = t + sigma (eps +
  w^2)`` about the turning point ``t`` of that half (or, on a piece that
  begins at a kink just past it, about the zero ``eps`` of that piece's own
  formula for ``E - U``; from a turning point just short of a saddle, after
  ``y = c sinh(z)^2``, ``c`` the distance to the mirror zero past the
  saddle: :func:`_mirror_piece`; at a saddle passed over, after ``x = s -+ h
  sinh(z)``): the inverse square roots become smooth integrands.  The error
  estimate is the change from half the nodes, plus, by a saddle, what the
  rounding of ``E - U`` there does to the period.

Everything is numpy on arrays of points: no Python per point.  Points the
fixed rules cannot vouch for (a start on an equilibrium, an orbit too small
for its turning points to be placed, a turning point on a saddle, a saddle
passed over next to a turning point or with little energy to spare, a fold,
an equilibrium on an edge, an error estimate above
:data:`FIXED_NODES_RTOL`) are returned *deferred*, with the reason, for the
scalar exact path (:func:`granosc.analysis.orbits.orbit_of`) to decide;
an orbit turning so close to a saddle that double precision cannot place
it is refused (``UNRESOLVED``): never a silently wrong number.  Volume fractions are dimensionless, ``p1``
in Pa, ``rho_s H0^2`` in kg/m, energies (``U``, ``E``) in 1/s^2, times in s.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .roots import EDGE_TOL, TOUCH_RTOL  # one set of root tolerances: the scalar root finder's
from .rows import row_any, row_count, row_first, row_max, row_min

__all__ = [
    "BatchModel",
    "PolynomialBranch",
    "BatchOrbits",
    "BatchEquilibria",
    "batch_orbits",
    "batch_equilibria",
    "branch_roots",
    "BATCH_NODES",
    "FIXED_NODES_RTOL",
    "Deferral",
]

#: Gauss-Legendre nodes per smooth piece of the period integral (in the
#: variable ``w`` of the module's substitution); the error estimate is the
#: change from half as many.  Orbits it does not settle are taken again with
#: twice and four times as many (a root of ``E - U`` just beyond a turning
#: point, from a saddle nearby, makes the integrand vary fast there).  On fig. 6 the integrand in ``w`` is analytic
#: in an ellipse of parameter ~3.4 about each piece: 12 nodes are good to
#: ~2e-13, 24 to rounding.
BATCH_NODES = 24
#: A fixed-node period is kept when halving the nodes changes it by less than
#: this (relative), as on the scalar path; otherwise the point is deferred.
FIXED_NODES_RTOL = 1e-11
#: Newton steps at most (bracketed: a step leaving the bracket is a bisection).
NEWTON_STEPS = 100
#: :func:`solve_bracketed` evaluates every point while more than this fraction of them iterate.
FULL_WIDTH = 0.5
#: Newton has converged when its step is below this many ulps of the offset.
NEWTON_ULPS = 4
#: Where a piece of the period integral begins this close to a turning point
#: (relative to its length) past a kink, it is integrated about the zero of
#: its own formula for ``E - U`` (see the module): beyond, the integrand is
#: smooth enough on the piece for plain nodes.
ANCHOR_RATIO = 0.1
#: A turning point short of a saddle: the mirror zero of ``E - U`` past the saddle
#: is sought between the saddle's distance and this many times it (about 2 for
#: a symmetric hump).
MIRROR_REACH = 8.0
#: The rounding of ``E - U`` at a node is taken as this many ulps of its sum of
#: absolute terms (the bound the error estimate adds to the change from half
#: the nodes).
ROUNDING_ULPS = 16
#: ``U = E`` is decided to this fraction of the potential's scale (about the
#: rounding of ``U`` there); shared with the scalar path, :mod:`granosc.analysis.orbits`.
LEVEL_RTOL = 1e-14
#: Turning points are sought no closer to the ends of the physical range than
#: this fraction of it (``p1`` may diverge there; shared with the scalar path).
RANGE_MARGIN = 1e-12
#: A start at rest this close to a critical point is left to the scalar path
#: (:data:`granosc.analysis.orbits.EQUILIBRIUM_TOL`, with room).
EQUILIBRIUM_TOL = 1e-12
#: Orbits with ``E - U(c)`` below this many times the resolution of ``U = E``
#: about a centre ``c`` may be in the harmonic limit of the scalar path
#: (shared with it): deferred.
HARMONIC_PREFILTER = 1e12
#: Room kept above the scalar path's harmonic limit (a factor on its threshold).
HARMONIC_ROOM = 10.0
#: An orbit turning short of a saddle by less than this fraction of its largest
#: kinetic energy is ``near_separatrix`` (on the scalar path too), as is one
#: passing a saddle with less than that left there; the engine defers a saddle
#: passed over next to a turning point (within this fraction of the amplitude)
#: or with less than this (times :data:`SADDLE_ROOM`) to spare.
NEAR_SEPARATRIX = 1e-3
#: Room kept above the scalar path's threshold for a saddle passed over near the
#: separatrix (its largest kinetic energy is sampled, this one is at the centres).
SADDLE_ROOM = 2.0
#: ``E - U`` by a saddle is known to this many ulps of the well's depth (the
#: rounding of ``int p1`` from the start): the noise a turning point there inherits.
NOISE_ULPS = 4
#: An orbit turning short of a saddle whose period that noise moves by more
#: than this (relative), or whose turning point by more than
#: :data:`AMPLITUDE_NOISE_LIMIT` of its amplitude, is refused (UNRESOLVED):
#: within ~1e-9 of the separatrix energy no double-precision path can place it.
PERIOD_NOISE_LIMIT = 1e-9
AMPLITUDE_NOISE_LIMIT = 1e-12
#: An orbit is cut into its halves at a kink inside it where each side's branch
#: formula, continued past the kink, keeps ``E - U > 0`` for this many times
#: that side's length (see ``_split``): a zero that far beyond the end of a
#: half leaves its integrand analytic in an ellipse wide enough for the fixed
#: nodes (else the orbit is cut at its middle).
SPLIT_RATIO = 0.5


class Deferral:
    """Why a point was left to the scalar path (the codes of :attr:`BatchOrbits.deferred`)."""

    NONE = 0
    OUTSIDE = 1  #: the start is outside the physical range
    EDGE = 2  #: an equilibrium on or within EDGE_TOL of an interior edge
    FOLD = 3  #: a touching root of a branch
    AT_REST = 4  #: at rest on or next to a critical point
    LEVEL = 5  #: a turning point on a critical point (U = E there)
    SMALL = 6  #: small enough for the harmonic limit
    SADDLE = 7  #: a turning point on or near a saddle
    OVER_SADDLE = 8  #: a saddle passed over
    QUADRATURE = 9  #: the fixed nodes disagree with half of them
    NOT_CONVERGED = 10  #: Newton did not converge, or a value is not finite
    UNRESOLVED = 11  #: so close to the separatrix that double precision cannot place the orbit: refused

    TEXT: ClassVar[dict[int, str]] = {
        0: "",
        1: "outside the physical range",
        2: "equilibrium on an edge",
        3: "fold",
        4: "at rest on an equilibrium",
        5: "turning point on a critical point",
        6: "harmonic limit",
        7: "turning point near a saddle",
        8: "passes over a saddle",
        9: "fixed nodes not converged",
        10: "not converged",
        11: "too close to the separatrix to resolve in double precision",
    }


@dataclass(frozen=True)
class PolynomialBranch:
    """One smooth branch whose ``p1`` (Pa) is a polynomial in ``nu``.

    ``p1(nu) = sum_k c_k (nu - centre)^k``, each ``c_k`` a function of the
    free values (``coefficients``, lowest order first, each returning a
    number or an array of the points' shape).  Branches hold
    ``lower <= nu < upper``; the first and last extend beyond.
    """

    lower: float
    upper: float
    centre: float
    coefficients: tuple[Callable[..., np.ndarray | float], ...]
    #: no coefficient depends on the values: one set of roots serves every point
    constant: bool = False

    @property
    def degree(self) -> int:
        return len(self.coefficients) - 1

    def taylor(self, values: Sequence[np.ndarray], n: int) -> np.ndarray:
        """The coefficients at ``n`` points, shape ``(degree + 1, n)``, Pa per unit of ``nu^k``."""
        out = np.empty((len(self.coefficients), n))
        for k, c in enumerate(self.coefficients):
            out[k] = c(*values)
        return out

    def magnitudes(self, values: Sequence[np.ndarray], n: int) -> np.ndarray:
        """Each coefficient's scale of rounding (the sum of its terms' absolute
        values where it has terms, else its absolute value), shape ``(degree + 1, n)``."""
        out = np.empty((len(self.coefficients), n))
        for k, c in enumerate(self.coefficients):
            out[k] = c.magnitude(*values) if hasattr(c, "magnitude") else np.abs(c(*values))
        return out


@dataclass(frozen=True)
class BatchModel:
    """A model compiled for arrays of values: polynomial branches, inertia and steady state.

    Attributes
    ----------
    branches : tuple of PolynomialBranch
        In order of volume fraction; ``edges`` between them.
    lower, upper : float
        The physical range of ``nu``.
    inertia_of, nu0_of : callable
        ``rho_s H0^2`` (kg/m) and ``nu0`` as functions of the values (numbers or arrays).
    """

    branches: tuple[PolynomialBranch, ...]
    lower: float
    upper: float
    inertia_of: Callable[..., np.ndarray | float]
    nu0_of: Callable[..., np.ndarray | float]

    @functools.cached_property
    def constant_roots(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """The roots (and touching flags) of each branch that does not depend on the values,
        by branch index, as :func:`branch_roots` gives them for one point: filled by
        :func:`_equilibria` on first use and kept with the model (they were found again in
        every block, ~1.4 ms of numpy's calls on one point)."""
        return {}

    @property
    def edges(self) -> tuple[float, ...]:
        """The interior edges, increasing."""
        return tuple(b.upper for b in self.branches[:-1])

    def coefficients(self, values: Sequence[np.ndarray], n: int) -> list[np.ndarray]:
        """Each branch's Taylor coefficients at the ``n`` points (:meth:`PolynomialBranch.taylor`)."""
        return [b.taylor(values, n) for b in self.branches]

    def magnitudes(self, values: Sequence[np.ndarray], n: int) -> list[np.ndarray]:
        """Each branch's :meth:`PolynomialBranch.magnitudes` at the ``n`` points."""
        return [b.magnitudes(values, n) for b in self.branches]

    def term_scale(self, magnitudes: list[np.ndarray], x: np.ndarray, branch: np.ndarray) -> np.ndarray:
        """``sum_k |c_k| |x - centre|^k`` (Pa) on the branch ``branch`` of each point:
        the scale of the rounding of ``p1`` there, of which ``p1`` may be a small remainder."""
        out = np.zeros(np.shape(x))
        for j, b in enumerate(self.branches):
            mask = branch == j
            if np.any(mask):
                out[mask] = horner(magnitudes[j][:, mask], np.abs(x[mask] - b.centre))
        return out

    def branch_of(self, nu: np.ndarray) -> np.ndarray:
        """Index of the branch holding each ``nu`` (an edge belongs to the branch above)."""
        return np.searchsorted(np.array(self.edges, dtype=float), nu, side="right")

    def shifted(self, coefficients: list[np.ndarray], nu: np.ndarray, branch: np.ndarray) -> np.ndarray:
        """Taylor coefficients of ``p1`` about each ``nu`` (shape ``(D + 1, n)``, ``D``
        the largest degree), of the branch ``branch`` of each point."""
        degree = max(b.degree for b in self.branches)
        out = np.zeros((degree + 1,) + np.shape(nu))
        for j, b in enumerate(self.branches):
            mask = branch == j
            if not np.any(mask):
                continue
            out[: b.degree + 1, mask] = taylor_shift(coefficients[j][:, mask], nu[mask] - b.centre)
        return out

    def integral(self, coefficients: list[np.ndarray], x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
        """``int_x0^x1 p1 dnu`` (Pa) per point, exactly on each branch crossed (a
        polynomial in the offset from where the path enters the branch)."""
        total = np.zeros(np.shape(x0))
        lo, hi = np.minimum(x0, x1), np.maximum(x0, x1)
        sign = np.where(x1 >= x0, 1.0, -1.0)
        for j, b in enumerate(self.branches):
            a = -math.inf if j == 0 else b.lower
            c = math.inf if j == len(self.branches) - 1 else b.upper
            u, v = np.clip(lo, a, c), np.clip(hi, a, c)
            mask = v > u
            if not np.any(mask):
                continue
            shifted = taylor_shift(coefficients[j][:, mask], u[mask] - b.centre)
            total[mask] += antiderivative(shifted, v[mask] - u[mask])
        return sign * total


def taylor_shift(coefficients: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Coefficients (lowest first) of ``p(y + h)`` from those of ``p(y)``, per point (Ruffini's rule)."""
    b = np.array(coefficients, dtype=float, copy=True)
    degree = b.shape[0] - 1
    for i in range(degree):
        for j in range(degree - 1, i - 1, -1):
            b[j] += h * b[j + 1]
    return b


def horner(coefficients: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``sum_k c_k y^k`` (``coefficients`` lowest first, one column per point; ``y`` with
    the points on its first axis, and any number of further axes)."""
    extra = np.ndim(y) - (coefficients.ndim - 1)
    cs = coefficients.reshape(coefficients.shape + (1,) * extra) if extra > 0 else coefficients
    if cs.shape[0] == 1:
        return np.zeros(np.broadcast_shapes(np.shape(y), cs.shape[1:])) + cs[0]
    acc = cs[-1] * y
    acc += cs[-2]
    for k in range(cs.shape[0] - 3, -1, -1):
        acc *= y
        acc += cs[k]
    return acc


def antiderivative(coefficients: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``int_0^s p(y) dy = s sum_k c_k s^k / (k + 1)``: exact, with the relative accuracy of a small ``s``."""
    k = np.arange(1, coefficients.shape[0] + 1, dtype=float).reshape((-1,) + (1,) * (coefficients.ndim - 1))
    return s * horner(coefficients / k, s)


def derivative(coefficients: np.ndarray) -> np.ndarray:
    """Coefficients of ``p'`` (lowest first)."""
    k = np.arange(1, coefficients.shape[0], dtype=float).reshape((-1,) + (1,) * (coefficients.ndim - 1))
    return coefficients[1:] * k if coefficients.shape[0] > 1 else np.zeros((1,) + coefficients.shape[1:])


def solve_bracketed(
    fun: Callable[[np.ndarray, np.ndarray | slice], tuple[np.ndarray, np.ndarray]],
    left: np.ndarray,
    right: np.ndarray,
    guess: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The root of ``fun`` between ``left`` and ``right`` per point, where it
    changes sign (or vanishes): Newton steps kept in the bracket, a bisection
    where a step leaves it.

    ``fun(x, idx)`` returns the value and derivative at ``x`` for the points
    ``idx`` (indices into the arrays given here, or a slice of all of them):
    only the points still iterating are evaluated, once most have converged.
    Returns the roots and whether each converged (:data:`NEWTON_ULPS` of the
    root, or a bracket that small).
    """
    lo, hi = np.array(left, dtype=float), np.array(right, dtype=float)
    n = lo.shape[0]
    x = 0.5 * (lo + hi) if guess is None else np.array(guess, dtype=float)
    ok = np.zeros(n, dtype=bool)
    # while most points iterate, all are evaluated (``fun`` gets a slice: its arrays as views) and
    # the converged ones kept as they were; once fewer than FULL_WIDTH of them are left, only those
    # (indices): gathering every array at every step cost more than the steps spared
    every = slice(None)
    active: slice | np.ndarray = every
    live = np.ones(n, dtype=bool)
    f_lo, _ = fun(lo, every)
    sign_lo = np.sign(f_lo)
    eps = NEWTON_ULPS * np.finfo(float).eps
    for _ in range(NEWTON_STEPS):
        xa, la, ha, sa = x[active], lo[active], hi[active], sign_lo[active]
        f, df = fun(xa, active)
        zero = f == 0
        same = np.sign(f) == sa
        la, ha = np.where(same, xa, la), np.where(same, ha, xa)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = xa - f / df
            a, b = np.minimum(la, ha), np.maximum(la, ha)
            inside = (newton > a) & (newton < b)
            # a Newton step below the tolerance is convergence even where it would leave the
            # bracket: x is then the bracket's end, on the root to rounding (bisecting instead
            # crept up on that end from the other one, 30 steps more for 1 orbit in 10)
            small = np.abs(newton - xa) <= eps * np.abs(xa)
        new = np.where(inside, newton, 0.5 * (la + ha))
        tiny = eps * np.maximum(np.abs(new), np.abs(xa))
        converged = zero | small | (np.abs(new - xa) <= tiny) | (b - a <= tiny)
        step = np.where(zero | (small & ~inside), xa, new)
        if active is every:
            x[:], lo[:], hi[:] = np.where(live, step, x), np.where(live, la, lo), np.where(live, ha, hi)
            ok |= live & converged
            live &= ~converged
            left_over = int(np.count_nonzero(live))
            if left_over < FULL_WIDTH * n:
                active = np.nonzero(live)[0]
        else:
            assert isinstance(active, np.ndarray)
            x[active], lo[active], hi[active] = step, la, ha
            ok[active[converged]] = True
            remaining = active[~converged]
            active, left_over = remaining, len(remaining)
        if not left_over:
            break
    return x, ok


def branch_roots(
    coefficients: np.ndarray, lower: np.ndarray | float, upper: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray]:
    """The real roots of ``p(y)`` (coefficients lowest first, per point) in ``lower < y < upper``.

    Returns ``(roots, touching)``: an array ``(n, degree)`` of the roots in
    increasing order, NaN where there are fewer, and whether a critical point
    of ``p`` in the interval is a (numerically) touching root, a fold.  The
    roots of ``p'`` (found the same way) cut the interval into monotone
    pieces; a piece whose ends differ in sign holds one root.
    """
    degree = coefficients.shape[0] - 1
    n = coefficients.shape[1]
    lower = np.broadcast_to(np.asarray(lower, dtype=float), (n,))
    upper = np.broadcast_to(np.asarray(upper, dtype=float), (n,))
    roots = np.full((n, max(degree, 1)), np.nan)
    touching = np.zeros(n, dtype=bool)
    if degree < 1:
        return roots, touching
    if degree == 1:
        with np.errstate(divide="ignore", invalid="ignore"):
            y = -coefficients[0] / coefficients[1]
        roots[:, 0] = np.where((y > lower) & (y < upper), y, np.nan)
        return roots, touching
    if degree == 2:  # the stable quadratic formula (no cancellation in either root)
        c0, c1, c2 = coefficients
        with np.errstate(divide="ignore", invalid="ignore"):
            disc = c1 * c1 - 4 * c2 * c0
            q = -0.5 * (c1 + np.copysign(np.sqrt(np.maximum(disc, 0.0)), c1))
            pair = np.stack([q / c2, c0 / q], axis=1)
            linear = -c0 / c1
        pair = np.where((c2 == 0)[:, None], np.stack([linear, np.full(n, np.nan)], axis=1), pair)
        pair = np.where(((disc < 0) & (c2 != 0))[:, None], np.nan, pair)
        # a double root: the discriminant at the rounding of its terms
        touching |= (
            (np.abs(disc) <= TOUCH_RTOL * np.maximum(c1 * c1, np.abs(4 * c2 * c0)))
            & (c2 != 0)
            & (np.abs(-c1 / (2 * np.where(c2 == 0, 1.0, c2)) - 0.5 * (lower + upper)) < 0.5 * (upper - lower))
        )
        roots[:, :2] = np.where((pair > lower[:, None]) & (pair < upper[:, None]), pair, np.nan)
        roots.sort(axis=1)
        return roots, touching
    slope = derivative(coefficients)
    critical, _ = branch_roots(slope, lower, upper)  # a double root of p' is no fold of p
    ends = np.concatenate([lower[:, None], np.sort(critical, axis=1), upper[:, None]], axis=1)
    ends = np.where(np.isnan(ends), upper[:, None], ends)  # absent critical points: empty pieces at the top
    values = horner(coefficients, ends)
    finite = np.abs(np.where(np.isfinite(values), values, 0.0))
    scale = row_max(finite)
    at_critical = np.abs(values[:, 1:-1]) <= TOUCH_RTOL * scale[:, None]
    touching |= row_any(at_critical & ~np.isnan(critical))
    count = 0
    for i in range(ends.shape[1] - 1):
        a, b = ends[:, i], ends[:, i + 1]
        fa, fb = values[:, i], values[:, i + 1]
        change = (b > a) & (np.sign(fa) * np.sign(fb) < 0)
        if not np.any(change):
            continue
        idx = np.nonzero(change)[0]
        cs, ds = coefficients[:, idx], slope[:, idx]
        # Newton from the chord's zero (false position), a few steps closer than the middle
        with np.errstate(divide="ignore", invalid="ignore"):
            chord = a[idx] - fa[idx] * (b[idx] - a[idx]) / (fb[idx] - fa[idx])
        chord = np.where((chord > a[idx]) & (chord < b[idx]), chord, 0.5 * (a[idx] + b[idx]))

        def newton(y, k, cs=cs, ds=ds):  # this piece's polynomial and its slope at the points k
            return horner(cs[:, k], y), horner(ds[:, k], y)

        y, ok = solve_bracketed(newton, a[idx], b[idx], guess=chord)
        column = roots[idx]
        slot = row_count(~np.isnan(column))
        column[np.arange(len(idx)), np.minimum(slot, degree - 1)] = np.where(ok, y, np.nan)
        roots[idx] = column
        touching[idx] |= ~ok
        count += 1
    roots.sort(axis=1)
    return roots, touching


@dataclass(frozen=True)
class BatchEquilibria:
    """The equilibria (roots of ``p1``) at ``n`` points, as arrays.

    Attributes
    ----------
    nu : ndarray
        ``(n, m)``: each point's equilibria in increasing order, NaN past the last.
    slope : ndarray
        ``(n, m)``: ``dp1/dnu`` there, Pa (a centre where positive, a saddle where negative).
    deferred : ndarray
        A :class:`Deferral` code per point: ``FOLD`` where a branch touches zero
        (a double root), ``EDGE`` where an equilibrium sits on or within
        :data:`EDGE_TOL` of an interior edge, or ``p1`` vanishes or changes sign
        there (a boundary equilibrium): those are the scalar root finder's
        (:func:`granosc.numeric.roots.model_roots`).
    """

    nu: np.ndarray
    slope: np.ndarray
    deferred: np.ndarray


def batch_equilibria(bm: BatchModel, values: Sequence[np.ndarray], n: int | None = None) -> BatchEquilibria:
    """Every equilibrium of ``bm`` at each point of ``values`` (one array per free
    quantity, SI), vectorised over the points (:func:`branch_roots` per branch).

    Parameters
    ----------
    bm : BatchModel
        The compiled model.
    values : sequence of ndarray
        One array of ``n`` values per free quantity.
    n : int, optional
        The number of points (needed only when there are no free values).

    Examples
    --------
    >>> import granosc, numpy as np
    >>> from granosc.analysis.parametric import ParametricModel
    >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
    >>> found = batch_equilibria(pm.batch, [np.array([41.0, 4109.0])])
    >>> found.nu.round(6).tolist(), (found.slope > 0).tolist()
    ([[0.566, 0.6, 0.600948], [0.566, 0.6, 0.600934]], [[True, False, True], [True, False, True]])
    """
    n = len(values[0]) if values else (1 if n is None else n)
    values = [np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in values]
    return _equilibria(bm, bm.coefficients(values, n), n)


def _equilibria(bm: BatchModel, coefficients: list[np.ndarray], n: int) -> BatchEquilibria:
    deferred = np.zeros(n, dtype=np.int8)

    def defer(mask, code):
        deferred[mask & (deferred == 0)] = code

    crit, slopes = [], []
    for j, b in enumerate(bm.branches):
        lo = bm.lower if j == 0 else b.lower
        hi = bm.upper if j == len(bm.branches) - 1 else b.upper
        if b.constant:  # the same roots at every point, and in every block: found once per model
            known = bm.constant_roots
            if j not in known:
                known[j] = branch_roots(coefficients[j][:, :1], lo - b.centre, hi - b.centre)
            one, touch = known[j]
            roots, touching = np.repeat(one, n, axis=0), np.repeat(touch, n)
        else:
            roots, touching = branch_roots(coefficients[j], lo - b.centre, hi - b.centre)
        defer(touching, Deferral.FOLD)
        x = roots + b.centre
        if 0 < j:
            defer(row_any(np.abs(x - b.lower) <= EDGE_TOL), Deferral.EDGE)
        if j < len(bm.branches) - 1:
            defer(row_any(np.abs(x - b.upper) <= EDGE_TOL), Deferral.EDGE)
        ds = derivative(coefficients[j])
        crit.append(x)
        slopes.append(horner(ds, np.where(np.isnan(roots), 0.0, roots)))
    for j, edge in enumerate(bm.edges):
        below = horner(coefficients[j], np.full(n, edge - bm.branches[j].centre))
        above = horner(coefficients[j + 1], np.full(n, edge - bm.branches[j + 1].centre))
        defer(np.sign(below) * np.sign(above) <= 0, Deferral.EDGE)
    nu = np.concatenate(crit, axis=1)
    slope = np.concatenate(slopes, axis=1)
    order = np.argsort(nu, axis=1)  # NaN last
    nu, slope = np.take_along_axis(nu, order, axis=1), np.take_along_axis(slope, order, axis=1)
    slope[np.isnan(nu)] = np.nan
    width = int(np.max(row_count(~np.isnan(nu)), initial=0))  # no column of NaN only
    return BatchEquilibria(nu=nu[:, :width], slope=slope[:, :width], deferred=deferred)


@dataclass(frozen=True)
class BatchOrbits:
    """Orbits at ``n`` points, as columns (SI: s, Hz, 1/s^2).

    ``kind`` holds :class:`granosc.analysis.orbits.OrbitKind` values as
    strings (``periodic``, ``unbounded``) or ``""`` where the point is
    deferred; ``deferred`` the :class:`Deferral` code of each point (0 for
    none).  Unbounded sides have NaN turning points.
    """

    kind: np.ndarray
    energy_above_start: np.ndarray
    nu_min: np.ndarray
    nu_max: np.ndarray
    amplitude: np.ndarray
    period: np.ndarray
    quadrature_error: np.ndarray
    deferred: np.ndarray
    #: the number of equilibria at each point (its roots of p1)
    equilibria: np.ndarray
    #: periodic orbits that pass over a saddle (about both wells)
    over_saddle: np.ndarray
    #: periodic orbits turning short of a saddle by little (their error estimate says by how much)
    near_separatrix: np.ndarray

    @property
    def frequency_hz(self) -> np.ndarray:
        with np.errstate(divide="ignore"):
            return np.where(np.isfinite(self.period), 1.0 / self.period, np.nan)


def batch_orbits(
    bm: BatchModel, values: Sequence[np.ndarray], nu: np.ndarray, rate: float = 0.0, nodes: int = BATCH_NODES
) -> BatchOrbits:
    """The exact orbits through ``(nu, rate)`` at every point of ``values`` (see the module).

    Parameters
    ----------
    bm : BatchModel
        The compiled model.
    values : sequence of ndarray
        One array of ``n`` values per free quantity, SI.
    nu : ndarray
        The start of each orbit (``n`` volume fractions).
    rate : float
        ``d nu/dt`` at the start, 1/s (the same for every point).
    nodes : int
        Gauss-Legendre nodes per piece (:data:`BATCH_NODES`).
    """
    nu = np.asarray(nu, dtype=float)
    n = nu.shape[0]
    values = [np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in values]
    deferred = np.zeros(n, dtype=np.int8)
    kind = np.empty(n, dtype=object)
    kind.fill("")  # fill, not np.full: 25x faster for objects
    nan = np.full(n, np.nan)
    out = dict(
        nu_min=nan.copy(), nu_max=nan.copy(), amplitude=nan.copy(), period=nan.copy(), quadrature_error=nan.copy()
    )
    kinetic = 0.5 * rate**2
    energy = np.full(n, kinetic)

    def defer(mask, code):
        fresh = mask & (deferred == 0)
        deferred[fresh] = code

    inside = (nu > bm.lower) & (nu < bm.upper)
    defer(~inside, Deferral.OUTSIDE)
    coefficients = bm.coefficients(values, n)
    magnitudes = bm.magnitudes(values, n)
    inertia = np.broadcast_to(np.asarray(bm.inertia_of(*values), dtype=float), (n,))

    # -- the critical points of U: each branch's roots, and the edges ----------------------
    found = _equilibria(bm, coefficients, n)
    defer(found.deferred == Deferral.FOLD, Deferral.FOLD)
    defer(found.deferred == Deferral.EDGE, Deferral.EDGE)
    roots, root_slopes = found.nu, found.slope
    saddles = np.where(root_slopes < 0, roots, np.nan)
    centres = np.where(root_slopes > 0, roots, np.nan)
    edges = np.broadcast_to(np.array(bm.edges, dtype=float), (n, len(bm.edges)))
    unsorted = np.concatenate([roots, edges], axis=1)
    order = np.argsort(unsorted, axis=1)  # NaN last
    critical = np.take_along_axis(unsorted, order, axis=1)
    if rate == 0.0:
        defer(row_any(np.abs(critical - nu[:, None]) <= EQUILIBRIUM_TOL), Deferral.AT_REST)

    # -- U relative to the start at the critical points: the level's resolution -----------
    start_ok = deferred == 0
    x_start = np.where(start_ok, nu, 0.5 * (bm.lower + bm.upper))
    # int p1 from the start to every root and edge (Pa), once: the turning points, the harmonic
    # limit and the saddles' margins all read it
    clean = np.where(np.isnan(unsorted), x_start[:, None], unsorted)
    phi_all = (
        np.stack([bm.integral(coefficients, x_start, clean[:, i]) for i in range(clean.shape[1])], axis=1)
        if clean.shape[1]
        else np.zeros((n, 0))
    )
    phi_crit = np.take_along_axis(phi_all, order, axis=1)
    gap_roots = kinetic - phi_all[:, : roots.shape[1]] / inertia[:, None]  # E - U at each root, 1/s^2
    gap_edges = kinetic - phi_all[:, roots.shape[1] :] / inertia[:, None]  # and at each edge
    scale = np.maximum(kinetic, row_max(np.abs(phi_crit), initial=0.0) / inertia)
    tolerance = LEVEL_RTOL * np.maximum(scale, 1e-300)
    start_branch = bm.branch_of(x_start)
    p1_start = horner(bm.shifted(coefficients, x_start, start_branch), np.zeros(n))

    # -- turning points on each side --------------------------------------------------------
    turns = {}
    for direction in (-1, +1):
        turns[direction] = _turning_points(
            bm,
            coefficients,
            inertia,
            x_start,
            kinetic,
            critical,
            phi_crit,
            tolerance,
            p1_start,
            direction,
            rate == 0.0,
            defer,
        )
    (a_anchor, a_off, a_ok), (b_anchor, b_off, b_ok) = turns[-1], turns[+1]
    a, b = a_anchor + a_off, b_anchor + b_off
    live = deferred == 0
    unbounded = live & ~(a_ok & b_ok)
    kind[unbounded] = "unbounded"
    out["nu_min"] = np.where(unbounded & a_ok, a, np.nan)
    out["nu_max"] = np.where(unbounded & b_ok, b, np.nan)
    periodic = live & a_ok & b_ok
    amplitude = 0.5 * ((b_anchor - a_anchor) + (b_off - a_off))

    # -- what the fixed rules leave to the scalar path --------------------------------------
    with np.errstate(invalid="ignore"):
        defer(periodic & (amplitude <= EQUILIBRIUM_TOL), Deferral.SMALL)
        near = (np.abs(a[:, None] - saddles) < NEAR_SEPARATRIX * amplitude[:, None]) | (
            np.abs(b[:, None] - saddles) < NEAR_SEPARATRIX * amplitude[:, None]
        )
        over = (saddles > a[:, None]) & (saddles < b[:, None])
        # a saddle passed over next to a turning point (one just outside is the mirror piece's)
        defer(periodic & row_any(near & over), Deferral.SADDLE)
        inside_centre = (centres >= a[:, None]) & (centres <= b[:, None])
    passes = periodic & row_any(over)
    excess = np.where(inside_centre, gap_roots, 0.0)  # E - U at the centres inside each orbit (1/s^2)
    most = row_max(excess, initial=0.0)  # the orbit's largest kinetic energy: at a centre
    if np.any(inside_centre):
        cx = np.where(inside_centre, centres, x_start[:, None])
        # the scalar path takes the harmonic limit while E - U(c) <= sqrt(tol) omega s, s the
        # distance from the centre to the next critical point: leave it those (with room)
        omega = np.sqrt(np.maximum(np.where(inside_centre, root_slopes, 0.0), 0.0) / inertia[:, None])
        others = np.concatenate([critical, np.full((n, 1), bm.lower), np.full((n, 1), bm.upper)], axis=1)
        gaps = np.abs(others[:, None, :] - cx[:, :, None])
        gaps = np.where((gaps > 0) & np.isfinite(gaps), gaps, np.inf)
        reach = row_min(gaps)
        limit = HARMONIC_ROOM * np.sqrt(tolerance)[:, None] * omega * reach
        small = inside_centre & (excess <= np.minimum(limit, (tolerance * HARMONIC_PREFILTER)[:, None]))
        defer(periodic & row_any(small), Deferral.SMALL)
    if np.any(passes):
        # a saddle passed over with little kinetic energy left is near the separatrix: the scalar
        # path's (its flag and its noise estimate); the largest kinetic energy is at a centre
        close = over & (gap_roots < SADDLE_ROOM * NEAR_SEPARATRIX * most[:, None])
        defer(passes & row_any(close), Deferral.OVER_SADDLE)
    # turning just short of a saddle, the turning point is only as good as E - U is where U is flat:
    # E - U is known to dm (a few ulps of the well's depth), so the orbit is that of a margin
    # U(s) - E known to dm; the period inherits dT = 2 dm / (omega_s margin) (the time spent by
    # the saddle, ln(1/margin) / omega_s, per unit of margin) and the turning point dm / |U'(t)|
    # (|U'(t)| = omega_s sqrt(2 margin) where t is by the saddle). Flagged near the separatrix below
    # NEAR_SEPARATRIX of the largest kinetic energy; dT added to the error estimate; refused
    # (UNRESOLVED) where either passes its limit
    near_flag = np.zeros(n, dtype=bool)
    period_noise = np.zeros(n)  # s
    turn_noise = np.zeros(n)  # volume fraction
    behind = []
    for t, anchor_t, off_t, side in ((a, a_anchor, a_off, -1.0), (b, b_anchor, b_off, +1.0)):
        with np.errstate(invalid="ignore"):
            ahead = np.where((critical - t[:, None]) * side > 0, critical, np.nan)
        far = np.inf * side
        nearest = (row_min if side > 0 else row_max)(np.where(np.isnan(ahead), far, ahead), initial=far)
        at_saddle = saddles == nearest[:, None]
        is_saddle = row_any(at_saddle) & periodic
        behind.append(np.where(is_saddle, side * ((nearest - anchor_t) - off_t), np.inf))
        if np.any(is_saddle):
            margin = row_max(np.where(at_saddle, -gap_roots, -np.inf))  # U(s) - E, 1/s^2
            near_flag |= is_saddle & (margin < NEAR_SEPARATRIX * most)
            # a start at rest is its own turning point, exactly: no noise from solving for it
            solved = is_saddle & ~((off_t == 0) & (t == x_start) & (rate == 0.0))
            # the margin is int p1 from the start to the saddle, known to a few ulps of its size or of
            # the well's depth (the largest kinetic energy); the turning point's E - U to those of the depth
            ulps = NOISE_ULPS * np.finfo(float).eps
            dm_saddle, dm_turn = ulps * np.maximum(most, np.abs(kinetic + margin)), ulps * most
            with np.errstate(divide="ignore", invalid="ignore"):
                omega_s = np.sqrt(np.abs(row_max(np.where(at_saddle, root_slopes, -np.inf))) / inertia)
                period_noise = np.where(
                    solved, np.maximum(period_noise, 2.0 * dm_saddle / (omega_s * margin)), period_noise
                )
                slope_t = np.abs(horner(bm.shifted(coefficients, anchor_t, bm.branch_of(t)), off_t)) / inertia
                turn_noise = np.where(solved, np.maximum(turn_noise, dm_turn / slope_t), turn_noise)
    saddle_cuts = np.where(over, saddles, np.nan)

    # -- the period -------------------------------------------------------------------------
    todo = np.nonzero(periodic & (deferred == 0))[0]
    for rule in (nodes, 2 * nodes, 4 * nodes):  # the orbits the fixed nodes do not settle: again with more
        if not len(todo):
            break
        half, error, rounding, ok = _period(
            bm,
            [c[:, todo] for c in coefficients],
            inertia[todo],
            (a_anchor[todo], a_off[todo]),
            (b_anchor[todo], b_off[todo]),
            amplitude[todo],
            rule,
            saddle_cuts[todo],
            gap_edges[todo],
            (behind[0][todo], behind[1][todo]),
            [m[:, todo] for m in magnitudes],
        )
        period, err = 2.0 * half, 2.0 * error
        good = ok & np.isfinite(period) & (period > 0) & (err <= FIXED_NODES_RTOL * period)
        # what rounding does is added to the claim, not a reason to defer: no other path rounds less
        err = err + 2.0 * rounding + period_noise[todo]
        # the nodes have converged, but the orbit is not resolved in double precision: refused
        unresolved = good & (
            (period_noise[todo] > PERIOD_NOISE_LIMIT * period)
            | (turn_noise[todo] > AMPLITUDE_NOISE_LIMIT * amplitude[todo])
        )
        defer(np.isin(np.arange(n), todo[unresolved]), Deferral.UNRESOLVED)
        good &= ~unresolved
        idx = todo[good]
        kind[idx] = "periodic"
        out["period"][idx], out["quadrature_error"][idx] = period[good], err[good]
        out["nu_min"][idx], out["nu_max"][idx], out["amplitude"][idx] = a[idx], b[idx], amplitude[idx]
        todo = todo[~good & ~unresolved]
    if len(todo):
        defer(np.isin(np.arange(n), todo), Deferral.QUADRATURE)
    kind[deferred != 0] = ""
    for key in ("nu_min", "nu_max", "amplitude", "period", "quadrature_error"):
        out[key][deferred != 0] = np.nan
    count = row_count(~np.isnan(roots))
    return BatchOrbits(
        kind=kind,
        energy_above_start=energy,
        deferred=deferred,
        equilibria=count,
        over_saddle=passes & (deferred == 0),
        near_separatrix=near_flag & (deferred == 0),
        **out,
    )


def _turning_points(
    bm, coefficients, inertia, x_start, kinetic, critical, phi_critical, tolerance, p1_start, direction, at_rest, defer
):
    """The turning points on the side ``direction`` of the starts, as ``(anchor, offset, found)``:
    the turning point is ``anchor + offset``, ``anchor`` the critical point (or the start) below
    it on its way out; ``found`` is false where the motion reaches the end of the range.
    ``phi_critical`` is ``int p1`` from the start to each of ``critical`` (Pa)."""
    n = len(x_start)
    rows = np.arange(n)
    end = (
        bm.upper - RANGE_MARGIN * (bm.upper - bm.lower)
        if direction > 0
        else bm.lower + RANGE_MARGIN * (bm.upper - bm.lower)
    )
    ahead = (critical - x_start[:, None]) * direction > 0
    # nearest first: ``critical`` is in increasing order (NaN last), so the points ahead are, going
    # up, those from the first past the start on, and going down, those before it, read backwards;
    # a rotation of each row puts them first (the rest after them, where their order is not read)
    m = critical.shape[1]
    below = row_count(~ahead & ~np.isnan(critical)) if direction > 0 else row_count(ahead)
    columns = np.arange(m)[None, :]
    order = (columns + below[:, None]) % m if direction > 0 else (below[:, None] - 1 - columns) % m
    stops = np.take_along_axis(np.where(ahead, critical, end), order, axis=1)
    height = np.take_along_axis(phi_critical, order, axis=1) / inertia[:, None] - kinetic  # U - E at each stop
    stops = np.concatenate([stops, np.full((n, 1), end)], axis=1)
    # U - E at the end of the range, where no critical point ahead stops the motion (only there is it read)
    height_end = np.full(n, -np.inf)
    with np.errstate(invalid="ignore"):
        open_ = ~row_any(np.take_along_axis(ahead, order, axis=1) & (height >= -tolerance[:, None]))
    if np.any(open_):
        height_end[open_] = (
            bm.integral([c[:, open_] for c in coefficients], x_start[open_], np.full(int(np.sum(open_)), end))
            / inertia[open_]
            - kinetic
        )
    height = np.concatenate([height, height_end[:, None]], axis=1)
    is_end = stops == end
    height = np.where(is_end, height_end[:, None], height)
    level = (np.abs(height) <= tolerance[:, None]) & ~is_end
    above = height > tolerance[:, None]
    hit = above | level
    first = row_first(hit)
    found = row_any(hit)
    defer(found & level[rows, first], Deferral.LEVEL)
    far = stops[rows, first]
    near = np.where(first > 0, stops[rows, np.maximum(first - 1, 0)], x_start)
    near_height = np.where(first > 0, height[rows, np.maximum(first - 1, 0)], -kinetic)
    anchor, offset = near.copy(), np.zeros(n)
    # at rest and pushed the other way: the start is this side's turning point
    pushed_back = (direction * -p1_start < 0) if at_rest else np.zeros(n, dtype=bool)
    anchor[pushed_back], offset[pushed_back] = x_start[pushed_back], 0.0
    solve = np.nonzero(found & ~pushed_back)[0]
    if len(solve):
        mid = 0.5 * (near[solve] + far[solve])
        branch = bm.branch_of(mid)
        base = near_height[solve]
        shifted = bm.shifted([c[:, solve] for c in coefficients], near[solve], branch)
        inv = 1.0 / inertia[solve]

        def fun(s, k):
            return base[k] + inv[k] * antiderivative(shifted[:, k], s), inv[k] * horner(shifted[:, k], s)

        span = far[solve] - near[solve]
        s, ok = solve_bracketed(fun, np.zeros(len(solve)), span, guess=_quadratic_guess(shifted, base, inv, span))
        offset[solve] = s
        bad = np.zeros(n, dtype=bool)
        bad[solve[~ok]] = True
        defer(bad, Deferral.NOT_CONVERGED)
    found = found | pushed_back
    return anchor, offset, found


def _quadratic_guess(shifted: np.ndarray, base: np.ndarray, inv: np.ndarray, span: np.ndarray) -> np.ndarray:
    """Where ``base + inv (c0 s + c1 s^2 / 2) = 0`` within ``(0, span)`` (the
    turning point's equation to second order), else the bracket's middle:
    Newton's start, a few steps from the root rather than many bisections."""
    qa, qb, qc = 0.5 * inv * shifted[1], inv * shifted[0], base
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(qb * qb - 4 * qa * qc, 0.0))
        q = -0.5 * (qb + np.copysign(disc, qb))
        roots = np.stack([q / qa, qc / q])
    inside = (roots * np.sign(span) > 0) & (np.abs(roots) < np.abs(span))
    best = np.where(inside, np.abs(roots), np.inf).min(axis=0) * np.sign(span)
    return np.where(np.isfinite(best), best, 0.5 * span)


@dataclass(frozen=True)
class _Half:
    """One half of an orbit, from its turning point ``t`` (``anchor + offset``) to the middle."""

    anchor: np.ndarray
    offset: np.ndarray
    sigma: float


@functools.cache
def _rules(nodes: int) -> tuple[np.ndarray, np.ndarray, int]:
    """Gauss-Legendre on [0, 1] with ``nodes`` and with half as many, side by side:
    the nodes, the weights, and where the second rule begins."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    xc, wc = np.polynomial.legendre.leggauss(nodes // 2)
    u = np.concatenate([0.5 * (x + 1.0), 0.5 * (xc + 1.0)])
    weights = np.concatenate([0.5 * w, 0.5 * wc])
    u.setflags(write=False)
    weights.setflags(write=False)
    return u, weights, nodes


@functools.cache
def _powers(degree: int, nodes: int) -> np.ndarray:
    """``u^j`` at both rules' nodes (:func:`_rules`), shape ``(degree + 1, nodes + nodes // 2)``."""
    u = _rules(nodes)[0]
    out = u[None, :] ** np.arange(degree + 1)[:, None]
    out.setflags(write=False)
    return out


def _gap_in_u(
    shifted: np.ndarray, phi: np.ndarray, inv: np.ndarray, sigma: float, w0: np.ndarray, span: np.ndarray
) -> np.ndarray:
    """Coefficients (lowest first, one row per orbit) in ``u`` of
    ``E - U = -(1/I) (phi + sum_k b_k s^(k+1) / (k+1))``, ``s = sigma (w^2 - w0^2)``,
    ``w = w0 + span u``.

    ``s = sigma u (alpha + beta u)`` with ``alpha = 2 w0 span``, ``beta = span^2``,
    so ``s^m = sigma^m sum_j C(m, j) alpha^(m-j) beta^j u^(m+j)``: ``E - U`` is a
    polynomial of degree ``2 (D + 1)`` in ``u``, with exact zeros for its low
    orders where ``w0 = 0`` (at a turning point), which keeps the relative
    accuracy of ``E - U`` as it vanishes.
    """
    degree = shifted.shape[0]  # D + 1: the antiderivative's
    n = shifted.shape[1]
    alpha, beta = 2.0 * w0 * span, span * span
    a_pow, b_pow = [np.ones(n)], [np.ones(n)]
    for _ in range(degree):
        a_pow.append(a_pow[-1] * alpha)
        b_pow.append(b_pow[-1] * beta)
    out = np.zeros((n, 2 * degree + 1))
    out[:, 0] = phi
    at_turning_point = not np.any(alpha)  # w0 = 0 on every row: s^m = sigma^m beta^m u^(2m) alone
    for m in range(1, degree + 1):
        scale = shifted[m - 1] * (sigma**m / m)
        for j in (m,) if at_turning_point else range(m + 1):
            out[:, m + j] += (math.comb(m, j) * scale) * a_pow[m - j] * b_pow[j]
    out *= -inv[:, None]
    return out


def _gap_in_u_squared(
    shifted: np.ndarray, phi: np.ndarray, inv: np.ndarray, sigma: float, span: np.ndarray
) -> np.ndarray:
    """:func:`_gap_in_u` where ``w0 = 0`` (a piece from its turning point): the
    coefficients of ``u^(2m)``, ``m = 0 .. D + 1`` (the odd ones are zero), the
    same digits as those of :func:`_gap_in_u` (``s^m = sigma^m span^(2m) u^(2m)``)."""
    degree = shifted.shape[0]
    n = shifted.shape[1]
    beta = span * span
    out = np.empty((n, degree + 1))
    out[:, 0] = phi
    power = np.ones(n)
    for m in range(1, degree + 1):
        power = power * beta
        out[:, m] = (shifted[m - 1] * (sigma**m / m)) * power
    out *= -inv[:, None]
    return out


def _split(bm, coefficients, inertia, lower_turn, upper_turn, amplitude, saddles, gap_edges):
    """Where each orbit is cut into its two halves: as distances from the lower
    and the upper turning point, and as a volume fraction.

    At a kink inside the orbit where one fits (the kink nearest the middle):
    each half then ends where its branch does, one piece fewer than halves cut
    at the middle with the kink inside one of them.  A kink fits where the
    formula of the branch on each side, continued past the kink, still has
    ``E - U > 0`` at :data:`SPLIT_RATIO` times that side's length beyond it: its
    zero there would be a singularity of the half's integrand just past its
    end (it is where the orbit turned had the branch gone on; its other
    turning point when the kink is near one of them).  Otherwise (no kink
    inside, none that fits, or a saddle passed over) at the middle.  A kink is
    placed by its own value, and its distances are those of :func:`_cuts`, so
    the half ends exactly there.
    """
    (a_anchor, a_off), (b_anchor, b_off) = lower_turn, upper_turn
    n = len(amplitude)
    reach_lo, reach_hi = amplitude.copy(), amplitude.copy()
    where_lo, where_hi = (a_anchor + a_off) + amplitude, (b_anchor + b_off) - amplitude
    if not bm.edges:
        return (reach_lo, where_lo), (reach_hi, where_hi)
    best = np.full(n, np.inf)
    a, b = a_anchor + a_off, b_anchor + b_off
    with np.errstate(invalid="ignore"):
        free = ~row_any((saddles > a[:, None]) & (saddles < b[:, None]))  # True on rows of no saddle
    inv = 1.0 / inertia
    for j, e in enumerate(bm.edges):
        lo, hi = (e - a_anchor) - a_off, (b_anchor - e) + b_off  # as _cuts measures them
        inside = free & (lo > 0) & (hi > 0)
        if not np.any(inside):
            continue
        idx = np.nonzero(inside)[0]
        at = np.full(len(idx), e)
        gap = gap_edges[idx, j]  # E - U at the kink, 1/s^2
        fits = gap > 0
        for branch, side, length in ((j, +1.0, lo[idx]), (j + 1, -1.0, hi[idx])):
            b_ = bm.branches[branch]
            shifted = taylor_shift(coefficients[branch][:, idx], at - b_.centre)
            fits &= gap - inv[idx] * antiderivative(shifted, side * SPLIT_RATIO * length) > 0
        take = np.zeros(n, dtype=bool)
        take[idx] = fits & (np.abs(lo[idx] - amplitude[idx]) < best[idx])
        best = np.where(take, np.abs(lo - amplitude), best)
        reach_lo, reach_hi = np.where(take, lo, reach_lo), np.where(take, hi, reach_hi)
        where_lo, where_hi = np.where(take, e, where_lo), np.where(take, e, where_hi)
    return (reach_lo, where_lo), (reach_hi, where_hi)


def _cuts(bm, anchor, off, sigma, reach, end, saddles):
    """The break points of one half of each orbit as distances from its turning
    point ``t = anchor + off`` (``sigma``: the side the half lies on): ``t``, the
    kinks and saddles strictly inside the half, a point halfway before each
    saddle (so that no piece has a turning point at one end and a saddle at the
    other), and the half's end at ``reach`` from ``t`` (volume fraction
    ``end``: see :func:`_split`); padded with the end.  Returns the distances,
    which of them are saddles, and the volume fractions there (a kink's and a
    saddle's own values, not ``t`` plus a rounded distance)."""
    n = len(anchor)
    t = anchor + off
    kinks = np.stack([sigma * ((e - anchor) - off) for e in bm.edges], axis=1) if bm.edges else np.zeros((n, 0))
    at_saddle = sigma * ((saddles - anchor[:, None]) - off[:, None])
    with np.errstate(invalid="ignore"):
        keep = np.any((at_saddle > 0) & (at_saddle < reach[:, None]), axis=0)
    at_saddle, saddles = at_saddle[:, keep], saddles[:, keep]  # only saddles some orbit passes in this half
    values = np.concatenate([np.zeros((n, 1)), kinks, at_saddle, reach[:, None]], axis=1)
    where = np.concatenate(
        [t[:, None], np.broadcast_to(np.array(bm.edges, dtype=float), (n, len(bm.edges))), saddles, end[:, None]],
        axis=1,
    )
    code = np.concatenate(
        [np.zeros((n, 1 + kinks.shape[1])), np.ones((n, at_saddle.shape[1])), np.zeros((n, 1))], axis=1
    )
    inside = (values > 0) & (values < reach[:, None])
    inside[:, 0] = inside[:, -1] = True
    values = np.where(inside, values, reach[:, None])  # absent ones: empty pieces at the end
    code = np.where(inside, code, 0.0)
    where = np.where(inside, where, end[:, None])
    if kinks.shape[1] + at_saddle.shape[1] > 1:  # else each row, 0 <= cut <= reach, is in order already
        order = np.argsort(values, axis=1, kind="stable")
        values, code, where = (np.take_along_axis(v, order, axis=1) for v in (values, code, where))
    if at_saddle.shape[1]:
        before = np.where(code[:, 1:] == 1, 0.5 * (values[:, :-1] + values[:, 1:]), reach[:, None])
        values = np.concatenate([values, before], axis=1)
        code = np.concatenate([code, np.zeros_like(before)], axis=1)
        where = np.concatenate([where, t[:, None] + sigma * before], axis=1)
        order = np.argsort(values, axis=1, kind="stable")
        values, code, where = (np.take_along_axis(v, order, axis=1) for v in (values, code, where))
    return values, code == 1, where


def _period(
    bm, coefficients, inertia, lower_turn, upper_turn, amplitude, nodes, saddles, gap_edges, behind, magnitudes
):
    """Half the period (s) of each orbit, its quadrature's error estimate (the
    change from half the nodes), the bound on what the rounding of ``E - U``
    does to it (s), and whether every node was finite.

    ``saddles`` (one row per orbit, NaN padded) are the saddles the orbits pass
    over: the pieces that end or begin there are integrated after ``x = s -+
    h sinh(z)``, ``h = sqrt(2 (E - U(s)) I / |p1'(s)|)`` the width of the
    integrand's peak there, which makes it smooth in ``z``.  ``gap_edges`` is
    ``E - U`` at each edge (1/s^2, one row per orbit).
    ``behind`` is, per half (lower, upper), the distance from its turning
    point to a saddle just outside the orbit (inf where there is none): the
    first piece of that half is integrated after :func:`_mirror_piece`'s
    substitution.  ``magnitudes`` (:meth:`BatchModel.magnitudes`) give the
    scale of the terms of ``p1`` for the rounding bound the error estimate
    includes.
    """
    n = len(amplitude)
    total = np.zeros((3, n))  # both rules' sums, and the bound on the rounding of E - U
    ok = np.ones(n, dtype=bool)
    halves = _split(bm, coefficients, inertia, lower_turn, upper_turn, amplitude, saddles, gap_edges)
    for (anchor, off), sigma, (reach, end), saddle_behind in zip(
        (lower_turn, upper_turn), (+1.0, -1.0), halves, behind, strict=False
    ):
        dist, is_saddle, start_x = _cuts(bm, anchor, off, sigma, reach, end, saddles)
        phi = np.zeros(n)  # int_t^{piece start} p1, Pa
        for i in range(dist.shape[1] - 1):
            d0, d1 = dist[:, i], dist[:, i + 1]
            length = d1 - d0
            live = length > 0
            if not np.any(live):
                continue
            idx = np.nonzero(live)[0]
            x0 = start_x[idx, i]
            branch = bm.branch_of(x0 + sigma * 0.5 * length[idx])
            if i == 0:  # about the turning point exactly: to its anchor, then by its offset
                shifted = taylor_shift(bm.shifted([c[:, idx] for c in coefficients], anchor[idx], branch), off[idx])
            else:
                shifted = bm.shifted([c[:, idx] for c in coefficients], x0, branch)
            inv = 1.0 / inertia[idx]
            p = phi[idx]
            # the scale of p1's terms from the turning point to the piece's end (largest at an end)
            mags = [m[:, idx] for m in magnitudes]
            scale = np.maximum(
                bm.term_scale(mags, anchor[idx] + off[idx], branch),
                bm.term_scale(mags, x0 + sigma * length[idx], branch),
            )
            peak = is_saddle[idx, i] | is_saddle[idx, i + 1]
            plain = ~peak
            mirror = np.zeros(len(idx), dtype=bool)
            if i == 0:  # a saddle just behind the turning point: its own substitution, where it applies
                close = plain & (saddle_behind[idx] < ANCHOR_RATIO * length)
                if np.any(close):
                    r = np.nonzero(close)[0]
                    sums, done = _mirror_piece(
                        shifted[:, r], inv[r], sigma, length[idx[r]], saddle_behind[idx[r]], nodes, scale[r]
                    )
                    total[:, idx[r[done]]] += sums[:, done]
                    mirror[r[done]] = True
            plain &= ~mirror
            if np.any(plain):
                r = np.nonzero(plain)[0]
                total[:, idx[r]] += _turning_piece(
                    shifted[:, r], p[r], inv[r], sigma, d0[idx[r]], d1[idx[r]], i, nodes, scale[r]
                )
            if np.any(peak):
                r = np.nonzero(peak)[0]
                total[:, idx[r]] += _peak_piece(
                    shifted[:, r],
                    p[r],
                    inv[r],
                    sigma,
                    length[idx[r]],
                    is_saddle[idx[r], i],
                    nodes,
                    scale[r],
                    d0[idx[r]],
                )
            phi[idx] = p + antiderivative(shifted, sigma * length[idx])
    half = total[0]
    error = np.abs(total[0] - total[1])
    ok &= np.isfinite(half) & np.isfinite(error) & np.isfinite(total[2])
    return half, error, total[2], ok


def _turning_piece(shifted, p, inv, sigma, d0, d1, i, nodes, scale):
    """A piece ``d0 .. d1`` (distances from the half's turning point) after
    ``distance = eps + w^2`` (see the module): both rules' sums and the rounding bound, shape ``(3, n)``."""
    nodes_u, weights, _ = _rules(nodes)
    # the zero eps of this piece's own E - U, about which to substitute
    eps = np.zeros(len(d0))
    if i > 0:
        close = d0 < ANCHOR_RATIO * (d1 - d0)
        if np.any(close):
            eps = _virtual_zero(shifted, p, sigma, d0, close)
    w0, w1 = np.sqrt(d0 - eps), np.sqrt(d1 - eps)
    span_w = w1 - w0
    # E - U = -(1/I) (phi + int_{x0}^{x} p1) as a polynomial in the node variable u
    # (w = w0 + span_w u), evaluated at both rules' nodes at once
    if i == 0:  # from the turning point (w0 = 0): E - U is even in u, its terms in u^2 alone
        coeffs = _gap_in_u_squared(shifted, p, inv, sigma, span_w)
        powers = _powers(2 * (coeffs.shape[1] - 1), nodes)[0::2]
    else:
        coeffs = _gap_in_u(shifted, p, inv, sigma, w0, span_w)
        powers = _powers(coeffs.shape[1] - 1, nodes)
    # einsum's own loops, not a BLAS product: the same digits whatever the number of orbits
    root = np.einsum("ij,jk->ik", coeffs, powers)
    with np.errstate(invalid="ignore", divide="ignore"):
        np.sqrt(root, out=root)
        np.reciprocal(root, out=root)  # 1 / sqrt(E - U) at the nodes, in place
    # 2 w / sqrt(2 (E - U)) summed with the weights, w = w0 + span_w u: two weighted sums per rule
    weighted, moment = weights, weights * nodes_u

    def summed(values, part):  # sum_nodes values (w0 + span_w u) weights: the w0 term is 0 from a turning point
        out = span_w * np.einsum("ij,j->i", values, moment[part])
        return w0 * np.einsum("ij,j->i", values, weighted[part]) + out if i > 0 else out

    sums = [summed(root[:, part], part) for part in (slice(0, nodes), slice(nodes, None))]
    # the rounding of E - U at the main rule's nodes: int p1 from the turning point, of terms up to
    # ``scale`` (Pa) over the distance there; where E - U is small beside them (by a near-double root,
    # a flat stretch) the integrand is only that good, which the change from half the nodes does not see
    # (on the half rule's nodes: a bound needs no more)
    half = slice(nodes, None)
    # the distance from the turning point, eps + w^2, as a quadratic in u at those nodes
    if i > 0:
        quadratic = np.stack([eps + w0 * w0, 2.0 * w0 * span_w, span_w * span_w], axis=1)
        term = np.einsum("ij,jk->ik", quadratic, _powers(2, nodes)[:, half])
    else:  # eps = w0 = 0: the quadratic's one term (the same digits as the sum with its zeros)
        term = (span_w * span_w)[:, None] * _powers(2, nodes)[2, half]
    r = root[:, half]
    term *= r
    term *= r
    term *= r  # distance / (E - U)^(3/2): |d(1/sqrt(E - U))| per unit of rounding over the distance
    factor = (0.5 * ROUNDING_ULPS * np.finfo(float).eps) * inv * scale
    sums.append(factor * summed(term, half))
    return (math.sqrt(2.0) * span_w) * np.stack(sums)


def _mirror_piece(shifted, inv, sigma, length, saddle, nodes, scale):
    """The first piece of a half whose turning point ``t`` lies just short of a
    saddle (``saddle``: its distance behind ``t``), of ``length`` from ``t``:
    both rules' sums and the rounding bound, shape ``(3, n)``, and where the substitution applied.

    Past the saddle the formula's ``E - U`` vanishes again, at the mirror
    turning point a distance ``c`` behind ``t`` (about twice the saddle's): so
    ``E - U ~ y (y + c)`` in the distance ``y`` from ``t``, and after the
    module's ``y = w^2`` the integrand ``2 / sqrt(2 (E - U) / y)`` still has a
    singularity at ``w = i sqrt(c)``, within ``sqrt(c / length)`` of the piece:
    fixed nodes would need thousands of points.  ``y = c sinh(z)^2`` removes
    both: ``dy / sqrt(y (y + c)) = 2 dz``, smooth in ``z`` up to the orbit's
    middle.  ``c`` is found by bracketed Newton between the saddle's distance
    and :data:`MIRROR_REACH` times it; where no zero is there the piece is
    left to :func:`_turning_piece` (``done`` False).
    """
    nodes_u, weights, _ = _rules(nodes)
    n = len(length)
    done = np.zeros(n, dtype=bool)
    sums = np.zeros((3, n))

    def gap_behind(y, k):  # (E - U) I behind t, at distance y > 0, and its derivative in y
        return -antiderivative(shifted[:, k], -sigma * y), sigma * horner(shifted[:, k], -sigma * y)

    every = np.arange(n)
    lo, hi = saddle, MIRROR_REACH * saddle
    f_lo, _ = gap_behind(lo, every)
    f_hi, _ = gap_behind(hi, every)
    change = (f_lo < 0) & (f_hi > 0)  # forbidden at the saddle, allowed again past the hump
    if not np.any(change):
        return sums, done
    k = np.nonzero(change)[0]
    c, ok = solve_bracketed(lambda y, j: gap_behind(y, k[j]), lo[k], hi[k])
    k, c = k[ok], c[ok]
    if not len(k):
        return sums, done
    zmax = np.arcsinh(np.sqrt(length[k] / c))
    z = zmax[:, None] * nodes_u[None, :]
    sh = np.sinh(z)
    y = c[:, None] * sh * sh
    with np.errstate(invalid="ignore", divide="ignore"):
        gap = -(antiderivative(shifted[:, k], sigma * y)) * inv[k][:, None]  # E - U at the nodes, 1/s^2
        f = 2.0 * c[:, None] * sh * np.cosh(z) / np.sqrt(2.0 * gap)
        rounding = _rounding(f, (inv[k] * scale[k])[:, None] * y, gap, nodes)
    f *= weights
    sums[:, k] = zmax * np.stack([np.sum(f[:, :nodes], axis=1), np.sum(f[:, nodes:], axis=1), rounding])
    done[k] = np.isfinite(sums[0, k]) & np.isfinite(sums[1, k])
    return sums, done


def _rounding(f, bound, gap, nodes):
    """The bound on what the rounding of ``E - U`` (``bound``: the scale of
    the terms it is the sum of, at each node, 1/s^2) does to the main rule's
    sum of the integrand ``f ~ 1 / sqrt(E - U)``, before the piece's own
    scale factor."""
    weights = _rules(nodes)[1]
    main = slice(0, nodes)
    return np.sum(
        np.abs(f[:, main])
        * (0.5 * ROUNDING_ULPS * np.finfo(float).eps)
        * bound[:, main]
        / np.abs(gap[:, main])
        * weights[main],
        axis=1,
    )


def _peak_piece(shifted, p, inv, sigma, length, at_start, nodes, scale, d0):
    """A piece of ``length`` that begins (``at_start``) or ends at a saddle passed
    over, after ``distance from the saddle = h sinh(z)``: both rules' sums and the rounding bound, shape ``(3, n)``."""
    nodes_u, weights, _ = _rules(nodes)
    with np.errstate(invalid="ignore", divide="ignore"):
        # E - U and p1' at the saddle: the piece's start, or its end
        g_start, g_end = -p * inv, -(p + antiderivative(shifted, sigma * length)) * inv
        s_start, s_end = shifted[1], horner(derivative(shifted), sigma * length)
        g_s, slope = np.where(at_start, g_start, g_end), np.where(at_start, s_start, s_end)
        h = np.sqrt(2.0 * g_s / (np.abs(slope) * inv))
        zmax = np.arcsinh(length / h)
        z = zmax[:, None] * nodes_u[None, :]
        q = h[:, None] * np.sinh(z)
        into = np.where(at_start[:, None], q, length[:, None] - q)
        gap = -(p[:, None] + antiderivative(shifted, sigma * into)) * inv[:, None]
        f = h[:, None] * np.cosh(z) / np.sqrt(2.0 * gap)
        f = np.where((slope < 0)[:, None], f, np.nan)  # a saddle: p1 decreasing through it
        rounding = _rounding(f, (inv * scale)[:, None] * (d0[:, None] + into), gap, nodes)
    f *= weights
    return zmax * np.stack([np.sum(f[:, :nodes], axis=1), np.sum(f[:, nodes:], axis=1), rounding])


def _virtual_zero(shifted, phi, sigma, d0, close):
    """Distances ``eps`` (from the turning point, < ``d0``) where the piece's own
    formula for ``E - U``, continued back from its start ``d0``, vanishes; 0 where
    not ``close`` or where no such zero is found."""
    n = len(d0)
    eps = np.zeros(n)
    idx = np.nonzero(close)[0]
    cs, p = shifted[:, idx], phi[idx]

    def fun(z, k):  # z: distance back from the piece start (>= 0)
        return p[k] + antiderivative(cs[:, k], -sigma * z), -sigma * horner(cs[:, k], -sigma * z)

    span = 2.0 * d0[idx]
    every = np.arange(len(idx))
    f0, _ = fun(np.zeros(len(idx)), every)
    f1, _ = fun(span, every)
    change = np.sign(f0) * np.sign(f1) < 0
    if np.any(change):
        z, conv = solve_bracketed(fun, np.zeros(len(idx)), span, guess=d0[idx])
        use = change & conv
        eps[idx[use]] = d0[idx][use] - z[use]
    return eps
