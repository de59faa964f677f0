"""Roots of ``p1``: one bracketing root finder, exact roots of polynomial branches,
and the roots of a whole compiled model.

Every analysis that needs the equilibria of numbers (:mod:`granosc.analysis.equilibria`
for a model, :class:`~granosc.analysis.parametric.ParametricModel` at each value of
a sweep or bifurcation diagram) goes through :func:`model_roots`, so they sample,
bracket, merge and classify the same way:

* a polynomial branch with numeric coefficients is solved exactly
  (:func:`polynomial_roots`: rational root isolation, multiplicities included);
* any other branch is sampled once, vectorised, on :data:`SAMPLES` points
  (:func:`sample_points`), and :func:`bracket_roots` brackets the sign
  changes, splits the cells where ``p1`` turns back past zero, recognises a
  touching (double) root, takes exact zeros at the samples, solves each
  bracket with Brent's method to the rounding of ``p1`` and merges roots a
  rounding apart;
* at each interior edge, ``p1`` is evaluated on both sides
  (:class:`EdgeValues`); an edge where it vanishes or changes sign is an
  equilibrium of its own (``boundary``).

Results are frozen dataclasses (:class:`Root`, :class:`BranchRoot`,
:class:`EdgeValues`, :class:`ModelRoots`); volume fractions are
dimensionless, ``p1`` is in Pa and slopes ``dp1/dnu`` in Pa.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import TYPE_CHECKING

import numpy as np
import sympy as sp

from .. import symbols
from ..errors import AnalysisError

if TYPE_CHECKING:
    from .compile import CompiledModel

__all__ = [
    "Root",
    "BranchRoot",
    "EdgeValues",
    "ModelRoots",
    "BranchSamples",
    "sample_points",
    "bracket_roots",
    "newton_polish",
    "polynomial_roots",
    "model_roots",
    "SAMPLES",
    "END_INSET",
    "SCALE_MARGIN",
    "BRENT_XTOL",
    "BRENT_RTOL",
    "TOUCH_RTOL",
    "MERGE_TOL",
    "POLISH_STEPS",
    "ROOT_TOL",
    "EDGE_TOL",
    "EDGE_RTOL",
    "FOLD_RTOL",
]

Function = Callable[..., np.ndarray | float]

# -- the tolerances, one set for every analysis ----------------------------------------------

#: Samples per branch, cosine-spaced (Chebyshev-Lobatto: denser near the ends,
#: where a law diverging at an open end varies fastest).  The widest cell is
#: pi/2/599 ~ 0.26 % of the branch, finer than any feature of the shipped
#: laws; two roots inside one cell are still found (the turning-point split
#: below), so the count only has to resolve the law's shape.  A sweep point
#: costs two vectorised evaluations of 600 points per branch (~0.1 ms).
SAMPLES = 600
#: The ends are sampled this fraction of the branch's width inside: an open
#: end may be a divergence (``p1 = inf`` there), and a root on a closed end
#: lies on an edge, whose equilibria are found from both sides (EdgeValues).
END_INSET = 1e-12
#: Scales of ``p1`` and ``dp1/dnu`` on a branch are their largest magnitudes on
#: the samples at least this fraction of the width from either end: near a
#: divergence they grow without bound and would make every relative
#: tolerance meaningless (the interior points of a 257-point grid, as before).
SCALE_MARGIN = 1 / 256
#: Brent's method stops on a bracket this narrow (absolute, in nu) plus
#: BRENT_RTOL times the root: a few ulps at nu ~ 0.6.
BRENT_XTOL = 1e-15
#: The smallest relative tolerance scipy's brentq accepts (4 machine epsilons).
BRENT_RTOL = 4 * np.finfo(float).eps
#: Where ``p1`` turns back without crossing zero, it touches zero (a double
#: root, a fold) if its value at the turning point is below this fraction of
#: its scale on the branch: far above the rounding of ``p1`` (1e-16 relative
#: in Taylor form, ~1e-13 for a cubic in monomials with C1 ~ 1e7 cancelling
#: near nu ~ 0.6), far below the pressure differences a law's parameters are
#: known to.
TOUCH_RTOL = 1e-10
#: Two roots closer than this (in nu) are one double root at their midpoint:
#: a double root is only determined to ~sqrt(machine epsilon) ~ 1.5e-8 in
#: double precision, so rounding splits it into two roots about this far apart.
MERGE_TOL = 1e-8
#: Newton steps at most in :func:`newton_polish`.  Brent's method is not
#: followed by them: it already stops within a few ulps, where ``p1`` is
#: rounding noise (on fig. 4's cubic in monomials, Newton steps from there
#: moved roots up to 9e-14 *away* from the exact ones while lowering the
#: computed ``|p1|``).  They polish a root from a guess
#: (``ParametricModel.root_near``).
POLISH_STEPS = 4
#: An exact root belongs to the branch ``lower - ROOT_TOL <= nu < upper - ROOT_TOL``
#: (the 30-digit roots of a branch that ends on its own root land a rounding past it).
ROOT_TOL = 1e-11
#: A root within this of an interior edge where ``p1`` vanishes or changes sign
#: is reported as the edge's (boundary) equilibrium.
EDGE_TOL = 1e-9
#: At an edge, ``|p1|`` below this fraction of the model's scale of ``p1`` is zero.
EDGE_RTOL = 1e-12
#: A root whose slope is below this fraction of its branch's scale of
#: ``dp1/dnu`` is a fold (degenerate), whatever its multiplicity.
FOLD_RTOL = 1e-9


@dataclass(frozen=True)
class Root:
    """A root of ``p1`` on one branch.

    ``multiplicity`` is 2 or more where ``p1`` and ``dp1/dnu`` vanish together
    (a fold), whose ``slope`` is then 0; otherwise ``slope`` is ``dp1/dnu``
    at ``nu``, Pa.
    """

    nu: float
    multiplicity: int = 1
    slope: float = 0.0


@lru_cache(maxsize=256)
def sample_points(lower: float, upper: float) -> np.ndarray:
    """The :data:`SAMPLES` points at which a branch ``lower <= nu < upper`` is
    sampled: cosine-spaced, the ends :data:`END_INSET` of the width inside.
    Read-only (the array is shared)."""
    width = upper - lower
    x = lower + width * 0.5 * (1 - np.cos(np.linspace(0.0, math.pi, SAMPLES)))  # denser near the ends
    x = np.clip(x, lower + END_INSET * width, upper - END_INSET * width)
    x.flags.writeable = False
    return x


@lru_cache(maxsize=256)
def _inner(lower: float, upper: float) -> slice:
    """The samples at least SCALE_MARGIN of the width from either end (a slice: they are sorted)."""
    x, margin = sample_points(lower, upper), SCALE_MARGIN * (upper - lower)
    return slice(
        int(np.searchsorted(x, lower + margin, side="left")), int(np.searchsorted(x, upper - margin, side="right"))
    )


def _on(f: Function, x: np.ndarray, values: Sequence[float]) -> np.ndarray:
    with np.errstate(all="ignore"):  # infinities and nans at the samples are masked, not warned about
        y = np.asarray(f(x, *values))
    if np.iscomplexobj(y):  # a law complex away from nu0 (a root of a negative number): no real pressure there
        y = np.where(y.imag == 0, y.real, np.nan)
    y = y.astype(float, copy=False)
    return y if y.shape == x.shape else np.broadcast_to(y, x.shape)


@dataclass(frozen=True)
class BranchSamples:
    """``p1`` and ``dp1/dnu`` (Pa) of one branch at its :func:`sample_points`."""

    lower: float
    upper: float
    x: np.ndarray
    p1: np.ndarray
    dp1: np.ndarray

    @classmethod
    def of(cls, f: Function, fp: Function, lower: float, upper: float, values: Sequence[float] = ()) -> BranchSamples:
        """Sample ``f = p1`` and ``fp = dp1/dnu``, functions of ``(nu, *values)``."""
        x = sample_points(float(lower), float(upper))
        return cls(lower=lower, upper=upper, x=x, p1=_on(f, x, values), dp1=_on(fp, x, values))

    def _scale(self, y: np.ndarray, default: float) -> float:
        inner = np.abs(y[_inner(float(self.lower), float(self.upper))])
        largest = float(inner.max()) if inner.size else math.nan
        if math.isfinite(largest):  # the usual case, without a mask
            return largest
        inner = inner[np.isfinite(inner)]
        return float(inner.max()) if inner.size else default

    @cached_property
    def p1_scale(self) -> float:
        """The largest ``|p1|`` away from the ends (see :data:`SCALE_MARGIN`), Pa; 0 if none is finite."""
        return self._scale(self.p1, 0.0)

    @cached_property
    def slope_scale(self) -> float:
        """The largest ``|dp1/dnu|`` away from the ends, Pa; 1 if none is finite."""
        return self._scale(self.dp1, 1.0)


def newton_polish(
    f: Function,
    fp: Function,
    x: float,
    values: Sequence[float] = (),
    lower: float = -math.inf,
    upper: float = math.inf,
    steps: int = POLISH_STEPS,
) -> float:
    """``x`` after up to ``steps`` Newton steps on ``f(nu, *values) = 0``, each kept
    only if it stays in ``[lower, upper]`` and lowers ``|f|`` (so a step never
    makes the root worse, nor jumps to another one outside the bounds)."""
    fx = float(f(x, *values))
    for _ in range(steps):
        d = float(fp(x, *values))
        if fx == 0.0 or d == 0.0 or not math.isfinite(d):
            break
        new = x - fx / d
        if not lower <= new <= upper:  # also refuses a nan
            break
        f_new = float(f(new, *values))
        if not abs(f_new) < abs(fx):  # rounding noise from here on
            break
        x, fx = new, f_new
    return x


def bracket_roots(
    f: Function,
    fp: Function,
    lower: float,
    upper: float,
    values: Sequence[float] = (),
    samples: BranchSamples | None = None,
) -> tuple[Root, ...]:
    """The roots of a smooth branch ``f = p1`` (``fp = dp1/dnu``, functions of
    ``(nu, *values)``) in ``lower < nu < upper``, increasing.

    Vectorised over the samples; Python loops only over the cells that hold a
    root.  ``samples`` (of the same functions and values) saves sampling twice.
    """
    from scipy import optimize  # on first use: the array engine imports this module for its tolerances only

    s = samples if samples is not None else BranchSamples.of(f, fp, lower, upper, values)
    x, y, dy = s.x, s.p1, s.dp1
    finite = np.isfinite(y)
    smooth = finite & np.isfinite(dy)
    sign, dsign = np.sign(y), np.sign(dy)
    keeps_sign = sign[:-1] * sign[1:]

    def fz(z):
        return float(f(z, *values))

    brackets = [(x[k], x[k + 1]) for k in np.nonzero(finite[:-1] & finite[1:] & (keeps_sign < 0))[0]]
    found: list[Root] = []
    # p1 keeps its sign at both ends of a cell but its slope changes sign inside:
    # a turning point, which may dip past zero (two roots in one cell, near a
    # fold) or touch it (a double root)
    turning = smooth[:-1] & smooth[1:] & (keeps_sign > 0) & (dsign[:-1] * dsign[1:] < 0)
    for k in np.nonzero(turning)[0]:
        xe = optimize.brentq(lambda z: float(fp(z, *values)), x[k], x[k + 1], xtol=BRENT_XTOL, rtol=BRENT_RTOL)
        ye = fz(xe)
        if ye * y[k] < 0:
            brackets += [(x[k], xe), (xe, x[k + 1])]
        elif abs(ye) <= TOUCH_RTOL * s.p1_scale:
            found.append(Root(nu=float(xe), multiplicity=2, slope=0.0))
    for a, b in brackets:
        r = optimize.brentq(fz, a, b, xtol=BRENT_XTOL, rtol=BRENT_RTOL)
        found.append(Root(nu=float(r), slope=float(fp(r, *values))))
    for k in np.nonzero(smooth & (y == 0.0))[0]:
        found.append(Root(nu=float(x[k]), slope=float(dy[k])))
    found.sort(key=lambda r: r.nu)
    # a double root (fold) shows up as two roots a rounding apart
    merged: list[Root] = []
    for r in found:
        if merged and abs(r.nu - merged[-1].nu) < MERGE_TOL:
            merged[-1] = Root(nu=0.5 * (r.nu + merged[-1].nu), multiplicity=2, slope=0.0)
        else:
            merged.append(r)
    return tuple(merged)


def polynomial_roots(poly: sp.Poly, lower: float, upper: float) -> tuple[Root, ...]:
    """Exact real roots of ``poly`` (rational coefficients, see
    :func:`~granosc.numeric.compile.exact_poly`) in ``[lower, upper]`` (widened
    by :data:`ROOT_TOL`), with their multiplicities, evaluated to 30 digits.

    Raises
    ------
    AnalysisError
        When ``poly`` is zero: every state of the branch is an equilibrium.
    """
    if poly.is_zero:
        raise AnalysisError(
            f"p1 vanishes identically on {lower:g} <= nu < {upper:g}: every state there is an equilibrium"
        )
    if poly.degree() < 1:
        return ()
    import mpmath  # on first use, as scipy in bracket_roots

    # the slope at the 30-digit root, in 40-digit arithmetic (sympy's own
    # evaluation at an algebraic root is exact but needlessly slow)
    dcoeffs = [mpmath.mpf(c.p) / c.q for c in poly.diff(symbols.nu).all_coeffs()]
    out = []
    for root, mult in poly.real_roots(multiple=False):
        x = sp.N(root, 30)
        value = float(x)
        if lower - ROOT_TOL <= value <= upper + ROOT_TOL:
            with mpmath.workdps(40):
                slope = float(mpmath.polyval(dcoeffs, mpmath.mpf(str(x)))) if mult == 1 else 0.0
            out.append(Root(nu=value, multiplicity=mult, slope=slope))
    return tuple(out)


# -- the roots of a whole model ------------------------------------------------------------------


@dataclass(frozen=True)
class BranchRoot:
    """A root of ``p1`` inside branch number ``branch`` (not on an edge, inside the physical range).

    ``fold`` where it is a multiple root or its slope is below :data:`FOLD_RTOL`
    of the branch's scale; ``slope`` is ``dp1/dnu`` there, Pa.
    """

    nu: float
    slope: float
    multiplicity: int
    branch: int
    fold: bool


@dataclass(frozen=True)
class EdgeValues:
    """``p1`` and ``dp1/dnu`` (Pa) on both sides of the interior edge ``nu``, the
    lower edge of branch number ``branch``; ``is_root`` where ``p1`` vanishes
    (to :data:`EDGE_RTOL`) or changes sign there."""

    nu: float
    branch: int
    p1_below: float
    p1_above: float
    slope_below: float
    slope_above: float
    is_root: bool


@dataclass(frozen=True)
class ModelRoots:
    """The roots of ``p1`` in the branches, in order of branch then ``nu``, and the
    interior edges, increasing."""

    roots: tuple[BranchRoot, ...]
    edges: tuple[EdgeValues, ...]


def model_roots(
    cm: CompiledModel,
    values: Sequence[float] = (),
    polynomials: Sequence[sp.Poly | None] | None = None,
    physical: tuple[float, float] | None = None,
) -> ModelRoots:
    """The roots of ``p1`` of the compiled model ``cm`` at ``values`` (its free quantities).

    ``polynomials[i]``, where given, is branch ``i``'s ``p1`` as an exact
    polynomial, solved exactly; other branches are bracketed
    (:func:`bracket_roots`).  Roots outside ``physical = (lower, upper)``
    (exclusive), outside their branch or on an interior edge are left out; the
    edges are reported in :attr:`ModelRoots.edges`.
    """
    branches = cm.branches
    polynomials = polynomials if polynomials is not None else (None,) * len(branches)
    samples = [BranchSamples.of(b.p1, b.dp1, b.lower, b.upper, values) for b in branches]
    zero = EDGE_RTOL * (max(s.p1_scale for s in samples) or 1.0)
    edges = []
    for i in range(1, len(branches)):
        e, below, above = branches[i].lower, branches[i - 1], branches[i]
        pb, pa = float(below.p1(e, *values)), float(above.p1(e, *values))
        edges.append(
            EdgeValues(
                nu=e,
                branch=i,
                p1_below=pb,
                p1_above=pa,
                slope_below=float(below.dp1(e, *values)),
                slope_above=float(above.dp1(e, *values)),
                is_root=abs(pb) <= zero or abs(pa) <= zero or pb * pa < 0,
            )
        )
    # a root within EDGE_TOL of an edge is the edge's (boundary) equilibrium only
    # where the edge is one; else it is kept: a stiff chain puts its centre a few
    # 1e-12 past its onset, where p1 at the onset itself is not zero
    at_root_edge = [ev.nu for ev in edges if ev.is_root]
    last = len(branches) - 1
    roots = []
    for i, (b, s, poly) in enumerate(zip(branches, samples, polynomials, strict=False)):
        found = (
            polynomial_roots(poly, b.lower, b.upper)
            if poly is not None
            else bracket_roots(b.p1, b.dp1, b.lower, b.upper, values, samples=s)
        )
        for r in found:
            if not b.lower - ROOT_TOL <= r.nu < b.upper - ROOT_TOL and not (i == last and r.nu <= b.upper):
                continue
            if any(abs(r.nu - e) <= EDGE_TOL for e in at_root_edge):
                continue  # reported with the edge
            if physical is not None and not physical[0] < r.nu < physical[1]:
                continue  # outside the physical range (0 < nu < 1, or a divergence)
            fold = r.multiplicity > 1 or abs(r.slope) <= FOLD_RTOL * s.slope_scale
            roots.append(BranchRoot(nu=r.nu, slope=r.slope, multiplicity=r.multiplicity, branch=i, fold=fold))
    return ModelRoots(roots=tuple(roots), edges=tuple(edges))
