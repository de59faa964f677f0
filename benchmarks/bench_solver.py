"""The fig. 6 orbit (K = 2e6 mg/d, 100 periods, rtol = 1e-10): granosc against a
hand-written scipy script, in one process.

granosc: ``granosc.analysis.oscillator.solve`` on the shipped fig6 scenario with the
stiffness raised to 2e6 mg/d (compiled branch functions, steps cut at the
chain edge, turning points located on the dense output).
Reference: ``scipy.integrate.solve_ivp`` (DOP853) on a hand-coded right-hand
side with an ``if`` for the chains, and an event on the rate for the period.
Both use the same rtol and atol.  Prints both times (best of REPEATS), their
ratio, both periods and the exact period by quadrature, and the time of the
exact quadrature.

    python benchmarks/bench_solver.py
"""

from __future__ import annotations

import time

import numpy as np
from hand_fig6 import fig6_rhs, rate_maximum
from scipy.integrate import solve_ivp

import granosc
from granosc.analysis.orbits import orbit
from granosc.analysis.oscillator import solve

REPEATS = 5
PERIODS = 100
RTOL = 1e-10


def build():
    mf = granosc.scenario_model("fig6")
    base = mf.model
    cubic, chain = base.laws
    stiff = granosc.law("linear_contact", K=float(chain.values["K"]) * 10, nu_star=float(chain.values["nu_star"]))
    model = granosc.Model([cubic, stiff], base.layer)
    return model, mf.initial.nu


def hand_written(model, start, duration, atol):
    sol = solve_ivp(
        fig6_rhs(model, float(model.laws[1].values["K"])),
        (0.0, duration),
        [start - float(model.nu0), 0.0],
        method="DOP853",
        rtol=RTOL,
        atol=atol,
        events=rate_maximum,
    )
    tmax = sol.t_events[0]
    return (tmax[-1] - tmax[0]) / (len(tmax) - 1)


def best(fn, repeats=REPEATS):
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main() -> None:
    model, start = build()
    ex = orbit(model, start)
    duration = PERIODS * ex.period
    solve(model, nu=start, duration=duration, rtol=RTOL)  # compile once, as any repeated use would
    t_ours, ours = best(lambda: solve(model, nu=start, duration=duration, rtol=RTOL))
    t_ref, ref_period = best(lambda: hand_written(model, start, duration, np.array(ours.atol)))
    t_quad, _ = best(lambda: orbit(model, start), repeats=20)
    print(
        f"fig6, K = 2e6 mg/d, {PERIODS} periods, DOP853, rtol = {RTOL:g}, atol = {ours.atol[0]:.2e}, {ours.atol[1]:.2e}"
    )
    print(f"granosc solve:            {t_ours * 1e3:8.1f} ms  ({ours.steps} steps, {ours.rhs_evaluations} rhs calls)")
    print(f"hand-written solve_ivp:   {t_ref * 1e3:8.1f} ms")
    print(f"ratio granosc / hand:     {t_ours / t_ref:8.2f}")
    print(f"exact quadrature period:  {t_quad * 1e3:8.2f} ms  ({t_ours / t_quad:.0f}x faster than integrating)")
    print(f"period granosc    = {ours.period:.12e} s")
    print(f"period hand       = {ref_period:.12e} s")
    print(f"period quadrature = {ex.period:.12e} s")
    print(
        f"relative error vs quadrature: granosc {ours.period / ex.period - 1:+.2e}, "
        f"hand {ref_period / ex.period - 1:+.2e}"
    )


if __name__ == "__main__":
    main()
