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

import csv
from pathlib import Path
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from ..errors import AnalysisError, ParameterError
from ..numeric.compile import compiled
from ..numeric.integrators import IMPLICIT_METHODS, SOLVER_METHODS, integrator
from .orbits import Orbit, orbit
from .results import jsonable

__all__ = ["solve", "Trajectory", "METHODS"]

#: The integrators ``method`` may name (:mod:`granosc.numeric.integrators`).
METHODS = SOLVER_METHODS


@dataclass(frozen=True)
class Trajectory:
    """An integrated orbit.

    Attributes
    ----------
    t, nu, rate : ndarray
        Time (s), volume fraction and ``d nu/dt`` (1/s) at every accepted
        step end, edge crossing and turning point, in time order.
    branch : ndarray of int
        Index of the branch each step was integrated on (``-1`` for the start).
    sample_t, sample_nu, sample_rate : ndarray
        Evenly spaced samples from the steps' dense output (empty unless
        asked for with ``samples``).
    turning_t, turning_nu : ndarray
        Located turning points; ``turning_kind`` is ``+1`` at maxima of ``nu``,
        ``-1`` at minima.
    period, frequency_hz, frequency_reduced, amplitude : float
        From the turning points (``nan`` if fewer than two of a kind).
    nu_min, nu_max : float
        Range of ``nu`` over the run.
    crossings : dict
        ``"<law> lower edge"`` -> number of crossings.
    energy_drift : float
        ``max |E - E0|`` over the run divided by the largest kinetic energy
        ``w^2/2`` reached (dimensionless).
    exact : Orbit
        The same orbit by quadrature.
    nu0 : float
        The model's steady state (``nu1 = nu - nu0``).
    """

    t: np.ndarray
    nu: np.ndarray
    rate: np.ndarray
    branch: np.ndarray
    turning_t: np.ndarray
    turning_nu: np.ndarray
    turning_kind: np.ndarray
    period: float
    frequency_hz: float
    frequency_reduced: float | None
    amplitude: float
    nu_min: float
    nu_max: float
    crossings: dict
    energy_drift: float
    method: str
    rtol: float
    atol: tuple
    steps: int
    rhs_evaluations: int
    duration: float
    exact: Orbit | None = None
    nu0: float = 0.0
    sample_t: np.ndarray = field(default_factory=lambda: np.empty(0))
    sample_nu: np.ndarray = field(default_factory=lambda: np.empty(0))
    sample_rate: np.ndarray = field(default_factory=lambda: np.empty(0))

    @property
    def period_relative_difference(self) -> float:
        """``(T_integrated - T_exact)/T_exact``."""
        if self.exact is None or not math.isfinite(self.exact.period) or not math.isfinite(self.period):
            return math.nan
        return (self.period - self.exact.period) / self.exact.period

    def to_dict(self, arrays: bool = False) -> dict:
        """JSON-ready summary (with the arrays if ``arrays``)."""
        out = {
            "period": self.period, "frequency_hz": self.frequency_hz, "frequency_reduced": self.frequency_reduced,
            "amplitude": self.amplitude, "nu_min": self.nu_min, "nu_max": self.nu_max,
            "crossings": self.crossings, "energy_drift": self.energy_drift, "method": self.method,
            "rtol": self.rtol, "atol": list(self.atol), "steps": self.steps,
            "rhs_evaluations": self.rhs_evaluations, "duration": self.duration,
            "turning_points": len(self.turning_t),
            "exact": self.exact.to_dict() if self.exact is not None else None,
            "period_relative_difference": self.period_relative_difference,
        }
        if arrays:
            out.update(t=self.t.tolist(), nu=self.nu.tolist(), rate=self.rate.tolist())
        return jsonable(out)

    def write_csv(self, path) -> None:
        """Write ``t, nu, nu1, rate`` rows (the samples if any, else the steps)."""
        if len(self.sample_t):
            t, nu, rate = self.sample_t, self.sample_nu, self.sample_rate
        else:
            t, nu, rate = self.t, self.nu, self.rate
        nu0 = self.nu0
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(["t_s", "nu", "nu1", "rate_per_s"])
            for row in zip(t, nu, nu - nu0, rate):
                w.writerow([f"{x:.17g}" for x in row])


def _branch_functions(cm, i):
    b = cm.branches[i]
    p1, dp1, nu0, inv = b.p1, b.dp1, cm.nu0, 1.0 / cm.inertia

    def rhs(t, y):
        return np.array([y[1], -p1(nu0 + y[0]) * inv])

    def jac(t, y):
        return np.array([[0.0, 1.0], [-dp1(nu0 + y[0]) * inv, 0.0]])

    return rhs, jac


def solve(model, *, nu: float | None = None, nu1: float | None = None, rate: float = 0.0,
          duration: float | None = None, periods: float | None = None, rtol: float = 1e-10,
          atol: float | tuple | None = None, method: str = "DOP853", max_step: float = math.inf,
          samples: int = 0) -> Trajectory:
    """Integrate ``model`` from ``nu`` (or ``nu0 + nu1``) with ``d nu/dt = rate`` (1/s).

    Parameters
    ----------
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

    Raises
    ------
    ParameterError
        For a bad start, duration, tolerance or method.
    AnalysisError
        When the state leaves the physical range or turns non-finite, or the
        integrator fails.
    """
    solver_cls = integrator(method)
    cm = compiled(model)
    nu0 = cm.nu0
    if (nu is None) == (nu1 is None):
        raise ParameterError("give the start as nu or as nu1 (not both)")
    start = float(nu) if nu is not None else nu0 + float(nu1)
    lo, hi = model.physical_range.lower, model.physical_range.upper
    if not lo < start < hi:
        raise ParameterError(f"start nu = {start:.6g} is outside the physical range {lo:g} < nu < {hi:g}")
    if not (0 < rtol < 1):
        raise ParameterError(f"rtol = {rtol!r}: expected 0 < rtol < 1")
    if not max_step > 0:
        raise ParameterError(f"max_step = {max_step!r}: expected max_step > 0 s")
    exact = orbit(model, start, rate)
    if (duration is None) == (periods is None):
        raise ParameterError("give duration (s) or periods, not both or neither")
    if periods is not None:
        if not periods > 0:
            raise ParameterError(f"periods = {periods!r}: expected periods > 0")
        if exact.kind != "periodic":
            raise ParameterError(f"periods needs a bounded periodic orbit, but this one is {exact.kind}; give duration")
        duration = periods * exact.period
    if not (duration > 0 and math.isfinite(duration)):
        raise ParameterError(f"duration = {duration!r}: expected a finite duration > 0 s")

    amp = exact.amplitude if exact.amplitude else max(abs(start - nu0), 1e-6)
    omega = 2 * math.pi / exact.period if exact.kind == "periodic" and math.isfinite(exact.period) else max(
        math.sqrt(abs(cm.dp1(start)) / cm.inertia), abs(rate) / amp, 1e-3)
    if atol is None:
        atol = (rtol * amp, rtol * amp * omega)
    elif np.ndim(atol) == 0:
        # one number is the tolerance on nu1; the rate's is that times the frequency
        atol = (float(atol), float(atol) * omega)
    atol_arr = np.broadcast_to(np.asarray(atol, dtype=float), (2,)).copy()

    labels = {}
    for edge in model.edges:
        labels.setdefault(edge.nu, []).append(f"{edge.law} {edge.side} edge")
    crossings = {name: 0 for names in labels.values() for name in names}

    # the starting branch; at an edge, the side the motion goes to
    i = cm.branch_index(start)
    if i > 0 and start == cm.branches[i].lower:
        going = rate if rate != 0 else -cm.p1(start)
        if going < 0:
            i -= 1

    ts, nus, rates, brs = [0.0], [start], [float(rate)], [-1]
    turn_t, turn_nu, turn_kind = [], [], []
    if rate == 0.0:
        accel = -cm.p1(start) / cm.inertia
        if accel != 0:
            turn_t.append(0.0)
            turn_nu.append(start)
            turn_kind.append(-1 if accel > 0 else +1)
    sample_times = np.linspace(0.0, duration, samples) if samples else np.empty(0)
    sample_y = np.full((2, len(sample_times)), np.nan)
    next_sample = 0

    t, y = 0.0, np.array([start - nu0, float(rate)])
    steps = nfev = 0
    first_step = None
    while t < duration:
        rhs, jac = _branch_functions(cm, i)
        kwargs = dict(rtol=rtol, atol=atol_arr, max_step=max_step, first_step=first_step)
        if method in IMPLICIT_METHODS:
            kwargs["jac"] = jac
        solver = solver_cls(rhs, t, y, duration, **kwargs)
        b = cm.branches[i]
        lower = b.lower - nu0 if i > 0 else lo - nu0
        upper = b.upper - nu0 if i < len(cm.branches) - 1 else hi - nu0
        restart = False
        while solver.status == "running":
            message = solver.step()
            if solver.status == "failed":
                raise AnalysisError(f"the integrator ({method}) failed at t = {solver.t:.6g} s: {message}")
            steps += 1
            t_old, t_new, y_new = solver.t_old, solver.t, solver.y
            if not np.all(np.isfinite(y_new)):
                raise AnalysisError(f"the state turned non-finite at t = {t_new:.6g} s (nu near {nus[-1]:.6g})")
            dense = None
            w_old, w_new = y[1], y_new[1]
            # a turning point in this step?
            t_turn = None
            if w_old * w_new < 0:
                dense = solver.dense_output()
                t_turn = optimize.brentq(lambda s_: dense(s_)[1], t_old, t_new, xtol=1e-15, rtol=8.9e-16)
            # the edge crossed, at the step's end or out and back within it
            x_far = y_new[0] if t_turn is None else dense(t_turn)[0]
            crossed = None
            if y_new[0] >= upper or x_far >= upper:
                crossed = "up"
            elif y_new[0] < lower or x_far < lower:
                crossed = "down"
            if crossed is not None:
                dense = dense or solver.dense_output()
                level = upper if crossed == "up" else lower
                # the first crossing: before the turn if the excursion went out and back
                beyond = (x_far >= upper) if crossed == "up" else (x_far < lower)
                t_hi = t_turn if t_turn is not None and beyond else t_new
                t_c = optimize.brentq(lambda s_: dense(s_)[0] - level, t_old, t_hi, xtol=1e-15, rtol=8.9e-16)
                y_c = np.array(dense(t_c))
                y_c[0] = level
                if t_turn is not None and t_turn < t_c:
                    _record_turn(turn_t, turn_nu, turn_kind, t_turn, nu0 + dense(t_turn)[0], w_old)
                next_sample = _fill_samples(sample_times, sample_y, next_sample, dense, t_c)
                ts.append(t_c); nus.append(nu0 + level); rates.append(y_c[1]); brs.append(i)
                edge = b.upper if crossed == "up" else b.lower
                if (crossed == "up" and i == len(cm.branches) - 1) or (crossed == "down" and i == 0):
                    raise AnalysisError(
                        f"the state left the physical range {lo:g} < nu < {hi:g} at t = {t_c:.6g} s "
                        f"(moving {crossed} through nu = {nu0 + level:.6g})")
                for name in labels.get(edge, []):
                    crossings[name] += 1
                i += 1 if crossed == "up" else -1
                t, y = t_c, y_c
                first_step = min(solver.step_size, duration - t) if solver.step_size else None
                nfev += solver.nfev
                restart = True
                break
            if t_turn is not None:
                yt = dense(t_turn)
                _record_turn(turn_t, turn_nu, turn_kind, t_turn, nu0 + yt[0], w_old)
            if samples:
                dense = dense or solver.dense_output()
                next_sample = _fill_samples(sample_times, sample_y, next_sample, dense, t_new)
            ts.append(t_new); nus.append(nu0 + y_new[0]); rates.append(y_new[1]); brs.append(i)
            t, y = t_new, np.array(y_new)
        if not restart:
            nfev += solver.nfev
            break

    t_arr, nu_arr, rate_arr = np.array(ts), np.array(nus), np.array(rates)
    U = cm.potential
    energy = 0.5 * rate_arr**2 + np.asarray(U(nu_arr), dtype=float) * np.ones_like(nu_arr)
    kinetic = float(np.max(0.5 * rate_arr**2))
    drift = float(np.max(np.abs(energy - energy[0]))) / kinetic if kinetic > 0 else 0.0
    tt, tn, tk = np.array(turn_t), np.array(turn_nu), np.array(turn_kind, dtype=int)
    estimates = []
    for kind in (+1, -1):
        times = tt[tk == kind]
        if len(times) >= 2:
            estimates.append(((times[-1] - times[0]) / (len(times) - 1), len(times) - 1))
    period = sum(p * n for p, n in estimates) / sum(n for _, n in estimates) if estimates else math.nan
    maxima, minima = tn[tk == +1], tn[tk == -1]
    amplitude = 0.5 * (maxima.mean() - minima.mean()) if len(maxima) and len(minima) else math.nan
    d, g = model.number("d"), model.number("g")
    freq = 1.0 / period if math.isfinite(period) else math.nan
    return Trajectory(
        t=t_arr, nu=nu_arr, rate=rate_arr, branch=np.array(brs), turning_t=tt, turning_nu=tn, turning_kind=tk,
        period=period, frequency_hz=freq, frequency_reduced=freq * math.sqrt(d / g) if d and g else None,
        amplitude=float(amplitude), nu_min=float(min(nu_arr.min(), tn.min(initial=np.inf))),
        nu_max=float(max(nu_arr.max(), tn.max(initial=-np.inf))),
        crossings=crossings, energy_drift=drift, method=method, rtol=rtol, atol=tuple(atol_arr),
        steps=steps, rhs_evaluations=nfev, duration=duration, exact=exact, nu0=nu0,
        sample_t=sample_times, sample_nu=nu0 + sample_y[0], sample_rate=sample_y[1],
    )


def _record_turn(turn_t, turn_nu, turn_kind, t, nu, w_before) -> None:
    if turn_t and abs(t - turn_t[-1]) < 1e-14 * max(1.0, abs(t)):
        return
    turn_t.append(t)
    turn_nu.append(nu)
    turn_kind.append(+1 if w_before > 0 else -1)


def _fill_samples(times, out, k, dense, t_end) -> int:
    while k < len(times) and times[k] <= t_end:
        out[:, k] = dense(times[k])
        k += 1
    return k
