"""The symbolic composition of issue 8, item 4: granosc against a hand-written
sympy derivation, in one process.

The model: a van der Waals equation of state in volume fraction,
``p = rho_s T0 (nu/(1 - b nu) - a nu^2)`` with ``a`` symbolic and ``b = 0.9``
(a test plugin registered here), plus ``linear_contact`` with ``K`` symbolic
and ``nu_star = 0.6``, on a layer whose every quantity is a symbol.  Before
the rewrite granosc gave nothing after 20 minutes.

granosc: ``analyse(model, symbolic=True)`` on a fresh model (branches,
cases of where ``nu0`` lies, roots, slopes, simplification where affordable,
classification), timed once per repeat.
Reference: the same equilibria derived by hand in sympy: ``p1`` written out
for each branch and each case of ``nu0``, its numerator in lowest terms
(``together``/``cancel``), factored, each factor solved by ``roots``, and the
slope ``N'(r)/D(r)`` at each root, with no simplification.  Prints both times
(best of REPEATS), their ratio, the number of equilibria each found and the
largest difference of the two at one set of values.

    python benchmarks/bench_symbolic.py
"""

from __future__ import annotations

import math
import time
import types

import sympy as sp

import granosc
from granosc import hookimpl, symbols
from granosc.analysis.equilibria import analyse
from granosc.symbols import T0, nu, rho_s
from granosc.testing import registered

REPEATS = 3
B_VALUE = sp.Rational(9, 10)
NU_STAR = sp.Rational(3, 5)
#: Where the two derivations are compared (a, K, then the layer).
CHECK = {
    "a": 5,
    "K": 1,
    "nu0": sp.Rational(55, 100),
    "T0": sp.Rational(192308, 10**10),
    "rho_s": 2500,
    "d": sp.Rational(4, 10**4),
    "H0": sp.Rational(16, 1000),
    "g": sp.Rational(981, 100),
}

A = granosc.Parameter("a", "1", "attraction, in units of rho_s T0", lower=0.0)
B = granosc.Parameter("b", "1", "excluded volume per unit volume fraction", lower=0.0)
VDW = granosc.LawSpec(
    name="vdw",
    summary="van der Waals in volume fraction (benchmark plugin)",
    parameters=(A, B),
    pressure=lambda a, b: rho_s * T0 * (nu / (1 - b * nu) - a * nu**2),
)


def plugin():
    mod = types.ModuleType("bench_symbolic_plugin")

    @hookimpl
    def granosc_register_laws(register):
        register(VDW)

    mod.granosc_register_laws = granosc_register_laws
    return mod


def reference(a, K):
    """Hand-written: every equilibrium of each branch and case, as (nu, omega^2, branch, case)."""
    n0, d, H0 = symbols.nu0, symbols.d, symbols.H0

    def vdw(x):
        return rho_s * T0 * (x / (1 - B_VALUE * x) - a * x**2)

    def chain(x):
        return 3 * sp.sqrt(2) * n0 * K / (sp.pi * d) * (x - NU_STAR)

    out = []
    for branch, on_chains in (("vdw", False), ("vdw+linear_contact", True)):
        for case, steady in (("nu0 < 3/5", vdw(n0)), ("nu0 >= 3/5", vdw(n0) + chain(n0))):
            p1 = vdw(nu) + (chain(nu) if on_chains else 0) - steady
            num, den = sp.fraction(sp.cancel(sp.together(p1), nu))
            dnum = sp.diff(num, nu)
            for factor, _ in sp.factor_list(num)[1]:
                if factor.has(nu):
                    for r in sp.roots(sp.Poly(factor, nu)):
                        slope = dnum.subs(nu, r) / den.subs(nu, r)
                        out.append((r, slope / (rho_s * H0**2), branch, case))
    return out


def real_on_branch(pairs, values):
    """The (nu, omega^2) of the equilibria that are real and on their branch at ``values``."""
    out = []
    for x, w2, branch, case in pairs:
        z = complex(sp.N(sp.sympify(x).subs(values), 40))
        lo, hi = (0.0, 0.6) if branch == "vdw" else (0.6, 1.0)
        nu0 = float(values[symbols.nu0])
        holds = nu0 < 0.6 if case.startswith("nu0 <") else nu0 >= 0.6
        if abs(z.imag) < 1e-20 and lo <= z.real < hi and holds:
            out.append((z.real, complex(sp.N(sp.sympify(w2).subs(values), 40)).real))
    return sorted(out)


def main() -> None:
    with registered(plugin(), "bench_symbolic"):
        vdw = granosc.law("vdw", b=float(B_VALUE), symbolic=True)
        chain = granosc.law("linear_contact", nu_star=float(NU_STAR), symbolic=True)
        a, K = vdw.values["a"], chain.values["K"]

        t_granosc = math.inf
        for _ in range(REPEATS):
            sp.core.cache.clear_cache()  # each repeat from scratch, as a new session would be
            t = time.perf_counter()
            model = granosc.Model(vdw + chain, granosc.Layer.symbolic())
            ours = analyse(model, symbolic=True, timeout=None, progress=False)
            t_granosc = min(t_granosc, time.perf_counter() - t)

        t_ref = math.inf
        for _ in range(REPEATS):
            sp.core.cache.clear_cache()
            t = time.perf_counter()
            ref = reference(a, K)
            t_ref = min(t_ref, time.perf_counter() - t)

    values = {
        a: CHECK["a"],
        K: CHECK["K"],
        **{symbols.LAYER_SYMBOLS[k]: v for k, v in CHECK.items() if k in symbols.LAYER_SYMBOLS},
    }
    mine = real_on_branch(
        [(e.nu, e.omega_squared, e.branch, (e.condition or "").split(" and ")[-1]) for e in ours.equilibria], values
    )
    theirs = real_on_branch(ref, values)
    diff = max((abs(x - y) for (x, _), (y, _) in zip(mine, theirs, strict=True)), default=float("nan"))

    print(f"granosc symbolic equilibria (item-4 composition): {t_granosc:9.2f} s")
    print(f"hand-written sympy derivation:                    {t_ref:9.2f} s")
    print(f"ratio granosc / reference:                        {t_granosc / t_ref:9.1f}")
    print(
        f"  equilibria: granosc {len(ours.equilibria)}, reference {len(ref)}; "
        f"incomplete: {list(ours.incomplete) or 'none'}"
    )
    print(
        f"  at a = {CHECK['a']}, K = {CHECK['K']}, nu0 = {float(CHECK['nu0'])}: granosc {len(mine)} real, "
        f"reference {len(theirs)} real, max |d nu| = {diff:.1e}"
    )


if __name__ == "__main__":
    main()
