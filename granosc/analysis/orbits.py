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
smooth pieces between the domain edges inside the orbit (the rules are in
:mod:`granosc.numeric.quadrature`); ``E - U`` is
integrated from the nearer turning point rather than taken as a difference of
potentials, so it keeps its relative accuracy as it goes to zero.  The error
estimate is the change from half the nodes.  An orbit whose turning point is a
saddle is a separatrix (infinite period); one that reaches the edge of the
physical range without turning is unbounded.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..display import html_quantities
from ..errors import AnalysisError, ParameterError, clip, expect_real
from ..kinds import Kind
from ..model.model import Model

# the tolerances the array engine and this scalar path share, defined once (numeric.batch)
from ..numeric.batch import (
    AMPLITUDE_NOISE_LIMIT,
    FIXED_NODES_RTOL,
    HARMONIC_PREFILTER,
    LEVEL_RTOL,
    NEAR_SEPARATRIX,
    NOISE_ULPS,
    RANGE_MARGIN,
    Deferral,
    batch_orbits,
)
from ..numeric.batch_compile import batch_model
from ..numeric.compile import compiled
from ..numeric.quadrature import THETA_NODES, integral_from, peak_integral, smoothstep_integral, smoothstep_rule
from ..numeric.roots import BRENT_RTOL, BRENT_XTOL
from .results import jsonable

__all__ = ["Orbit", "OrbitKind", "OrbitProblem", "orbit", "orbit_of", "engine_orbit", "energy_gap"]

#: A turning point within this distance (volume fraction) of a saddle makes a separatrix.
SEPARATRIX_TOL = 1e-9
#: A start at rest within this distance (volume fraction) of a critical point,
#: with no force or, beside a centre, no more than a displacement of this
#: distance gives (``p1`` at the rounding level of the branch there: 0.566 of
#: fig6 has ``p1 = -8e-15 Pa``), is that equilibrium.
EQUILIBRIUM_TOL = 1e-15
#: Step (volume fraction) of the probe of ``p1`` beside a centre that gives the
#: force a small displacement makes, and so the rounding level of ``p1``.
FORCE_PROBE_STEP = 1e-9
#: Step (volume fraction) of the central difference for ``p1'`` at a centre:
#: truncation and rounding both near 1e-10 (relative) for fig6's 0.566.
SLOPE_STEP = 1e-7
#: Bracketing tolerances for a turning point: volume fraction to rounding,
#: the root finder's own (:mod:`granosc.numeric.roots`).
TURN_XTOL = BRENT_XTOL
TURN_RTOL = BRENT_RTOL
#: ``E - U`` is known to about this fraction of the orbit's largest kinetic
#: energy (the rounding of the sums that give it).
GAP_RESOLUTION = 256 * np.finfo(float).eps
#: A saddle passed over with less kinetic energy than this many times that
#: resolution is on the separatrix as far as numbers tell: the period would be
#: known to worse than ``1/SEPARATRIX_RESOLUTIONS``.
SEPARATRIX_RESOLUTIONS = 1e3
#: The fixed rules the period integral tries in turn (nodes per piece in
#: theta), each checked against the one before (the first against half its
#: nodes), until the change is below :data:`PERIOD_RTOL` (relative): the
#: accuracy the exact orbit promises, 1e-12 with room.
THETA_RULES = (THETA_NODES, 2 * THETA_NODES, 4 * THETA_NODES)
PERIOD_RTOL = 1e-13
#: Where the last fixed rule still changes the period by more than
#: :data:`FIXED_NODES_RTOL`, adaptive quadrature to this tolerance (relative).
ADAPTIVE_RTOL = 1e-12
#: Step (fraction of the piece) of the finite difference that measures the
#: curvature of ``E - U`` at a saddle passed over.
CURVATURE_STEP = 1e-4


class OrbitKind(Kind):
    """What an orbit of the conservative oscillator does.

    Examples
    --------
    >>> OrbitKind("periodic") is OrbitKind.PERIODIC, str(OrbitKind.SEPARATRIX)
    (True, 'separatrix')
    """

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
    """The exact orbit through a state, made by :func:`orbit`.

    Parameters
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

    Examples
    --------
    >>> import granosc
    >>> o = granosc.orbit(granosc.scenario_model("fig6").model, 0.6007)
    >>> str(o.kind), round(o.period, 9), round(o.frequency_hz, 4), o.edges_inside  # s, Hz
    ('periodic', 0.038343245, 26.0802, (0.600933520587,))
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
        """Every field as plain data for JSON (NaN as ``None``, infinity as ``"inf"``).

        Examples
        --------
        >>> Orbit("separatrix", 0.0, 0.59, 0.6, 0.005, float("inf"), 0.0, 0.0).to_dict()["period"]
        'inf'
        """
        return jsonable(self.__dict__)

    def _repr_html_(self) -> str:
        """The orbit as a notebook shows it: its quantities with their units."""
        return html_quantities(
            f"{self.kind} orbit",
            [
                ("E", self.energy, "1/s^2"),
                ("\\nu_{\\min}", self.nu_min, "1"),
                ("\\nu_{\\max}", self.nu_max, "1"),
                ("\\text{amplitude of } \\nu", self.amplitude, "1"),
                ("T", self.period, "s"),
                ("f", self.frequency_hz, "Hz"),
                ("f/\\sqrt{g/d}", self.frequency_reduced, "1"),
                ("\\text{quadrature error of } T", self.quadrature_error, "s"),
            ],
        )


@dataclass(frozen=True)
class OrbitProblem:
    """The numeric facts an orbit analysis needs (no sympy).

    Parameters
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
        For the frequency in ``sqrt(g/d)``: m and m/s^2.

    Examples
    --------
    >>> import granosc
    >>> problem = OrbitProblem.of_model(granosc.scenario_model("fig6").model)
    >>> problem.saddles, problem.edges, problem.inertia  # -, -, kg/m
    ((0.6,), (0.600933520587,), 0.64)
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
        """The problem of a numeric model (its compiled functions and analysis).

        Parameters
        ----------
        model : granosc.Model
            A model with numbers for every quantity.

        Examples
        --------
        >>> import granosc
        >>> problem = OrbitProblem.of_model(granosc.scenario_model("fig6").model)
        >>> [round(x, 6) for x in problem.critical]
        [0.566, 0.6, 0.600934, 0.600935]
        """
        cm = compiled(model)
        analysis = model.equilibria(symbolic=False)
        rng = model.physical_range
        crit = sorted({float(e.nu) for e in analysis.equilibria} | {float(e.nu) for e in analysis.edges})
        saddles = [
            float(e.nu)
            for e in analysis.equilibria
            if e.kind in ("saddle", "degenerate") or (e.kind == "boundary" and e.stable is False)
        ]
        return cls(
            p1=cm.p1_field,
            potential=cm.potential,
            inertia=cm.inertia,
            lower=rng.lower,
            upper=rng.upper,
            critical=tuple(crit),
            saddles=tuple(saddles),
            edges=tuple(float(e.nu) for e in analysis.edges),
            d=model.number("d"),
            g=model.number("g"),
        )


def orbit(model, nu: float, rate: float = 0.0) -> Orbit:
    """The exact orbit of ``model`` through volume fraction ``nu`` with ``d nu/dt = rate`` (1/s).

    The turning points solve ``U = E``; the period is the quadrature of
    ``dt = dnu/w`` between them, cut at the law edges: no time stepping.

    Parameters
    ----------
    model : granosc.Model
        A model with numbers for every quantity.
    nu : float
        The state's volume fraction.
    rate : float
        Its ``d nu/dt``, 1/s.

    Returns
    -------
    Orbit

    Raises
    ------
    AnalysisError
        When ``nu`` is outside the physical range or the model is symbolic.
    ParameterError
        A number that is not finite, or a ``model`` that is not a Model.

    Examples
    --------
    >>> import granosc
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> round(granosc.orbit(fig6, 0.6007).period, 9)  # s
    0.038343245
    >>> str(granosc.orbit(fig6, 0.6).kind)  # at rest on the saddle nu_b
    'equilibrium'
    >>> granosc.orbit(fig6, 1.5)
    Traceback (most recent call last):
    ...
    granosc.errors.AnalysisError: the state nu = 1.5 is outside the physical range 0 < nu < 1
    """
    nu, rate = expect_real("nu", nu), expect_real("rate", rate)
    if not isinstance(model, Model):
        raise ParameterError(f"orbit: model = {clip(repr(model))}: expected a Model, got {type(model).__name__}")
    problem = OrbitProblem.of_model(model)
    bm = batch_model(model) if getattr(model, "contraction", None) is None else None
    return engine_orbit(bm, (), problem, nu, rate) or orbit_of(problem, nu, rate)


def engine_orbit(bm, values, problem: OrbitProblem, nu: float, rate: float = 0.0) -> Orbit | None:
    """The orbit through ``(nu, rate)`` from the array engine with one point
    (:func:`granosc.numeric.batch.batch_orbits`), or ``None`` where there is
    no batch model ``bm`` or the engine defers the point: the caller then
    takes :func:`orbit_of`.  A sweep's point and a single orbit are one
    computation.

    Parameters
    ----------
    bm : BatchModel or None
        The model compiled for the engine.
    values : sequence of float
        Its free values (none for a numeric model).
    problem : OrbitProblem
        The same model's facts (for the energy and the edges).
    nu : float
        The state's volume fraction.
    rate : float
        Its ``d nu/dt``, 1/s.

    Raises
    ------
    AnalysisError, ParameterError
        As :func:`orbit_of`, for a state outside the range or not finite.

    Examples
    --------
    >>> import granosc
    >>> from granosc.numeric.batch_compile import batch_model
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> problem = OrbitProblem.of_model(fig6)
    >>> round(engine_orbit(batch_model(fig6), (), problem, 0.6007).period, 9)  # s
    0.038343245
    >>> engine_orbit(batch_model(fig6), (), problem, 0.6) is None  # at rest on the saddle: the scalar path's
    True
    """
    _check_state(problem, nu, rate)
    if bm is None:
        return None
    found = batch_orbits(bm, [np.array([float(v)]) for v in values], np.array([nu]), rate)
    if found.deferred[0] == Deferral.UNRESOLVED:
        raise AnalysisError(unresolved_message(nu))
    if found.deferred[0]:
        return None
    E = 0.5 * rate**2 + _scalar(problem.potential)(nu)
    a, b = float(found.nu_min[0]), float(found.nu_max[0])
    if found.kind[0] == OrbitKind.UNBOUNDED:
        return Orbit(
            kind=OrbitKind.UNBOUNDED,
            energy=E,
            nu_min=a if math.isfinite(a) else None,
            nu_max=b if math.isfinite(b) else None,
            amplitude=None,
            period=math.nan,
            frequency_hz=math.nan,
            frequency_reduced=None,
        )
    period = float(found.period[0])
    return Orbit(
        kind=OrbitKind.PERIODIC,
        energy=E,
        nu_min=a,
        nu_max=b,
        amplitude=float(found.amplitude[0]),
        period=period,
        frequency_hz=1.0 / period,
        frequency_reduced=_reduced(1.0 / period, problem),
        edges_inside=tuple(e for e in problem.edges if a < e < b),
        near_separatrix=bool(found.near_separatrix[0]),
        quadrature_error=float(found.quadrature_error[0]),
    )


def unresolved_message(nu: float) -> str:
    """Why an orbit is refused that turns so close to a saddle that double
    precision cannot place it (:attr:`Deferral.UNRESOLVED`)."""
    return (
        f"the orbit from nu = {nu!r} turns within rounding of a saddle (the separatrix energy): its period "
        "and turning point are not resolved in double precision; start a little farther from the separatrix"
    )


def _check_state(problem: OrbitProblem, nu: float, rate: float) -> None:
    """A state the analysis can take: finite, a rate whose energy fits in a float, inside the range."""
    lo, hi = problem.lower, problem.upper
    if not (math.isfinite(nu) and math.isfinite(rate)):
        # an infinite rate would give an infinite energy and a "periodic" orbit of infinite amplitude
        raise ParameterError(f"the state nu = {nu!r}, d nu/dt = {rate!r} 1/s: expected finite numbers")
    if abs(rate) > MAX_RATE:
        raise ParameterError(
            f"the state d nu/dt = {rate:.6g} 1/s: expected |rate| <= {MAX_RATE:g} 1/s (its "
            f"energy rate^2/2 must fit in a float)"
        )
    if not lo < nu < hi:
        raise AnalysisError(f"the state nu = {nu:g} is outside the physical range {lo:g} < nu < {hi:g}")


def _scalar(f):
    def call(x):
        value = f(x)
        return float(value) if np.ndim(value) == 0 else float(np.asarray(value).reshape(-1)[0])

    return call


#: The largest rate d nu/dt (1/s) of a state: its kinetic energy rate^2/2,
#: and the turning points far off, stay well inside the float range.
MAX_RATE = 1e100


def orbit_of(problem: OrbitProblem, nu: float, rate: float = 0.0) -> Orbit:
    """The exact orbit through ``(nu, rate)`` of a numeric :class:`OrbitProblem`.

    What sweeps call per point (no sympy, no model).

    Parameters
    ----------
    problem : OrbitProblem
        The compiled model's facts.
    nu : float
        The state's volume fraction.
    rate : float
        Its ``d nu/dt``, 1/s.

    Raises
    ------
    AnalysisError
        ``nu`` outside the physical range.
    ParameterError
        ``nu`` or ``rate`` not finite, or ``|rate|`` too large for its energy.

    Examples
    --------
    >>> import granosc
    >>> problem = OrbitProblem.of_model(granosc.scenario_model("fig6").model)
    >>> round(orbit_of(problem, 0.6007).amplitude, 9)
    0.000129668
    """
    _check_state(problem, nu, rate)
    level = _Level.through(problem, nu, rate)
    E = level.energy
    if _at_rest_on_equilibrium(problem, nu, rate):
        return _at_rest(problem, E, nu)
    a = _turning_point(problem, level, nu, rate, -1)
    b = _turning_point(problem, level, nu, rate, +1)
    if a is None or b is None:
        return Orbit(
            kind=OrbitKind.UNBOUNDED,
            energy=E,
            nu_min=a,
            nu_max=b,
            amplitude=None,
            period=math.nan,
            frequency_hz=math.nan,
            frequency_reduced=None,
        )
    small = _small_oscillation(problem, level, nu, rate, a, b)
    if small is not None:
        return small
    if b - a <= 2 * EQUILIBRIUM_TOL:
        # the turning points coincide: at rest at a minimum of U (on a kink, say) that the
        # test above did not recognise; an orbit of no size, not a period of zero
        return _at_rest(problem, E, nu)
    amplitude = 0.5 * (b - a)
    if _turns_on_saddle(problem, a, b):
        return _separatrix(problem, E, a, b, amplitude)
    edges = tuple(e for e in problem.edges if a < e < b)
    passage = _passes_over_saddles(problem, a, b, edges)
    if passage.on_separatrix:
        return _separatrix(problem, E, a, b, amplitude)
    short = _short_of_saddles(problem, level, a, b, edges, start=nu if rate == 0.0 else None)
    if short.turn_noise > AMPLITUDE_NOISE_LIMIT * amplitude:
        # turning so close to a saddle that double precision cannot place it: refused, as the engine does
        raise AnalysisError(unresolved_message(nu))
    near = _turns_near_saddle(problem, a, b, amplitude) or passage.near or short.near
    turns = (_TurningPoint.of(problem, nu, rate, a), _TurningPoint.of(problem, nu, rate, b))
    half, err = _half_period(problem.p1, problem.inertia, turns, edges, passage.saddles)
    period = 2.0 * half
    # the turning points to the digits of their offsets: an orbit 1e-9 wide keeps its amplitude
    amplitude = 0.5 * ((b - a) + (turns[1].offset - turns[0].offset))
    # the period's sensitivity to E - U near a saddle, passed over or just beyond a turning point
    err = max(2.0 * err, passage.noise * period, short.noise * period)
    return Orbit(
        kind=OrbitKind.PERIODIC,
        energy=E,
        nu_min=turns[0].at + turns[0].offset,
        nu_max=turns[1].at + turns[1].offset,
        amplitude=amplitude,
        period=period,
        frequency_hz=1.0 / period,
        frequency_reduced=_reduced(1.0 / period, problem),
        edges_inside=edges,
        near_separatrix=near,
        quadrature_error=err,
    )


def _reduced(frequency: float, problem: OrbitProblem) -> float | None:
    """``frequency`` (Hz) in units of ``sqrt(g/d)``, or ``None`` without ``d`` and ``g``."""
    d, g = problem.d, problem.g
    return frequency * math.sqrt(d / g) if d and g else None


def _separatrix(problem: OrbitProblem, energy: float, a: float, b: float, amplitude: float) -> Orbit:
    """The orbit between ``a`` and ``b`` that reaches a saddle: infinite period."""
    return Orbit(
        kind=OrbitKind.SEPARATRIX,
        energy=energy,
        nu_min=a,
        nu_max=b,
        amplitude=amplitude,
        period=math.inf,
        frequency_hz=0.0,
        frequency_reduced=_reduced(0.0, problem),
        near_separatrix=True,
    )


@dataclass(frozen=True)
class _Level:
    """The energy level ``E = w^2/2 + U`` (1/s^2) of an orbit, and how finely
    ``U = E`` can be decided (``tolerance``, 1/s^2)."""

    potential: Callable[[float], float]
    energy: float
    tolerance: float

    @classmethod
    def through(cls, problem: OrbitProblem, nu: float, rate: float) -> _Level:
        U = _scalar(problem.potential)
        E = 0.5 * rate**2 + U(nu)
        crit = problem.critical
        scale = max(abs(E), max(abs(U(x)) for x in crit) if crit else 1.0, 1e-300)
        return cls(potential=U, energy=E, tolerance=LEVEL_RTOL * scale)

    def height(self, x: float) -> float:
        """``U(x) - E``, 1/s^2: negative where the orbit can go."""
        return self.potential(x) - self.energy


def _centres(problem: OrbitProblem) -> list[float]:
    """The critical points that are minima of ``U`` off the edges: the smooth centres."""
    return [c for c in problem.critical if c not in problem.saddles and c not in problem.edges]


def _small_oscillation(
    problem: OrbitProblem, level: _Level, nu: float, rate: float, a: float, b: float
) -> Orbit | None:
    """The orbit about a centre ``c`` between ``a`` and ``b``, in the harmonic limit, when
    it is too small for ``U = E`` to place its turning points; else ``None``.

    With ``U = E`` decided to ``tol`` (:data:`LEVEL_RTOL`), the quadrature's
    period is off by about ``tol / (E - U(c))`` (relative; an orbit of 1e-9 or
    less about fig6's 0.566 gave its turning point on the centre and a period of
    1e140 s), the harmonic period by about ``(A / s)^2``, ``A`` the amplitude
    and ``s`` the distance to the next critical point: the harmonic limit is
    taken while ``E - U(c) <= sqrt(tol) omega s``, where the two errors meet.
    Its period is ``2 pi / omega``, ``omega^2 = p1'(c)/I`` (``p1'`` by a central
    difference of :data:`SLOPE_STEP`, or a quarter of ``s``), its turning points ``c -+ A`` with
    ``A^2 = (nu - c)^2 + (rate/omega)^2``; ``(A / s)^2`` is the error reported.
    """
    for centre in _centres(problem):
        if not a <= centre <= b:
            continue
        excess = level.energy - level.potential(centre)
        if excess > level.tolerance * HARMONIC_PREFILTER:
            continue
        scale = min(abs(x - centre) for x in (*problem.critical, problem.lower, problem.upper) if x != centre)
        p1, step = _scalar(problem.p1), min(SLOPE_STEP, 0.25 * scale)
        slope = (p1(centre + step) - p1(centre - step)) / (2 * step)
        if not slope > 0:
            continue
        omega = math.sqrt(slope / problem.inertia)
        if excess > math.sqrt(level.tolerance) * omega * scale:
            continue
        amplitude = math.hypot(nu - centre, rate / omega)
        period = 2 * math.pi / omega
        return Orbit(
            kind=OrbitKind.PERIODIC,
            energy=level.energy,
            nu_min=centre - amplitude,
            nu_max=centre + amplitude,
            amplitude=amplitude,
            period=period,
            frequency_hz=1.0 / period,
            frequency_reduced=_reduced(1.0 / period, problem),
            quadrature_error=period * (amplitude / scale) ** 2,
        )
    return None


def _at_rest(problem, energy: float, nu: float) -> Orbit:
    """The orbit of a layer at rest at ``nu`` (an equilibrium): no size, no period, zero frequency."""
    return Orbit(
        kind=OrbitKind.EQUILIBRIUM,
        energy=energy,
        nu_min=nu,
        nu_max=nu,
        amplitude=0.0,
        period=math.nan,
        frequency_hz=0.0,
        frequency_reduced=_reduced(0.0, problem),
    )


def _at_rest_on_equilibrium(problem: OrbitProblem, nu: float, rate: float) -> bool:
    """The state is at rest on a critical point of ``U`` (within :data:`EQUILIBRIUM_TOL`),
    with no force, or beside a centre with a force at the rounding level of ``p1``."""
    if rate != 0.0:
        return False
    near = [c for c in problem.critical if abs(nu - c) < EQUILIBRIUM_TOL]
    if not near:
        return False
    p1 = _scalar(problem.p1)
    force = p1(nu)
    if force == 0.0:
        return True
    if not any(c in _centres(problem) for c in near):
        return False  # beside a saddle, the least force pushes the state down one side: a separatrix
    # the force a displacement of FORCE_PROBE_STEP gives (the larger side, should nu sit on a kink)
    step = FORCE_PROBE_STEP
    beside = max(abs(p1(min(nu + step, problem.upper))), abs(p1(max(nu - step, problem.lower)))) / step
    return abs(force) <= beside * EQUILIBRIUM_TOL


def _turning_point(problem: OrbitProblem, level: _Level, nu: float, rate: float, direction: int) -> float | None:
    """The turning point (``U = E``) nearest to ``nu`` on the side ``direction``
    (``+1``: larger ``nu``), or ``None`` if the motion reaches the end of the
    physical range first.

    ``U`` is monotone between consecutive critical points, so walking them
    outwards from ``nu`` the first piece whose far end is above ``E`` holds
    the one root, and it is bracketed there: none is missed.
    """
    if rate == 0.0 and direction * (-_scalar(problem.p1)(nu)) < 0:
        return nu  # at rest and pushed the other way: the start is this turning point
    lo, hi, crit, tol = problem.lower, problem.upper, problem.critical, level.tolerance
    stops = ([c for c in crit if c > nu] + [hi]) if direction > 0 else ([c for c in reversed(crit) if c < nu] + [lo])
    near = nu
    for stop in stops:
        far = stop - direction * RANGE_MARGIN * (hi - lo) if stop in (lo, hi) else stop
        height = level.height(far)
        if abs(height) <= tol and stop not in (lo, hi):
            return far
        if height > tol:
            left, right = sorted((near, far))
            if stop in problem.saddles and height < NEAR_SEPARATRIX * max(-level.height(near), tol):
                # just short of a saddle, where U is flat: the integral from the start
                return _solve_level(problem, level, nu, rate, left, right)
            from scipy import optimize  # on first use: the engine's sweeps never need it

            return optimize.brentq(level.height, left, right, xtol=TURN_XTOL, rtol=TURN_RTOL)
        near = far
    return None


def _solve_level(problem: OrbitProblem, level: _Level, nu: float, rate: float, left: float, right: float) -> float:
    """The root of ``U = E`` bracketed by ``left``, ``right`` (one side of the
    start ``nu``), on a piece that ends at a saddle a little above ``E``.

    ``U(x) - E`` is taken as ``-(1/I) int_nu^x p1 - rate^2/2``, the integral from
    the start, rather than as a difference of potentials: next to a saddle,
    where ``U`` is flat, a turning point is only as good as ``U - E`` is, and
    the difference of two potentials of ~1 loses the digits of a margin of
    1e-9 (the turning point 8e-9 off, the amplitude with it).  (Elsewhere the
    potential is better: a parametric ``p1`` in monomials loses more to
    cancellation than the exact potential.)  Where rounding leaves the integral
    without a sign change on the bracket, the potential's.
    """

    def from_start(x: float) -> float:
        if x == nu:
            return -0.5 * rate**2
        return -float(energy_gap(problem.p1, problem.inertia, nu, np.array([x - nu]), problem.edges)[0]) - 0.5 * rate**2

    f_left, f_right = from_start(left), from_start(right)
    if f_left == 0.0:
        return left
    if f_right == 0.0:
        return right
    f = from_start if f_left * f_right < 0 else level.height
    from scipy import optimize  # on first use (as above)

    return optimize.brentq(f, left, right, xtol=TURN_XTOL, rtol=TURN_RTOL)


def _turns_on_saddle(problem: OrbitProblem, a: float, b: float) -> bool:
    """A turning point is on a saddle (within :data:`SEPARATRIX_TOL`): a separatrix."""
    return any(abs(a - s) <= SEPARATRIX_TOL or abs(b - s) <= SEPARATRIX_TOL for s in problem.saddles)


def _short_of_saddles(
    problem: OrbitProblem, level: _Level, a: float, b: float, edges: tuple[float, ...], start: float | None = None
) -> _SaddlePassage:
    """How far below the saddle just beyond each turning point (the next critical
    point past it, where that is a saddle) the orbit's energy is.

    Turning just short of a saddle, the period grows like the log of the margin
    ``U(s) - E`` and inherits its uncertainty: the resolution of ``E - U``
    (:data:`GAP_RESOLUTION` of the largest kinetic energy, or the level's
    tolerance) over the margin, as for a saddle passed over.  A margin below
    :data:`NEAR_SEPARATRIX` of the largest kinetic energy is near the separatrix.
    """
    beyond = []
    for t, direction in ((a, -1.0), (b, +1.0)):
        # (a start at rest, nu, is its own turning point, exactly; the margin beyond it is exact too)
        ahead = [c for c in problem.critical if (c - t) * direction > 0]
        if ahead:
            s = min(ahead, key=lambda c: abs(c - t))
            if s in problem.saddles:
                beyond.append((t, s))
    if not beyond:
        return _SaddlePassage(saddles=())
    probe = a + (b - a) * smoothstep_rule(THETA_NODES // 2)[0]
    kinetic = float(np.max(energy_gap(problem.p1, problem.inertia, a, probe - a, edges)))
    resolution = max(GAP_RESOLUTION * kinetic, level.tolerance)
    near, noise, turn_noise = False, 0.0, 0.0
    p1 = _scalar(problem.p1)
    for t, s in beyond:
        margin = -float(energy_gap(problem.p1, problem.inertia, t, np.array([s - t]), problem.edges)[0])
        if not margin > 0:
            continue
        near = near or margin < NEAR_SEPARATRIX * kinetic
        if t != start:
            noise = max(noise, resolution / margin)
            # a solved turning point by a saddle, where U is flat, is only as good as E - U is there
            # (the array engine's estimate: NOISE_ULPS of the largest kinetic energy over |U'(t)|)
            slope = abs(p1(t)) / problem.inertia
            turn_noise = max(turn_noise, NOISE_ULPS * np.finfo(float).eps * kinetic / slope if slope > 0 else math.inf)
    return _SaddlePassage(saddles=(), near=near, noise=noise, turn_noise=turn_noise)


def _turns_near_saddle(problem: OrbitProblem, a: float, b: float, amplitude: float) -> bool:
    """A turning point is close to a saddle relative to the orbit's size
    (:data:`NEAR_SEPARATRIX`): the period grows like the log of the distance
    and is sensitive to ``E``."""
    return any(min(abs(a - s), abs(b - s)) < NEAR_SEPARATRIX * amplitude for s in problem.saddles)


@dataclass(frozen=True)
class _SaddlePassage:
    """How an orbit between two turning points passes over the saddles there.

    Attributes
    ----------
    saddles : tuple of float
        The saddles passed over (volume fraction), where the period integrand peaks.
    on_separatrix : bool
        One is passed with less kinetic energy than ``E - U`` resolves.
    near : bool
        One is passed with little kinetic energy left (:data:`NEAR_SEPARATRIX`).
    noise : float
        Relative uncertainty of the period from the resolution of ``E - U``.
    turn_noise : float
        Uncertainty (volume fraction) of a turning point solved next to a
        saddle beyond it, from the resolution of ``E - U`` there.
    """

    saddles: tuple[float, ...]
    on_separatrix: bool = False
    near: bool = False
    noise: float = 0.0
    turn_noise: float = 0.0


def _passes_over_saddles(problem: OrbitProblem, a: float, b: float, edges: tuple[float, ...]) -> _SaddlePassage:
    """The saddles the orbit between ``a`` and ``b`` passes over, and how close to the separatrix.

    Near a separatrix the period grows like the log of the distance to it and
    is sensitive to ``E``: a saddle passed over with little kinetic energy
    left makes the period noisy, and one passed with less than ``E - U``
    resolves is on the separatrix as far as numbers tell.
    """
    over = tuple(s for s in problem.saddles if a < s < b)
    if not over:
        return _SaddlePassage(saddles=over)
    # the largest kinetic energy on the orbit, sampled at the period integral's nodes
    probe = a + (b - a) * smoothstep_rule(THETA_NODES // 2)[0]
    kinetic = float(np.max(energy_gap(problem.p1, problem.inertia, a, probe - a, edges)))
    resolution = GAP_RESOLUTION * kinetic
    near, noise = False, 0.0
    for saddle in over:
        turn = a if saddle - a <= b - saddle else b  # from the nearer turning point
        gap = float(energy_gap(problem.p1, problem.inertia, turn, np.array([saddle - turn]), edges)[0])
        if gap <= SEPARATRIX_RESOLUTIONS * resolution:
            return _SaddlePassage(saddles=over, on_separatrix=True)
        if gap < NEAR_SEPARATRIX * kinetic:
            near = True
            noise = max(noise, resolution / gap)
    return _SaddlePassage(saddles=over, near=near, noise=noise)


def energy_gap(p1, inertia: float, t: float, delta, edges) -> np.ndarray:
    """``E - U(t + delta) = -(1/I) int_t^{t+delta} p1 ds`` (1/s^2) for an array
    ``delta`` (all of one sign), from the turning point ``t`` where ``U = E``.

    ``p1`` (Pa) takes arrays; ``inertia`` is ``rho_s H0^2`` (kg/m).  The
    integral is taken from the turning point, not as a difference of
    potentials, so ``E - U`` keeps its relative accuracy as it goes to zero;
    the path is cut at the ``edges`` it crosses
    (:func:`granosc.numeric.quadrature.integral_from`).

    Parameters
    ----------
    p1 : callable
        ``p1(nu)`` in Pa, on arrays.
    inertia : float
        ``rho_s H0^2``, kg/m.
    t : float
        A turning point (volume fraction).
    delta : ndarray
        Offsets from ``t``, all of one sign.
    edges : sequence of float
        Law edges (breaks of smoothness of ``p1``).

    Examples
    --------
    >>> import granosc, numpy as np
    >>> problem = OrbitProblem.of_model(granosc.scenario_model("fig6").model)
    >>> energy_gap(problem.p1, problem.inertia, 0.6007, np.array([1e-5, 2e-4]), problem.edges)  # 1/s^2
    array([1.41741374e-05, 3.22118658e-04])
    """
    return -integral_from(p1, t, delta, edges) / inertia


@dataclass(frozen=True)
class _TurningPoint:
    """A turning point as the double ``at`` the root finder gave and the
    ``offset`` (volume fraction, below an ulp or so) from it to where ``U = E``
    exactly.

    Where ``p1`` is large at the turning point (a stiff chain law past its
    edge: fig. 6's 236 Pa at 2e-6 past a Hertz ``nu*``), half an ulp of ``at``
    is ``p1 ulp / I`` of energy, 2e-11 of the kinetic energy near the edge:
    integrating ``E - U`` from ``at`` as if it were the turning point gave the
    other half of the orbit another energy and the period 5e-12 off.  With
    the offset the quadrature is about the true turning point.
    """

    at: float
    offset: float = 0.0

    @classmethod
    def of(cls, problem: OrbitProblem, nu: float, rate: float, at: float) -> _TurningPoint:
        """The turning point near ``at`` of the orbit through ``(nu, rate)``: ``E - U(at)`` (1/s^2)
        from the start (an integral of ``p1``, not a difference of potentials), then one Newton step."""
        if at == nu and rate == 0.0:
            return cls(at)  # a start at rest is its own turning point, exactly
        step = np.array([at - nu])
        gap = 0.5 * rate**2 + (
            float(energy_gap(problem.p1, problem.inertia, nu, step, problem.edges)[0]) if at != nu else 0.0
        )
        # E - U(at) is the sum of p1 over the whole way from the start: it is known to a few ulps of
        # int |p1| (by a saddle, where p1 is small at the turning point, that noise over p1 is more
        # than the root finder's own error: there the correction would make the turning point worse)
        p1 = problem.p1
        noise = (
            TURN_GAP_ULPS
            * np.finfo(float).eps
            * abs(float(energy_gap(lambda x: np.abs(p1(x)), problem.inertia, nu, step, problem.edges)[0]))
            if at != nu
            else 0.0
        )
        force = float(_scalar(p1)(at))
        if not (force != 0.0 and math.isfinite(gap) and abs(gap) > noise):
            return cls(at)
        offset = gap * problem.inertia / force
        # a correction of the root finder's last digits only (BRENT_XTOL): beyond, the linear step is not to be trusted
        if not abs(offset) <= TURN_OFFSET_LIMIT:
            return cls(at)
        return cls(at, offset)

    def gap_at(self, p1, inertia: float, distance: np.ndarray, side: float, edges) -> np.ndarray:
        """``E - U`` at ``distance`` (>= 0) from the true turning point, into the orbit
        (``side``: +1 from a lower turning point, -1 from an upper one), 1/s^2: the
        integral of ``p1`` from there, so it keeps its relative accuracy however close."""
        return (
            -integral_from(p1, self.at, side * np.asarray(distance, dtype=float), edges, offset=self.offset) / inertia
        )


#: ``E - U`` at a turning point from the start is trusted (and the turning
#: point corrected by it) beyond this many ulps of ``int |p1|`` from the start.
TURN_GAP_ULPS = 16
#: The largest correction of a turning point (volume fraction) :class:`_TurningPoint` makes:
#: a few times the root finder's tolerance (:data:`TURN_XTOL`).
TURN_OFFSET_LIMIT = 64 * TURN_XTOL


def _half_period(p1, inertia, turns: tuple[_TurningPoint, _TurningPoint], edges, peaks=()) -> tuple[float, float]:
    """``int_0^pi r sin(theta)/sqrt(2 (E - U)) d theta`` (s) and its error estimate,
    between the turning points ``turns`` (lower, upper).

    ``edges`` (kinks) and ``peaks`` (saddles the orbit passes over, where the
    integrand peaks) become break points."""
    lower, upper = turns
    r = 0.5 * ((upper.at - lower.at) + (upper.offset - lower.offset))

    def theta_of(x: float) -> float:
        # the theta of a volume fraction x from its distance to the nearer turning point, as gap_at
        # takes it (distance = 2 r sin^2(theta/2) from below): acos(1 - distance/r) loses the digits
        # of a distance small beside r, and a break off its place puts a kink inside a piece
        below, above = (x - lower.at) - lower.offset, (upper.at - x) + upper.offset
        if below <= above:
            return 2.0 * math.asin(math.sqrt(min(max(below / (2.0 * r), 0.0), 1.0)))
        return math.pi - 2.0 * math.asin(math.sqrt(min(max(above / (2.0 * r), 0.0), 1.0)))

    breaks = sorted({0.0, math.pi, 0.5 * math.pi} | {theta_of(e) for e in (*edges, *peaks)})

    def gap_at(theta):
        theta = np.atleast_1d(np.asarray(theta, dtype=float))
        gap = np.empty_like(theta)
        left = theta <= 0.5 * math.pi
        # distance from the nearer turning point, exactly
        if np.any(left):
            gap[left] = lower.gap_at(p1, inertia, 2.0 * r * np.sin(0.5 * theta[left]) ** 2, 1.0, edges)
        if np.any(~left):
            gap[~left] = upper.gap_at(p1, inertia, 2.0 * r * np.cos(0.5 * theta[~left]) ** 2, -1.0, edges)
        return gap

    def integrand(theta):
        return r * np.sin(theta) / np.sqrt(2.0 * np.maximum(gap_at(theta), 1e-300))

    peak_thetas = [theta_of(p) for p in peaks]

    def piece(lower, upper, n):
        for side, theta_p in ((1.0, lower), (-1.0, upper)):
            if any(abs(theta_p - t) < 1e-15 for t in peak_thetas):
                # the integrand peaks like 1/sqrt(eps + c (theta - theta_p)^2) at
                # a saddle passed over: theta = theta_p +- w sinh(z) makes it smooth
                width = _peak_width(gap_at, theta_p, side, upper - lower)
                if width is not None:
                    return peak_integral(integrand, theta_p, side, upper - lower, width, n)
        return smoothstep_integral(integrand, lower, upper, n)

    def gauss(n):
        return sum(piece(lower, upper, n) for lower, upper in itertools.pairwise(breaks))

    coarse = gauss(THETA_NODES // 2)
    for nodes in THETA_RULES:
        # more nodes while halving them changes the period by more than the 1e-12 an exact orbit
        # promises (FIXED_NODES_RTOL, the engine's threshold for handing a point over, is 1e-11)
        fine = gauss(nodes)
        if abs(fine - coarse) <= PERIOD_RTOL * fine:
            return fine, abs(fine - coarse)
        coarse = fine
    if abs(fine - coarse) <= FIXED_NODES_RTOL * fine:
        return fine, abs(fine - coarse)
    # a turning point near a saddle makes the integrand nearly singular there:
    # adaptive quadrature instead of fixed nodes
    from scipy import integrate  # on first use (as optimize)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", integrate.IntegrationWarning)  # its error estimate is reported
        value, err = integrate.quad(
            lambda th: float(integrand(np.array([th]))[0]),
            0.0,
            math.pi,
            points=breaks[1:-1],
            limit=500,
            epsabs=0.0,
            epsrel=ADAPTIVE_RTOL,
        )
    return value, err


def _peak_width(gap_at, theta: float, side: float, length: float) -> float | None:
    """Width (rad) of the period integrand's peak at ``theta`` (a saddle passed
    over), on ``side`` of it within ``length``.

    There ``E - U ~ eps + curv (theta' - theta)^2 / 2``, so ``1/sqrt(E - U)``
    peaks with width ``sqrt(2 eps / curv)``; ``curv`` is a one-sided finite
    difference.  ``None`` unless both are positive.
    """
    eps = float(gap_at(theta)[0])
    delta = CURVATURE_STEP * length
    curv = 2.0 * (float(gap_at(theta + side * delta)[0]) - eps) / delta**2
    if eps > 0 and curv > 0:
        return math.sqrt(2.0 * eps / curv)
    return None
