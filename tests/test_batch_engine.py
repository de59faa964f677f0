"""The array engine (granosc.numeric.batch) against a 50-digit mpmath reference
(tests/mpref.py) and against the scalar exact path, point by point.

The engine's periods and amplitudes must equal the reference to 1e-12
(relative), including turning points a hair past a kink; the points it
cannot vouch for are deferred, never given a wrong number; a point's
result does not depend on the other points computed with it.
"""

from __future__ import annotations

import math
import os

import mpmath
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import granosc
from granosc.analysis.orbits import orbit_of
from granosc.analysis.parametric import ParametricModel
from granosc.numeric.batch import Deferral, batch_orbits, branch_roots, taylor_shift
from granosc.numeric.batch_compile import compile_batch

from .mpref import reference_orbit

RTOL = 1e-12


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6")


@pytest.fixture(scope="module")
def mg_d(fig6):
    """The unit mg/d of stiffness, N/m (the scenario's K is 2e5 mg/d)."""
    return float(fig6.model.laws[1].values["K"]) / 2e5


@pytest.fixture(scope="module")
def pm_K(fig6):
    return ParametricModel(fig6.model, ["linear_contact.K"])


def relative(x, ref) -> float:
    return abs(float((mpmath.mpf(x) - ref) / ref))


def test_fig6_periods_and_amplitudes_equal_the_reference(fig6, pm_K, mg_d):
    K = np.geomspace(1e4, 1e7, 7) * mg_d
    start = fig6.initial.nu
    orbits = batch_orbits(pm_K.batch, [K], np.full(len(K), start))
    assert np.all(orbits.deferred == 0) and set(orbits.kind) == {"periodic"}
    for i, k in enumerate(K):
        ref = reference_orbit(fig6.model.with_parameter("K", float(k)), start)
        assert relative(orbits.period[i], ref.period) < RTOL
        assert relative(orbits.amplitude[i], ref.amplitude) < RTOL
        assert relative(orbits.nu_max[i], ref.nu_max) < 1e-15
        assert orbits.quadrature_error[i] < 1e-11 * orbits.period[i]


@pytest.mark.parametrize("past", [1e-9, 1e-7, 1e-5])
def test_a_turning_point_a_hair_past_the_kink(fig6, pm_K, mg_d, past):
    """Starting at rest at nu* + past, the orbit turns there: the piece beyond the
    kink is `past` long, and the engine keeps its length exactly."""
    nu_star = float(fig6.model.laws[1].values["nu_star"])
    K = np.array([1e4, 1e5, 1e6]) * mg_d
    start = nu_star + past
    orbits = batch_orbits(pm_K.batch, [K], np.full(len(K), start))
    assert np.all(orbits.deferred == 0)
    for i, k in enumerate(K):
        ref = reference_orbit(fig6.model.with_parameter("K", float(k)), start)
        assert relative(orbits.period[i], ref.period) < RTOL
        assert relative(orbits.amplitude[i], ref.amplitude) < RTOL


def test_a_start_a_hair_below_the_kink(fig6, pm_K, mg_d):
    nu_star = float(fig6.model.laws[1].values["nu_star"])
    K = np.array([3e4, 3e6]) * mg_d
    start = nu_star - 1e-9
    orbits = batch_orbits(pm_K.batch, [K], np.full(len(K), start))
    assert np.all(orbits.deferred == 0)
    for i, k in enumerate(K):
        ref = reference_orbit(fig6.model.with_parameter("K", float(k)), start)
        assert relative(orbits.period[i], ref.period) < RTOL


def test_fig4_over_nu0(fig6):
    """Starts 0.002 above the unstable steady state: orbits turning short of the
    saddle below them.  Wherever they are computed (the engine, or the scalar
    path for those it leaves near the separatrix), the period is the
    reference's to 1e-12 or to its own claimed error."""
    fig4 = granosc.scenario_model("fig4")
    pm = ParametricModel(fig4.model, ["nu0"])
    for v in (0.600, 0.605, 0.61):
        ob = pm.orbit((v,), v + 0.002)
        ref = reference_orbit(fig4.model.with_parameter("nu0", v), v + 0.002)
        assert abs(float(ob.period - ref.period)) <= max(RTOL * float(ref.period), ob.quadrature_error)
        assert relative(ob.amplitude, ref.amplitude) < RTOL
    orbits = batch_orbits(pm.batch, [np.array([0.61])], np.array([0.612]))
    assert orbits.deferred[0] == 0  # well short of the separatrix: the engine's own


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(nu_b=st.floats(0.592, 0.6004), log_k=st.floats(4.0, 7.0), offset=st.floats(0.05, 0.95))
def test_random_cubics_equal_the_reference(fig6, mg_d, nu_b, log_k, offset):
    """The cubic's middle root (its saddle) and the chains' stiffness drawn at
    random, the start between the saddle and the kink: wherever the engine
    gives a number it is the reference's to 1e-12."""
    model = fig6.model.with_parameter("nu_b", nu_b)
    pm = ParametricModel(model, ["linear_contact.K"])
    nu_star = float(model.laws[1].values["nu_star"])
    start = nu_b + offset * (nu_star - nu_b)
    k = 10.0**log_k * mg_d
    orbits = batch_orbits(pm.batch, [np.array([k])], np.array([start]))
    assume(orbits.deferred[0] == 0 and orbits.kind[0] == "periodic")
    ref = reference_orbit(model.with_parameter("K", k), start)
    assert relative(orbits.period[0], ref.period) < RTOL
    assert relative(orbits.amplitude[0], ref.amplitude) < RTOL


def test_one_orbit_is_the_engine_with_one_point(fig6, pm_K, mg_d):
    """granosc.orbit on the concrete model and ParametricModel.orbit are the
    engine with one point (to the rounding of their coefficients); the
    adaptive scalar path orbit_of, which evaluates the parametric p1 in
    monomials, agrees to a few 1e-11 (its error the engine does not have)."""
    K = np.geomspace(1e4, 1e7, 25) * mg_d
    start = fig6.initial.nu
    orbits = batch_orbits(pm_K.batch, [K], np.full(len(K), start))
    for i, k in enumerate(K):
        single = granosc.orbit(fig6.model.with_parameter("K", float(k)), start)
        assert str(single.kind) == orbits.kind[i] == "periodic"
        assert abs(single.period / orbits.period[i] - 1) < 1e-14
        assert single.edges_inside == (float(fig6.model.laws[1].values["nu_star"]),)
        assert pm_K.orbit((float(k),), start).period == orbits.period[i]
        adaptive = orbit_of(pm_K.orbit_problem((float(k),)), start)
        assert abs(orbits.period[i] / adaptive.period - 1) < 5e-11
        assert abs(orbits.nu_max[i] - adaptive.nu_max) < 1e-13


def test_a_point_does_not_depend_on_its_block(fig6, pm_K, mg_d):
    K = np.geomspace(1e4, 1e7, 300) * mg_d
    start = np.full(len(K), fig6.initial.nu)
    whole = batch_orbits(pm_K.batch, [K], start)
    for i in range(0, 300, 37):
        one = batch_orbits(pm_K.batch, [K[i : i + 1]], start[i : i + 1])
        assert one.period[0] == whole.period[i] and one.nu_max[0] == whole.nu_max[i]
    part = batch_orbits(pm_K.batch, [K[11:200]], start[11:200])
    assert np.array_equal(part.period, whole.period[11:200])


@pytest.mark.parametrize("pool_blocks", [4, 10**9], ids=["processes", "threads"])
def test_the_engine_workers_change_no_digit(fig6, pm_K, mg_d, monkeypatch, pool_blocks):
    """An in-process sweep over several blocks on one core and on two (forked workers
    where processes fork, else threads; and threads alone): the same bits (each block
    is computed alone), and both equal to the engine on one block."""
    from granosc.analysis import sweep as sweeping

    monkeypatch.setattr(sweeping, "BLOCK", 64)
    monkeypatch.setattr(sweeping, "POOL_BLOCKS", pool_blocks)
    K = np.geomspace(1e4, 1e7, 300) * mg_d
    runs = []
    for threads in (1, 2):
        monkeypatch.setattr(sweeping, "ENGINE_THREADS", threads)
        assert sweeping.engine_threads() == min(threads, len(os.sched_getaffinity(0)))
        runs.append(sweeping.sweep(fig6.model, {"K": K}, nu=fig6.initial.nu).columns)
    whole = batch_orbits(pm_K.batch, [K], np.full(len(K), fig6.initial.nu))
    for key in ("period_s", "amplitude", "nu_min", "nu_max", "equilibria", "near_separatrix"):
        assert np.array_equal(runs[0][key], runs[1][key])
    for key in ("kind", "orbit", "error"):
        assert runs[0][key].tolist() == runs[1][key].tolist()
    assert np.array_equal(runs[0]["period_s"], whole.period) and np.array_equal(runs[0]["nu_max"], whole.nu_max)


@pytest.mark.skipif(
    __import__("multiprocessing").get_start_method() != "fork" or len(os.sched_getaffinity(0)) < 2,
    reason="the engine's blocks go to processes only where they fork, on two cores or more",
)
def test_the_engine_s_workers_inherit_the_model_and_never_rebuild_or_recompile_it(fig6, mg_d, monkeypatch):
    """A worker that rebuilt the model from its spec, or compiled it for the engine again
    (sympy: 0.2-0.6 s each), fails here: they find the parent's, built and warm."""
    from granosc.analysis import sweep as sweeping
    from granosc.model.model import Model
    from granosc.numeric import batch_compile

    parent = os.getpid()
    build, compile_ = Model.from_spec.__func__, batch_compile.compile_batch

    def from_spec(cls, spec):
        assert os.getpid() == parent, "a worker rebuilt the model from its spec"
        return build(cls, spec)

    def compile_batch(*args, **kwargs):
        assert os.getpid() == parent, "a worker compiled the model again"
        return compile_(*args, **kwargs)

    monkeypatch.setattr(Model, "from_spec", classmethod(from_spec))
    monkeypatch.setattr(batch_compile, "compile_batch", compile_batch)
    monkeypatch.setattr(sweeping, "_WORKER_CACHE", {})
    monkeypatch.setattr(sweeping, "BLOCK", 64)
    monkeypatch.setattr(sweeping, "ENGINE_THREADS", 2)
    seen = []
    pool = sweeping.process_pool

    def counted(workers=None, **kwargs):
        seen.append(workers)
        return pool(workers, **kwargs)

    monkeypatch.setattr(sweeping, "process_pool", counted)
    K = np.geomspace(1e4, 1e7, 64 * sweeping.POOL_BLOCKS) * mg_d
    swept = sweeping.sweep(fig6.model, {"K": K}, nu=fig6.initial.nu)
    assert seen == [2]  # the engine's blocks went to two processes
    assert set(swept.column("kind")) == {"periodic"}


def test_near_the_separatrix_right_to_the_last_digit_or_left_alone(fig6, mg_d):
    """Starts at rest ever closer above the saddle nu_b = 0.6: the start is the
    turning point by the saddle, exact, and the mirror piece (``y = c sinh(z)^2``)
    integrates past the near-singularity the saddle makes: flagged near the
    separatrix and equal to the 50-digit reference to the last digits; on the
    saddle to rounding (U = E there) the engine leaves it, and the sweep gives
    the scalar path's answer (a separatrix)."""
    model = fig6.model
    pm = ParametricModel(model, ["linear_contact.K"])
    starts = 0.6 + np.array([3e-4, 1e-5, 1e-8, 1e-10])
    K = np.full(len(starts), 2e5 * mg_d)
    orbits = batch_orbits(pm.batch, [K], starts)
    assert np.all(orbits.deferred[:3] == 0) and orbits.deferred[3] in (Deferral.SADDLE, Deferral.LEVEL)
    assert orbits.near_separatrix.tolist()[:3] == [False, True, True]
    for i in range(3):
        ref = reference_orbit(model, float(starts[i]))
        assert abs(orbits.period[i] - float(ref.period)) <= max(orbits.quadrature_error[i], 1e-15 * orbits.period[i])
        assert relative(orbits.period[i], ref.period) < RTOL and relative(orbits.amplitude[i], ref.amplitude) < RTOL
    swept = granosc.sweep(model, {"K": [2e5 * mg_d]}, nu=float(starts[3]))
    assert swept.column("near_separatrix")[0] and swept.column("kind")[0] in ("separatrix", "periodic")


@pytest.mark.parametrize("offset", [-1e-5, -1e-8, 1e-6, 1e-8])
def test_next_to_a_fold_the_claimed_error_covers_the_rounding(offset):
    """fig. 4 over nu0 next to its fold at nu0 = 0.577 (two equilibria meet at nu
    = 0.64): an orbit from 0.639 crosses the stretch where p1 is a small remainder
    of terms 1e4 times larger, which rounding leaves 1.3e-12 off the reference,
    while the change from half the nodes is 2e-13: the claimed error includes the
    bound on that rounding (it did not, once), and the orbit is still the engine's."""
    fig4 = granosc.scenario_model("fig4").model
    pm = ParametricModel(fig4, ["nu0"])
    value = 0.577 + offset
    found = batch_orbits(pm.batch, [np.array([value])], np.array([0.639]))
    assert found.deferred[0] == 0 and found.kind[0] == "periodic"
    ref = reference_orbit(fig4.with_parameter("nu0", value), 0.639)
    assert abs(found.period[0] - float(ref.period)) <= found.quadrature_error[0] < 1e-11 * found.period[0]


def test_an_orbit_too_close_to_the_separatrix_is_refused_with_the_reason(fig6, mg_d):
    """1e-9 of the well's depth below the saddle, the far turning point a start at
    rest: the turning point by the saddle cannot be placed to 1e-12 of the
    amplitude in double precision, so the engine refuses it (UNRESOLVED):
    granosc.orbit raises, a sweep marks it failed with the reason."""
    from granosc.numeric.batch import AMPLITUDE_NOISE_LIMIT
    from granosc.numeric.batch_compile import batch_model

    from .test_orbit_reference import SEPARATRIX_CASES, separatrix_start

    make, centre, beyond = SEPARATRIX_CASES["fig4 left well"]
    model = make()
    start = separatrix_start(model, centre, beyond, -1e-9)
    found = batch_orbits(batch_model(model), [], np.array([start]))
    assert found.deferred[0] == Deferral.UNRESOLVED and AMPLITUDE_NOISE_LIMIT == 1e-12
    with pytest.raises(granosc.AnalysisError, match="within rounding of a saddle"):
        granosc.orbit(model, start)
    swept = granosc.sweep(model, {"nu0": [float(model.nu0)]}, nu=start)
    assert swept.column("kind")[0] == "failed" and "not resolved in double precision" in swept.column("error")[0]
    # 1e-6 below it the same orbit is flagged and right to its claimed error
    start = separatrix_start(model, centre, beyond, -1e-6)
    ref = reference_orbit(model, start)
    o = granosc.orbit(model, start)
    assert o.near_separatrix and abs(o.period - float(ref.period)) <= o.quadrature_error
    assert relative(o.amplitude, ref.amplitude) < RTOL


def test_a_grid_keeps_every_point_in_place_with_its_kind(fig6, mg_d):
    """A K x nu0 grid from nu0 + nu1: kinds and values in grid order, the
    deferred points through the scalar path, equal to it point by point."""
    K = np.geomspace(1e4, 1e7, 6) * mg_d
    nu0 = np.linspace(0.59, 0.605, 7)
    swept = granosc.sweep(fig6.model, {"K": K, "nu0": nu0}, nu1=0.0007)
    assert len(swept) == 42
    grid = np.array(swept.grid)
    assert np.array_equal(grid[:, 0], np.repeat(K, 7)) and np.array_equal(grid[:, 1], np.tile(nu0, 6))
    pm = ParametricModel(fig6.model, ["linear_contact.K", "nu0"])
    checked = 0
    for i in range(0, 42, 5):
        k, v = grid[i]
        ob = pm.orbit((k, v), v + 0.0007)  # one point: the same digits as in the grid
        assert swept.column("kind")[i] == str(ob.kind)
        assert swept.column("period_s")[i] == ob.period or not math.isfinite(ob.period)
        if ob.kind == "periodic" and checked < 2:
            ref = reference_orbit(fig6.model.with_parameter("K", k).with_parameter("nu0", v), v + 0.0007)
            assert relative(ob.period, ref.period) < RTOL
            checked += 1
    assert checked == 2


def test_failed_and_unbounded_points_keep_their_place(fig6):
    """nu0 + nu1 outside the range fails with the reason; the rest are computed."""
    swept = granosc.sweep(fig6.model, {"nu0": [0.58, 0.6, 0.62]}, nu1=0.39)
    kinds = list(swept.column("kind"))
    assert kinds[2] == "failed" and "outside the physical range" in swept.column("error")[2]
    assert kinds[0] != "failed" and swept.column("error")[0] == ""


def test_branch_roots_of_random_cubics():
    rng = np.random.default_rng(1)
    roots = np.sort(rng.uniform(-1, 1, (200, 3)), axis=1)
    lead = rng.uniform(0.5, 2, 200)
    c = np.stack(
        [
            -lead * roots[:, 0] * roots[:, 1] * roots[:, 2],
            lead * (roots[:, 0] * roots[:, 1] + roots[:, 0] * roots[:, 2] + roots[:, 1] * roots[:, 2]),
            -lead * roots.sum(axis=1),
            lead,
        ]
    )
    found, touching = branch_roots(c, -2.0, 2.0)
    well_apart = np.min(np.diff(roots, axis=1), axis=1) > 1e-3
    assert np.allclose(found[well_apart], roots[well_apart], atol=1e-12) and not touching[well_apart].any()
    # only the roots inside the interval
    inside, _ = branch_roots(c, 0.0, 2.0)
    assert np.array_equal(np.sum(~np.isnan(inside), axis=1), np.sum(roots > 0, axis=1))


def test_a_double_root_is_a_fold():
    c = np.array([[0.25], [-1.0], [1.0]])  # (y - 1/2)^2
    _, touching = branch_roots(c, 0.0, 1.0)
    assert touching[0]
    cubic = np.array([[-0.25], [1.25], [-2.0], [1.0]])  # (y - 1/2)^2 (y - 1)
    _, touching = branch_roots(cubic, 0.0, 2.0)
    assert touching[0]


def test_taylor_shift_is_exact_on_integers():
    c = np.array([[1.0], [2.0], [3.0]])  # 1 + 2y + 3y^2 at y + 2: 17 + 14 y + 3 y^2
    assert taylor_shift(c, np.array([2.0]))[:, 0].tolist() == [17.0, 14.0, 3.0]


def test_models_the_engine_cannot_take(fig6):
    """A moving edge or a branch that is not a polynomial: no batch model, the scalar path."""
    assert ParametricModel(fig6.model, ["linear_contact.nu_star"]).batch is None
    kinetic = granosc.Model([granosc.law("kinetic_random")], fig6.model.layer) if hasattr(granosc, "law") else None
    if kinetic is not None:
        try:
            assert compile_batch(kinetic, ()) is None
        except granosc.errors.GranoscError:
            pytest.skip("kinetic_random needs more of a layer here")


def test_the_orbit_and_equilibria_columns_of_a_grid(fig6, mg_d):
    """Over K x nu0: an orbit 'over the saddle' spans a saddle, a 'centre orbit'
    spans none; the equilibrium count is the scalar root finder's."""
    K = np.geomspace(1e4, 1e7, 5) * mg_d
    nu0 = np.linspace(0.597, 0.603, 13)
    swept = granosc.sweep(fig6.model, {"K": K, "nu0": nu0}, nu1=0.0007)
    orbit, count = swept.column("orbit"), swept.column("equilibria")
    assert {"centre orbit", "over the saddle"} <= set(orbit) and set(orbit) <= set(granosc.analysis.sweep.REGIMES)
    pm = ParametricModel(fig6.model, ["linear_contact.K", "nu0"])
    for i, (k, v) in enumerate(swept.grid):
        eqs = pm.equilibria((k, v))
        assert count[i] == len(eqs)
        saddles = [e.nu for e in eqs if e.kind == "saddle"]
        spans = any(swept.column("nu_min")[i] < s < swept.column("nu_max")[i] for s in saddles)
        if orbit[i] == "over the saddle":
            assert spans
        elif orbit[i] == "centre orbit":
            assert not spans


def test_a_grid_of_two_quantities_is_drawn_as_heat_maps(fig6, mg_d, tmp_path):
    from granosc.output.plot import figure_sweep, plot_sweep

    K = np.geomspace(1e4, 1e7, 6) * mg_d
    nu0 = np.linspace(0.597, 0.603, 9)
    swept = granosc.sweep(fig6.model, {"K": K, "nu0": nu0}, nu1=0.0007)
    fig = figure_sweep(swept, "N/m", log=True, second_unit="1")
    maps = [ax for ax in fig.axes if ax.collections and ax.get_xlabel()]
    assert len(maps) == 2 and all(ax.get_xscale() == "log" and ax.get_yscale() == "linear" for ax in maps)
    labels = {t.get_text() for ax in maps for t in ax.get_legend().get_texts()}
    assert labels == {"separatrix", "fold"}
    assert plot_sweep(swept, tmp_path / "map.png", "N/m", log=True).stat().st_size > 10_000
    line = granosc.sweep(fig6.model, {"K": K, "nu0": nu0[:2]}, nu1=0.0007)  # two values: lines, not a map
    assert [ax.get_ylabel() for ax in figure_sweep(line, "N/m").axes] == [
        "frequency (Hz)",
        "amplitude (volume fraction)",
    ]


def test_orbits_over_the_saddle_equal_the_reference(fig6, mg_d):
    """Orbits about both wells pass over the saddle, where the period's integrand
    peaks: the engine takes them (x = s -+ h sinh z there) to 1e-12 of the
    reference, and defers those passing it with little kinetic energy left."""
    pm = ParametricModel(fig6.model, ["linear_contact.K", "nu0"])
    K = np.array([1e4, 1.5e5, 5e6]) * mg_d
    nu0 = np.full(3, 0.6005)
    orbits = batch_orbits(pm.batch, [K, nu0], nu0 + 0.0007)
    assert np.all(orbits.deferred == 0) and np.all(orbits.over_saddle)
    for i in range(3):
        ref = reference_orbit(fig6.model.with_parameter("K", K[i]).with_parameter("nu0", nu0[i]), nu0[i] + 0.0007)
        assert len(ref.saddles_passed) == 1
        assert relative(orbits.period[i], ref.period) < RTOL
        assert relative(orbits.amplitude[i], ref.amplitude) < RTOL
    # ever closer to the separatrix: the saddle passed with ever less to spare, until deferred
    starts = np.linspace(0.6005 + 0.0007, 0.6002, 40)
    grazing = batch_orbits(pm.batch, [np.full(40, K[0]), np.full(40, 0.6005)], starts)
    assert Deferral.OVER_SADDLE in set(grazing.deferred.tolist()) or Deferral.SADDLE in set(grazing.deferred.tolist())
    swept = granosc.sweep(fig6.model, {"K": [K[0]], "nu0": [0.6005]}, nu1=0.0007)
    assert swept.column("orbit")[0] == "over the saddle"


def test_an_unbounded_orbit_keeps_its_place_and_its_one_turning_point(mg_d):
    """fig6 under the literal reading: the stiffest chains throw the layer past
    nu = 0 (user guide); the engine says so itself, as the scalar path does."""
    literal = granosc.scenario_model("fig6_literal")
    K = np.array([2e4, 2e7, 2e5]) * mg_d
    start = literal.initial.nu
    swept = granosc.sweep(literal.model, {"K": K}, nu=start)
    assert list(swept.column("kind")) == ["periodic", "unbounded", "periodic"]
    assert list(swept.column("orbit")) == ["centre orbit", "unbounded", "centre orbit"]
    assert math.isnan(swept.column("frequency_hz")[1]) and math.isnan(swept.column("nu_min")[1])
    assert swept.column("nu_max")[1] == start and swept.column("error")[1] == ""
    pm = ParametricModel(literal.model, ["linear_contact.K"])
    orbits = batch_orbits(pm.batch, [K], np.full(3, start))
    assert orbits.deferred[1] == 0 and orbits.kind[1] == "unbounded"
    assert str(orbit_of(pm.orbit_problem((float(K[1]),)), start).kind) == "unbounded"


_DAEMON_WORK: dict = {}


def _sweep_in_a_daemon(_) -> list:
    from granosc.analysis import sweep as sweeping

    model, K, nu = _DAEMON_WORK["sweep"]  # inherited by the fork (a model does not pickle)
    sweeping.BLOCK = 64  # several blocks: a pool of its own would be tried
    sweeping.SCALAR_IN_PROCESS = 2  # and for the points the engine defers
    return sweeping.sweep(model, {"K": K}, nu=nu).column("period_s").tolist()


@pytest.mark.skipif(
    __import__("multiprocessing").get_start_method() != "fork", reason="the engine forks workers only where it may"
)
def test_a_sweep_inside_a_daemonic_worker_takes_threads_not_processes(fig6, mg_d):
    """A daemonic process (a multiprocessing pool's worker) may not start processes:
    a sweep there runs the engine on threads, with the same digits."""
    import multiprocessing

    K = np.geomspace(1e4, 1e7, 300) * mg_d
    K[::50] = 1e-6  # chains too soft for the fixed nodes: the engine defers these to the scalar path
    _DAEMON_WORK["sweep"] = (fig6.model, K, fig6.initial.nu)
    with multiprocessing.get_context("fork").Pool(1) as pool:
        inside = pool.map(_sweep_in_a_daemon, [0])[0]
    assert inside == granosc.sweep(fig6.model, {"K": K}, nu=fig6.initial.nu).column("period_s").tolist()
