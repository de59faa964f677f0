"""Time integration of the homogeneous oscillator of any composed model.

    d nu1/dt = w,   dw/dt = -p1(nu0 + nu1) / (rho_s H0^2)

The state is integrated branch by branch: within a branch the right-hand
side is that branch's smooth expression, and when the state reaches a law's
domain edge the step is cut there (the crossing located on the step's dense
output) and the integration restarts on the next branch.  So no step
straddles a kink, which keeps high-order methods at their order.  A step in
which the motion turns is also checked for an excursion past an edge and
back.  Turning points (``w = 0``) are located the same way and give the
period and amplitude; the energy ``w^2/2 + U`` is recorded to measure drift.

The solver receives compiled callables only (:mod:`granosc.numeric`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy import optimize

from ..errors import AnalysisError, ParameterError, clip, expect_count, expect_real
from ..model.model import Model
from ..numeric.compile import compiled
from ..numeric.integrators import (
    ATOL_MAX,
    ATOL_MIN,
    IMPLICIT_METHODS,
    METHOD_ORDER,
    RTOL_MAX,
    RTOL_MIN,
    SOLVER_METHODS,
    check_tolerance,
    integrator,
)
from .orbits import Orbit, OrbitKind, orbit
from .trajectory import Trajectory

__all__ = ["solve", "Trajectory", "METHODS", "MAX_STEPS", "MAX_SAMPLES"]

#: The integrators ``method`` may name (:mod:`granosc.numeric.integrators`).
METHODS = SOLVER_METHODS


#: Bracketing tolerances for turning points and edge crossings on a step's
#: dense output: time to about one rounding of ``t`` (``rtol`` just above
#: brentq's floor of ``4 eps``), far below any step size the tolerances allow.
ROOT_XTOL = 1e-15
ROOT_RTOL = 8.9e-16
#: A turning point closer than this (relative to ``max(1 s, t)``) to the last
#: one recorded is the same one, found again in the first step after a restart.
SAME_TURN_RTOL = 1e-14
#: A restart on the next branch that moves time on by less than this (relative
#: to ``max(1 s, t)``) has not advanced; so many of them in a row is a state the
#: edge logic cannot resolve, reported instead of looping (a grazing orbit
#: crosses twice, each crossing a step later than its restart).
STALLED_RESTART_RTOL = 1e-14
MAX_STALLED_RESTARTS = 16
#: Floors of the orbit's scales for the default ``atol`` when the exact orbit
#: gives none (a start at rest on an equilibrium, an unbounded orbit):
#: amplitude (volume fraction) and angular frequency (1/s).
AMPLITUDE_FLOOR = 1e-6
ANGULAR_FREQUENCY_FLOOR = 1e-3
#: The default ``atol`` on ``nu1`` is at least this times its size (the
#: distance of the start from ``nu0`` plus the amplitude): a few roundings.
NU1_ROUNDING = 8 * np.finfo(float).eps

#: The most integration steps of one run by default (``max_steps``, ``[solve]
#: max_steps``): each step end is recorded (:data:`STEP_BYTES`), and a step
#: costs tens of microseconds, so a million is about 130 MB and a minute.
MAX_STEPS = 1_000_000
#: Bytes of record per step (time, nu, rate, branch in Python lists), for the estimate in messages.
STEP_BYTES = 130
#: The fewest steps a period can take (one per quarter: the turning points
#: and the crossings cut them), for the estimate of a run before it starts.
MIN_STEPS_PER_PERIOD = 4
#: The estimate of steps a period, ``rtol ** (-1/order)``, times this is
#: below what every method takes on fig. 6 at rtol 1e-6 and 1e-10 (DOP853
#: takes 1.8 times the bare estimate, RK23 2.2, BDF 2.9 ...).
STEP_ESTIMATE_FACTOR = 0.5
#: The most samples of the dense output by default (``max_samples``,
#: ``granosc solve --max-samples``): :data:`SAMPLE_BYTES` each.
MAX_SAMPLES = 1_000_000
#: Bytes per sample (t, nu1, w and the CSV row being written).
SAMPLE_BYTES = 32

#: Which way a step left its branch: to larger or to smaller ``nu``.
Direction = Literal["up", "down"]


def solve(
    model,
    *,
    nu: float | None = None,
    nu1: float | None = None,
    rate: float = 0.0,
    duration: float | None = None,
    periods: float | None = None,
    rtol: float = 1e-10,
    atol: float | tuple | None = None,
    method: str = "DOP853",
    max_step: float = math.inf,
    samples: int = 0,
    max_steps: int = MAX_STEPS,
    max_samples: int = MAX_SAMPLES,
) -> Trajectory:
    """Integrate ``model`` from ``nu`` (or ``nu0 + nu1``) with ``d nu/dt = rate`` (1/s).

    Parameters
    ----------
    model : granosc.Model
        A model with numbers for every quantity.
    nu, nu1 : float, optional
        The start: its volume fraction, or its perturbation ``nu - nu0``
        (give one).
    rate : float
        The start's ``d nu/dt``, 1/s.
    duration : float, optional
        Time to integrate, s.
    periods : float, optional
        Or a number of periods of the exact orbit (needs a bounded orbit).
    rtol, atol : float
        Tolerances; ``atol`` defaults to ``rtol`` times the orbit's scales
        (its amplitude for ``nu1``, amplitude times angular frequency for ``w``);
        one number is the tolerance on ``nu1``, scaled by the angular frequency
        for ``w`` (1/s); a pair gives both.
    method : str
        One of :data:`METHODS`; ``Radau``, ``BDF`` and ``LSODA`` get the exact Jacobian.
    max_step : float
        Largest step, s.
    samples : int
        Number of evenly spaced samples to take from the dense output (for plots).
    max_steps : int
        At most this many integration steps (:data:`MAX_STEPS`): a run whose
        estimate (``duration / max_step``, :data:`MIN_STEPS_PER_PERIOD` a
        period) is larger is refused before it starts, and one that takes
        more is stopped.
    max_samples : int
        At most this many ``samples`` (:data:`MAX_SAMPLES`).

    Raises
    ------
    ParameterError
        For a bad start (one at rest on an equilibrium, where nothing
        oscillates, included), duration, tolerance or method, and for a run
        beyond ``max_steps`` or ``max_samples``, naming the limit.
    AnalysisError
        When the state leaves the physical range or turns non-finite, or the
        integrator fails.

    Examples
    --------
    >>> import granosc
    >>> run = granosc.solve(granosc.scenario_model("fig6").model, nu=0.6007, duration=0.1)
    >>> run.method, round(float(run.frequency_hz), 4), round(run.exact.frequency_hz, 4)  # Hz
    ('DOP853', 26.0802, 26.0802)
    """
    nu, nu1, duration, periods = (
        None if v is None else expect_real(k, v)
        for k, v in (("nu", nu), ("nu1", nu1), ("duration", duration), ("periods", periods))
    )
    rate, rtol, max_step = expect_real("rate", rate), expect_real("rtol", rtol), expect_real("max_step", max_step)
    samples = expect_count("samples", samples)
    max_steps, max_samples = expect_count("max_steps", max_steps, 1), expect_count("max_samples", max_samples)
    if samples > max_samples:
        raise ParameterError(
            f"samples = {samples}: more than max_samples = {max_samples} ({SAMPLE_BYTES} bytes "
            f"each, {_size(samples * SAMPLE_BYTES)} for these); raise the limit with "
            f"--max-samples N (granosc solve) or solve(max_samples=N)"
        )
    if not isinstance(method, str):
        raise ParameterError(f"method = {clip(repr(method))}: expected an integrator name, one of {', '.join(METHODS)}")
    if not isinstance(model, Model):
        raise ParameterError(f"solve: model = {clip(repr(model))}: expected a Model, got {type(model).__name__}")
    solver_cls = integrator(method)
    cm = compiled(model)
    start = _check_inputs(model, cm, nu, nu1, rtol, max_step)
    exact = orbit(model, start, rate)
    if exact.kind == OrbitKind.EQUILIBRIUM:
        # nothing to integrate: the state stays put, and a run would only integrate the
        # rounding of p1 there (a "period" of noise)
        raise ParameterError(
            f"the start nu = {start!r} with rate = {float(rate)!r} 1/s is an equilibrium of the "
            f"model (to within rounding): nothing oscillates; start off it or give a rate"
        )
    duration = _duration(exact, duration, periods)
    per_period = max(MIN_STEPS_PER_PERIOD, STEP_ESTIMATE_FACTOR * rtol ** (-1 / METHOD_ORDER[method]))
    _check_work(exact, duration, max_step, max_steps, per_period)
    atol_arr = _tolerances(exact, cm, start, rate, rtol, atol)
    labels = _edge_labels(model)
    run = _Recorder.begin(cm, start, rate, duration, samples, labels)
    run.max_steps = max_steps

    # overflow and NaN inside a step are caught as a state turned non-finite (an AnalysisError),
    # not printed as numpy's RuntimeWarnings
    with np.errstate(all="ignore"):
        t, y, i = 0.0, np.array([start - cm.nu0, float(rate)]), _start_branch(cm, start, rate)
        first_step, stalled = None, 0
        while t < duration:
            solver = _branch_solver(
                cm,
                i,
                solver_cls,
                method,
                t,
                y,
                duration,
                rtol=rtol,
                atol=atol_arr,
                max_step=max_step,
                first_step=first_step,
            )
            span = _Span.of(cm, i, model.physical_range)
            crossing = _integrate_branch(solver, span, y, run, method)
            if crossing is None:
                run.rhs_evaluations += solver.nfev
                break
            _cross_edge(crossing, span, cm, model.physical_range, run, labels)
            stalled = stalled + 1 if crossing.t - t <= STALLED_RESTART_RTOL * max(1.0, abs(t)) else 0
            if stalled >= MAX_STALLED_RESTARTS:
                raise AnalysisError(
                    f"the integration ({method}) stalled at t = {crossing.t:.17g} s, "
                    f"nu = {cm.nu0 + crossing.y[0]:.17g}: "
                    f"{stalled} restarts across the edge without time advancing; try a smaller rtol or another method"
                )
            i += 1 if crossing.direction == "up" else -1
            t, y = crossing.t, crossing.y
            first_step = min(solver.step_size, duration - t) if solver.step_size else None
            run.rhs_evaluations += solver.nfev
    return _summarise(model, cm, run, exact, method=method, rtol=rtol, atol=atol_arr, duration=duration)


def _check_inputs(model, cm, nu, nu1, rtol, max_step) -> float:
    """The start ``nu`` (from ``nu`` or ``nu0 + nu1``) after checking it and the step controls."""
    if (nu is None) == (nu1 is None):
        raise ParameterError("give the start as nu or as nu1 (not both)")
    start = float(nu) if nu is not None else cm.nu0 + float(nu1)
    lo, hi = model.physical_range.lower, model.physical_range.upper
    if not lo < start < hi:
        raise ParameterError(f"start nu = {start:.6g} is outside the physical range {lo:g} < nu < {hi:g}")
    check_tolerance("rtol", rtol, RTOL_MIN, RTOL_MAX)
    if not max_step > 0:
        raise ParameterError(f"max_step = {max_step!r}: expected max_step > 0 s")
    return start


def _duration(exact: Orbit, duration, periods) -> float:
    """The time to integrate, s: ``duration``, or ``periods`` periods of the exact orbit."""
    if (duration is None) == (periods is None):
        raise ParameterError("give duration (s) or periods, not both or neither")
    if periods is not None:
        if not periods > 0:
            raise ParameterError(f"periods = {periods!r}: expected periods > 0")
        if exact.kind != OrbitKind.PERIODIC:
            raise ParameterError(f"periods needs a bounded periodic orbit, but this one is {exact.kind}; give duration")
        duration = periods * exact.period
    if not (duration > 0 and math.isfinite(duration)):
        raise ParameterError(f"duration = {duration!r}: expected a finite duration > 0 s")
    return duration


def _size(n_bytes: float) -> str:
    """``n_bytes`` as ``"3.2 GB"``."""
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n_bytes >= size:
            return f"{n_bytes / size:.3g} {unit}"
    return f"{n_bytes:.0f} bytes"


def _check_work(exact: Orbit, duration: float, max_step: float, max_steps: int, per_period: float) -> None:
    """Refuse a run that needs more than ``max_steps`` steps, before any step:
    at least ``duration / max_step`` of them, and ``per_period`` a period of
    a periodic orbit (:data:`STEP_ESTIMATE_FACTOR` ``rtol ** (-1/order)`` of
    the method, at least :data:`MIN_STEPS_PER_PERIOD`).  A lower bound, so
    that a run refused would not have fitted: fig. 6 at rtol 1e-10 takes 16
    steps a period with DOP853 (estimate 9), 110 with RK45 (50), 2400 with
    RK23 (1077), 242 with BDF (50)."""
    estimate = duration / max_step if math.isfinite(max_step) else 0.0
    if exact.kind == OrbitKind.PERIODIC and math.isfinite(exact.period) and exact.period > 0:
        estimate = max(estimate, per_period * duration / exact.period)
    if estimate > max_steps:
        why = (
            f"{duration / exact.period:.3g} periods of {exact.period:.4g} s"
            if exact.kind == OrbitKind.PERIODIC and math.isfinite(exact.period)
            else f"{duration:.6g} s"
        )
        raise ParameterError(
            f"integrating {why} needs at least about {estimate:.3g} steps ({_size(estimate * STEP_BYTES)} of record), "
            f"more than max_steps = {max_steps}; raise the limit with max_steps = N in [solve] "
            f"(or solve(max_steps=N)), or integrate for less time"
        )


def _tolerances(exact: Orbit, cm, start: float, rate: float, rtol: float, atol) -> np.ndarray:
    """``atol`` for ``(nu1, w)`` (1, 1/s), scaled by the exact orbit.

    The scales are the orbit's amplitude and angular frequency; without a
    periodic orbit, the linear frequency at the start or the rate over the
    amplitude, whichever is larger (both floored).
    """
    amp = exact.amplitude if exact.amplitude else max(abs(start - cm.nu0), AMPLITUDE_FLOOR)
    omega = (
        2 * math.pi / exact.period
        if exact.kind == OrbitKind.PERIODIC and math.isfinite(exact.period)
        else max(math.sqrt(abs(cm.dp1(start)) / cm.inertia), abs(rate) / amp, ANGULAR_FREQUENCY_FLOOR)
    )
    if atol is None:
        # never below the rounding of nu1 itself: an orbit of 1e-12 about a centre away from
        # nu0 would otherwise be integrated in its rounding noise, in 1e5 steps a period
        atol_nu1 = max(rtol * amp, NU1_ROUNDING * (abs(start - cm.nu0) + amp))
        atol = (atol_nu1, atol_nu1 * omega)
    elif np.ndim(atol) == 0:
        # one number is the tolerance on nu1; the rate's is that times the frequency
        atol = (check_tolerance("atol", expect_real("atol", atol), ATOL_MIN, ATOL_MAX), float(atol) * omega)
    else:
        pair = [expect_real("atol", a) for a in np.asarray(atol, dtype=object).reshape(-1)]
        if len(pair) != 2:
            raise ParameterError(f"atol = {clip(repr(atol))}: expected one number or a pair (nu1, w)")
        atol = tuple(
            check_tolerance("atol", a, ATOL_MIN, ATOL_MAX * max(1.0, omega) if k else ATOL_MAX)
            for k, a in enumerate(pair)
        )
    return np.broadcast_to(np.asarray(atol, dtype=float), (2,)).copy()


def _edge_labels(model) -> dict[float, list[str]]:
    """``"<law> <side> edge"`` names of the law edges at each edge's ``nu``."""
    labels: dict[float, list[str]] = {}
    for edge in model.edges:
        labels.setdefault(edge.nu, []).append(f"{edge.law} {edge.side} edge")
    return labels


def _start_branch(cm, start: float, rate: float) -> int:
    """Index of the branch to start on; at an edge, the side the motion goes to
    (the rate's sign, or the force's when at rest)."""
    i = cm.branch_index(start)
    if i > 0 and start == cm.branches[i].lower:
        going = rate if rate != 0 else -cm.p1(start)
        if going < 0:
            i -= 1
    return i


def _branch_functions(cm, i):
    """Right-hand side and Jacobian of the oscillator on branch ``i`` (its smooth expression
    continued past the branch's edges, so a step may overshoot them)."""
    b = cm.branches[i]
    p1, dp1, nu0, inv = b.p1, b.dp1, cm.nu0, 1.0 / cm.inertia

    def rhs(t, y):
        return np.array([y[1], -p1(nu0 + y[0]) * inv])

    def jac(t, y):
        return np.array([[0.0, 1.0], [-dp1(nu0 + y[0]) * inv, 0.0]])

    return rhs, jac


def _branch_solver(cm, i, solver_cls, method, t, y, duration, **controls):
    """A fresh scipy ``OdeSolver`` on branch ``i`` from ``(t, y)`` to ``duration`` (s);
    ``controls`` are its tolerances and step sizes; the implicit methods get the Jacobian."""
    rhs, jac = _branch_functions(cm, i)
    if method in IMPLICIT_METHODS:
        controls["jac"] = jac
    return solver_cls(rhs, t, y, duration, **controls)


@dataclass(frozen=True)
class _Span:
    """Where branch ``index`` holds, in ``nu1``: between its law edges, or up
    to the physical range at the two ends; ``lower_edge``/``upper_edge`` are
    the branch's own bounds in ``nu`` (the keys of the edge labels)."""

    index: int
    lower: float
    upper: float
    lower_edge: float
    upper_edge: float
    last: bool

    @classmethod
    def of(cls, cm, i: int, physical_range) -> _Span:
        b, nu0 = cm.branches[i], cm.nu0
        last = i == len(cm.branches) - 1
        lower = b.lower - nu0 if i > 0 else physical_range.lower - nu0
        upper = b.upper - nu0 if not last else physical_range.upper - nu0
        return cls(index=i, lower=lower, upper=upper, lower_edge=b.lower, upper_edge=b.upper, last=last)

    def left(self, x_end: float, x_far: float) -> Direction | None:
        """Whether a step ending at ``x_end`` that reached ``x_far`` (its turning
        point, else its end) left the span, and which way."""
        if x_end >= self.upper or x_far >= self.upper:
            return "up"
        if x_end < self.lower or x_far < self.lower:
            return "down"
        return None


@dataclass(frozen=True)
class _Crossing:
    """A step left its branch at time ``t`` (s) in state ``y = (nu1, w)``, with ``nu1`` on the edge."""

    t: float
    y: np.ndarray
    direction: Direction


@dataclass
class _Recorder:
    """What the run has produced so far, in time order.

    Mutable on purpose: the one object the stepping loop writes into;
    :func:`_summarise` turns it into the frozen :class:`Trajectory`.
    """

    nu0: float
    t: list[float]
    nu: list[float]
    rate: list[float]
    branch: list[int]
    sample_t: np.ndarray
    sample_y: np.ndarray
    crossings: dict[str, int]
    turning_t: list[float] = field(default_factory=list)
    turning_nu: list[float] = field(default_factory=list)
    turning_kind: list[int] = field(default_factory=list)
    next_sample: int = 0
    steps: int = 0
    max_steps: int = 0
    rhs_evaluations: int = 0

    @classmethod
    def begin(
        cls, cm, start: float, rate: float, duration: float, samples: int, labels: dict[float, list[str]]
    ) -> _Recorder:
        """The record of a run from ``nu = start`` with ``d nu/dt = rate`` (1/s):
        the start itself, and a turning point there if it starts at rest."""
        sample_t = np.linspace(0.0, duration, samples) if samples else np.empty(0)
        run = cls(
            nu0=cm.nu0,
            t=[0.0],
            nu=[start],
            rate=[float(rate)],
            branch=[-1],
            sample_t=sample_t,
            sample_y=np.full((2, len(sample_t)), np.nan),
            crossings={name: 0 for names in labels.values() for name in names},
        )
        if rate == 0.0:
            accel = -cm.p1(start) / cm.inertia
            if accel != 0:
                run.turning_t.append(0.0)
                run.turning_nu.append(start)
                run.turning_kind.append(-1 if accel > 0 else +1)
        return run

    def point(self, t: float, nu: float, rate: float, branch: int) -> None:
        """A step end or edge crossing at ``t`` (s)."""
        self.t.append(t)
        self.nu.append(nu)
        self.rate.append(rate)
        self.branch.append(branch)

    def turn(self, t: float, nu: float, w_before: float) -> None:
        """A turning point at ``t`` (s), a maximum of ``nu`` if ``w`` was positive before it."""
        if self.turning_t and abs(t - self.turning_t[-1]) < SAME_TURN_RTOL * max(1.0, abs(t)):
            return
        self.turning_t.append(t)
        self.turning_nu.append(nu)
        self.turning_kind.append(+1 if w_before > 0 else -1)

    def fill_samples(self, dense, t_end: float) -> None:
        """The samples up to ``t_end`` (s) from a step's dense output."""
        times, out, k = self.sample_t, self.sample_y, self.next_sample
        while k < len(times) and times[k] <= t_end:
            out[:, k] = dense(times[k])
            k += 1
        self.next_sample = k


def _integrate_branch(solver, span: _Span, y: np.ndarray, run: _Recorder, method: str) -> _Crossing | None:
    """Step ``solver`` (started in state ``y``) until it finishes, or a step leaves
    ``span``: that step is cut at the edge, and the crossing returned.

    Every step end, turning point, crossing and sample goes into ``run``.
    """
    nu0, t_start = run.nu0, solver.t
    while solver.status == "running":
        message = solver.step()
        if solver.status == "failed":
            raise AnalysisError(f"the integrator ({method}) failed at t = {solver.t:.6g} s: {message}")
        run.steps += 1
        if run.steps > run.max_steps:  # the estimate was low (steps shrank at an edge, a stiff stretch)
            raise ParameterError(
                f"the integration took more than max_steps = {run.max_steps} steps by t = "
                f"{solver.t:.6g} s; raise the limit with max_steps = N in [solve] (or "
                f"solve(max_steps=N)), or integrate for less time"
            )
        t_old, t_new, y_new = solver.t_old, solver.t, solver.y
        if not np.all(np.isfinite(y_new)):
            raise AnalysisError(f"the state turned non-finite at t = {t_new:.6g} s (nu near {run.nu[-1]:.6g})")
        w_old = y[1]
        t_turn, dense = _locate_turn(solver, w_old, y_new[1])
        y_turn = dense(t_turn) if t_turn is not None else None
        # the edge crossed, at the step's end or out and back within it
        x_far = y_new[0] if y_turn is None else y_turn[0]
        direction = span.left(y_new[0], x_far)
        if direction is not None:
            dense = dense or solver.dense_output()
            t_c, y_c = _locate_crossing(dense, t_start, t_old, t_new, t_turn, x_far, direction, span)
            if t_turn is not None and y_turn is not None and (t_turn < t_c or t_turn == t_c > t_old):
                run.turn(t_turn, nu0 + y_turn[0], w_old)
            run.fill_samples(dense, t_c)
            run.point(t_c, nu0 + y_c[0], y_c[1], span.index)
            return _Crossing(t=t_c, y=y_c, direction=direction)
        if t_turn is not None and y_turn is not None:
            run.turn(t_turn, nu0 + y_turn[0], w_old)
        if len(run.sample_t):
            dense = dense or solver.dense_output()
            run.fill_samples(dense, t_new)
        run.point(t_new, nu0 + y_new[0], y_new[1], span.index)
        y = np.array(y_new)
    return None


def _locate_turn(solver, w_old: float, w_new: float):
    """``(t, dense)``: the turning point (``w = 0``, s) inside the last step, located
    on its dense output, and that output; ``(None, None)`` if ``w`` keeps its sign.

    An interpolant need not reproduce a step's ends exactly (LSODA's does not):
    when it shows no sign change between them, the turn is at the end where it
    disagrees with the step.
    """
    if w_old * w_new < 0:
        dense = solver.dense_output()
        t_old, t_new = solver.t_old, solver.t

        def rate(s):
            return dense(s)[1]

        t_turn = _bracketed_root(rate, t_old, t_new, "a turning point")
        if t_turn is None:
            t_turn = t_old if (rate(t_old) > 0) == (w_new > 0) else t_new
        return t_turn, dense
    return None, None


def _bracketed_root(f, a: float, b: float, what: str) -> float | None:
    """The root of ``f`` on ``[a, b]`` (s), or ``None`` if ``f`` has one sign at both ends
    (brentq's first two evaluations, so nothing is spent on checking them first);
    any other failure is an :class:`AnalysisError` naming ``what`` was sought."""
    try:
        return optimize.brentq(f, a, b, xtol=ROOT_XTOL, rtol=ROOT_RTOL)
    except ValueError:
        if f(a) * f(b) > 0:
            return None
        raise AnalysisError(
            f"could not locate {what} between t = {a:.17g} s and t = {b:.17g} s on the step's dense output"
        ) from None
    except RuntimeError as exc:
        raise AnalysisError(
            f"could not locate {what} between t = {a:.17g} s and t = {b:.17g} s on the step's dense output: {exc}"
        ) from exc


def _locate_crossing(
    dense,
    t_start: float,
    t_old: float,
    t_new: float,
    t_turn: float | None,
    x_far: float,
    direction: Direction,
    span: _Span,
) -> tuple[float, np.ndarray]:
    """``(t, y)`` where the step first crossed the edge ``direction`` of ``span``
    (s; ``nu1`` set exactly on the edge), strictly after ``t_start``, the time
    the integration (re)started on this branch.

    An excursion that went out past the edge and came back within the step
    (its turning point beyond the edge) is bracketed before the turn.  A step
    that starts on the edge (a restart) and moving into the branch, and dips
    in and out again within the step (a grazing orbit), is bracketed after its
    turn: the crossing at its own start is the one that brought it here.  The
    bracket's ends are checked on the dense output itself: where it does not
    bracket the edge, the crossing is taken at the end where it is known to be
    past it (the step's start if the dense output is past it there, else the
    step's end or its turn beyond the edge).
    """
    level = span.upper if direction == "up" else span.lower
    beyond = (x_far >= span.upper) if direction == "up" else (x_far < span.lower)
    t_hi = t_turn if t_turn is not None and beyond else t_new

    def offset(s):
        return dense(s)[0] - level

    t_lo: float | None = t_old
    if t_old == t_start and offset(t_old) * (1.0 if direction == "up" else -1.0) >= 0:
        # on the edge at the restart: the crossing out lies after the dip's turn, or, when the
        # dense output does not resolve the dip, at the far end of the step
        inside = t_turn is not None and t_turn < t_hi and (offset(t_turn) < 0) == (direction == "up")
        t_lo = t_turn if inside else None
    if t_lo is None:
        t_c = t_hi
    else:
        root = _bracketed_root(offset, t_lo, t_hi, "the edge crossing")
        if root is not None:
            t_c = root
        elif (offset(t_lo) > 0) == (direction == "up") and t_lo > t_start:
            t_c = t_lo  # past the edge already where the step began
        else:
            t_c = t_hi  # the dense output never reaches the edge: the step end that does
        if t_c <= t_start:  # a restart of zero length would find this crossing again: refused
            t_c = t_hi
    y_c = np.array(dense(t_c))
    y_c[0] = level
    return t_c, y_c


def _cross_edge(
    crossing: _Crossing, span: _Span, cm, physical_range, run: _Recorder, labels: dict[float, list[str]]
) -> None:
    """Count ``crossing`` on its edge's labels; an error if it leaves the physical range."""
    up = crossing.direction == "up"
    if (up and span.last) or (not up and span.index == 0):
        lo, hi = physical_range.lower, physical_range.upper
        raise AnalysisError(
            f"the state left the physical range {lo:g} < nu < {hi:g} at t = {crossing.t:.6g} s "
            f"(moving {crossing.direction} through nu = {cm.nu0 + crossing.y[0]:.6g})"
        )
    for name in labels.get(span.upper_edge if up else span.lower_edge, []):
        run.crossings[name] += 1


def _summarise(
    model, cm, run: _Recorder, exact: Orbit, *, method: str, rtol: float, atol: np.ndarray, duration: float
) -> Trajectory:
    """The :class:`Trajectory` of a finished run: its arrays, and period, amplitude
    and energy drift from them."""
    t_arr, nu_arr, rate_arr = np.array(run.t), np.array(run.nu), np.array(run.rate)
    tt, tn, tk = np.array(run.turning_t), np.array(run.turning_nu), np.array(run.turning_kind, dtype=int)
    period = _period(tt, tk)
    d, g = model.number("d"), model.number("g")
    freq = 1.0 / period if math.isfinite(period) else math.nan
    return Trajectory(
        t=t_arr,
        nu=nu_arr,
        rate=rate_arr,
        branch=np.array(run.branch),
        turning_t=tt,
        turning_nu=tn,
        turning_kind=tk,
        period=period,
        frequency_hz=freq,
        frequency_reduced=freq * math.sqrt(d / g) if d and g else None,
        amplitude=float(_amplitude(tn, tk)),
        nu_min=float(min(nu_arr.min(), tn.min(initial=np.inf))),
        nu_max=float(max(nu_arr.max(), tn.max(initial=-np.inf))),
        crossings=run.crossings,
        energy_drift=_energy_drift(cm, nu_arr, rate_arr),
        method=method,
        rtol=rtol,
        atol=tuple(atol),
        steps=run.steps,
        rhs_evaluations=run.rhs_evaluations,
        duration=duration,
        exact=exact,
        nu0=run.nu0,
        sample_t=run.sample_t,
        sample_nu=run.nu0 + run.sample_y[0],
        sample_rate=run.sample_y[1],
    )


def _energy_drift(cm, nu: np.ndarray, rate: np.ndarray) -> float:
    """``max |E - E0|`` over the recorded states over the largest ``w^2/2`` (dimensionless)."""
    energy = 0.5 * rate**2 + np.asarray(cm.potential(nu), dtype=float) * np.ones_like(nu)
    kinetic = float(np.max(0.5 * rate**2))
    return float(np.max(np.abs(energy - energy[0]))) / kinetic if kinetic > 0 else 0.0


def _period(turning_t: np.ndarray, turning_kind: np.ndarray) -> float:
    """Mean time between turning points of a kind (maxima and minima pooled,
    weighted by their number of periods), s; ``nan`` if neither kind recurs."""
    estimates = []
    for kind in (+1, -1):
        times = turning_t[turning_kind == kind]
        if len(times) >= 2:
            estimates.append(((times[-1] - times[0]) / (len(times) - 1), len(times) - 1))
    return sum(p * n for p, n in estimates) / sum(n for _, n in estimates) if estimates else math.nan


def _amplitude(turning_nu: np.ndarray, turning_kind: np.ndarray) -> float:
    """Half the mean maximum of ``nu`` minus the mean minimum; ``nan`` without both."""
    maxima, minima = turning_nu[turning_kind == +1], turning_nu[turning_kind == -1]
    return 0.5 * (maxima.mean() - minima.mean()) if len(maxima) and len(minima) else math.nan
