"""An independent 50-digit reference for the exact orbits of a model (mpmath).

Nothing here calls granosc's numeric code (no compiled functions, no root
finder, no quadrature rule, no potential): it reads a model's smooth branches
symbolically (:attr:`granosc.Model.branches`: their ends ``lower``/``upper``
and ``p1_exact``, or ``p1_extended`` where a law is piecewise and no exact
form is made; ``p1_exact`` because ``p1_extended`` carries products of the
values rounded to floats, ``6 nu*`` of the Hertz chains as 3.605601123522,
2.2e-16 off, which moves a Hertz period by 2e-12 to 6e-12), its inertia
``rho_s H0^2`` and its steady state, converts
their numbers exactly (a float to the binary fraction it stores, a rational
to working precision) and does everything else in mpmath:

* ``p1`` of each branch by ``sympy.lambdify(..., modules="mpmath")``; a
  polynomial branch also as its coefficients, so that integrals of ``p1``
  over it are exact (a Taylor shift to the point they start from), the
  others by tanh-sinh quadrature (``mpmath.quad``), which takes the
  endpoint singularities of a branch (a 3/2 power at a chain edge, a pole at
  the end of the range) in its stride;
* the roots of ``p1`` (exactly, by ``mpmath.polyroots``, on a polynomial
  branch; by a sign scan refined the same way
  otherwise), and with the law edges they are the critical points of ``U``,
  between which ``U`` is monotone;
* the turning points, walking out from the start through those critical
  points to the first where ``E - U < 0`` and solving ``E - U = 0`` there by
  Newton's method kept inside the bracket (bisection where it would leave it), polished by Newton steps;
* the period ``T = 2 int_a^b dnu / sqrt(2 (E - U))``, split at every kink
  inside the orbit, at every saddle passed over and at the middle of the
  orbit; ``E - U`` is always an integral of ``p1`` from the nearer turning
  point (never a difference of potentials), taken as an offset from a point
  where it is known, so it keeps its relative accuracy as it goes to zero;
  on a piece that starts at a turning point ``nu = t +- L u^2``, which makes
  the integrand ``sqrt(2 L / g(u))`` with ``g`` the mean of ``-p1/I`` from
  the turning point: smooth, no singularity left; each piece by tanh-sinh,
  cut at geometric distances from an end where the integrand varies on a
  scale much smaller than the piece (a turning point next to a saddle, a
  kink next to a turning point, a saddle passed over just above its energy).

Everything runs at ``dps`` digits plus :data:`GUARD_DPS`; results are mpmath
numbers.  Only bounded orbits (two turning points) are references: an
unbounded orbit, a separatrix (a turning point within ``10**-(dps/2)`` of a
saddle) or a start at rest on an equilibrium (within ``10**-dps`` of a root
of ``p1``) is refused with :class:`granosc.errors.AnalysisError`.  ``nu``
and ``rate`` may be mpmath numbers (to start closer to a saddle than a float
can).
Roots of ``p1`` that touch zero without a sign change (a fold) are not found
on a non-polynomial branch; no test here has one.

Use :func:`reference_orbit` for an orbit (a :class:`ReferenceOrbit`: turning
points, amplitude, period and its error estimate, energy), and
:func:`reference_model` for the model's facts (``roots``, ``critical``,
``saddles``, ``edges``; ``p1``, ``potential``, ``gap`` for ``E - U`` from a
point where it is known, ``level_point`` to solve ``U = level``, for
building starts); both are cached per model and ``dps``.

    >>> import granosc
    >>> ref = reference_orbit(granosc.scenario_model("fig6").model, 0.600700140441)
    >>> mpmath.nstr(ref.period, 15)  # s
    '0.0383297206214607'
"""

from __future__ import annotations

import itertools
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field

import mpmath
import sympy as sp

from granosc import symbols
from granosc.errors import AnalysisError

__all__ = ["DPS", "ReferenceModel", "ReferenceOrbit", "reference_model", "reference_orbit"]

#: Digits of the reference.
DPS = 50
#: Extra digits carried inside, for what offsets and sums lose (a turning point
#: 1e-9 from a kink costs 9 digits of the piece between them).
GUARD_DPS = 15
#: Points of the sign scan for roots of ``p1`` on a non-polynomial branch.
ROOT_SCAN_POINTS = 1000
#: Digits of that scan (its roots are refined at full precision).
ROOT_SCAN_DPS = 20
#: Turning points are sought no closer to an end of the physical range than
#: this fraction of it (``p1`` may diverge there).
RANGE_MARGIN = mpmath.mpf("1e-30")
#: Degrees of the Chebyshev interpolation that turns an analytic piece of a
#: non-polynomial branch into a polynomial for the period integral (tried in
#: turn until one reaches the working precision).
FIT_DEGREES = (24, 48, 96, 160)
#: Extra digits per degree for converting a Chebyshev series on [0, 1] into
#: powers of t (its coefficients grow like (3 + 2 sqrt 2)^n, 0.77 digits per degree).
FIT_DIGITS_PER_DEGREE = 0.8
#: Newton steps that polish a root of a polynomial branch found by polyroots.
NEWTON_STEPS = 3
#: Iterations of the safeguarded Newton method before it gives up (bisection
#: alone needs about 3.3 per digit).
BRACKET_ITERATIONS = 400
#: Ratio of the geometric cuts near an end where the integrand varies fast.
CUT_RATIO = 4
#: ``E - U`` at the middle of the orbit from one turning point and from the
#: other may differ by at most ``10**-(dps + MIDDLE_MISMATCH_DIGITS)`` times
#: the orbit's largest ``E - U`` (a check of the turning points and of the
#: guard digits; a difference of relative size r moves the period by about
#: r/2, which is added to its error estimate).
MIDDLE_MISMATCH_DIGITS = 0


def to_mpf(value) -> mpmath.mpf:
    """A number as an mpf: a float (Python's or sympy's) exactly as the binary
    fraction it stores, a rational to working precision, anything else
    (``sqrt(2)/pi``) evaluated by sympy to working precision."""
    if isinstance(value, (int, float)):
        return mpmath.mpf(value)
    v = sp.sympify(value)
    if isinstance(v, sp.Float):
        return mpmath.mpf(v._mpf_)
    if isinstance(v, sp.Rational):
        return mpmath.mpf(v.p) / v.q
    number = sp.N(v, mpmath.mp.dps + 10)
    if not number.is_real:
        raise AnalysisError(f"reference: the number {v} is not real")
    return mpmath.mpf(sp.Float(number)._mpf_)


def _real(value, branch, x) -> mpmath.mpf:
    """``value`` (``p1`` of ``branch`` at ``x``) as a real mpf: a complex value, from
    a fractional power of a negative base, is an error, not a number to take
    the real part of."""
    if isinstance(value, mpmath.mpc):
        if value.imag != 0:
            raise AnalysisError(f"reference: p1 is complex ({value}) at nu = {x} on branch {branch.name}")
        value = value.real
    return mpmath.mpf(value)


def _mp_function(expr: sp.Expr) -> Callable:
    """``expr`` (in ``nu``) as an mpmath function, its constants converted once.

    Every constant subexpression (a float, a rational, ``sqrt(6)/pi``, a 3/2
    exponent) becomes an argument bound to its mpf value at the working
    precision (:func:`to_mpf`: floats exactly); lambdify would otherwise
    rebuild the 100-digit rationals of an exact branch on every call.
    """
    constants: dict[sp.Dummy, mpmath.mpf] = {}

    def freeze(e):
        if not e.free_symbols:
            if e.is_Integer:
                return e
            d = sp.Dummy()
            constants[d] = to_mpf(e)
            return d
        if not e.args:
            return e
        return e.func(*[freeze(a) for a in e.args])

    frozen = freeze(sp.sympify(expr))
    names = tuple(constants)
    values = tuple(constants[d] for d in names)
    f = sp.lambdify((symbols.nu, *names), frozen, modules="mpmath")
    return lambda x: f(x, *values)


def _taylor_shift(coeffs: list, point) -> list:
    """Coefficients (increasing powers) of ``P(point + y)`` in ``y`` for ``P``
    with coefficients ``coeffs`` (decreasing powers): repeated synthetic division."""
    c = list(coeffs)
    n = len(c)
    out = []
    for k in range(n):
        # divide by (x - point): the remainder is the k-th Taylor coefficient
        for i in range(1, n - k):
            c[i] += c[i - 1] * point
        out.append(c[n - k - 1])
    return out


def _bracketed_root(f, df, x0, x1) -> mpmath.mpf:
    """The root of ``f`` (derivative ``df``) between ``x0`` and ``x1``, where ``f``
    changes sign, to working precision: Newton's method kept inside a shrinking
    bracket, a bisection step wherever Newton would leave it or stall."""
    lo, hi = (x0, x1) if x0 < x1 else (x1, x0)
    f_lo = f(lo)
    if f_lo == 0:
        return lo
    tol = mpmath.eps * max(abs(lo), abs(hi), hi - lo)
    x = (lo + hi) / 2
    for _ in range(BRACKET_ITERATIONS):
        fx = f(x)
        if fx == 0:
            return x
        if (fx > 0) == (f_lo > 0):
            lo, f_lo = x, fx
        else:
            hi = x
        slope = df(x)
        step = fx / slope if slope != 0 else None
        if step is not None and lo < x - step < hi:
            x_new = x - step
            if abs(step) <= tol:
                return x_new
        else:
            x_new = (lo + hi) / 2
            if hi - lo <= tol:
                return x_new
        x = x_new
    raise AnalysisError(f"reference: no convergence to a root between {x0} and {x1}")


@dataclass(frozen=True)
class _Fit:
    """``int_0^s p1`` along a piece as a polynomial in the piece's variable
    ``theta`` (see :meth:`_Branch.local_fit`): ``coeffs`` in increasing powers of
    the integrand ``p1 d sigma/d theta / length``, evaluated at ``digits``."""

    coeffs: list
    digits: int
    mode: str
    length: mpmath.mpf

    def __post_init__(self) -> None:
        # the mean as a polynomial (decreasing powers, for Horner): int_0^theta of
        # sum c_k t^k is sum c_k theta^(k+1)/(k+1); divided by theta (plain, far) or,
        # where c_0 = 0, by theta^2 (near, both)
        c = self.coeffs
        skip = 1 if self.mode in ("near", "both") else 0
        with mpmath.workdps(self.digits):
            horner = [c[k] / (k + 1) for k in range(skip, len(c))][::-1]
        object.__setattr__(self, "_horner", horner)

    def mean(self, s) -> mpmath.mpf:
        """``(1/s) int_0^s p1 d sigma`` (Pa), in forms that keep their relative
        accuracy as ``s`` goes to 0."""
        with mpmath.workdps(self.digits):
            x = s / self.length
            if self.mode == "plain":  # theta = x
                return +mpmath.polyval(self._horner, x)
            if self.mode == "far":  # theta = x / (1 + sqrt(1 - x)), so theta / x = 1 / (1 + sqrt(1 - x))
                root = 1 + mpmath.sqrt(1 - x)
                return +(mpmath.polyval(self._horner, x / root) / root)
            if self.mode == "near":  # theta = sqrt(x)
                return +mpmath.polyval(self._horner, mpmath.sqrt(x))
            # both: x = sin^2(pi theta/2)
            theta = 2 * mpmath.asin(mpmath.sqrt(x)) / mpmath.pi
            ratio = (2 / mpmath.pi) ** 2 if theta == 0 else theta**2 / mpmath.sinpi(theta / 2) ** 2
            return +(ratio * mpmath.polyval(self._horner, theta))


@dataclass
class _Branch:
    """One smooth piece of ``p1`` (Pa) on ``lower <= nu < upper``."""

    lower: mpmath.mpf
    upper: mpmath.mpf
    name: str
    function: Callable = field(repr=False)
    #: coefficients in decreasing powers (mpf) of a polynomial branch, else None
    coeffs: list | None = field(default=None, repr=False)
    _shifted: dict = field(default_factory=dict, repr=False)
    _fits: dict = field(default_factory=dict, repr=False)

    def value(self, x) -> mpmath.mpf:
        """``p1(x)``, Pa, by this branch's formula."""
        if self.coeffs is not None:
            return mpmath.polyval(self.coeffs, x)
        return _real(self.function(x), self, x)

    def slope(self, x, direction: int) -> mpmath.mpf:
        """``dp1/dnu`` at ``x``, Pa, one-sided into ``direction`` (+1: above)."""
        if self.coeffs is not None:
            n = len(self.coeffs) - 1
            return mpmath.polyval([c * (n - i) for i, c in enumerate(self.coeffs[:-1])], x) if n else mpmath.mpf(0)
        return mpmath.diff(lambda y: self.value(y), x, direction=direction)

    def local_fit(self, point, direction: int, length, near_edge: bool, far_edge: bool) -> _Fit | None:
        """``int_0^s p1(point + direction sigma) d sigma`` for ``0 <= s <= length`` as a
        polynomial (:class:`_Fit`), or ``None`` where no degree of :data:`FIT_DEGREES`
        reaches the working precision.

        An end that is a law edge may be a branch point of this branch's formula
        (a 3/2 power at a chain edge): there ``sigma`` is a square (``near_edge``:
        ``sigma = L theta^2``; ``far_edge``: ``L - sigma = L (1 - theta)^2``; both:
        ``sigma = L sin^2(pi theta/2)``), which makes a half-integer power analytic.
        The integrand in ``theta`` is interpolated at Chebyshev points, converted
        to powers of ``theta`` at enough extra digits for the conversion's growth
        (:data:`FIT_DIGITS_PER_DEGREE`), and checked against ``p1`` at points
        crowding both ends.
        """
        key = (point, direction, length, near_edge, far_edge)
        if key in self._fits:
            return self._fits[key]
        mode = {(False, False): "plain", (True, False): "near", (False, True): "far", (True, True): "both"}[
            (near_edge, far_edge)
        ]
        target = mpmath.mp.dps
        result = None
        for n in FIT_DEGREES:
            digits = target + int(FIT_DIGITS_PER_DEGREE * n) + 10
            with mpmath.workdps(digits):

                def integrand(theta):  # p1 (Pa) times d sigma / d theta / length
                    if mode == "plain":
                        sigma, dsigma = theta, 1
                    elif mode == "near":
                        sigma, dsigma = theta**2, 2 * theta
                    elif mode == "far":
                        sigma, dsigma = theta * (2 - theta), 2 * (1 - theta)
                    else:
                        sigma, dsigma = mpmath.sinpi(theta / 2) ** 2, mpmath.pi / 2 * mpmath.sinpi(theta)
                    return self.value(point + direction * length * sigma) * dsigma

                nodes = [(1 + mpmath.cospi((j + mpmath.mpf(1) / 2) / n)) / 2 for j in range(n)]
                try:
                    values = [integrand(t) for t in nodes]
                except (ZeroDivisionError, AnalysisError):
                    break
                cosines = [mpmath.cospi(mpmath.mpf(m) / (2 * n)) for m in range(4 * n)]
                cheb = [
                    2 * mpmath.fsum(v * cosines[k * (2 * j + 1) % (4 * n)] for j, v in enumerate(values)) / n
                    for k in range(n)
                ]
                cheb[0] /= 2
                # sum c_k T_k(z) in increasing powers of z (T_k+1 = 2 z T_k - T_k-1), then z = 2 theta - 1
                in_z = [mpmath.mpf(0)] * n
                t_prev, t_curr = [mpmath.mpf(1)], [mpmath.mpf(0), mpmath.mpf(1)]
                for k in range(n):
                    tk = t_prev if k == 0 else t_curr
                    for i, c in enumerate(tk):
                        in_z[i] += cheb[k] * c
                    if k >= 1:
                        nxt = [mpmath.mpf(0)] + [2 * c for c in t_curr]
                        for i, c in enumerate(t_prev):
                            nxt[i] -= c
                        t_prev, t_curr = t_curr, nxt
                coeffs = [c * 2**k for k, c in enumerate(_taylor_shift(in_z[::-1], -1))]
                if mode in ("near", "both"):
                    coeffs[0] = mpmath.mpf(0)  # d sigma/d theta vanishes at theta = 0
                scale = max(abs(v) for v in values)
                checks = [mpmath.mpf(10) ** -k for k in range(1, 9)]
                checks += [1 - c for c in checks] + [mpmath.mpf(k) / 7 for k in range(1, 7)]
                try:
                    worst = max(abs(mpmath.polyval(coeffs[::-1], t) - integrand(t)) for t in checks)
                except (ZeroDivisionError, AnalysisError):
                    break
            if worst <= mpmath.mpf(10) ** -(target + 2) * scale:
                result = _Fit(coeffs=coeffs, digits=digits, mode=mode, length=length)
                break
        self._fits[key] = result
        return result

    def mean(self, point, direction: int, length, *, force_quad: bool = False) -> mpmath.mpf:
        """The mean of ``p1`` over ``point`` to ``point + direction * length`` (Pa),
        that is ``(1/(direction length)) int p1``, from an offset (``length``
        may be far below the resolution of ``point``)."""
        if length == 0:
            return self.value(point)
        if self.coeffs is not None and not force_quad:
            q = self._shifted.get(point)
            if q is None:
                q = self._shifted[point] = _taylor_shift(self.coeffs, point)
            y = direction * length
            return mpmath.fsum(qk * y**k / (k + 1) for k, qk in enumerate(q))
        return mpmath.quad(lambda t: self.value(point + direction * length * t), [0, 1])


@dataclass(frozen=True)
class ReferenceOrbit:
    """A bounded orbit of a model to ``dps`` digits (mpmath numbers).

    Attributes
    ----------
    energy : mpf
        ``E = rate^2/2 + U(nu)``, 1/s^2, with ``U(nu0) = 0``.
    nu_min, nu_max : mpf
        The turning points.
    amplitude : mpf
        ``(nu_max - nu_min)/2``.
    period : mpf
        s.
    period_error : mpf
        The quadrature's own error estimate of ``period``, s.
    edges_inside : tuple of mpf
        Branch edges strictly between the turning points.
    saddles_passed : tuple of mpf
        Maxima of ``U`` strictly between the turning points.
    dps : int
        Digits asked for.
    """

    energy: mpmath.mpf
    nu_min: mpmath.mpf
    nu_max: mpmath.mpf
    amplitude: mpmath.mpf
    period: mpmath.mpf
    period_error: mpmath.mpf
    edges_inside: tuple = ()
    saddles_passed: tuple = ()
    dps: int = DPS


class ReferenceModel:
    """A model's branches, inertia, steady state, critical points and saddles in mpmath.

    Made (and kept as long as the model lives) by :func:`reference_model`;
    every method works at the model's working precision (``dps`` plus
    :data:`GUARD_DPS`) and takes and returns mpf (floats are taken exactly).
    """

    def __init__(self, model, dps: int = DPS, force_quad: bool = False) -> None:
        self.dps = dps
        self.prec_dps = dps + GUARD_DPS
        #: integrate polynomial branches by quadrature too (a check of the exact path)
        self.force_quad = force_quad
        with mpmath.workdps(self.prec_dps):
            self.inertia = to_mpf(model.inertia)
            self.nu0 = to_mpf(model.nu0)
            rng = model.physical_range
            self.lower, self.upper = to_mpf(rng.lower), to_mpf(rng.upper)
            self.branches = [self._branch(b) for b in model.branches]
            #: interior branch edges (kinks and law edges), increasing
            self.edges = [b.lower for b in self.branches[1:]]
            self.roots = sorted(r for b in self.branches for r in self._roots(b))
            self.critical = sorted(set(self.roots) | set(self.edges))
            self.saddles = [c for c in self.critical if self._is_maximum(c)]

    # -- construction ---------------------------------------------------------------------------

    def _branch(self, b) -> _Branch:
        expr = b.p1_exact if b.p1_exact is not None else b.p1_extended
        stray = expr.free_symbols - {symbols.nu}
        if stray:
            raise AnalysisError(f"reference: branch {b.name} has symbols {sorted(map(str, stray))}; give them values")
        coeffs = None
        if expr.is_polynomial(symbols.nu):
            coeffs = [to_mpf(c) for c in sp.Poly(sp.expand(expr), symbols.nu).all_coeffs()]
        return _Branch(
            lower=to_mpf(b.lower), upper=to_mpf(b.upper), name=b.name, function=_mp_function(expr), coeffs=coeffs
        )

    def _roots(self, branch: _Branch) -> list:
        """The roots of ``p1`` on ``branch`` (with a sign change, on a non-polynomial one)."""
        lo, hi = branch.lower, branch.upper
        inside = []
        if branch.coeffs is not None:
            coeffs = list(branch.coeffs)
            while coeffs and coeffs[0] == 0:
                coeffs.pop(0)
            if len(coeffs) < 2:
                return []
            found = mpmath.polyroots(coeffs, maxsteps=200, extraprec=4 * self.prec_dps)
            for r in found:
                r = mpmath.mpc(r)
                if abs(r.imag) <= mpmath.mpf(10) ** (-self.prec_dps // 2) * max(1, abs(r)):
                    x = r.real
                    for _ in range(NEWTON_STEPS):  # polish on the real axis
                        slope = branch.slope(x, 0)
                        if slope == 0:
                            break
                        x -= branch.value(x) / slope
                    if lo <= x < hi:
                        inside.append(x)
            return sorted(set(inside))
        with mpmath.workdps(ROOT_SCAN_DPS):
            xs = [lo + (hi - lo) * (i + mpmath.mpf(1) / 2) / ROOT_SCAN_POINTS for i in range(ROOT_SCAN_POINTS)]
            values = []
            for x in [lo, *xs, hi]:
                try:
                    values.append((x, branch.value(x)))
                except (ZeroDivisionError, AnalysisError):
                    continue  # a pole at an end
        for (x0, v0), (x1, v1) in itertools.pairwise(values):
            if v0 == 0 and lo <= x0 < hi:
                inside.append(mpmath.mpf(x0))
            elif v0 * v1 < 0:
                root = _bracketed_root(branch.value, lambda x: branch.slope(x, 0), mpmath.mpf(x0), mpmath.mpf(x1))
                if lo <= root < hi:
                    inside.append(root)
        return sorted(set(inside))

    def _is_maximum(self, x) -> bool:
        """``U`` has a local maximum at the critical point ``x``: ``p1`` goes from + to -."""
        h = mpmath.mpf(10) ** (-self.prec_dps // 3) * (self.upper - self.lower)
        below, above = self.branch_of(x - h), self.branch_of(x)
        return below.value(x - h) > 0 > above.value(x + h)

    # -- p1 and E - U -------------------------------------------------------------------------------

    def branch_of(self, x) -> _Branch:
        """The branch holding ``x`` (an edge belongs to the branch above)."""
        for b in reversed(self.branches):
            if x >= b.lower:
                return b
        return self.branches[0]

    def branch_between(self, x0, x1) -> _Branch:
        """The branch holding the open interval between ``x0`` and ``x1`` (which crosses no edge)."""
        return self.branch_of((x0 + x1) / 2)

    def p1(self, x) -> mpmath.mpf:
        """``p1(x)``, Pa (an edge belongs to the branch above)."""
        with mpmath.workdps(self.prec_dps):
            x = mpmath.mpf(x)
            return self.branch_of(x).value(x)

    def _cuts(self, x0, x1) -> list:
        """``x0``, the edges strictly between ``x0`` and ``x1``, ``x1``, in the order from ``x0``."""
        inner = [e for e in self.edges if min(x0, x1) < e < max(x0, x1)]
        return [x0, *(inner if x1 > x0 else reversed(inner)), x1]

    def integral(self, x0, x1) -> mpmath.mpf:
        """``int_x0^x1 p1``, Pa, cut at the edges between."""
        with mpmath.workdps(self.prec_dps):
            x0, x1 = mpmath.mpf(x0), mpmath.mpf(x1)
            total = mpmath.mpf(0)
            cuts = self._cuts(x0, x1)
            for lo, r in itertools.pairwise(cuts):
                d = 1 if r > lo else -1
                total += (
                    d * abs(r - lo) * self.branch_between(lo, r).mean(lo, d, abs(r - lo), force_quad=self.force_quad)
                )
            return total

    def potential(self, x) -> mpmath.mpf:
        """``U(x) = (1/I) int_nu0^x p1``, 1/s^2."""
        with mpmath.workdps(self.prec_dps):
            return self.integral(self.nu0, x) / self.inertia

    def gap(self, anchor, gap_at_anchor, x) -> mpmath.mpf:
        """``E - U(x) = (E - U(anchor)) - (1/I) int_anchor^x p1``, 1/s^2: from a point where it is known."""
        with mpmath.workdps(self.prec_dps):
            return mpmath.mpf(gap_at_anchor) - self.integral(anchor, x) / self.inertia

    def level_point(self, anchor, rise, other) -> mpmath.mpf:
        """The point between ``anchor`` and ``other`` where ``U - U(anchor) = rise`` (1/s^2);
        ``U`` must be monotone between them, with no law edge between (take them from
        :attr:`critical`); found like a turning point (offsets from ``anchor``)."""
        with mpmath.workdps(self.prec_dps):
            anchor, other = mpmath.mpf(anchor), mpmath.mpf(other)
            return self._solve_level(anchor, mpmath.mpf(rise), other)

    # -- turning points --------------------------------------------------------------------------------

    def _solve_level(self, start, gap0, stop) -> mpmath.mpf:
        """Where ``E - U`` (``gap0`` at ``start``) vanishes between ``start`` and ``stop``,
        which lie between consecutive critical points (one sign change at most)."""
        d = 1 if stop > start else -1
        length = abs(stop - start)
        branch = self.branch_between(start, stop)

        def h(s):
            return gap0 - d * s * branch.mean(start, d, s, force_quad=self.force_quad) / self.inertia

        def dh(s):
            return -d * branch.value(start + d * s) / self.inertia

        if h(length) * h(mpmath.mpf(0)) > 0:
            raise AnalysisError(f"reference: no level crossing between {start} and {stop}")
        return start + d * _bracketed_root(h, dh, mpmath.mpf(0), length)

    def turning_point(self, nu, rate, direction: int):
        """The turning point on the side ``direction`` (+1: larger ``nu``) of the
        state ``(nu, rate)``; refuses an unbounded side or a separatrix."""
        with mpmath.workdps(self.prec_dps):
            nu, rate = mpmath.mpf(nu), mpmath.mpf(rate)
            if rate == 0 and direction * self.p1(nu) > 0:
                return nu  # at rest and pushed the other way: the start is this turning point
            end = self.upper if direction > 0 else self.lower
            end -= direction * RANGE_MARGIN * (self.upper - self.lower)
            stops = [c for c in self.critical if direction * (c - nu) > 0] + [end]
            stops.sort(key=lambda c: direction * c)
            near, gap = nu, rate**2 / 2
            for stop in stops:
                g = self.gap(near, gap, stop)
                if g == 0:
                    return stop
                if g < 0:
                    return self._solve_level(near, gap, stop)
                near, gap = stop, g
            raise AnalysisError(
                f"reference: the orbit through nu = {nu}, rate = {rate} is unbounded (direction {direction:+d})"
            )

    # -- the period -------------------------------------------------------------------------------------

    def _scale(self, point, gap, direction: int, turning: bool):
        """Distance (volume fraction) from ``point`` into ``direction`` over which the
        period integrand changes by order one: ``E - U`` doubles or its linear and
        quadratic terms meet; ``None`` when there is no such scale."""
        branch = self.branch_between(point, point + direction * mpmath.mpf(10) ** (-self.prec_dps // 2))
        v1 = abs(branch.value(point)) / self.inertia
        v2 = abs(branch.slope(point, direction)) / self.inertia
        if turning:
            return v1 / v2 if v2 > 0 else None
        scales = []
        if v1 > 0:
            scales.append(gap / v1)
        if v2 > 0:
            scales.append(mpmath.sqrt(2 * gap / v2))
        return min(scales) if scales else None

    def _piece(self, anchor, gap, direction: int, length, turning: bool, far_gap):
        """``int dnu/sqrt(2 (E - U))`` (s) over ``anchor`` to ``anchor + direction length``,
        with ``E - U = gap`` at ``anchor`` (0 at a turning point) and ``far_gap`` at the other end;
        returns (value, error estimate)."""
        branch = self.branch_between(anchor, anchor + direction * length)
        inertia = self.inertia
        fit = (
            None
            if branch.coeffs is not None or self.force_quad
            else branch.local_fit(
                anchor, direction, length, anchor in self.edges, anchor + direction * length in self.edges
            )
        )
        if fit is not None:
            mean = fit.mean
        else:

            def mean(s):
                return branch.mean(anchor, direction, s, force_quad=self.force_quad)

        # offsets s from the anchor where to cut: geometric from each end whose scale is short
        cuts = set()
        near = self._scale(anchor, gap, direction, turning)
        far = self._scale(anchor + direction * length, far_gap, -direction, False)
        for scale, from_anchor in ((near, True), (far, False)):
            while scale is not None and scale < length / 2:
                cuts.add(scale if from_anchor else length - scale)
                scale *= CUT_RATIO
        cuts = sorted(cuts)
        if turning:
            # nu = t + d L u^2: the integrand is sqrt(2 L / g(u)), g the mean of -d p1/I from t
            def integrand(u):
                g = -direction * mean(length * u**2) / inertia
                if g <= 0:
                    raise AnalysisError(f"reference: E - U <= 0 inside the orbit near the turning point {anchor}")
                return mpmath.sqrt(2 * length / g)

            points = [mpmath.mpf(0), *(mpmath.sqrt(c / length) for c in cuts), mpmath.mpf(1)]
        else:

            def integrand(s):
                g = gap - direction * s * mean(s) / inertia
                if g <= 0:
                    raise AnalysisError(f"reference: E - U <= 0 inside the orbit at {anchor} + {direction * s}")
                return 1 / mpmath.sqrt(2 * g)

            points = [mpmath.mpf(0), *cuts, length]
        value, error = mpmath.quad(integrand, points, error=True)
        return value, error

    def orbit(self, nu, rate=0.0) -> ReferenceOrbit:
        """The bounded orbit through ``(nu, rate)`` (volume fraction, 1/s)."""
        with mpmath.workdps(self.prec_dps):
            nu, rate = mpmath.mpf(nu), mpmath.mpf(rate)
            if not self.lower < nu < self.upper:
                raise AnalysisError(f"reference: nu = {nu} is outside the physical range")
            width = self.upper - self.lower
            if rate == 0 and any(abs(nu - c) <= mpmath.mpf(10) ** -self.dps * width for c in self.roots):
                raise AnalysisError(f"reference: nu = {mpmath.nstr(nu, 20)} at rest is an equilibrium")
            a = self.turning_point(nu, rate, -1)
            b = self.turning_point(nu, rate, +1)
            for t in (a, b):
                if any(abs(t - s) <= mpmath.mpf(10) ** -(self.dps // 2) * width for s in self.saddles):
                    raise AnalysisError(
                        f"reference: the turning point {mpmath.nstr(t, 20)} is on a saddle: "
                        f"a separatrix (its period needs more than {self.dps // 2} digits of E)"
                    )
            energy = rate**2 / 2 + self.potential(nu)
            m = (a + b) / 2
            inside = [e for e in self.edges if a < e < b]
            over = [s for s in self.saddles if a < s < b]
            breaks = sorted({a, b, m, *inside, *over})
            # E - U at every break, from the nearer turning point
            gaps = {a: mpmath.mpf(0), b: mpmath.mpf(0)}
            left = [x for x in breaks if x <= m]
            for x0, x1 in itertools.pairwise(left):
                gaps[x1] = self.gap(x0, gaps[x0], x1)
            from_a = gaps[m]
            right = [x for x in reversed(breaks) if x >= m]
            for x0, x1 in itertools.pairwise(right):
                gaps[x1] = self.gap(x0, gaps[x0], x1)
            largest = max(gaps.values())
            mismatch = abs(from_a - gaps[m])
            if mismatch > mpmath.mpf(10) ** -(self.dps + MIDDLE_MISMATCH_DIGITS) * largest:
                raise AnalysisError(
                    f"reference: E - U at the middle of the orbit differs from its two turning "
                    f"points by {mpmath.nstr(mismatch, 3)} 1/s^2 (largest E - U {mpmath.nstr(largest, 3)})"
                )
            half, error = mpmath.mpf(0), mpmath.mpf(0)
            for lo, r in itertools.pairwise(breaks):
                if lo == a:
                    anchor, d, turning = lo, 1, True
                elif r == b:
                    anchor, d, turning = r, -1, True
                elif lo in over:
                    anchor, d, turning = lo, 1, False
                elif r in over:
                    anchor, d, turning = r, -1, False
                elif lo < m:
                    anchor, d, turning = lo, 1, False
                else:
                    anchor, d, turning = r, -1, False
                far = r if d > 0 else lo
                value, err = self._piece(anchor, gaps[anchor], d, r - lo, turning, gaps[far])
                half += value
                error += err
            error += half * mismatch / (2 * largest)
            with mpmath.workdps(self.dps):
                return ReferenceOrbit(
                    energy=+energy,
                    nu_min=+a,
                    nu_max=+b,
                    amplitude=+((b - a) / 2),
                    period=+(2 * half),
                    period_error=+(2 * error),
                    edges_inside=tuple(+e for e in inside),
                    saddles_passed=tuple(+s for s in over),
                    dps=self.dps,
                )


#: Reference models by model (kept as long as the model lives) and by (dps, force_quad).
_MODELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def reference_model(model, dps: int = DPS, force_quad: bool = False) -> ReferenceModel:
    """The mpmath form of ``model`` (see :class:`ReferenceModel`), built once per model and ``dps``.

    ``force_quad`` integrates polynomial branches by tanh-sinh quadrature as
    well, instead of exactly (a check of the exact path; slower).
    """
    per_model = _MODELS.setdefault(model, {})
    key = (dps, force_quad)
    if key not in per_model:
        per_model[key] = ReferenceModel(model, dps, force_quad)
    return per_model[key]


def reference_orbit(model, nu, rate=0.0, dps: int = DPS, force_quad: bool = False) -> ReferenceOrbit:
    """The bounded orbit of ``model`` through volume fraction ``nu`` with ``d nu/dt = rate`` (1/s),
    to ``dps`` digits: turning points, amplitude, period (s) and energy (1/s^2).

    ``nu`` and ``rate`` are taken exactly as given (a float as the binary
    fraction it stores).

    Raises
    ------
    AnalysisError
        The orbit is unbounded, a separatrix, or an equilibrium.
    """
    return reference_model(model, dps, force_quad).orbit(nu, rate)
