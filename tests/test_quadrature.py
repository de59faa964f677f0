"""The quadrature rules of the orbit analyses (granosc.numeric.quadrature)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granosc.numeric.quadrature import (
    GAUSS_NODES,
    THETA_NODES,
    integral_from,
    peak_integral,
    smoothstep_integral,
    smoothstep_rule,
)

EPS = np.finfo(float).eps


def exact_degree(n: int) -> int:
    # x^k becomes a polynomial of degree 3k + 2 in tau; n-point Gauss-Legendre is exact to 2n - 1
    return (2 * n - 3) // 3


@pytest.mark.parametrize("n", [4, 8, GAUSS_NODES, THETA_NODES // 2, THETA_NODES])
def test_smoothstep_rule_is_exact_for_polynomials_to_its_degree(n):
    nodes, weights = smoothstep_rule(n)
    assert np.all((nodes > 0) & (nodes < 1)) and np.all(weights > 0)
    assert np.all(np.diff(nodes) > 0)
    for k in range(exact_degree(n) + 1):
        assert float(np.dot(weights, nodes**k)) == pytest.approx(1.0 / (k + 1), rel=64 * EPS, abs=0), k


def test_smoothstep_rule_is_not_exact_beyond_its_degree():
    # the degree is what it should be, not more: 4 nodes take x (degree 1) but not x^2
    nodes, weights = smoothstep_rule(4)
    assert exact_degree(4) == 1
    assert abs(float(np.dot(weights, nodes**2)) - 1.0 / 3.0) > 1e-6


@pytest.mark.parametrize("n", [GAUSS_NODES, THETA_NODES])
def test_smoothstep_rule_integrates_half_integer_powers_at_either_end(n):
    # a Hertz chain's (nu - nu_star)^(3/2) at a law edge: full accuracy on [0, 1]
    nodes, weights = smoothstep_rule(n)
    assert float(np.dot(weights, nodes**1.5)) == pytest.approx(0.4, rel=8 * EPS, abs=0)
    assert float(np.dot(weights, (1.0 - nodes) ** 1.5)) == pytest.approx(0.4, rel=8 * EPS, abs=0)
    # and the inverse square root of a simple turning point, after the map
    assert float(np.dot(weights, nodes**-0.5)) == pytest.approx(2.0, rel=1e-12, abs=0)


def test_plain_gauss_legendre_does_not_do_that():
    # why the map: plain 16-point Gauss-Legendre loses digits on x^(3/2)
    x, w = np.polynomial.legendre.leggauss(GAUSS_NODES)
    plain = float(np.dot(0.5 * w, (0.5 * (1 + x)) ** 1.5))
    assert abs(plain - 0.4) > 1e3 * EPS


def test_smoothstep_rule_is_shared_and_read_only():
    nodes, weights = smoothstep_rule(GAUSS_NODES)
    assert smoothstep_rule(GAUSS_NODES)[0] is nodes
    with pytest.raises(ValueError):
        nodes[0] = 0.0
    with pytest.raises(ValueError):
        weights[0] = 0.0


def test_smoothstep_integral_on_an_interval():
    assert smoothstep_integral(np.cos, 0.0, 1.0, GAUSS_NODES) == pytest.approx(math.sin(1.0), rel=4 * EPS)
    # reversed limits change the sign
    assert smoothstep_integral(np.cos, 1.0, 0.0, GAUSS_NODES) == pytest.approx(-math.sin(1.0), rel=4 * EPS)


def kinked(x):
    # smooth on either side of 0.3, with a (x - 0.3)^(3/2) onset above it
    x = np.asarray(x, dtype=float)
    return np.cos(x) + np.where(x > 0.3, np.abs(x - 0.3) ** 1.5, 0.0)


def kinked_integral(lo, hi):
    def primitive(x):
        return math.sin(x) + (0.4 * (x - 0.3) ** 2.5 if x > 0.3 else 0.0)

    return primitive(hi) - primitive(lo)


@pytest.mark.parametrize("start, sign", [(0.1, 1.0), (0.9, -1.0)])
def test_integral_from_cuts_at_the_breaks(start, sign):
    deltas = sign * np.array([0.0, 1e-9, 0.05, 0.2, 0.5, 0.8])
    got = integral_from(kinked, start, deltas, breaks=[0.3, 5.0])
    want = [kinked_integral(start, start + d) for d in deltas]
    assert got.shape == deltas.shape
    assert got[0] == 0.0
    np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-16)


def test_integral_from_keeps_relative_accuracy_over_short_distances():
    # delta is used as given: a tiny step from a large start keeps its digits
    start, delta = 0.6009335, 3e-13
    got = float(integral_from(np.cos, start, np.array([delta]), breaks=[])[0])
    assert got == pytest.approx(math.cos(start) * delta, rel=1e-12)


def test_peak_integral_resolves_a_narrow_peak():
    width = 1e-6

    def peaked(x):
        return 1.0 / np.sqrt(width**2 + x**2)

    exact = math.asinh(1.0 / width)  # int_0^1 dx / sqrt(w^2 + x^2)
    assert peak_integral(peaked, 0.0, 1.0, 1.0, width, THETA_NODES) == pytest.approx(exact, rel=1e-13)
    # the other side, to the left of a peak at 1
    left = peak_integral(lambda x: peaked(x - 1.0), 1.0, -1.0, 1.0, width, THETA_NODES)
    assert left == pytest.approx(exact, rel=1e-13)
    # where fixed nodes on x fail
    assert abs(smoothstep_integral(peaked, 0.0, 1.0, THETA_NODES) - exact) > 1e-3 * exact
