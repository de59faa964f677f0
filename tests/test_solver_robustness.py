"""The solver and the exact orbit on degenerate states: grazing orbits that dip
just past a law edge, and starts at rest within rounding of an equilibrium."""

from __future__ import annotations

import functools
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import granosc
import granosc.analysis.oscillator as oscillator
from granosc.analysis.orbits import Orbit, orbit
from granosc.analysis.oscillator import Trajectory, solve
from granosc.errors import AnalysisError, GranoscError, ParameterError

from .conftest import C1, D, G, H0, PHI, RHO, ROOTS

#: The fig6 orbit whose lower turning point lies 1e-8 below the chain edge.
FIG6_GRAZING = 0.6009364301602281
#: A grazing run must finish in far fewer steps than this (a loop at the edge
#: used to restart 300,000 times at the same t).
MAX_GRAZING_STEPS = 2000


@functools.cache
def grazing_models():
    """fig6, and the two Hertz chain laws on the fig6 cubic and layer (one edge each)."""
    a, b, c = ROOTS
    layer = granosc.Layer(d=D, rho_s=RHO, g=G, phi=PHI, H0=H0, nu0=b)
    cubic = granosc.law("cubic", nu_a=a, nu_b=b, nu_c=c, C1=C1)
    fig6 = granosc.scenario_model("fig6").model
    chains = {
        "hertz_chain": granosc.law("hertz_chain", G=30e9, psi=0.2, k=4.0, nu_star=0.6009),
        "hertz_nonlinear": granosc.law("hertz_nonlinear", G=30e9, psi=0.2, nu_star=0.6009),
    }
    out = {"fig6": fig6}
    out.update({name: granosc.Model(cubic + law, layer) for name, law in chains.items()})
    return out


def grazing_start(model, dip):
    """The upper turning point of the orbit whose lower one lies ``dip`` below the
    model's one edge, and that orbit."""
    (edge,) = model.edges
    ex = orbit(model, edge.nu - dip)
    assert ex.kind == "periodic" and ex.nu_min < edge.nu < ex.nu_max
    return ex.nu_max, ex


def test_fig6_grazing_orbit_finishes_and_counts_both_crossings():
    model = granosc.scenario_model("fig6").model
    ex = orbit(model, FIG6_GRAZING)
    (edge,) = model.edges
    assert 0 < edge.nu - ex.nu_min < 2e-8
    tr = solve(model, nu=FIG6_GRAZING, rtol=1e-4, duration=ex.period)
    assert tr.steps < MAX_GRAZING_STEPS
    assert tr.t[-1] == pytest.approx(ex.period, rel=1e-12)
    # down through the edge, the dip, and up again: two crossings in the one period
    assert tr.crossings == {"linear_contact lower edge": 2}
    assert tr.nu_min < edge.nu


#: Dips below the edge, volume fraction (hertz_chain's exact orbit at a 1e-12 dip
#: takes a second of adaptive quadrature: 1e-11 there).
GRAZES = [(name, dip) for name in ("fig6", "hertz_nonlinear") for dip in (1e-12, 1e-10, 1e-8)] + [
    ("hertz_chain", dip) for dip in (1e-11, 1e-9)
]


@pytest.mark.parametrize("name, dip", GRAZES)
@pytest.mark.parametrize("rtol", [1e-4, 1e-7, 1e-10])
def test_grazing_orbits_finish(name, dip, rtol):
    model = grazing_models()[name]
    start, ex = grazing_start(model, dip)
    tr = solve(model, nu=start, rtol=rtol, duration=2 * ex.period)
    assert tr.steps < MAX_GRAZING_STEPS
    assert tr.t[-1] == pytest.approx(2 * ex.period, rel=1e-12)
    (count,) = tr.crossings.values()
    if rtol <= 1e-10:
        assert count == 4  # twice per period, however shallow the dip
        assert abs(tr.period_relative_difference) < 1e-5
    else:
        assert count % 2 == 0  # in and out again (a loose run may miss a dip below its accuracy)


@pytest.mark.parametrize("name", ["fig6", "hertz_nonlinear"])
def test_grazing_orbit_started_in_the_dip(name):
    # at rest on the lower turning point, a hair below the edge: out and back every period
    model = grazing_models()[name]
    _, ex = grazing_start(model, 1e-12)
    tr = solve(model, nu=ex.nu_min, rtol=1e-10, duration=3 * ex.period)
    assert tr.steps < MAX_GRAZING_STEPS
    (count,) = tr.crossings.values()
    assert count == 6
    assert abs(tr.period_relative_difference) < 1e-5


def test_restarts_without_time_advancing_are_an_error(monkeypatch):
    # the last guard: a crossing logic that keeps finding the edge at the restart
    # time is reported, naming t and nu, instead of looping
    def at_the_start(dense, t_start, t_old, t_new, t_turn, x_far, direction, span):
        y = dense(t_old).copy()
        y[0] = span.upper if direction == "up" else span.lower
        return t_old, y

    monkeypatch.setattr(oscillator, "_locate_crossing", at_the_start)
    model = granosc.scenario_model("fig6").model
    ex = orbit(model, FIG6_GRAZING)
    with pytest.raises(AnalysisError, match=r"stalled at t = .* s, nu = 0\.6009335"):
        solve(model, nu=FIG6_GRAZING, rtol=1e-4, duration=ex.period)
    assert oscillator.MAX_STALLED_RESTARTS < 100


#: Grazing runs in which scipy's brentq raised "f(a) and f(b) must have different
#: signs" out of solve() (LSODA's dense output does not reproduce a step's
#: ends exactly): model, dip below the edge, start at the top or in the dip, rtol.
LSODA_GRAZES = [
    ("fig6", 1e-10, "top", 1e-4),
    ("fig6", 1e-10, "dip", 1e-4),
    ("hertz_chain", 1e-10, "top", 1e-4),
    ("hertz_nonlinear", 1e-9, "dip", 1e-6),
]


@pytest.mark.parametrize("name, dip, where, rtol", LSODA_GRAZES)
def test_lsoda_grazing_orbits_locate_turns_and_crossings(name, dip, where, rtol):
    model = grazing_models()[name]
    top, ex = grazing_start(model, dip)
    start = top if where == "top" else ex.nu_min
    tr = solve(model, nu=start, rtol=rtol, duration=2 * ex.period, method="LSODA")
    assert tr.t[-1] == pytest.approx(2 * ex.period, rel=1e-12)
    assert abs(tr.period_relative_difference) < 1e-2  # LSODA at a loose rtol, on an orbit of 1e-6 amplitude
    assert 2 <= sum(tr.crossings.values()) <= 6


def _step(dense, t_old=0.0, t_new=1.0):
    """A stand-in for a scipy OdeSolver after one step, with the given dense output."""
    return SimpleNamespace(t_old=t_old, t=t_new, dense_output=lambda: dense)


def test_turn_without_a_sign_change_on_the_dense_output_is_at_the_end_it_misplaces():
    # the step's ends say w went from +1 to -1; the interpolant stays positive: the turn is at its end
    positive = _step(lambda s: np.array([0.0, 1.0 - 0.999 * s]))
    t_turn, _ = oscillator._locate_turn(positive, 1.0, -1.0)
    assert t_turn == 1.0
    # ... or negative already at the start: the turn is at the start
    negative = _step(lambda s: np.array([0.0, -1e-3 - s]))
    t_turn, _ = oscillator._locate_turn(negative, 1.0, -1.0)
    assert t_turn == 0.0


def test_crossing_without_a_bracket_on_the_dense_output_is_the_step_end():
    span = oscillator._Span(index=0, lower=-1.0, upper=0.0, lower_edge=0.5, upper_edge=0.6, last=False)
    short = lambda s: np.array([-1e-3 * (1.0 - s) - 1e-12, 1.0])  # noqa: E731 (never reaches the edge)
    t_c, y_c = oscillator._locate_crossing(short, 0.0, 0.5, 1.0, None, 1e-12, "up", span)
    assert t_c == 1.0 and y_c[0] == 0.0
    # past the edge already where a later step began: the crossing is there, not at the step end
    past = lambda s: np.array([1e-12 + s, 1.0])  # noqa: E731
    t_c, _ = oscillator._locate_crossing(past, 0.0, 0.5, 1.0, None, 1.0, "up", span)
    assert t_c == 0.5


def test_a_root_finder_failure_is_an_analysis_error(monkeypatch):
    def fails(*args, **kwargs):
        raise RuntimeError("failed to converge after 100 iterations")

    monkeypatch.setattr(oscillator, "optimize", SimpleNamespace(brentq=fails))  # the solver's root finder only
    model = granosc.scenario_model("fig6").model
    with pytest.raises(AnalysisError, match=r"could not locate .* between t = .* s on the step.s dense output"):
        solve(model, nu=0.6007, rtol=1e-8, duration=0.05)


def centres(model):
    return [float(e.nu) for e in model.equilibria(symbolic=False).equilibria if e.kind == "centre"]


@pytest.mark.parametrize("scenario", ["fig6", "fig4"])
def test_rest_within_rounding_of_a_centre_is_the_equilibrium(scenario):
    # p1 at the centres is -8e-15 Pa or so, not 0.0: both turning points used to come back
    # as nu, and the period as 0 (ZeroDivisionError)
    model = granosc.scenario_model(scenario).model
    for c in centres(model):
        for nu in (c, np.nextafter(c, 0.0), np.nextafter(c, 1.0)):
            ex = orbit(model, nu)
            assert ex.kind == "equilibrium" and ex.amplitude == 0.0 and math.isnan(ex.period)
            assert ex.nu_min == ex.nu_max == nu
        # a small real orbit about it is still one
        assert orbit(model, c + 1e-6).kind == "periodic"
    assert orbit(model, model.nu0).kind == "equilibrium"  # the saddle, where p1 is exactly 0


def test_fig6_0566_is_an_equilibrium():
    model = granosc.scenario_model("fig6").model
    assert orbit(model, 0.566).kind == "equilibrium"


@pytest.mark.parametrize("nu", [0.566, 0.6])
def test_solve_from_an_equilibrium_at_rest_is_a_parameter_error(nu):
    model = granosc.scenario_model("fig6").model
    with pytest.raises(
        ParameterError, match=rf"start nu = {nu!r} with rate = 0.0 1/s is an equilibrium .*nothing oscillates"
    ):
        solve(model, nu=nu, duration=1.0)
    # with a rate it oscillates
    tr = solve(model, nu=nu, rate=1e-4, duration=0.1, rtol=1e-8)
    assert tr.exact.kind in ("periodic", "separatrix", "unbounded") and len(tr.t) > 2


@functools.cache
def shipped(scenario):
    return granosc.scenario_model(scenario).model


#: Orbits smaller than this (volume fraction) are integrated near the rounding
#: of nu1 (the default atol is rtol times the amplitude): their integrated
#: period is noise-limited, not a check of the exact one.
RESOLVED_AMPLITUDE = 1e-7


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    scenario=st.sampled_from(["fig6", "fig4"]),
    where=st.floats(0.0, 1.0, exclude_min=True, exclude_max=True),
    rate=st.one_of(st.just(0.0), st.floats(-1e-2, 1e-2)),
)
def test_solve_and_orbit_return_or_raise_granosc_errors(scenario, where, rate):
    model = shipped(scenario)
    lo, hi = model.physical_range.lower, model.physical_range.upper
    nu = lo + where * (hi - lo)
    assume(lo < nu < hi)
    try:
        ex = orbit(model, nu, rate)
    except GranoscError:
        return
    assert isinstance(ex, Orbit)
    periodic = ex.kind == "periodic" and math.isfinite(ex.period)
    try:
        if periodic:
            tr = solve(model, nu=nu, rate=rate, periods=2)
        else:
            tr = solve(model, nu=nu, rate=rate, duration=0.05, rtol=1e-8)
    except GranoscError:
        return
    assert isinstance(tr, Trajectory)
    if periodic and not ex.near_separatrix and ex.amplitude > RESOLVED_AMPLITUDE:
        assert abs(tr.period_relative_difference) < 1e-5


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    scenario=st.sampled_from(["fig6", "fig4"]),
    which=st.integers(0, 5),
    ulps=st.integers(-4, 4),
    rate=st.sampled_from([0.0, 1e-12, -1e-9]),
)
def test_starts_at_or_beside_the_critical_points(scenario, which, ulps, rate):
    # the degenerate starts: on or a few roundings from an equilibrium or an edge
    model = shipped(scenario)
    points = sorted({float(e.nu) for e in model.equilibria(symbolic=False).equilibria} | {e.nu for e in model.edges})
    nu = points[which % len(points)]
    for _ in range(abs(ulps)):
        nu = float(np.nextafter(nu, 1.0 if ulps > 0 else 0.0))
    try:
        ex = orbit(model, nu, rate)
        assert isinstance(ex, Orbit)
        # atol in volume fraction: the default (rtol times an amplitude of 1e-12 or so)
        # would integrate at the rounding of nu1, slowly
        tr = solve(model, nu=nu, rate=rate, duration=0.05, rtol=1e-8, atol=1e-13)
        assert isinstance(tr, Trajectory)
    except GranoscError:
        pass


@pytest.mark.parametrize("scenario", ["fig6", "fig4"])
@pytest.mark.parametrize("offset", [1e-12, 1e-9, -1e-7])
def test_orbits_too_small_to_resolve_take_the_harmonic_limit(scenario, offset):
    # U = E is decided to about 1e-14 of U: an orbit of 1e-9 about 0.566 had its
    # turning point on the centre and a period of 1e140 s
    model = shipped(scenario)
    for eq in model.equilibria(symbolic=False).equilibria:
        if eq.kind != "centre":
            continue
        ex = orbit(model, float(eq.nu) + offset)
        assert ex.kind == "periodic"
        assert ex.period == pytest.approx(2 * math.pi / eq.omega, rel=1e-8)
        assert ex.amplitude == pytest.approx(abs(offset), rel=1e-6)
        kicked = orbit(model, float(eq.nu), rate=offset * eq.omega)
        assert kicked.amplitude == pytest.approx(abs(offset), rel=1e-6)
