"""The oscillator solver against the exact orbit analysis, energy, events and errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc.analysis.orbits import orbit
from granosc.analysis.oscillator import solve
from granosc.numeric.compile import compiled

from .conftest import C1, D, G, H0, RHO, ROOTS

MG_D = RHO * math.pi * D**3 / 6 * G / D
NU_STAR = 0.600933520587
START = 0.600700140441  # 75 % of the way from nu_b to nu_star


def models(layer):
    a, b, c = ROOTS
    cubic = granosc.law("cubic", nu_a=a, nu_b=b, nu_c=c, C1=C1)
    return {
        "cubic": (granosc.Model(cubic, layer), 0.5665),
        "linear_contact": (
            granosc.Model(cubic + granosc.law("linear_contact", K=2e5 * MG_D, nu_star=NU_STAR), layer),
            START,
        ),
        "hertz_nonlinear": (
            granosc.Model(cubic + granosc.law("hertz_nonlinear", G=1e8, psi=0.2, nu_star=NU_STAR), layer),
            START,
        ),
    }


@pytest.mark.parametrize("which", ["cubic", "linear_contact", "hertz_nonlinear"])
def test_energy_and_period_against_quadrature(which, layer):
    model, start = models(layer)[which]
    tr = solve(model, nu=start, periods=8, rtol=1e-11)
    assert tr.energy_drift < 1e-8
    assert tr.exact.kind == "periodic"
    assert abs(tr.period_relative_difference) < 1e-6
    assert tr.amplitude == pytest.approx(tr.exact.amplitude, rel=1e-6)
    assert tr.nu_min == pytest.approx(tr.exact.nu_min, abs=1e-9)
    assert tr.nu_max == pytest.approx(tr.exact.nu_max, abs=1e-9)
    if which != "cubic":
        # the orbit crosses the chain edge twice per period
        ((name, count),) = tr.crossings.items()
        assert name.endswith("lower edge") and count in (16, 17)


def test_energy_independently_of_recorded_potential(layer):
    # energy from a hand-integrated potential of the cubic, not granosc's U
    model, start = models(layer)["cubic"]
    tr = solve(model, nu=start, periods=3, rtol=1e-11)
    a, b, c = ROOTS
    T0 = float(model.constant("T0"))
    k = RHO * T0 * C1 / (RHO * H0**2)

    # U(nu) = int_b^nu k (s - a)(s - b)(s - c) ds in u = nu - b (nu0 = b), well conditioned
    def F(u):
        return k * (u**4 / 4 + (2 * b - a - c) * u**3 / 3 + (b - a) * (b - c) * u**2 / 2)

    E = 0.5 * tr.rate**2 + F(tr.nu - b)
    assert np.max(np.abs(E - E[0])) / np.max(0.5 * tr.rate**2) < 1e-8


@pytest.mark.parametrize("amplitude", [1e-3, 3e-4, 1e-4])
def test_small_amplitude_period_tends_to_linear(amplitude, layer):
    model, _ = models(layer)["cubic"]
    centre = model.equilibria().nearest(ROOTS[0])
    linear = 2 * math.pi / centre.omega
    tr = solve(model, nu=ROOTS[0] + amplitude, periods=4, rtol=1e-11)
    rel = tr.period / linear - 1
    # anharmonic correction of a cubic force: second order in the amplitude
    assert abs(rel) < 600 * amplitude**2
    assert abs(tr.exact.period / linear - 1) < 600 * amplitude**2


def test_small_amplitude_correction_is_quadratic(layer):
    model, _ = models(layer)["cubic"]
    linear = 2 * math.pi / model.equilibria().nearest(ROOTS[0]).omega
    r1 = orbit(model, ROOTS[0] + 1e-4).period / linear - 1
    r2 = orbit(model, ROOTS[0] + 2e-4).period / linear - 1
    assert r2 / r1 == pytest.approx(4.0, rel=2e-2)


def test_no_step_straddles_the_chain_edge(layer):
    model, start = models(layer)["linear_contact"]
    tr = solve(model, nu=start, periods=5, rtol=1e-10)
    side = np.sign(tr.nu - NU_STAR)
    for k in range(1, len(tr.t)):
        if tr.nu[k] == NU_STAR or tr.nu[k - 1] == NU_STAR:
            continue  # a step that starts or ends on the edge
        assert side[k] == side[k - 1], f"step {k} goes from {tr.nu[k - 1]} to {tr.nu[k]} across nu_star"
    # points integrated above the edge were integrated on the contact branch
    branch_of = np.where(tr.nu > NU_STAR, 1, 0)
    integrated = tr.branch[1:]
    assert np.all((integrated == branch_of[1:]) | (tr.nu[1:] == NU_STAR))


def test_results_do_not_change_with_max_step(layer):
    model, start = models(layer)["linear_contact"]
    loose = solve(model, nu=start, periods=5, rtol=1e-11)
    tight = solve(model, nu=start, periods=5, rtol=1e-11, max_step=loose.exact.period / 200)
    assert tight.steps > loose.steps
    assert tight.period == pytest.approx(loose.period, rel=1e-8)
    assert tight.amplitude == pytest.approx(loose.amplitude, rel=1e-8)
    assert tight.crossings == loose.crossings


def test_implicit_method_agrees(layer):
    model, start = models(layer)["linear_contact"]
    radau = solve(model, nu=start, periods=3, rtol=1e-9, method="Radau")
    assert abs(radau.period_relative_difference) < 1e-5


def test_samples_and_csv(layer, tmp_path):
    model, start = models(layer)["linear_contact"]
    tr = solve(model, nu=start, periods=2, rtol=1e-10, samples=501)
    assert len(tr.sample_t) == 501 and np.all(np.isfinite(tr.sample_nu))
    assert tr.sample_nu[0] == pytest.approx(start, abs=1e-14)
    assert tr.sample_nu.min() >= tr.exact.nu_min - 1e-9 and tr.sample_nu.max() <= tr.exact.nu_max + 1e-9
    path = tmp_path / "orbit.csv"
    tr.write_csv(path)
    rows = path.read_text().splitlines()
    assert rows[0] == "t_s,nu,nu1,rate_per_s" and len(rows) == 502
    assert float(rows[1].split(",")[2]) == pytest.approx(start - 0.6, abs=1e-14)


def test_separatrix_and_unbounded_orbits(layer):
    model, _ = models(layer)["cubic"]
    a, b, _c = ROOTS
    # at rest a hair beside the saddle: the orbit hugs the separatrix
    near = orbit(model, b - 1e-7)
    assert near.kind == "periodic" and near.near_separatrix and near.period > 4 * orbit(model, a + 1e-3).period
    # on the saddle with a kick that just reaches it again: separatrix, unbounded period
    U = compiled(model).potential
    assert orbit(model, b, 0.0).kind == "equilibrium"
    # start left of nu_a with the energy of the saddle (U = U(nu_b)): the far turning point is the saddle
    from scipy.optimize import brentq

    left = brentq(lambda z: float(U(z)) - float(U(b)), 0.45, a)
    sep = orbit(model, left)
    assert sep.kind == "separatrix" and math.isinf(sep.period)
    # kicked hard enough to climb out of the physical range: unbounded
    kick = 1.1 * math.sqrt(2 * (float(U(1e-9)) - float(U(a))))
    esc = orbit(model, a, rate=-kick)
    assert esc.kind == "unbounded" and esc.nu_min is None
    assert orbit(model, a, rate=-0.9 * kick).nu_min is not None  # turns before nu = 0 (escapes above nu = 1)
    with pytest.raises(granosc.ParameterError, match="bounded periodic orbit"):
        solve(model, nu=a, rate=-kick, periods=2)
    with pytest.raises(granosc.AnalysisError, match="left the physical range"):
        solve(model, nu=a, rate=-kick, duration=1.0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(nu=0.6005), "duration"),
        (dict(nu=0.6005, duration=1.0, periods=2), "not both"),
        (dict(nu=1.2, duration=1.0), "outside the physical range"),
        (dict(nu=0.6005, nu1=0.0, duration=1.0), "not both"),
        (dict(nu=0.6005, duration=-1.0), "duration"),
        (dict(nu=0.6005, duration=1.0, rtol=2.0), "rtol"),
        (dict(nu=0.6005, duration=1.0, method="Euler"), "method"),
        (dict(nu=0.6005, duration=1.0, max_step=0.0), "max_step"),
        (dict(nu=0.6005, periods=-1), "periods"),
    ],
)
def test_bad_solver_arguments(kwargs, message, layer):
    model, _ = models(layer)["linear_contact"]
    with pytest.raises(granosc.ParameterError, match=message):
        solve(model, **kwargs)


def test_fixed_node_quadrature_against_adaptive(layer):
    # the period integral by fixed Gauss-Legendre nodes equals scipy's adaptive quad
    import warnings

    from scipy import integrate as si

    from granosc.analysis.orbits import OrbitProblem
    from granosc.analysis.orbits import energy_gap as _gap

    for which in ("cubic", "linear_contact", "hertz_nonlinear"):
        model, start = models(layer)[which]
        ob = orbit(model, start)
        prob = OrbitProblem.of_model(model)
        a, b = ob.nu_min, ob.nu_max
        m, r = 0.5 * (a + b), 0.5 * (b - a)

        def f(th):
            # called only within this iteration (by quad below): the loop's a, b, r, prob, ob are this orbit's
            t, delta = (a, 2 * r * np.sin(th / 2) ** 2) if th <= np.pi / 2 else (b, -2 * r * np.cos(th / 2) ** 2)  # noqa: B023
            gap = _gap(prob.p1, prob.inertia, t, np.array([delta]), ob.edges_inside)[0]  # noqa: B023
            return r * np.sin(th) / np.sqrt(2 * gap) if gap > 0 else 0.0  # noqa: B023

        pts = [np.pi / 2] + [float(np.arccos((m - e) / r)) for e in ob.edges_inside]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref, _ = si.quad(f, 0, np.pi, points=pts, limit=500, epsabs=0, epsrel=1e-13)
        assert ob.period == pytest.approx(2 * ref, rel=1e-10)
        assert ob.quadrature_error < 1e-9 * ob.period


def test_hertz_orbit_quadrature_matches_tight_integration(layer):
    model, start = models(layer)["hertz_nonlinear"]
    ob = orbit(model, start)
    tight = solve(model, nu=start, periods=10, rtol=1e-13)
    assert ob.period == pytest.approx(tight.period, rel=1e-10)


def test_passing_just_over_a_saddle_is_flagged():
    m4 = granosc.scenario_model("fig4").model
    far = orbit(m4, 0.605, rate=0.05)
    near = orbit(m4, 0.605, rate=1e-5)
    assert not far.near_separatrix and near.near_separatrix
    assert near.period > far.period


@settings(max_examples=12, deadline=None)
@given(gap1=st.floats(0.01, 0.08), gap2=st.floats(0.01, 0.08), c1=st.floats(1e6, 3e7), frac=st.floats(0.05, 0.95))
def test_random_cubic_orbits_integration_equals_quadrature(gap1, gap2, c1, frac):
    # any orbit inside the well of nu_a, from near the bottom to near the separatrix
    a = 0.55
    b, c = a + gap1, a + gap1 + gap2
    cubic = granosc.law("cubic", nu_a=a, nu_b=b, nu_c=c, C1=c1)
    model = granosc.Model(cubic, granosc.Layer(d=D, rho_s=RHO, g=G, phi=math.radians(17.5), H0=H0, nu0=a))
    U = compiled(model).potential
    from scipy.optimize import brentq

    # the left turning point of the separatrix (U = U(nu_b)), then a start a fraction of the way from nu_a
    left = brentq(lambda x: float(U(x)) - float(U(b)), 0.05, a)
    start = a - frac * (a - left)
    ob = orbit(model, start)
    assert ob.kind == "periodic"
    tr = solve(model, nu=start, periods=3, rtol=1e-11)
    assert abs(tr.period_relative_difference) < 1e-6
    assert tr.energy_drift < 1e-8


def test_orbit_over_a_saddle_is_accurate_or_called_a_separatrix():
    m4 = granosc.scenario_model("fig4").model
    # independent 40-digit quadrature of the same orbit (mpmath): 1.2708079 s
    ob = orbit(m4, 0.605, rate=1e-3)
    assert ob.period == pytest.approx(1.2708079, rel=1e-7) and ob.near_separatrix
    assert ob.quadrature_error < 1e-6 * ob.period
    tight = solve(m4, nu=0.605, rate=1e-3, periods=3, rtol=1e-12)
    assert tight.period == pytest.approx(ob.period, rel=1e-6)
    # closer than numbers can resolve: a separatrix, not a wrong period
    assert orbit(m4, 0.605, rate=1e-7).kind == "separatrix"
