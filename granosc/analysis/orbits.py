"""Exact analysis of an orbit of the conservative oscillator, without time stepping.

With ``U(nu)`` the potential of the model, the orbit through ``(nu, w)`` has the
energy ``E = w^2/2 + U(nu)``; it lives between the turning points ``a < b``
where ``U = E``, and its period is

    T = 2 int_a^b dnu / sqrt(2 (E - U(nu))).

The turning points are bracketed on the monotone pieces of ``U`` between its
critical points (the model's equilibria and domain edges), where each piece
holds at most one root, so none is missed.  The period integral is taken with
``nu = (a+b)/2 - (b-a)/2 cos(theta)``, which removes the inverse-square-root
singularities at simple turning points, by Gauss-Legendre quadrature on the
smooth pieces between the domain edges inside the orbit; ``E - U`` is
integrated from the nearer turning point rather than taken as a difference of
potentials, so it keeps its relative accuracy as it goes to zero.  The error
estimate is the change from half the nodes.  An orbit whose turning point is a
saddle is a separatrix (infinite period); one that reaches the edge of the
physical range without turning is unbounded.
"""

from __future__ import annotations

import enum
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import integrate, optimize

from ..errors import AnalysisError
from ..numeric.compile import compiled
from .results import jsonable

__all__ = ["Orbit", "OrbitKind", "OrbitProblem", "orbit", "orbit_of"]

#: Gauss-Legendre nodes per smooth piece when integrating p1 for E - U.
GAUSS_NODES = 16
#: Gauss-Legendre nodes in theta per smooth piece of the period integral.
THETA_NODES = 64
#: A turning point closer to a saddle than this fraction of the amplitude is
#: flagged ``near_separatrix``.
NEAR_SEPARATRIX = 1e-3
#: A turning point within this distance (volume fraction) of a saddle makes a separatrix.
SEPARATRIX_TOL = 1e-9


class OrbitKind(enum.StrEnum):
    """What an orbit of the conservative oscillator does."""

    #: Bounded between two turning points.
    PERIODIC = "periodic"
    #: Reaches a saddle: infinite period.
    SEPARATRIX = "separatrix"
    #: Leaves the physical range without turning.
    UNBOUNDED = "unbounded"
    #: Starts at rest on an equilibrium.
    EQUILIBRIUM = "equilibrium"


@dataclass(frozen=True)
class Orbit:
    """The exact orbit through a state.

    Attributes
    ----------
    kind : str
        ``periodic``, ``separatrix`` (reaches a saddle: infinite period),
        ``unbounded`` (leaves the physical range) or ``equilibrium`` (starts
        at rest on one).
    energy : float
        ``E = w^2/2 + U``, 1/s^2.
    nu_min, nu_max : float or None
        Turning points (``None`` on an unbounded side).
    amplitude : float or None
        ``(nu_max - nu_min)/2``.
    period : float
        s (``inf`` for a separatrix, ``nan`` when unbounded).
    frequency_hz : float
        ``1/period``.
    frequency_reduced : float or None
        In units of ``sqrt(g/d)``.
    edges_inside : tuple of float
        Domain edges the orbit crosses (twice per period each).
    near_separatrix : bool
        A turning point is close to a saddle (period very sensitive to ``E``).
    quadrature_error : float
        Estimated absolute error of the period integral, s.
    """

    kind: OrbitKind
    energy: float
    nu_min: float | None
    nu_max: float | None
    amplitude: float | None
    period: float
    frequency_hz: float
    frequency_reduced: float | None
    edges_inside: tuple[float, ...] = ()
    near_separatrix: bool = False
    quadrature_error: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", OrbitKind(self.kind))

    def to_dict(self) -> dict:
        return jsonable(self.__dict__)


@dataclass(frozen=True)
class OrbitProblem:
    """The numeric facts an orbit analysis needs (no sympy).

    Attributes
    ----------
    p1 : callable
        ``p1(nu)`` in Pa, accepting arrays.
    potential : callable
        ``U(nu)`` in 1/s^2, accepting arrays.
    inertia : float
        ``rho_s H0^2``, kg/m.
    lower, upper : float
        Physical range of ``nu``.
    critical : tuple of float
        Where ``U`` may change monotony: equilibria and law edges, sorted.
    saddles : tuple of float
        Local maxima of ``U`` (saddles, folds).
    edges : tuple of float
        Law edges and kinks (breaks of smoothness).
    d, g : float or None
        For the frequency in ``sqrt(g/d)``.
    """

    p1: Callable
    potential: Callable
    inertia: float
    lower: float
    upper: float
    critical: tuple[float, ...]
    saddles: tuple[float, ...]
    edges: tuple[float, ...]
    d: float | None = None
    g: float | None = None

    @classmethod
    def of_model(cls, model) -> OrbitProblem:
        """The problem of a numeric model (its compiled functions and analysis)."""
        cm = compiled(model)
        analysis = model.equilibria(symbolic=False)
        rng = model.physical_range
        crit = sorted({float(e.nu) for e in analysis.equilibria} | {float(e.nu) for e in analysis.edges})
        saddles = [float(e.nu) for e in analysis.equilibria
                   if e.kind in ("saddle", "degenerate") or (e.kind == "boundary" and e.stable is False)]
        return cls(p1=cm.p1_array, potential=cm.potential, inertia=cm.inertia, lower=rng.lower, upper=rng.upper,
                   critical=tuple(crit), saddles=tuple(saddles), edges=tuple(float(e.nu) for e in analysis.edges),
                   d=model.number("d"), g=model.number("g"))


def orbit(model, nu: float, rate: float = 0.0) -> Orbit:
    """The exact orbit of ``model`` through volume fraction ``nu`` with ``d nu/dt = rate`` (1/s).

    Raises
    ------
    AnalysisError
        When ``nu`` is outside the physical range or the model is symbolic.
    """
    return orbit_of(OrbitProblem.of_model(model), nu, rate)


def _scalar(f):
    def call(x):
        value = f(x)
        return float(value) if np.ndim(value) == 0 else float(np.asarray(value).reshape(-1)[0])

    return call


def orbit_of(problem: OrbitProblem, nu: float, rate: float = 0.0) -> Orbit:
    """The exact orbit through ``(nu, rate)`` of a numeric :class:`OrbitProblem`."""
    lo, hi = problem.lower, problem.upper
    if not lo < nu < hi:
        raise AnalysisError(f"the state nu = {nu:g} is outside the physical range {lo:g} < nu < {hi:g}")
    p1 = _scalar(problem.p1)
    U = _scalar(problem.potential)
    inertia = problem.inertia
    E = 0.5 * rate**2 + U(nu)
    d, g = problem.d, problem.g
    crit, saddles = list(problem.critical), problem.saddles
    fr = (lambda f: f * math.sqrt(d / g)) if d and g else (lambda f: None)

    def V(x):
        return U(x) - E

    if rate == 0.0 and p1(nu) == 0.0 and any(abs(nu - c) < 1e-15 for c in crit):
        return Orbit(kind="equilibrium", energy=E, nu_min=nu, nu_max=nu, amplitude=0.0, period=math.nan,
                     frequency_hz=0.0, frequency_reduced=fr(0.0))

    scale = max(abs(E), max(abs(U(x)) for x in crit) if crit else 1.0, 1e-300)
    tol = 1e-14 * scale

    def turning(direction: int) -> float | None:
        # the nearest root of V beyond nu in ``direction``, walking the monotone pieces of U
        if rate == 0.0 and direction * (-p1(nu)) < 0:
            return nu  # at rest and pushed the other way: the start is this turning point
        stops = ([c for c in crit if c > nu] + [hi]) if direction > 0 else ([c for c in reversed(crit) if c < nu] + [lo])
        left = nu
        for stop in stops:
            end = stop - direction * 1e-12 * (hi - lo) if stop in (lo, hi) else stop
            v_end = V(end)
            if abs(v_end) <= tol and stop not in (lo, hi):
                return end
            if v_end > tol:
                a_, b_ = sorted((left, end))
                return optimize.brentq(V, a_, b_, xtol=1e-15, rtol=4 * np.finfo(float).eps)
            left = end
        return None

    a, b = turning(-1), turning(+1)
    if a is None or b is None:
        return Orbit(kind="unbounded", energy=E, nu_min=a, nu_max=b, amplitude=None, period=math.nan,
                     frequency_hz=math.nan, frequency_reduced=None)
    amplitude = 0.5 * (b - a)
    if any(abs(a - s_) <= SEPARATRIX_TOL or abs(b - s_) <= SEPARATRIX_TOL for s_ in saddles):
        return Orbit(kind="separatrix", energy=E, nu_min=a, nu_max=b, amplitude=amplitude, period=math.inf,
                     frequency_hz=0.0, frequency_reduced=fr(0.0), near_separatrix=True)
    edges = tuple(e for e in problem.edges if a < e < b)
    over = tuple(s_ for s_ in saddles if a < s_ < b)  # saddles the orbit passes over
    # near a separatrix the period grows like the log of the distance to it and
    # is sensitive to E: a turning point close to a saddle (relative to the
    # orbit's size), or a saddle passed over with little kinetic energy left
    near = any(min(abs(a - s_), abs(b - s_)) < NEAR_SEPARATRIX * amplitude for s_ in saddles)
    noise = 0.0
    if over:
        probe = a + (b - a) * _GL[THETA_NODES // 2][0]
        kinetic = float(np.max(_gap(problem.p1, inertia, a, probe - a, edges)))
        # E - U is known to about this much: a saddle passed over with less
        # kinetic energy than that is on the separatrix as far as numbers tell
        resolution = 256 * np.finfo(float).eps * kinetic
        for s_ in over:
            left = s_ - a <= b - s_
            g_s = float(_gap(problem.p1, inertia, a if left else b, np.array([s_ - (a if left else b)]), edges)[0])
            if g_s <= 1e3 * resolution:  # the period would be known to worse than 1e-3
                return Orbit(kind="separatrix", energy=E, nu_min=a, nu_max=b, amplitude=amplitude, period=math.inf,
                             frequency_hz=0.0, frequency_reduced=fr(0.0), near_separatrix=True)
            if g_s < NEAR_SEPARATRIX * kinetic:
                near = True
                noise = max(noise, resolution / g_s)
    half, err = _half_period(problem.p1, inertia, a, b, edges, over)
    period = 2.0 * half
    err = max(2.0 * err, noise * period)  # the period's sensitivity to E - U near a saddle
    return Orbit(kind="periodic", energy=E, nu_min=a, nu_max=b, amplitude=amplitude, period=period,
                 frequency_hz=1.0 / period, frequency_reduced=fr(1.0 / period), edges_inside=edges,
                 near_separatrix=near, quadrature_error=err)


def _smoothstep_rule(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre on [0, 1] after ``x = 3 tau^2 - 2 tau^3``: nodes cluster at
    both ends, so a piece that ends on a law edge where the integrand has a
    half-integer power (a Hertz chain's ``(nu - nu_star)^(3/2)``) or a turning
    point is integrated to full accuracy."""
    x, w = np.polynomial.legendre.leggauss(n)
    tau, wt = 0.5 * (1.0 + x), 0.5 * w
    return 3 * tau**2 - 2 * tau**3, wt * 6 * tau * (1 - tau)


_GL = {n: _smoothstep_rule(n) for n in (GAUSS_NODES, THETA_NODES, THETA_NODES // 2)}


def _gap(p1, inertia, t, delta, edges) -> np.ndarray:
    """``E - U(t + delta) = -(1/I) int_t^{t+delta} p1 ds`` for an array ``delta``
    (all of one sign), from the turning point ``t`` where ``U = E``.

    The path is cut at the edges it crosses, so every Gauss-Legendre piece is
    smooth; ``delta`` is used as given, never rebuilt from a rounded ``t + delta``.
    """
    nodes, weights = _GL[GAUSS_NODES]
    delta = np.asarray(delta, dtype=float)
    sign = 1.0 if np.all(delta >= 0) else -1.0
    anchors = [t] + sorted((e for e in edges if (e - t) * sign > 0), key=lambda e: abs(e - t))
    # integral from t to each anchor
    cumulative = [0.0]
    for u, v in zip(anchors, anchors[1:]):
        xs = u + (v - u) * nodes
        cumulative.append(cumulative[-1] + (v - u) * float(np.dot(weights, p1(xs))))
    offsets = np.abs(np.array(anchors) - t)
    k = np.searchsorted(offsets, np.abs(delta), side="left") - 1
    k = np.clip(k, 0, len(anchors) - 1)
    start = np.array(anchors)[k]
    width = np.where(k == 0, delta, delta - (start - t))
    xs = start[:, None] + width[:, None] * nodes[None, :]
    pieces = width * (np.asarray(p1(xs.ravel()), dtype=float).reshape(xs.shape) @ weights)
    return -(np.array(cumulative)[k] + pieces) / inertia


def _half_period(p1, inertia, a, b, edges, peaks=()) -> tuple[float, float]:
    """``int_0^pi r sin(theta)/sqrt(2 (E - U)) d theta`` and its error estimate.

    ``edges`` (kinks) and ``peaks`` (saddles the orbit passes over, where the
    integrand peaks) become break points."""
    m, r = 0.5 * (a + b), 0.5 * (b - a)
    breaks = sorted({0.0, math.pi, 0.5 * math.pi}
                    | {math.acos(max(-1.0, min(1.0, (m - e) / r))) for e in (*edges, *peaks)})

    def gap_at(theta):
        theta = np.atleast_1d(np.asarray(theta, dtype=float))
        gap = np.empty_like(theta)
        left = theta <= 0.5 * math.pi
        # distance from the nearer turning point, exactly
        if np.any(left):
            gap[left] = _gap(p1, inertia, a, 2.0 * r * np.sin(0.5 * theta[left]) ** 2, edges)
        if np.any(~left):
            gap[~left] = _gap(p1, inertia, b, -2.0 * r * np.cos(0.5 * theta[~left]) ** 2, edges)
        return gap

    def integrand(theta):
        return r * np.sin(theta) / np.sqrt(2.0 * np.maximum(gap_at(theta), 1e-300))

    peak_thetas = [math.acos(max(-1.0, min(1.0, (m - p_) / r))) for p_ in peaks]

    def piece(lo_, hi_, n):
        nodes, weights = _GL[n]
        for side, theta_p in ((1.0, lo_), (-1.0, hi_)):
            if any(abs(theta_p - t_) < 1e-15 for t_ in peak_thetas):
                # the integrand peaks like 1/sqrt(eps + c (theta - theta_p)^2) at
                # a saddle passed over: theta = theta_p +- w sinh(z) makes it smooth
                length = hi_ - lo_
                eps = float(gap_at(theta_p)[0])
                delta = 1e-4 * length
                curv = 2.0 * (float(gap_at(theta_p + side * delta)[0]) - eps) / delta**2
                if eps > 0 and curv > 0:
                    w = math.sqrt(2.0 * eps / curv)
                    zmax = math.asinh(length / w)
                    z = zmax * nodes
                    theta = theta_p + side * w * np.sinh(z)
                    return zmax * float(np.dot(weights, integrand(theta) * w * np.cosh(z)))
        return (hi_ - lo_) * float(np.dot(weights, integrand(lo_ + (hi_ - lo_) * nodes)))

    def gauss(n):
        return sum(piece(lo_, hi_, n) for lo_, hi_ in zip(breaks, breaks[1:]))

    fine, coarse = gauss(THETA_NODES), gauss(THETA_NODES // 2)
    if abs(fine - coarse) <= 1e-11 * fine:
        return fine, abs(fine - coarse)
    # a turning point near a saddle makes the integrand nearly singular there:
    # adaptive quadrature instead of fixed nodes
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", integrate.IntegrationWarning)  # its error estimate is reported
        value, err = integrate.quad(lambda th: float(integrand(np.array([th]))[0]), 0.0, math.pi,
                                    points=breaks[1:-1], limit=500, epsabs=0.0, epsrel=1e-12)
    return value, err
