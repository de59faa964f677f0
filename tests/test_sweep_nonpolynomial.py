"""Sweeps over models the array engine cannot compile (a branch that is not a
polynomial in nu), issue 10: every point goes through the scalar exact path,
and must still equal a 50-digit mpmath reference (tests/mpref.py) to 1e-12 in
frequency and amplitude, on a grid of the full Hertz chain law's modulus
(orbits turning in the stiff 3/2-power branch, 2e-6 to 1e-4 past nu*) and of
the kinetic-theory random branch's restitution (across Torquato's kink).
"""

from __future__ import annotations

import functools

import mpmath
import numpy as np
import pytest

import granosc

from .conftest import D, G, H0, PHI, RHO, ROOTS
from .mpref import reference_orbit

RTOL = 1e-12


def layer(nu0: float) -> granosc.Layer:
    return granosc.Layer(d=D, rho_s=RHO, g=G, phi=PHI, H0=H0, nu0=nu0)


@functools.cache
def hertz_model():
    cubic = granosc.scenario_model("fig6").model.laws[0]
    return granosc.Model(cubic + granosc.law("hertz_nonlinear", G=1e8, psi=0.2, nu_star=0.6009), layer(ROOTS[1]))


@functools.cache
def kinetic_model():
    return granosc.Model(granosc.law("kinetic_random"), layer(0.5))


def relative(x: float, ref) -> float:
    return float(abs((mpmath.mpf(x) - ref) / ref))


@pytest.mark.parametrize("case", ["hertz", "kinetic"])
def test_a_sweep_the_engine_cannot_compile_is_exact_at_every_point(case):
    if case == "hertz":
        model, name, values, start = hertz_model(), "hertz_nonlinear.G", np.geomspace(1e7, 44e9, 5), 0.6007
    else:
        model, name, values, start = kinetic_model(), "kinetic_random.e", np.linspace(0.3, 0.9, 4), 0.47
    swept = granosc.sweep(model, {name: values}, nu=start)
    assert list(swept.column("kind")) == ["periodic"] * len(values)
    for value, f, amplitude in zip(values, swept.column("frequency_hz"), swept.column("amplitude"), strict=True):
        concrete = model.with_parameter(name.split(".")[1], float(value))
        r = reference_orbit(concrete, start)
        assert relative(1.0 / f, r.period) <= RTOL, (name, value)
        assert relative(amplitude, r.amplitude) <= RTOL, (name, value)
    if case == "kinetic":  # the orbits cross the kink at 0.49: the case is what it says
        assert np.all(swept.column("nu_max") > 0.49) and np.all(swept.column("nu_min") < 0.49)


def test_a_small_sweep_of_such_a_model_runs_in_this_process(monkeypatch):
    # a few points are a fraction of a second of work: a pool's start (its workers' imports and
    # model) costs more than that, so none is started
    from granosc.analysis import sweep as sweep_module

    def no_pool(*args, **kwargs):
        raise AssertionError("a process pool was started for a small sweep")

    monkeypatch.setattr(sweep_module, "process_pool", no_pool)
    told = []
    swept = granosc.sweep(
        kinetic_model(),
        {"kinetic_random.e": [0.4, 0.8]},
        nu=0.47,
        progress=lambda done, total: told.append((done, total)),
    )
    assert list(swept.column("kind")) == ["periodic", "periodic"]
    assert told[-1] == (2, 2)  # the progress is told the end


@pytest.mark.skipif(
    __import__("multiprocessing").get_start_method() != "fork",
    reason="workers inherit the model only when they are forked",
)
def test_a_pool_s_workers_inherit_the_model_and_never_rebuild_it(monkeypatch):
    # more points than SCALAR_IN_PROCESS go to a pool; its forked workers find the parent's built
    # model: a worker that rebuilt it from its spec (sympy, 0.2-0.6 s each) fails here
    import os

    from granosc.analysis import sweep as sweep_module
    from granosc.model.model import Model

    parent = os.getpid()
    build = Model.from_spec.__func__

    def from_spec(cls, spec):
        if os.getpid() != parent:
            raise AssertionError("a worker rebuilt the model from its spec")
        return build(cls, spec)

    monkeypatch.setattr(Model, "from_spec", classmethod(from_spec))
    monkeypatch.setattr(sweep_module, "SCALAR_IN_PROCESS", 2)
    monkeypatch.setattr(sweep_module, "_WORKER_CACHE", {})
    values = np.linspace(0.3, 0.9, 6)
    swept = granosc.sweep(kinetic_model(), {"kinetic_random.e": values}, nu=0.47)
    assert list(swept.column("kind")) == ["periodic"] * len(values)
    here = granosc.sweep(
        kinetic_model(),
        {"kinetic_random.e": values},
        nu=0.47,
        executor=__import__("concurrent.futures").futures.ThreadPoolExecutor(1),
    )
    assert np.array_equal(swept.column("frequency_hz"), here.column("frequency_hz"))


_DAEMON_WORK: dict = {}


def _kinetic_sweep_in_a_daemon(_) -> list:
    from granosc.analysis import sweep as sweep_module

    sweep_module.SCALAR_IN_PROCESS = 2  # more points than that: a pool, where a pool may be started
    model, values = _DAEMON_WORK["sweep"]
    return granosc.sweep(model, {"kinetic_random.e": values}, nu=0.47).column("frequency_hz").tolist()


@pytest.mark.skipif(
    __import__("multiprocessing").get_start_method() != "fork", reason="the model reaches the daemon by the fork"
)
def test_a_model_the_engine_cannot_take_is_swept_in_a_daemonic_process_without_a_pool():
    """A daemonic process (a multiprocessing pool's worker) may not start processes: the scalar
    path's points are computed there, one by one, with the same digits."""
    import multiprocessing

    values = np.linspace(0.3, 0.9, 4)
    _DAEMON_WORK["sweep"] = (kinetic_model(), values)
    with multiprocessing.get_context("fork").Pool(1) as pool:
        inside = pool.map(_kinetic_sweep_in_a_daemon, [0])[0]
    assert (
        inside == granosc.sweep(kinetic_model(), {"kinetic_random.e": values}, nu=0.47).column("frequency_hz").tolist()
    )


@pytest.mark.skipif(
    __import__("multiprocessing").get_start_method() != "fork",
    reason="the warm-up point is computed where workers fork",
)
def test_the_point_that_warms_the_model_up_is_not_computed_again(monkeypatch, tmp_path):
    """Before its workers fork, the sweep computes the grid's first point (the scalar path's
    functions are made on first use): that point is the result's, not computed a second time
    by the pool. Every process appends the points it computes to one file."""
    from granosc.analysis import sweep as sweep_module

    log = tmp_path / "points.txt"
    analyse = sweep_module.analyse_points

    def logged(pm, names, values, start):
        with open(log, "a") as fh:  # one line per point, from the parent and from every worker
            fh.writelines(f"{float(v)!r}\n" for v in values[0])
        return analyse(pm, names, values, start)

    monkeypatch.setattr(sweep_module, "analyse_points", logged)
    monkeypatch.setattr(sweep_module, "SCALAR_IN_PROCESS", 2)
    seen = []
    values = np.linspace(0.3, 0.9, 6)
    swept = granosc.sweep(
        kinetic_model(), {"kinetic_random.e": values}, nu=0.47, progress=lambda d, t: seen.append((d, t))
    )
    computed = sorted(float(line) for line in log.read_text().split())
    assert computed == sorted(values.tolist())  # each point once
    assert list(swept.column("kinetic_random.e")) == values.tolist() and set(swept.column("kind")) == {"periodic"}
    assert seen[-1] == (6, 6)  # the progress counts the warm-up point too
