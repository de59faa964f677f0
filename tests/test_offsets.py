"""Volume fractions as offsets from an edge or a turning point (issue 10): the
compiled ``p1`` of a numeric model keeps its relative accuracy next to a law's
edge (:func:`granosc.numeric.compile.compile_expression` with ``offsets``, the
``about`` of :attr:`CompiledModel.p1_field`), and the integral of a stiff law
over a short piece past an edge, from a start moved by less than an ulp
(:func:`granosc.numeric.quadrature.integral_from`), keeps it too; each against
a 50-digit mpmath evaluation of the same exact formula.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc import symbols
from granosc.numeric.compile import about, compile_expression, compiled
from granosc.numeric.quadrature import integral_from

from .conftest import D, G, H0, PHI, RHO, ROOTS

NU_STAR = 0.6009  # fig. 6's chain edge moved to a value that is not a short binary fraction


def hertz_model(nu_star: float = NU_STAR):
    """fig. 6's cubic with quartz Hertz chains (44 GPa, psi = 0.08) past ``nu_star``."""
    cubic = granosc.scenario_model("fig6").model.laws[0]
    layer = granosc.Layer(d=D, rho_s=RHO, g=G, phi=PHI, H0=H0, nu0=ROOTS[1])
    return granosc.Model(cubic + granosc.law("hertz_nonlinear", G=44e9, psi=0.08, nu_star=nu_star), layer)


def mp_value(expr, x) -> mpmath.mpf:
    """``expr`` (exact rationals) at the float ``x`` taken exactly, to 50 digits."""
    with mpmath.workdps(50):
        return mpmath.mpf(sp.N(expr.xreplace({symbols.nu: sp.Rational(x)}), 50))


def relative(value: float, ref: mpmath.mpf) -> float:
    return float(abs((mpmath.mpf(value) - ref) / ref))


@pytest.mark.parametrize("past", [1e-5, 1e-7, 1e-9, 1e-11])
def test_offset_form_keeps_the_digits_of_a_three_halves_power_next_to_its_edge(past):
    """``(6 (nu - nu*))^(3/2)``, distributed by sympy into ``(6 nu - 6 nu*)^(3/2)``,
    loses ``1e-15/(nu - nu*)`` without the offset form (5.6e-12 at 1e-5 past
    ``nu*``, 1e-9 at 1e-7); with it, a few ulps."""
    branch = hertz_model().branches[1]
    x = NU_STAR + past
    ref = mp_value(branch.p1_exact, x)
    assert relative(compile_expression(branch.p1_exact, offsets=True)(x), ref) <= 1e-14
    if past in (1e-5, 1e-7):  # the loss the offsets remove is real (so this test can fail)
        assert relative(compile_expression(branch.p1_exact)(x), ref) > 1e-12


def test_the_compiled_model_evaluates_offsets_from_an_edge_exactly():
    """``p1_field.about(nu*, y)`` takes ``nu* + y`` with ``y`` as given: on the Hertz
    branch at offsets far below an ulp of 0.6, ``p1`` follows the law's 3/2 power
    (``p1(nu*) ~ p1_cubic(nu*)``, then ``+ c y^(3/2)``)."""
    model = hertz_model()
    field = compiled(model).p1_field
    branch = model.branches[1]
    ys = np.array([1e-19, 1e-18, 1e-17, 1e-13])
    got = field.about(NU_STAR, ys)
    with mpmath.workdps(50):
        exact = sp.lambdify(symbols.nu, branch.p1_exact, "mpmath")
        refs = [exact(mpmath.mpf(NU_STAR) + mpmath.mpf(float(y))) for y in ys]
    assert all(relative(g, r) <= 1e-14 for g, r in zip(got, refs, strict=True))
    # rounded into nu* + y they would all be p1 at nu* or one ulp past it
    assert len(set(field(NU_STAR + ys).tolist())) <= 2 < len(set(got.tolist()))


def test_about_falls_back_to_the_sum_for_a_plain_function():
    assert about(np.sin, 0.5, np.array([0.0, 0.25])).tolist() == np.sin([0.5, 0.75]).tolist()


@settings(max_examples=20, deadline=None, derandomize=True)
@given(k=st.floats(1e3, 1e9), length=st.floats(1e-10, 1e-5), shift=st.floats(-60.0, 60.0))
def test_integral_of_a_stiff_law_past_an_edge_from_a_sub_ulp_start(k, length, shift):
    """``int p1`` for a linear chain ``k (nu - nu*)`` plus a constant, across ``nu*``,
    from a start ``start + offset`` with ``offset`` a fraction of an ulp: exact for
    a polynomial, so it must equal the closed form to rounding (relative to the
    integral of ``|p1|``), whatever the stiffness and the length."""
    edge = NU_STAR
    start = edge - 0.25 * length
    offset = shift * 1e-18

    def p1(x):
        x = np.asarray(x, dtype=float)
        return np.where(x < edge, -1.0, -1.0 + k * (x - edge))

    p1.about = lambda base, y: np.where(base + y < edge, -1.0, -1.0 + k * ((base - edge) + y))
    got = integral_from(p1, start, np.array([length]), (edge,), offset=offset)[0]
    with mpmath.workdps(50):
        s = mpmath.mpf(start) + mpmath.mpf(offset)
        e = s + mpmath.mpf(length)
        below = -(mpmath.mpf(edge) - s)
        above = -(e - mpmath.mpf(edge)) + k * (e - mpmath.mpf(edge)) ** 2 / 2
        ref = below + above
        scale = mpmath.mpf(length) + k * (e - mpmath.mpf(edge)) ** 2 / 2
    assert abs(mpmath.mpf(got) - ref) <= 64 * np.finfo(float).eps * scale


def test_a_hertz_orbit_by_its_stiff_end_is_exact():
    """The orbit from 0.6007 at rest turns 2.2e-6 past a quartz Hertz ``nu* = 0.6009``,
    where ``p1 = 236 Pa``: its period to 1e-12 of the 50-digit reference (it was 4.5e-12
    off, the turning point taken as a rounded double and ``p1`` as sympy distributed it)."""
    from .mpref import reference_orbit

    model = hertz_model()
    o = granosc.orbit(model, 0.6007)
    r = reference_orbit(model, 0.6007)
    assert relative(o.period, r.period) <= 1e-12
    assert relative(o.amplitude, r.amplitude) <= 1e-12
    assert math.isclose(o.nu_max, float(r.nu_max), rel_tol=0, abs_tol=2.3e-16)


def test_the_offset_form_compiles_to_the_same_bits_whatever_the_hash_seed():
    # the offsets were found in the order of a set of sympy Adds: the compiled code's order of
    # summation, so its last bits, changed with PYTHONHASHSEED (the example plugin's integrated orbit
    # moved by 4e-10 from run to run)
    import subprocess
    import sys

    code = (
        "import numpy as np, sympy as sp\n"
        "from granosc import symbols\n"
        "from granosc.numeric.compile import compile_expression\n"
        "nu = symbols.nu\n"
        "e = sp.Float('2.5e4') * (nu - sp.Float('0.6009335')) ** sp.Rational(3, 2) / (1 - sp.Float('0.6009335'))"
        " + sp.Float('1.2e3') * (2 * nu - sp.Float('1.2')) ** 2 * (3 * nu - sp.Float('1.7')) "
        "+ sp.Float('7.7') * (5 * nu - sp.Float('3.1')) ** 3\n"
        "f = compile_expression(sp.diff(e, nu), offsets=True)\n"
        "x = np.linspace(0.6009336, 0.6021, 9)\n"
        "print(' '.join(float(v).hex() for v in f(x)))\n"
    )
    outputs = set()
    for seed in ("1", "2", "3", "4", "5", "6"):
        env = {**__import__("os").environ, "PYTHONHASHSEED": seed}
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
        outputs.add(done.stdout)
    assert len(outputs) == 1, outputs
