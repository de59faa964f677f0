"""K sweeps of the fig. 6 model of 1e3 to 1e6 points: granosc in-process and as a
whole CLI process, against two hand-written references, in one run.

For N = 1e3, 1e4, 1e5, 1e6 values of K (1e4 to 1e7 mg/d, geometric, the grid of
``granosc sweep --range "1e4 mg/d:1e7 mg/d:N" --log``), each orbit from the
fig. 6 start at rest:

- granosc in-process: ``granosc.analysis.sweep.sweep(model, {"K": K}, nu=start)``
  (its default executor);
- granosc as a whole process: ``granosc sweep --scenario fig6 --param K --range
  "1e4 mg/d:1e7 mg/d:N" --log --csv FILE`` (import, build, compute, write);
- the hand-written vectorised numpy reference (``hand_vectorised.py``: exact
  turning point and Gauss-Legendre period, 2e-16 against mpmath), one core;
- the hand-written solve_ivp loop (``hand_fig6.py``: DOP853, rtol 1e-10, 20
  periods, the period from successive maxima), timed on ``--loop-points``
  points spread over the range and scaled to N.

It prints wall time, orbits per second and ns of CPU per orbit (CPU time of
this process and its children, so a pool's workers count: per core), the
ratio granosc / hand-written vectorised (goal of issue 10: <= 1.5) and the
ratio solve_ivp loop / granosc, and the worst relative difference between
granosc's frequencies (in-process and from the CLI's CSV) and the hand
reference's on every point both computed.

A granosc run whose time, extrapolated from the smaller sizes measured, is
more than ``--budget`` seconds is not run: it prints ``skipped (estimated N s)``
and its ratios are estimates too.  The script runs every size unchanged once
granosc's sweep is fast enough.

    python benchmarks/bench_sweep.py [--budget SECONDS] [--sizes 1000,10000,...] [--loop-points M]
"""

from __future__ import annotations

import argparse
import csv
import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from hand_fig6 import fig6_numbers, fig6_rhs, rate_maximum
from hand_vectorised import Fig6Kernel, mpmath_period
from scipy.integrate import solve_ivp

import granosc
from granosc.analysis.sweep import parse_range, sweep

SIZES = (1_000, 10_000, 100_000, 1_000_000)
RANGE = "1e4 mg/d:1e7 mg/d:{n}"
#: Periods integrated per point by the solve_ivp loop, and its relative tolerance.
PERIODS = 20
RTOL = 1e-10
#: Points of the solve_ivp loop actually integrated (spread over the range); its time is scaled to N.
LOOP_POINTS = 20
#: Points of the second probe run of granosc (with a 1-point run: its fixed cost and cost per point).
PROBE = 100
#: A run is repeated while the runs so far took less than this (s), at most REPEATS times; the best counts.
REPEAT_WITHIN = 3.0
REPEATS = 3
#: Default budget per granosc run, s.
BUDGET = 60.0


def hand_period(model, start, K, guess):
    """The period (s) of the orbit with stiffness ``K`` by solve_ivp over ``PERIODS`` periods of ``guess``."""
    sol = solve_ivp(
        fig6_rhs(model, K),
        (0.0, PERIODS * guess),
        [start - float(model.nu0), 0.0],
        method="DOP853",
        rtol=RTOL,
        atol=[1e-16, 1e-14],
        events=rate_maximum,
    )
    tmax = sol.t_events[0]
    return (tmax[-1] - tmax[0]) / (len(tmax) - 1)


@dataclass
class Timing:
    """One run: wall time (s), CPU time of this process and its children (s), or an estimate."""

    wall: float
    cpu: float = float("nan")
    estimated: bool = False


def timed(work) -> tuple[Timing, object]:
    """Run ``work()``, again while the runs so far took less than :data:`REPEAT_WITHIN` s (at most
    :data:`REPEATS` runs); the best run's wall time and the CPU time of this process and of the children it
    waited for, and the last run's result.  A short run is repeated because its first call pays for fresh
    memory (page faults) and is the one most disturbed by other processes on a shared machine."""

    def cpu():
        own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
        return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime

    best, spent = None, 0.0
    for _ in range(REPEATS):
        c, t = cpu(), time.perf_counter()
        out = work()
        run = Timing(time.perf_counter() - t, cpu() - c)
        best = run if best is None or run.wall < best.wall else best
        spent += run.wall
        if spent >= REPEAT_WITHIN:
            break
    return best, out


def estimate(measured: dict[int, Timing], n: int) -> float:
    """Wall time at ``n`` points from the sizes measured: a fixed cost plus a cost per point through the two
    largest (or, where noise makes that cost negative, through the smallest and the largest); the largest's
    time where every fit says no cost per point (a whole process dominated by its start-up); proportional
    to the largest when there is only one.  (Scaling the largest in proportion whatever the fit said made a
    1000-point CLI run of 0.9 s, nearly all start-up, an "estimated 875 s" at 1e6 points, and skipped it.)"""
    sizes = sorted(k for k, v in measured.items() if not v.estimated)
    if not sizes:
        return 0.0
    n2 = sizes[-1]
    t2 = measured[n2].wall
    if len(sizes) == 1:
        return t2 * n / n2
    for n1 in (sizes[-2], sizes[0]):
        per_point = (t2 - measured[n1].wall) / (n2 - n1)
        if per_point > 0:
            return t2 + per_point * (n - n2)
    return t2


def worst_gap(freq: np.ndarray, ref: np.ndarray) -> str:
    """The largest |f / f_ref - 1| where ``freq`` is finite, and how many points are not."""
    ok = np.isfinite(freq)
    text = f"{np.max(np.abs(freq[ok] / ref[ok] - 1)):.1e}" if ok.any() else "n/a"
    return text + (f" ({np.count_nonzero(~ok)} points not finite)" if not ok.all() else "")


def cli_frequencies(path: Path) -> np.ndarray:
    """The ``frequency_hz`` column of a sweep CSV, in grid order."""
    with open(path, newline="") as fh:
        return np.array([float(row["frequency_hz"] or "nan") for row in csv.DictReader(fh)])


def machine() -> str:
    name = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                name = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{name}, {os.cpu_count()} cores, Python {sys.version.split()[0]}, numpy {np.__version__}; {load()}"


def load() -> str:
    """The 1-minute load average: other processes on a shared machine inflate every time printed."""
    return f"load average {os.getloadavg()[0]:.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--budget",
        type=float,
        default=BUDGET,
        help="s per granosc run at most (default 60): a size estimated longer is skipped",
    )
    parser.add_argument("--sizes", default=",".join(str(s) for s in SIZES), help="numbers of K values, comma-separated")
    parser.add_argument("--loop-points", type=int, default=LOOP_POINTS, help="points the solve_ivp loop integrates")
    args = parser.parse_args()
    sizes = sorted(int(float(s)) for s in args.sizes.split(","))

    mf = granosc.scenario_model("fig6")
    model, start = mf.model, mf.initial.nu
    kernel = Fig6Kernel(fig6_numbers(model), start)
    grids = {n: parse_range(RANGE.format(n=n), log=True, si_unit="N/m", reduced=mf.units) for n in sizes}
    kernel(grids[sizes[0]][:10])  # numpy's first calls out of the timings
    print(f"fig6 K sweep from the start nu = {start}, K from 1e4 to 1e7 mg/d (geometric)")
    print(f"machine: {machine()}; budget {args.budget:g} s per granosc run")

    # the solve_ivp loop: per-point cost on a sample, the same at every N
    K_loop = parse_range(RANGE.format(n=args.loop_points), log=True, si_unit="N/m", reduced=mf.units)
    ref_loop = kernel(K_loop)
    t_loop, loop_periods = timed(
        lambda: np.array([hand_period(model, start, k, T) for k, T in zip(K_loop, ref_loop.period, strict=True)])
    )
    loop_per_point = t_loop.wall / args.loop_points
    loop_cpu_per_point = t_loop.cpu / args.loop_points
    print(
        f"solve_ivp loop: {loop_per_point * 1e3:.1f} ms per orbit (on {args.loop_points} points), worst "
        f"|f_loop / f_hand - 1| = {worst_gap(1 / loop_periods, ref_loop.frequency_hz)}"
    )

    rows = []
    measured: dict[str, dict[int, Timing]] = {"in-process": {}, "cli": {}}
    checks = []
    worst = {}  # path -> (gap, K, f_hand, f_granosc) at its worst point
    with tempfile.TemporaryDirectory() as tmp:

        def cli(n: int, path: Path) -> Timing:
            command = [
                "granosc",
                "sweep",
                "--scenario",
                "fig6",
                "--param",
                "K",
                "--range",
                RANGE.format(n=n),
                "--log",
                "--csv",
                str(path),
            ]
            run, done = timed(
                lambda: subprocess.run(
                    command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, check=False
                )
            )
            if done.returncode != 0:
                sys.exit(f"{' '.join(command)} failed: {done.stderr.strip()}")
            return run

        def check(label: str, n: int, freq: np.ndarray, hand) -> None:
            checks.append(
                f"N = {n}: {label} against hand: worst |f / f_hand - 1| = {worst_gap(freq, hand.frequency_hz)}"
            )
            gap = np.where(np.isfinite(freq), np.abs(freq / hand.frequency_hz - 1), -1.0)
            i = int(np.argmax(gap))
            if gap[i] > worst.get(label, (-1.0,))[0]:
                worst[label] = (gap[i], float(grids[n][i]), hand.frequency_hz[i], freq[i], hand.past_kink[i])

        # probes of 1 and PROBE points: the fixed cost of a run (pool or process start, model build) and
        # a first cost per point, so that a size not run is extrapolated from them and the sizes measured
        for n in (1, PROBE):
            probe = parse_range(RANGE.format(n=n), log=True, si_unit="N/m", reduced=mf.units)
            measured["in-process"][n], _ = timed(lambda probe=probe: sweep(model, {"K": probe}, nu=start))
            measured["cli"][n] = cli(n, Path(tmp) / "probe.csv")
        print(
            "granosc probes (fixed cost and first cost per point): "
            + ", ".join(
                f"{n} point{'s' if n > 1 else ''} in-process {measured['in-process'][n].wall:.2f} s, "
                f"CLI {measured['cli'][n].wall:.2f} s"
                for n in (1, PROBE)
            )
        )
        for n in sizes:
            K = grids[n]
            t_hand, hand = timed(lambda K=K: kernel(K))
            runs = {"hand": t_hand, "loop": Timing(loop_per_point * n, loop_cpu_per_point * n, estimated=True)}
            guess = estimate(measured["in-process"], n)
            if guess > args.budget:
                runs["in-process"] = Timing(guess, estimated=True)
            else:
                runs["in-process"], result = timed(lambda K=K: sweep(model, {"K": K}, nu=start))
                measured["in-process"][n] = runs["in-process"]
                check("granosc in-process", n, result.column("frequency_hz"), hand)
                del result
            guess = estimate(measured["cli"], n)
            if guess > args.budget:
                runs["cli"] = Timing(guess, estimated=True)
            else:
                path = Path(tmp) / f"k{n}.csv"
                runs["cli"] = measured["cli"][n] = cli(n, path)
                check("granosc CLI (its CSV)", n, cli_frequencies(path), hand)
                path.unlink()
            rows.append((n, runs, hand))

    names = {
        "hand": "hand-written vectorised numpy",
        "in-process": "granosc in-process",
        "cli": "granosc CLI, whole process",
        "loop": "hand-written solve_ivp loop",
    }
    print()
    print(f"{'N':>9}  {'path':<31}{'wall s':>12}{'orbits/s':>11}{'ns/orbit/core':>15}")
    for n, runs, _ in rows:
        for key in ("hand", "in-process", "cli", "loop"):
            t = runs[key]
            if t.estimated and key != "loop":
                print(f"{n:>9}  {names[key]:<31}   skipped (estimated {t.wall:.0f} s)")
                continue
            cpu = f"{t.cpu / n * 1e9:15.0f}" if np.isfinite(t.cpu) else f"{'':>15}"
            wall = f"{t.wall:12.2f}" if t.wall >= 1 else f"{t.wall:12.4f}"
            print(
                f"{n:>9}  {names[key]:<31}{wall}{n / t.wall:11.3g}{cpu}"
                + (f"  (timed on {args.loop_points} points, scaled)" if key == "loop" else "")
            )
    print()
    for n, runs, _ in rows:
        hand, ours, cli, loop = runs["hand"].wall, runs["in-process"], runs["cli"], runs["loop"].wall

        def est(t):
            return " (estimated)" if t.estimated else ""

        cpu = f", CPU {ours.cpu / runs['hand'].cpu:.1f}" if np.isfinite(ours.cpu) else ""
        print(
            f"N = {n:>7}: granosc / hand-written vectorised = {ours.wall / hand:.1f}{est(ours)}{cpu} "
            f"(goal <= 1.5); CLI / hand = {cli.wall / hand:.1f}{est(cli)}; "
            f"solve_ivp loop / granosc = {loop / ours.wall:.1f}{est(ours)}"
        )
    print()
    for line in checks:
        print(line)
    # who is right where they differ most: a 50-digit quadrature of that orbit
    for label, (_gap, k, f_hand, f_ours, past) in worst.items():
        T = mpmath_period(fig6_numbers(model), start, k)[0]
        print(
            f"{label}: worst point K = {k:.6g} N/m (b - nu* = {past:.2g}); against mpmath (50 digits) there: "
            f"hand |f T - 1| = {abs(f_hand * T - 1):.1e}, granosc |f T - 1| = {abs(f_ours * T - 1):.1e}"
        )
    print(f"at the end: {load()}")
    f = rows[-1][2].frequency_hz
    print(
        f"hand-written: worst embedded error estimate {max(r[2].error.max() for r in rows):.1e}; "
        f"frequency from {f[0]:.6g} Hz to {f[-1]:.6g} Hz"
    )


if __name__ == "__main__":
    main()
