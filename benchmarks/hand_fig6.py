"""The hand-written reference of the benchmarks: the fig. 6 right-hand side
coded by hand from the paper's eq. 11 (cubic plus linear chains), with the
numbers read off a granosc model so that both sides solve the same problem."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Fig6Numbers:
    """The numbers of the fig. 6 model, read off a granosc model (SI).

    ``p1(nu) = k (nu - nu_a)(nu - nu_b)(nu - nu_c) - p_cubic(nu0)
    + chain_per_K * K * (nu - nu_star)`` for ``nu >= nu_star`` (paper eq. 11),
    and ``d^2 nu / dt^2 = -p1 / inertia``.

    Attributes
    ----------
    k : float
        ``rho_s T0 C1``, Pa.
    nu_a, nu_b, nu_c : float
        The cubic's roots.
    nu0 : float
        The steady state.
    nu_star : float
        Where the chains start (the kink).
    chain_per_K : float
        ``3 sqrt(2) nu0 / (pi d)``: the chain's slope per unit of ``K``, Pa per (N/m).
    inertia : float
        ``rho_s H0^2``, kg/m.
    K : float
        The model's own contact stiffness, N/m.
    """

    k: float
    nu_a: float
    nu_b: float
    nu_c: float
    nu0: float
    nu_star: float
    chain_per_K: float
    inertia: float
    K: float

    def cubic(self, nu: float) -> float:
        """The collisional cubic's pressure at ``nu`` (Pa, not less its steady value)."""
        return self.k * (nu - self.nu_a) * (nu - self.nu_b) * (nu - self.nu_c)


def fig6_numbers(model) -> Fig6Numbers:
    """The :class:`Fig6Numbers` of a granosc fig. 6 model (a cubic, then a linear contact law)."""
    cubic, chain = model.laws
    a, b, c = (float(cubic.values[k]) for k in ("nu_a", "nu_b", "nu_c"))
    rho, T0, H0, d = (float(model.constant(k)) for k in ("rho_s", "T0", "H0", "d"))
    nu0 = float(model.nu0)
    return Fig6Numbers(
        k=rho * T0 * float(model.substitute(cubic.derived["C1"])),
        nu_a=a,
        nu_b=b,
        nu_c=c,
        nu0=nu0,
        nu_star=float(chain.values["nu_star"]),
        chain_per_K=3 * math.sqrt(2) * nu0 / (math.pi * d),
        inertia=rho * H0**2,
        K=float(chain.values["K"]),
    )


def fig6_rhs(model, K: float):
    """``rhs(t, y)`` of ``y = (nu1, w)`` for the fig. 6 model with stiffness ``K`` (N/m)."""
    f = fig6_numbers(model)
    k, a, b, c, nu0, nu_star, inertia = f.k, f.nu_a, f.nu_b, f.nu_c, f.nu0, f.nu_star, f.inertia
    kc = f.chain_per_K * K
    steady = f.cubic(nu0) + (kc * (nu0 - nu_star) if nu0 >= nu_star else 0.0)

    def rhs(t, y):  # the arithmetic inline: this is the hot loop of solve_ivp
        nu = nu0 + y[0]
        p = k * (nu - a) * (nu - b) * (nu - c) - steady
        if nu >= nu_star:
            p += kc * (nu - nu_star)
        return [y[1], -p / inertia]

    return rhs


def rate_maximum(t, y):
    """Event: the rate crosses zero downward (a maximum of nu)."""
    return y[1]


rate_maximum.direction = -1
