"""The hand-written reference of the benchmarks: the fig. 6 right-hand side
coded by hand from the paper's eq. 11 (cubic plus linear chains), with the
numbers read off a granosc model so that both sides solve the same problem."""

from __future__ import annotations

import math


def fig6_rhs(model, K: float):
    """``rhs(t, y)`` of ``y = (nu1, w)`` for the fig. 6 model with stiffness ``K`` (N/m)."""
    cubic, chain = model.laws
    a, b, c = (float(cubic.values[k]) for k in ("nu_a", "nu_b", "nu_c"))
    rho, T0, H0, d = (float(model.constant(k)) for k in ("rho_s", "T0", "H0", "d"))
    nu0 = float(model.nu0)
    k = rho * T0 * float(model.substitute(cubic.derived["C1"]))
    kc = 3 * math.sqrt(2) * nu0 * K / (math.pi * d)
    nu_star = float(chain.values["nu_star"])
    inertia = rho * H0**2

    def rhs(t, y):
        nu = nu0 + y[0]
        p = k * (nu - a) * (nu - b) * (nu - c)
        if nu >= nu_star:
            p += kc * (nu - nu_star)
        return [y[1], -p / inertia]

    return rhs


def rate_maximum(t, y):
    """Event: the rate crosses zero downward (a maximum of nu)."""
    return y[1]


rate_maximum.direction = -1
