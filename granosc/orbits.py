"""Exact analysis of an orbit of the conservative oscillator, without time stepping.

With ``U(nu)`` the potential of the model, the orbit through ``(nu, w)`` has the
energy ``E = w^2/2 + U(nu)``; it lives between the turning points ``a < b``
where ``U = E``, and its period is

    T = 2 int_a^b dnu / sqrt(2 (E - U(nu))).

The turning points are bracketed on the monotone pieces of ``U`` between its
critical points (the model's equilibria and domain edges), where each piece
holds at most one root, so none is missed.  The period integral is taken with
``nu = (a+b)/2 - (b-a)/2 cos(theta)``, which removes the inverse-square-root
singularities at simple turning points; domain edges inside the orbit are
passed to the quadrature as break points.  An orbit whose turning point is a
saddle is a separatrix (infinite period); one that reaches the edge of the
physical range without turning is unbounded.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import integrate, optimize

from .errors import AnalysisError
from .numeric import compiled
from .results import jsonable

__all__ = ["Orbit", "orbit"]

#: Gauss-Legendre nodes per smooth piece when integrating p1 for E - U.
GAUSS_NODES = 16
#: A turning point closer to a saddle than this fraction of the amplitude is
#: flagged ``near_separatrix``.
NEAR_SEPARATRIX = 1e-3
#: A turning point within this distance (volume fraction) of a saddle makes a separatrix.
SEPARATRIX_TOL = 1e-9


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

    kind: str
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

    def to_dict(self) -> dict:
        return jsonable(self.__dict__)


def _critical_points(model) -> list[float]:
    analysis = model.equilibria(symbolic=False)
    pts = {float(e.nu) for e in analysis.equilibria}
    pts |= {float(e.nu) for e in analysis.edges}
    return sorted(pts)


def _saddles(model) -> list[float]:
    out = []
    for e in model.equilibria(symbolic=False).equilibria:
        if e.kind in ("saddle", "degenerate") or (e.kind == "boundary" and e.stable is False):
            out.append(float(e.nu))
    return out


def orbit(model, nu: float, rate: float = 0.0) -> Orbit:
    """The exact orbit of ``model`` through volume fraction ``nu`` with ``d nu/dt = rate``.

    Raises
    ------
    AnalysisError
        When ``nu`` is outside the physical range or the model is symbolic.
    """
    cm = compiled(model)
    lo, hi, _, _ = model.physical_range
    if not lo < nu < hi:
        raise AnalysisError(f"the state nu = {nu:g} is outside the physical range {lo:g} < nu < {hi:g}")
    U = cm.potential
    E = 0.5 * rate**2 + float(U(nu))
    d, g = model.number("d"), model.number("g")
    crit = _critical_points(model)
    saddles = _saddles(model)

    def V(x):
        return float(U(x)) - E

    if rate == 0.0 and abs(cm.p1(nu)) == 0.0 and any(abs(nu - c) < 1e-15 for c in crit):
        return Orbit(kind="equilibrium", energy=E, nu_min=nu, nu_max=nu, amplitude=0.0, period=math.nan,
                     frequency_hz=0.0, frequency_reduced=0.0 if d and g else None)

    scale = max(abs(E), max(abs(float(U(x))) for x in crit) if crit else 1.0, 1e-300)
    tol = 1e-14 * scale

    def turning(direction: int) -> float | None:
        # the nearest root of V beyond nu in ``direction``, walking the monotone pieces of U
        if rate == 0.0:
            force = -cm.p1(nu) / cm.inertia  # nu'' at the start
            if direction * force < 0:
                return nu  # at rest and pushed the other way: the start is this turning point
        if direction > 0:
            stops = [c for c in crit if c > nu] + [hi]
        else:
            stops = [c for c in reversed(crit) if c < nu] + [lo]
        left = nu
        for stop in stops:
            end = stop
            if stop in (lo, hi):
                end = stop - direction * 1e-12 * (hi - lo)
            v_end = V(end)
            if v_end > tol or (abs(v_end) <= tol and stop not in (lo, hi)):
                if abs(v_end) <= tol:
                    return end
                a, b = sorted((left, end))
                return optimize.brentq(V, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps)
            left = end
        return None

    a, b = turning(-1), turning(+1)
    fr = (lambda f: f * math.sqrt(d / g)) if d and g else (lambda f: None)
    if a is None or b is None:
        return Orbit(kind="unbounded", energy=E, nu_min=a, nu_max=b, amplitude=None, period=math.nan,
                     frequency_hz=math.nan, frequency_reduced=None)
    amplitude = 0.5 * (b - a)
    if any(abs(a - s) <= SEPARATRIX_TOL or abs(b - s) <= SEPARATRIX_TOL for s in saddles):
        return Orbit(kind="separatrix", energy=E, nu_min=a, nu_max=b, amplitude=amplitude, period=math.inf,
                     frequency_hz=0.0, frequency_reduced=fr(0.0), near_separatrix=True)

    edges = tuple(float(e.nu) for e in model.equilibria(symbolic=False).edges if a < float(e.nu) < b)
    m, r = 0.5 * (a + b), 0.5 * (b - a)

    nodes, weights = np.polynomial.legendre.leggauss(GAUSS_NODES)

    def p1_integral(u: float, width: float) -> float:
        # Gauss-Legendre on one smooth piece [u, u + width]
        return 0.5 * width * float(np.dot(weights, cm.p1_array(u + 0.5 * width * (1.0 + nodes))))

    def gap(theta: float) -> float:
        # E - U(x) = -(1/I) int_t^x p1 ds from the nearer turning point t (where
        # U = E), with x - t = 2 r sin^2(theta/2) (or -2 r cos^2(theta/2)) taken
        # as is: no cancellation between nearly equal potentials, no rounding
        # of x near the ends
        if theta <= 0.5 * math.pi:
            t, delta = a, 2.0 * r * math.sin(0.5 * theta) ** 2
        else:
            t, delta = b, -2.0 * r * math.cos(0.5 * theta) ** 2
        sign = 1.0 if delta > 0 else -1.0
        inner = sorted((e for e in edges if 0 < (e - t) * sign < abs(delta)), key=lambda e: abs(e - t))
        total, u = 0.0, t
        for e in inner:
            total += p1_integral(u, e - u)
            u = e
        total += p1_integral(u, delta - (u - t))
        return -total / cm.inertia

    def integrand(theta: float) -> float:
        g_ = gap(theta)
        return r * math.sin(theta) / math.sqrt(2.0 * g_) if g_ > 0.0 else 0.0

    # where the gap switches from one turning point to the other, and the edges
    breaks = sorted({math.acos(max(-1.0, min(1.0, (m - e) / r))) for e in edges} | {0.5 * math.pi})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", integrate.IntegrationWarning)  # the error estimate is reported
        half, err = integrate.quad(integrand, 0.0, math.pi, points=breaks, limit=500,
                                   epsabs=0.0, epsrel=1e-12)
    period = 2.0 * half
    # a turning point close to a saddle (relative to the orbit's size): the
    # period then grows like the log of that distance and is sensitive to E
    near = any(min(abs(a - s_), abs(b - s_)) < NEAR_SEPARATRIX * amplitude for s_ in saddles)
    return Orbit(kind="periodic", energy=E, nu_min=a, nu_max=b, amplitude=amplitude, period=period,
                 frequency_hz=1.0 / period, frequency_reduced=fr(1.0 / period), edges_inside=edges,
                 near_separatrix=near, quadrature_error=2.0 * err)
