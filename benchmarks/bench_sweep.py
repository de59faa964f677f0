"""A 1,000-point K sweep of the fig. 6 model: granosc's default path against a
loop of hand-written solve_ivp calls, in one process.

granosc: ``granosc.analysis.sweep.sweep`` (exact orbit quadrature, process pool on
every core), K from 1e4 to 1e7 mg/d, geometric.
Reference: for each K, ``solve_ivp`` (DOP853, rtol 1e-10) on a hand-coded
right-hand side over 20 periods, the period from successive maxima (an event
on the rate).  By default the loop is timed on every 20th point and scaled to
1,000 (say --full to run all of it: about three minutes).  The script prints
both times, the ratio, and the largest relative difference between the two
frequencies on the points both computed.

    python benchmarks/bench_sweep.py [--full]
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

import granosc
from hand_fig6 import fig6_rhs, rate_maximum
from granosc.analysis.sweep import sweep

POINTS = 1000
PERIODS = 20
RTOL = 1e-10


def hand_period(model, start, K, guess):
    sol = solve_ivp(fig6_rhs(model, K), (0.0, PERIODS * guess), [start - float(model.nu0), 0.0], method="DOP853",
                    rtol=RTOL, atol=[1e-16, 1e-14], events=rate_maximum)
    tmax = sol.t_events[0]
    return (tmax[-1] - tmax[0]) / (len(tmax) - 1)


def main() -> None:
    full = "--full" in sys.argv
    mf = granosc.scenario_model("fig6")
    model, start = mf.model, mf.initial.nu
    mg_d = float(model.laws[1].values["K"]) / 2e5
    K = np.geomspace(1e4, 1e7, POINTS) * mg_d

    t = time.perf_counter()
    result = sweep(model, {"K": K}, nu=start)
    t_granosc = time.perf_counter() - t
    freq = result.column("frequency_hz")

    sample = range(POINTS) if full else range(0, POINTS, 20)
    t = time.perf_counter()
    hand = {i: 1.0 / hand_period(model, start, K[i], 1.0 / freq[i]) for i in sample}
    t_loop = (time.perf_counter() - t) * (POINTS / len(sample))
    worst = max(abs(hand[i] / freq[i] - 1) for i in hand)

    print(f"fig6 K sweep, {POINTS} points, 1e4 to 1e7 mg/d")
    print(f"granosc sweep (exact quadrature, process pool): {t_granosc:8.2f} s")
    print(f"hand-written solve_ivp loop ({PERIODS} periods each):  {t_loop:8.2f} s"
          + ("" if full else f"  (timed on {len(sample)} points, scaled)"))
    print(f"speed-up:                                     {t_loop / t_granosc:8.1f}x")
    print(f"largest |f_hand / f_granosc - 1| on {len(hand)} points: {worst:.2e}")
    print(f"frequency from {freq[0]:.4g} Hz to {freq[-1]:.4g} Hz")


if __name__ == "__main__":
    main()
