"""Equilibria of the fig. 6 model: granosc against a hand-written numpy script.

granosc builds the model symbolically, splits it at the chain edge and finds
the roots of each branch exactly (rational root isolation), which also
classifies folds without tolerances.  The reference computes the same three
equilibria with numpy.roots on hand-coded coefficients.  Both run in this
process; the script prints both times, the ratio and both answers.

    python benchmarks/bench_equilibria.py
"""

from __future__ import annotations

import math
import time

import numpy as np

import granosc

REPEATS = 20


def reference(T0, rho_s, H0, nu0, roots, C1, K, nu_star, d):
    """Hand-written: roots of each branch polynomial, kept where the branch is active."""
    a, b, c = roots
    k = rho_s * T0 * C1
    cubic = k * np.poly([a, b, c])  # p1 of the cubic, nu0 is a root
    chain = 3 * math.sqrt(2) * nu0 * K / (math.pi * d) * np.array([1.0, -nu_star])
    out = []
    for poly, lo, hi in ((cubic, 0.0, nu_star), (np.polyadd(cubic, chain), nu_star, 1.0)):
        for r in np.roots(poly):
            if abs(r.imag) < 1e-9 and lo <= r.real < hi:
                slope = np.polyval(np.polyder(poly), r.real)
                w2 = slope / (rho_s * H0**2)
                out.append((r.real, "centre" if w2 > 0 else "saddle", math.sqrt(abs(w2))))
    return sorted(out)


def main() -> None:
    mf = granosc.scenario_model("fig6")
    m = mf.model
    cubic, chain = m.laws
    args = dict(
        T0=float(m.constant("T0")),
        rho_s=float(m.constant("rho_s")),
        H0=float(m.constant("H0")),
        nu0=float(m.nu0),
        roots=tuple(float(cubic.values[k]) for k in ("nu_a", "nu_b", "nu_c")),
        C1=float(m.substitute(cubic.derived["C1"])),
        K=float(chain.values["K"]),
        nu_star=float(chain.values["nu_star"]),
        d=float(m.constant("d")),
    )

    t = time.perf_counter()
    for _ in range(REPEATS):
        model = granosc.Model(m.laws, m.layer)  # fresh model: symbolic work included
        ours = model.equilibria()
    t_granosc = (time.perf_counter() - t) / REPEATS

    t = time.perf_counter()
    for _ in range(REPEATS):
        ref = reference(**args)
    t_ref = (time.perf_counter() - t) / REPEATS

    print(f"granosc equilibria (model build + exact roots): {t_granosc * 1e3:9.3f} ms")
    print(f"hand-written numpy.roots:                       {t_ref * 1e3:9.3f} ms")
    print(f"ratio granosc / reference:                      {t_granosc / t_ref:9.1f}")
    for e, (nu, kind, _w) in zip(ours.equilibria, ref, strict=True):
        print(
            f"  granosc nu = {e.nu:.12f} {e.kind:<7}   reference nu = {nu:.12f} {kind:<7}"
            f"   |d nu| = {abs(e.nu - nu):.1e}"
        )


if __name__ == "__main__":
    main()
