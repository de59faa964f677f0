"""Quadrature rules for integrands that are smooth on pieces, with weak end singularities.

The integrals of an orbit analysis (``E - U`` from a turning point, the
period) are smooth between law edges, but a piece may end on an edge where
the integrand has a half-integer power (a Hertz chain's
``(nu - nu_star)^(3/2)``) or on a turning point.  Gauss-Legendre after the
smoothstep map ``x = 3 tau^2 - 2 tau^3`` (:func:`smoothstep_rule`) clusters
its nodes at both ends and integrates such pieces to full accuracy;
:func:`integral_from` strings pieces together across break points, and
:func:`peak_integral` resolves a sharp interior peak.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable

import numpy as np

__all__ = ["GAUSS_NODES", "THETA_NODES", "smoothstep_rule", "smoothstep_integral", "integral_from", "peak_integral"]

#: Nodes per smooth piece when integrating p1 for ``E - U`` (:func:`integral_from`).
GAUSS_NODES = 16
#: Nodes in theta per smooth piece of the period integral; the error estimate
#: is the change from half as many.
THETA_NODES = 64


@functools.cache
def smoothstep_rule(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on [0, 1]: ``n``-point Gauss-Legendre after ``x = 3 tau^2 - 2 tau^3``.

    The nodes cluster at both ends, so a piece that ends on a law edge where
    the integrand has a half-integer power (a Hertz chain's
    ``(nu - nu_star)^(3/2)``) or a turning point is integrated to full
    accuracy.  Polynomials in ``x`` up to degree ``(2n - 3) // 3`` are
    integrated exactly (the map makes them degree ``3k + 2`` in ``tau``).
    The arrays are shared between callers, hence read-only.
    """
    x, w = np.polynomial.legendre.leggauss(n)
    tau, wt = 0.5 * (1.0 + x), 0.5 * w
    nodes, weights = 3 * tau**2 - 2 * tau**3, wt * 6 * tau * (1 - tau)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def smoothstep_integral(f: Callable[[np.ndarray], np.ndarray], lower: float, upper: float, n: int) -> float:
    """``int_lower^upper f`` by the ``n``-point :func:`smoothstep_rule` (``f`` takes arrays)."""
    nodes, weights = smoothstep_rule(n)
    return (upper - lower) * float(np.dot(weights, f(lower + (upper - lower) * nodes)))


def integral_from(
    f: Callable[[np.ndarray], np.ndarray],
    start: float,
    delta,
    breaks: Iterable[float],
    n: int = GAUSS_NODES,
    offset: float = 0.0,
) -> np.ndarray:
    """``int_s^{s + delta} f(x) dx``, ``s = start + offset``, for each of an array ``delta``
    (all of one sign).

    The path is cut at the ``breaks`` it crosses (where ``f`` is not smooth),
    so every piece is integrated by :func:`smoothstep_rule` on a smooth
    stretch; the integrals up to each break are shared by all ``delta``.
    ``delta`` is used as given, never rebuilt from a rounded ``start + delta``,
    so an integral over a short distance keeps its relative accuracy; where
    ``f`` has an ``about(base, y)`` (:func:`granosc.numeric.compile.about`) it
    is evaluated at each node as an offset from the piece's start, so a
    stiff law on a short piece keeps it too.  ``offset`` (small: a turning
    point's correction below an ulp of ``start``) moves the start by less
    than a double near ``start`` can, exactly.
    """
    nodes, weights = smoothstep_rule(n)
    delta = np.asarray(delta, dtype=float)
    sign = 1.0 if np.all(delta >= 0) else -1.0
    beyond = sorted((e for e in breaks if ((e - start) - offset) * sign > 0), key=lambda e: abs(e - start))
    # f at base + y: through f.about(base, y) where f has one, which keeps the digits of the offsets
    # y (a node rounded into base + y near 0.6 is 1e-16 off, 1e-9 of a piece of 1e-7 past a kink)
    at = getattr(f, "about", None)

    def values(base, y):
        return np.asarray(at(base, y) if at is not None else f(base + y), dtype=float)

    # the integral from the start to each break (the first piece from the start's offset)
    cumulative, lead = [0.0], offset
    for u, v in zip([start, *beyond], beyond, strict=False):
        width = (v - u) - lead
        cumulative.append(cumulative[-1] + width * float(np.dot(weights, values(u, lead + width * nodes))))
        lead = 0.0
    reach = np.array([0.0] + [abs((e - start) - offset) for e in beyond])  # each break's distance
    k = np.searchsorted(reach, np.abs(delta), side="left") - 1
    k = np.clip(k, 0, len(reach) - 1)
    base = np.array([start, *beyond])[k]
    width = delta - sign * reach[k]
    ys = np.where(k == 0, offset, 0.0)[:, None] + width[:, None] * nodes[None, :]
    bases = np.broadcast_to(base[:, None], ys.shape)
    pieces = width * (values(bases.ravel(), ys.ravel()).reshape(ys.shape) @ weights)
    return np.array(cumulative)[k] + pieces


def peak_integral(
    f: Callable[[np.ndarray], np.ndarray], peak: float, side: float, length: float, width: float, n: int
) -> float:
    """``int f`` from ``peak`` over ``length`` on ``side`` (``+1`` or ``-1``) of it, for
    ``f`` peaked there like ``1/sqrt(width^2 + (x - peak)^2)``.

    ``x = peak + side * width * sinh(z)`` makes such a peak smooth in ``z``;
    ``z`` is integrated by the ``n``-point :func:`smoothstep_rule`.
    """
    nodes, weights = smoothstep_rule(n)
    zmax = math.asinh(length / width)
    z = zmax * nodes
    x = peak + side * width * np.sinh(z)
    return zmax * float(np.dot(weights, f(x) * width * np.cosh(z)))
