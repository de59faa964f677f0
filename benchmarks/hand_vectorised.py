"""A hand-written vectorised numpy reference for the fig. 6 orbits over an array of K.

The fig. 6 model (the paper's eq. 11) is a cubic ``p_c(nu) = k (nu - nu_a)(nu -
nu_b)(nu - nu_c)`` plus, for ``nu >= nu*``, linear chains ``kc (nu - nu*)``
with ``kc = 3 sqrt(2) nu0 K / (pi d)``; ``p1 = P(nu) - P(nu0)`` and
``d^2 nu/dt^2 = -p1 / I``, ``I = rho_s H0^2`` (numbers read off the granosc
model by :func:`hand_fig6.fig6_numbers`).  From the start ``a`` at rest (left
of ``nu*``, where ``p1 < 0``, so the orbit moves up and crosses the kink) this
computes, for N values of K at once:

- ``E - U`` exactly: on ``[a, nu*]`` the quartic ``G(x) = -(1/I) int_0^x p1``
  in ``x = nu - a``, on ``[nu*, b]`` the quartic about the kink in ``y = nu -
  nu*`` (positions kept as offsets from the start and the kink, never as
  absolute doubles near 0.6);
- the other turning point ``b = nu* + y_b`` by vectorised Newton on that
  quartic, started where it is guaranteed to the right of the root (``G`` is
  concave past the kink, checked, so Newton then descends monotonically);
- the period ``T = 2 int_a^b dnu / sqrt(2 (E - U))`` by fixed Gauss-Legendre
  nodes: on ``[a, nu*]`` with ``x = L1 u^2`` (``L1 = nu* - a``), which removes
  the inverse square root at ``a``; on ``[nu*, b]`` with ``b - nu = L2 cos^2
  phi`` (``L2 = y_b``), which removes it at ``b`` and also clusters nodes at the
  kink, where the quartic continued below ``nu*`` vanishes just past the end
  of the piece.  ``E - U`` is an exact polynomial about each turning point,
  ``G = x g(x)``, so the integrands ``1/sqrt(g)`` are smooth: no inner quadrature;
- an embedded error estimate: the same with half the nodes, ``|T_n - T_{n/2}| / T_n``.

Nothing is hoisted out of the per-orbit work because K only touches the chains
(piece 1 does not depend on K here, but would in a sweep of nu0 or C1): every
orbit's coefficients, turning point and both pieces are computed per orbit.

    python benchmarks/hand_vectorised.py [--points N] [--check M]

prints the time for N values of K (1e4 to 1e7 mg/d, geometric), the worst
embedded error estimate, and the worst relative difference in period and
amplitude against granosc's scalar exact path ``granosc.orbit`` on M points
(and against a 50-digit mpmath quadrature on a few).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np
from hand_fig6 import Fig6Numbers, fig6_numbers

#: Gauss-Legendre nodes on the piece from the start to the kink (``x = L1 u^2``).
NODES_START = 16
#: Gauss-Legendre nodes on the piece from the kink to the turning point (``b - nu = L2 cos^2 phi``).
NODES_KINK = 32
#: Orbits per block of the node matrices: (BLOCK x nodes) doubles stay in cache.
BLOCK = 2048
#: Orbits per chunk of the whole computation: its arrays of per-orbit coefficients stay in cache, and are
#: reused by the allocator instead of being mapped afresh (page faults) at every operation on 1e6 orbits.
CHUNK = 16384
#: Newton on the turning point stops when every step is below this, relative to ``y_b``.
NEWTON_RTOL = 4 * np.finfo(float).eps
#: Newton iterations at most (from the guaranteed start it takes about 5).
NEWTON_MAX = 50


@dataclass(frozen=True)
class Orbits:
    """The exact orbits of a batch, one entry per K (SI).

    Attributes
    ----------
    period : ndarray
        s.
    error : ndarray
        ``|T_n - T_{n/2}| / T_n``: the embedded error estimate of the period.
    past_kink : ndarray
        ``b - nu*``: the turning point as its offset from the kink.
    amplitude : ndarray
        ``(b - a) / 2``.
    newton_steps : int
        Newton iterations the batch took.
    """

    period: np.ndarray
    error: np.ndarray
    past_kink: np.ndarray
    amplitude: np.ndarray
    newton_steps: int

    @property
    def frequency_hz(self) -> np.ndarray:
        """``1 / period``, Hz."""
        return 1.0 / self.period


def cubic_about(f: Fig6Numbers, origin: float) -> np.ndarray:
    """The coefficients ``[c0, c1, c2, c3]`` of ``p_c(origin + x) - p_c(nu0)`` in ``x`` (Pa):
    built from the roots' offsets from ``origin`` (exact differences of nearby doubles)."""
    r1, r2, r3 = f.nu_a - origin, f.nu_b - origin, f.nu_c - origin
    c = f.k * np.array([-r1 * r2 * r3, r1 * r2 + r1 * r3 + r2 * r3, -(r1 + r2 + r3), 1.0])
    c[0] -= f.cubic(f.nu0)
    return c


def _legendre(n: int, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    return lo + (hi - lo) * (x + 1) / 2, w * (hi - lo) / 2


def _rules(n: int, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """The nodes of the n- and n/2-point rules side by side, and a (nodes x 2) weight matrix."""
    x1, w1 = _legendre(n, lo, hi)
    x2, w2 = _legendre(n // 2, lo, hi)
    weights = np.zeros((n + n // 2, 2))
    weights[:n, 0], weights[n:, 1] = w1, w2
    return np.concatenate([x1, x2]), weights


class Fig6Kernel:
    """The vectorised orbit of the fig. 6 model from ``start`` at rest, for arrays of K."""

    def __init__(self, f: Fig6Numbers, start: float, nodes_start: int = NODES_START, nodes_kink: int = NODES_KINK):
        if not (f.nu0 < f.nu_star and start < f.nu_star):
            raise ValueError(f"the reference needs nu0 = {f.nu0} and the start {start} below nu* = {f.nu_star}")
        self.f, self.start = f, start
        self.about_start = cubic_about(f, start)  # p1(start + x), x <= L1
        self.about_kink = cubic_about(f, f.nu_star)  # p1(nu* + y) without the chain's kc * y
        self.L1 = f.nu_star - start  # exact: nearby doubles
        if not self.about_start[0] < 0:
            raise ValueError(f"p1 at the start {start} is {self.about_start[0]} Pa: the orbit must move up to nu*")
        u, self.w_start = _rules(nodes_start, 0.0, 1.0)
        self.t_start = (u**2)[None, :] ** np.arange(4)[:, None]  # (4, nodes): (u^2)^k
        phi, w = _rules(nodes_kink, 0.0, np.pi / 2)
        self.w_kink = w * np.sin(phi)[:, None]
        self.t_kink = (np.cos(phi) ** 2)[None, :] ** np.arange(4)[:, None]  # (4, nodes): (cos^2 phi)^k

    def __call__(self, K: np.ndarray) -> Orbits:
        """The orbits for stiffnesses ``K`` (N/m, any shape flattened to one axis), :data:`CHUNK` at a time."""
        K = np.ravel(np.asarray(K, dtype=float))
        parts = [self._chunk(K[lo : lo + CHUNK]) for lo in range(0, K.size, CHUNK)]
        return Orbits(
            *(np.concatenate([getattr(p, k) for p in parts]) for k in ("period", "error", "past_kink", "amplitude")),
            newton_steps=max(p.newton_steps for p in parts),
        )

    def _chunk(self, K: np.ndarray) -> Orbits:
        n = K.size
        inv_i = 1.0 / self.f.inertia
        # -- per-orbit coefficients (arrays of K's length: no work shared between orbits)
        c = np.broadcast_to(self.about_start[:, None], (4, n)).copy()
        d = np.broadcast_to(self.about_kink[:, None], (4, n)).copy()
        d[1] += self.f.chain_per_K * K  # the chains, for nu >= nu*
        L1 = np.full(n, self.L1)
        # g(x) = G(x)/x on [a, nu*] in t = x/L1: q_k t^k, q_k = -c_k L1^k / ((k+1) I)
        q = np.empty((4, n))
        Lk = np.ones(n)
        for k in range(4):
            q[k] = -c[k] * Lk * (inv_i / (k + 1))
            Lk = Lk * L1
        g_kink = L1 * (q[0] + q[1] + q[2] + q[3])  # E - U at the kink, > 0 (the orbit crosses it)
        if not np.all(g_kink > 0):
            raise ValueError("an orbit turns before the kink: not the case this reference computes")
        # -- the turning point past the kink: G(y) = g_kink - y (d0 + d1 y/2 + d2 y^2/3 + d3 y^3/4) / I
        #    is concave where p1' = d1 + 2 d2 y + 3 d3 y^2 > 0; its least value over y >= 0 is m
        m = np.where(d[2] >= 0, d[1], d[1] - d[2] ** 2 / (3 * d[3]))
        if not np.all(m > 0):
            raise ValueError("p1 is not increasing past the kink for some K: the turning point is not unique")
        # G <= g_kink - d0 y / I - m y^2 / (2 I): the root of that bound lies right of b
        disc = np.sqrt(d[0] ** 2 + 2 * m * self.f.inertia * g_kink)
        y = np.where(d[0] < 0, (disc - d[0]) / m, 2 * self.f.inertia * g_kink / (disc + d[0]))
        a1, a2, a3 = d[1] / 2, d[2] / 3, d[3] / 4
        for steps in range(1, NEWTON_MAX + 1):  # noqa: B007 (the count, read after the loop)
            G = g_kink - y * (d[0] + y * (a1 + y * (a2 + y * a3))) * inv_i
            dG = -(d[0] + y * (d[1] + y * (d[2] + y * d[3]))) * inv_i
            step = G / dG
            y = y - step
            if np.all(np.abs(step) <= NEWTON_RTOL * y):
                break
        else:
            raise ValueError("Newton on the turning point did not converge")
        L2 = y
        # p1(b + z) = f0 + f1 z + f2 z^2 + f3 z^3 (Taylor shift of d by y_b)
        f0 = d[0] + y * (d[1] + y * (d[2] + y * d[3]))
        f1 = d[1] + y * (2 * d[2] + 3 * y * d[3])
        f2 = d[2] + 3 * y * d[3]
        f3 = d[3]
        # h(v) = G(b - v)/v in s = v/L2: r_k s^k, r_k = (-1)^k f_k L2^k / ((k+1) I)
        r = np.empty((4, n))
        r[0] = f0 * inv_i
        r[1] = -f1 * L2 * (inv_i / 2)
        r[2] = f2 * L2**2 * (inv_i / 3)
        r[3] = -f3 * L2**3 * (inv_i / 4)
        # -- the two pieces by Gauss-Legendre, block by block: the (orbits x nodes) matrices stay in cache
        halves = np.empty((n, 2))
        for lo in range(0, n, BLOCK):
            hi = min(lo + BLOCK, n)
            gs = q[:, lo:hi].T @ self.t_start  # g at the nodes
            np.sqrt(gs, out=gs)
            np.reciprocal(gs, out=gs)
            one = (gs @ self.w_start) * np.sqrt(2 * L1[lo:hi])[:, None]
            hs = r[:, lo:hi].T @ self.t_kink  # h at the nodes
            np.sqrt(hs, out=hs)
            np.reciprocal(hs, out=hs)
            two = (hs @ self.w_kink) * np.sqrt(2 * L2[lo:hi])[:, None]
            halves[lo:hi] = one + two
        period = 2 * halves[:, 0]
        error = np.abs(halves[:, 0] - halves[:, 1]) / halves[:, 0]
        return Orbits(period=period, error=error, past_kink=L2, amplitude=(L1 + L2) / 2, newton_steps=steps)


def mpmath_period(f: Fig6Numbers, start: float, K: float, digits: int = 50) -> tuple[float, float]:
    """Period (s) and amplitude of one orbit by mpmath at ``digits`` digits: the
    turning point by findroot on the exact quartic, the period by tanh-sinh
    quadrature of ``1/sqrt(2 (E - U))`` split at the kink (the doubles read off
    the model taken as exact)."""
    import mpmath as mp

    with mp.workdps(digits):
        k, na, nb, nc, n0, ns = (mp.mpf(v) for v in (f.k, f.nu_a, f.nu_b, f.nu_c, f.nu0, f.nu_star))
        a, inertia, kc = mp.mpf(start), mp.mpf(f.inertia), mp.mpf(f.chain_per_K) * mp.mpf(K)

        def cubic_integral(x):  # int_a^x k (s - na)(s - nb)(s - nc) - p_c(n0) ds, exact polynomial
            def prim(s):
                return (
                    k
                    * (
                        s**4 / 4
                        - (na + nb + nc) * s**3 / 3
                        + (na * nb + na * nc + nb * nc) * s**2 / 2
                        - na * nb * nc * s
                    )
                    - k * (n0 - na) * (n0 - nb) * (n0 - nc) * s
                )

            return prim(x) - prim(a)

        def gap(x):  # E - U
            chain = kc * (x - ns) ** 2 / 2 if x > ns else 0
            return -(cubic_integral(x) + chain) / inertia

        b = mp.findroot(gap, (ns + mp.mpf("1e-12"), mp.mpf(f.nu_c)), solver="anderson")
        b = mp.findroot(gap, b)  # polish

        def rate(x):  # tanh-sinh puts nodes within 1e-50 of the ends, where the gap rounds to zero
            g = gap(x)
            return 1 / mp.sqrt(2 * g) if g > 0 else mp.mpf(0)

        half = mp.quad(rate, [a, ns, b])
        return float(2 * half), float((b - a) / 2)


def _sample_K(model, points: int) -> np.ndarray:
    mg_d = float(model.laws[1].values["K"]) / 2e5  # the scenario's K is 2e5 mg/d
    return np.geomspace(1e4, 1e7, points) * mg_d


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1_000_000, help="values of K (default 1e6)")
    parser.add_argument("--check", type=int, default=20, help="points checked against granosc.orbit")
    parser.add_argument("--mpmath", type=int, default=3, help="points checked against mpmath (50 digits)")
    args = parser.parse_args()

    import granosc

    mf = granosc.scenario_model("fig6")
    model, start = mf.model, mf.initial.nu
    kernel = Fig6Kernel(fig6_numbers(model), start)
    K = _sample_K(model, args.points)
    kernel(K[:10])  # warm up
    t = time.perf_counter()
    out = kernel(K)
    elapsed = time.perf_counter() - t
    print(
        f"hand-written vectorised fig6, {args.points} values of K (1e4 to 1e7 mg/d): {elapsed:.3f} s, "
        f"{elapsed / args.points * 1e9:.0f} ns per orbit, {out.newton_steps} Newton steps, "
        f"{NODES_START}+{NODES_KINK} nodes"
    )
    print(f"worst embedded error estimate |T_n - T_n/2| / T_n: {out.error.max():.1e}")
    print(
        f"frequency from {out.frequency_hz[0]:.6g} Hz to {out.frequency_hz[-1]:.6g} Hz, "
        f"b - nu* from {out.past_kink.min():.3g} to {out.past_kink.max():.3g}"
    )
    idx = np.unique(np.linspace(0, args.points - 1, args.check).astype(int))
    granosc_period = {}
    worst_a = 0.0
    for i in idx:
        ob = granosc.orbit(model.with_parameter("K", float(K[i])), start)
        granosc_period[i] = ob.period
        worst_a = max(worst_a, abs(out.amplitude[i] / ob.amplitude - 1))
    gaps = {i: abs(out.period[i] / T - 1) for i, T in granosc_period.items()}
    worst = max(gaps, key=gaps.get)
    print(
        f"against granosc.orbit (scalar exact path) on {len(idx)} points: worst |T/T_granosc - 1| = "
        f"{gaps[worst]:.1e} (K = {K[worst]:.6g} N/m), worst |A/A_granosc - 1| = {worst_a:.1e}"
    )
    if args.mpmath:
        # 50 digits on a few points and on the worst one above: which side is right
        f = fig6_numbers(model)
        picks = sorted({*np.linspace(0, args.points - 1, args.mpmath).astype(int).tolist(), int(worst)})
        worst_t = worst_a = worst_g = 0.0
        for i in picks:
            T, A = mpmath_period(f, start, float(K[i]))
            T_g = granosc_period.get(i) or granosc.orbit(model.with_parameter("K", float(K[i])), start).period
            worst_t = max(worst_t, abs(out.period[i] / T - 1))
            worst_a = max(worst_a, abs(out.amplitude[i] / A - 1))
            worst_g = max(worst_g, abs(T_g / T - 1))
        print(
            f"against mpmath (50 digits) on {len(picks)} points: worst |T/T_mp - 1| = {worst_t:.1e}, "
            f"worst |A/A_mp - 1| = {worst_a:.1e}; granosc.orbit there: worst |T/T_mp - 1| = {worst_g:.1e}"
        )


if __name__ == "__main__":
    main()
