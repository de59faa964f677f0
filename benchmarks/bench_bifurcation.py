"""Bifurcation diagrams of up to 1e5 values: ``granosc.bifurcation`` against a
hand-written ``numpy.roots`` loop, in one run.

Two diagrams (``--case``):

- ``fig4``: the paper's fig. 4 global cubic (``p/(rho_s T0) = C1 (nu^3 - 3/2
  (nu_max + nu_min) nu^2 + 3 nu_max nu_min nu)``) over ``nu0`` from 0.55 to
  0.66: one equilibrium or three, two exchanges at the spinodals and a fold;
- ``fig6``: the fig. 6 cubic plus linear chains over ``K`` from 1e4 to 1e7
  mg/d (geometric): two polynomial pieces split at the kink ``nu*``.

granosc: ``granosc.bifurcation(model, name, values)`` (every equilibrium at
every value with its kind, and the folds located by Newton).  Reference: for
each value, ``numpy.roots`` of each piece's polynomial ``p1`` (coefficients
hand-coded from the numbers read off the model), its real roots inside the
piece kept, classified by the sign of ``dp1/dnu`` there (``> 0`` centre,
``< 0`` saddle).  It prints both times and the ratio for sizes 1e3, 1e4, ...
up to ``--points`` (default 1e5), and checks on every value both computed
that they find the same number of equilibria, of the same kinds, and the
largest ``|nu_granosc - nu_hand|``.

A run (either side) estimated, from probes and the sizes measured, to take
more than ``--budget`` seconds is printed as ``skipped (estimated N s)``.

    python benchmarks/bench_bifurcation.py [--points N] [--budget SECONDS] [--case fig4,fig6]
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from bench_sweep import BUDGET, PROBE, Timing, estimate, load, machine, timed
from hand_fig6 import fig6_numbers

import granosc
from granosc.analysis.sweep import parse_range

#: A root of numpy.roots is real when its imaginary part is at most this (the
#: roots here are O(0.5); a double root splits by about sqrt(eps) in numpy.roots).
IMAG_TOL = 1e-7
#: Two real roots this close are one double root (a spinodal at the value), which numpy.roots splits by
#: about sqrt(eps) (2e-9 at fig. 4's nu0 = nu_min); it is ``degenerate``.
DOUBLE_TOL = 1e-8
POINTS = 100_000

#: A polynomial piece of p1: coefficients (highest first, Pa) and the interval [lo, hi) where it holds.
Piece = tuple[np.ndarray, float, float]


@dataclass(frozen=True)
class Case:
    """One diagram: the model, the quantity varied, its values for N points, and the hand-coded pieces of p1."""

    label: str
    model: object
    name: str
    values: Callable[[int], np.ndarray]
    pieces: Callable[[float], list[Piece]]


def fig4_case() -> Case:
    model = granosc.scenario_model("fig4").model
    (law,) = model.laws
    k = float(model.constant("rho_s")) * float(model.constant("T0")) * float(law.values["C1"])
    a, b = float(law.values["nu_max"]), float(law.values["nu_min"])
    shape = k * np.array([1.0, -1.5 * (a + b), 3 * a * b, 0.0])  # P(nu), zero at nu = 0

    def pieces(nu0: float) -> list[Piece]:
        p1 = shape.copy()
        p1[3] = -np.polyval(shape, nu0)  # p1 = P(nu) - P(nu0)
        return [(p1, 0.0, 1.0)]

    return Case("fig4 over nu0 (0.55 to 0.66)", model, "nu0", lambda n: np.linspace(0.55, 0.66, n), pieces)


def fig6_case() -> Case:
    mf = granosc.scenario_model("fig6")
    f = fig6_numbers(mf.model)
    cubic = f.k * np.poly([f.nu_a, f.nu_b, f.nu_c])
    cubic[3] -= f.cubic(f.nu0)  # p1 = P - P(nu0); nu0 < nu*

    def pieces(K: float) -> list[Piece]:
        kc = f.chain_per_K * K
        return [(cubic, 0.0, f.nu_star), (cubic + np.array([0.0, 0.0, kc, -kc * f.nu_star]), f.nu_star, 1.0)]

    return Case(
        "fig6 over K (1e4 to 1e7 mg/d)",
        mf.model,
        "K",
        lambda n: parse_range(f"1e4 mg/d:1e7 mg/d:{n}", log=True, si_unit="N/m", reduced=mf.units),
        pieces,
    )


CASES = {"fig4": fig4_case, "fig6": fig6_case}


def hand_equilibria(pieces: Callable[[float], list[Piece]], values: np.ndarray) -> list[list[tuple[float, str]]]:
    """The hand-written loop: at each value, numpy.roots of each piece, real roots in the piece, by dp1/dnu."""
    out = []
    for v in values:
        found = []
        for coeffs, lo, hi in pieces(float(v)):
            slope = np.polyder(coeffs)
            real = sorted(
                r.real for r in np.roots(coeffs) if abs(r.imag) <= IMAG_TOL and lo <= r.real < hi and r.real > 0
            )
            while real:
                r = real.pop(0)
                if real and real[0] - r <= DOUBLE_TOL:  # one double root, split by numpy.roots
                    found.append(((r + real.pop(0)) / 2, "degenerate"))
                    continue
                s = np.polyval(slope, r)
                found.append((float(r), "centre" if s > 0 else "saddle" if s < 0 else "degenerate"))
        out.append(sorted(found))
    return out


def compare(ours, hand, values) -> str:
    """Same count and kinds at every value, and the largest |nu_granosc - nu_hand|."""
    miscount, kinds, worst, where = [], 0, 0.0, None
    for v, eqs, ref in zip(values, ours, hand, strict=True):
        if len(eqs) != len(ref):
            miscount.append(float(v))
            continue
        kinds += sum(str(e.kind) != k for e, (_, k) in zip(eqs, ref, strict=True))
        for e, (nu, _) in zip(eqs, ref, strict=True):
            if abs(e.nu - nu) > worst:
                worst, where = abs(e.nu - nu), (float(v), e.nu)
    text = (
        f"{len(values) - len(miscount)} of {len(values)} values with the same count; {kinds} kinds differ; "
        f"worst |nu_granosc - nu_hand| = {worst:.1e}"
        + (f" (value {where[0]:.9g}, nu {where[1]:.9g})" if worst > 0 else "")
    )
    if miscount:
        text += f"; counts differ at {len(miscount)} values, e.g. {miscount[:3]}"
    return text


def run_case(case: Case, sizes: list[int], budget: float) -> None:
    print(f"\n{case.label}")
    measured: dict[str, dict[int, Timing]] = {"granosc": {}, "hand": {}}
    for n in (1, PROBE):  # the fixed cost and a first cost per point of each side
        vals = case.values(n)
        measured["granosc"][n], _ = timed(lambda vals=vals: granosc.bifurcation(case.model, case.name, vals))
        measured["hand"][n], _ = timed(lambda vals=vals: hand_equilibria(case.pieces, vals))
    for n in sizes:
        values = case.values(n)
        runs, results = {}, {}
        for side, work in (
            ("granosc", lambda values=values: granosc.bifurcation(case.model, case.name, values)),
            ("hand", lambda values=values: hand_equilibria(case.pieces, values)),
        ):
            guess = estimate(measured[side], n)
            if guess > budget:
                runs[side] = Timing(guess, estimated=True)
                continue
            runs[side], results[side] = timed(work)
            measured[side][n] = runs[side]
        shown = {
            side: (f"{t.wall:8.2f} s" if not t.estimated else f"skipped (estimated {t.wall:.0f} s)")
            for side, t in runs.items()
        }
        ratio = runs["granosc"].wall / runs["hand"].wall
        est = " (estimated)" if runs["granosc"].estimated or runs["hand"].estimated else ""
        print(
            f"  N = {n:>7}: granosc.bifurcation {shown['granosc']}, hand-written numpy.roots loop "
            f"{shown['hand']}; granosc / hand = {ratio:.2f}{est}"
        )
        if "granosc" in results and "hand" in results:
            diagram = results["granosc"]
            print(f"               {compare(diagram.equilibria, results['hand'], values)}")
            counts = np.bincount(diagram.count())
            print(
                f"               granosc: {', '.join(f'{c} values with {i}' for i, c in enumerate(counts) if c)} "
                f"equilibria; folds {[(round(fd.value, 6), fd.kind) for fd in diagram.folds]}"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=POINTS, help="values of the largest diagram (default 1e5)")
    parser.add_argument(
        "--budget",
        type=float,
        default=BUDGET,
        help="s per run at most (default 60): a size estimated longer is skipped",
    )
    parser.add_argument("--case", default=",".join(CASES), help="diagrams, comma-separated: fig4, fig6")
    args = parser.parse_args()
    sizes = [n for n in (1_000, 10_000, 100_000, 1_000_000) if n < args.points] + [args.points]
    print(f"machine: {machine()}; budget {args.budget:g} s per run")
    for label in args.case.split(","):
        run_case(CASES[label.strip()](), sizes, args.budget)
    print(f"at the end: {load()}")


if __name__ == "__main__":
    main()
