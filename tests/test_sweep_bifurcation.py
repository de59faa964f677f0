"""Bifurcation diagrams (folds at the spinodals) and sweeps on any executor."""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import granosc
from granosc.analysis.bifurcation import bifurcation
from granosc.analysis.orbits import orbit
from granosc.analysis.sweep import parse_range, sweep

from .conftest import cli_status


@pytest.fixture(scope="module")
def fig4():
    return granosc.scenario_model("fig4").model


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6")


def test_global_cubic_folds_at_the_spinodals(fig4):
    nu_max, nu_min = (float(fig4.laws[0].values[k]) for k in ("nu_max", "nu_min"))
    values = np.linspace(0.55, 0.68, 400)
    result = bifurcation(fig4, "nu0", values)
    folds = [f for f in result.folds if f.kind == "fold"]
    exchanges = [f for f in result.folds if f.kind == "exchange"]
    # the saddle-nodes sit at the two spinodals, to 1e-10
    assert sorted(f.nu for f in folds) == pytest.approx([nu_max, nu_min], abs=1e-10)
    # the steady state itself passes each spinodal (and turns unstable between them)
    assert sorted(f.value for f in exchanges) == pytest.approx([nu_max, nu_min], abs=1e-10)
    assert sorted(f.nu for f in exchanges) == pytest.approx([nu_max, nu_min], abs=1e-10)
    lo, hi = sorted(f.value for f in folds)
    counts = result.count()
    for v, n, eqs in zip(values, counts, result.equilibria, strict=True):
        if lo + 1e-3 < v < hi - 1e-3:
            assert n == 3 and [e.kind for e in eqs] == ["centre", "saddle", "centre"]
        elif v < lo - 1e-3 or v > hi + 1e-3:
            assert n == 1 and eqs[0].kind == "centre"

    # the outer folds are where the level p(nu0) reaches the spinodal levels
    def P(x):
        return x**3 - 1.5 * (nu_max + nu_min) * x**2 + 3 * nu_max * nu_min * x

    assert P(lo) == pytest.approx(P(nu_min), rel=1e-12) and P(hi) == pytest.approx(P(nu_max), rel=1e-12)


def test_bifurcation_agrees_with_full_analysis(fig4):
    values = np.linspace(0.56, 0.67, 12)
    result = bifurcation(fig4, "nu0", values)
    for v, eqs in zip(values, result.equilibria, strict=True):
        full = fig4.with_layer(nu0=float(v)).equilibria()
        assert [e.nu for e in full.equilibria] == pytest.approx([e.nu for e in eqs], abs=1e-11)
        assert [e.kind for e in full.equilibria] == [e.kind for e in eqs]


def test_bifurcation_against_inclination(fig6):
    values = np.radians(np.linspace(15, 25, 21))
    result = bifurcation(fig6.model, "phi", values)
    assert set(result.count()) == {3}
    # T0 grows like tan^9(phi): the contact centre, set by the chain against the
    # cubic, moves toward nu_star as the collisional pressure grows
    contact = [eqs[-1].nu for eqs in result.equilibria]
    full = fig6.model.with_layer(phi=float(values[-1])).equilibria().equilibria[-1].nu
    assert contact[-1] == pytest.approx(full, abs=1e-11)


def test_bifurcation_refuses_unknown_or_out_of_range_quantities(fig6):
    # (varying an edge such as nu_star is supported: tests/test_moving_edges.py)
    with pytest.raises(granosc.UnknownNameError, match="quantity to vary"):
        bifurcation(fig6.model, "stiffness", [1.0, 2.0])
    with pytest.raises(granosc.ParameterError, match="nu0"):
        bifurcation(fig6.model, "nu0", [0.5, 1.5])


@pytest.fixture(scope="module")
def k_values(fig6):
    mg_d = float(fig6.model.laws[1].values["K"]) / 2e5
    return np.geomspace(1e4, 1e7, 9) * mg_d


def test_sweep_exact_equals_orbit_and_integration(fig6, k_values):
    exact = sweep(fig6.model, {"K": k_values}, nu=fig6.initial.nu, executor=ThreadPoolExecutor(2))
    assert exact.names == ("linear_contact.K",)
    for K, p in zip(k_values, exact.points, strict=True):
        ob = orbit(fig6.model.with_parameter("linear_contact.K", float(K)), fig6.initial.nu)
        assert p.frequency_hz == pytest.approx(ob.frequency_hz, rel=1e-10)
        assert p.kind == "periodic"
    sample = k_values[::4]
    integrated = sweep(
        fig6.model, {"K": sample}, nu=fig6.initial.nu, method="integrate", executor=ThreadPoolExecutor(2)
    )
    np.testing.assert_allclose(integrated.column("frequency_hz"), exact.column("frequency_hz")[::4], rtol=1e-6)
    # stiffer chains: higher frequency, smaller amplitude, over three decades
    f, a = exact.column("frequency_hz"), exact.column("amplitude")
    assert np.all(np.diff(f) > 0) and np.all(np.diff(a) < 0)


def test_sweep_same_on_every_executor(fig6, k_values):
    kwargs = dict(nu=fig6.initial.nu)
    default = sweep(fig6.model, {"K": k_values}, **kwargs)
    threads = sweep(fig6.model, {"K": k_values}, executor=ThreadPoolExecutor(3), **kwargs)
    distributed = pytest.importorskip("distributed")
    # the scheduler's and the worker's HTTP servers too on 127.0.0.1 (dashboard_address=None alone leaves
    # the scheduler's on 0.0.0.0:8787, the worker's on 0.0.0.0 at a free port)
    with (
        distributed.LocalCluster(
            n_workers=1,
            threads_per_worker=2,
            processes=False,
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
            worker_dashboard_address="127.0.0.1:0",
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        dask = sweep(fig6.model, {"K": k_values}, executor=client.get_executor(), **kwargs)
    for other in (threads, dask):
        assert [p.row() for p in other.points] == [p.row() for p in default.points]


def test_cli_sweep_on_a_dask_scheduler_matches_the_process_pool(run_cli):
    distributed = pytest.importorskip("distributed")
    argv = ["sweep", "--scenario", "fig6", "--param", "K", "--range", "2e4:2e6:4", "--unit", "mg/d", "--log", "--json"]
    status, out, _ = run_cli(*argv, "--workers", "1")
    assert status == 0
    # in-process cluster: its address is inproc://; its HTTP servers on 127.0.0.1 only (as above)
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=2,
        processes=False,
        dashboard_address=None,
        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        worker_dashboard_address="127.0.0.1:0",
    ) as cluster:
        status, out_dask, err = run_cli(*argv, "--scheduler", cluster.scheduler_address)
    assert status == 0, err
    assert json.loads(out_dask)["points"] == json.loads(out)["points"]


def test_sweep_grid_and_progress(fig6):
    seen = []
    res = sweep(
        fig6.model,
        {"K": [300.0, 3000.0], "phi": np.radians([17.0, 17.5, 18.0])},
        nu=fig6.initial.nu,
        executor=ThreadPoolExecutor(2),
        chunks=3,
        progress=lambda d, t: seen.append((d, t)),
    )
    assert len(res.points) == 6 and seen[-1] == (6, 6)
    assert [tuple(p.values.values()) for p in res.points] == [tuple(g) for g in res.grid]


def test_sweep_errors(fig6):
    with pytest.raises(granosc.ParameterError, match="K"):
        sweep(fig6.model, {"K": [-1.0, 10.0]}, nu=fig6.initial.nu)
    with pytest.raises(granosc.ParameterError, match="not both"):
        sweep(fig6.model, {"K": [1.0]}, nu=0.6, nu1=0.0)
    with pytest.raises(granosc.ParameterError, match="method"):
        sweep(fig6.model, {"K": [1.0]}, nu=0.6007, method="guess")
    with pytest.raises(granosc.ParameterError, match="at least one"):
        sweep(fig6.model, {}, nu=0.6007)


def test_parse_range():
    assert parse_range("1:3:3", False).tolist() == [1.0, 2.0, 3.0]
    assert parse_range("1:100:3", True).tolist() == pytest.approx([1.0, 10.0, 100.0])
    assert parse_range("15 deg:25 deg:2", False, si_unit="rad").tolist() == pytest.approx(
        [math.radians(15), math.radians(25)]
    )
    for bad, msg in (
        ("1:2", "START:STOP:COUNT"),
        ("1:2:x", "whole number"),
        ("0:1:3", "positive"),
        ("1:2:0", "at least 1"),
    ):
        with pytest.raises(granosc.ParameterError, match=msg):
            parse_range(bad, True)


def test_cli_bifurcation_and_sweep(run_cli, tmp_path):
    png, csv = tmp_path / "b.png", tmp_path / "b.csv"
    status, out, err = run_cli(
        "bifurcation",
        "--scenario",
        "fig4",
        "--param",
        "nu0",
        "--range",
        "0.55:0.68:200",
        "--plot",
        str(png),
        "--csv",
        str(csv),
    )
    assert status == 0, err
    assert "fold     at nu0 = 0.577" in out and "exchange at nu0 = 0.598" in out
    assert png.stat().st_size > 10_000 and csv.read_text().startswith("nu0,nu,kind")
    status, out, _ = run_cli("bifurcation", "--scenario", "fig4", "--param", "nu0", "--range", "0.55:0.68:50", "--json")
    assert len(json.loads(out)["folds"]) == 4
    png, csv = tmp_path / "s.png", tmp_path / "s.csv"
    status, out, err = run_cli(
        "sweep",
        "--scenario",
        "fig6",
        "--param",
        "K",
        "--range",
        "1e4:1e7:12",
        "--log",
        "--unit",
        "mg/d",
        "--workers",
        "2",
        "--plot",
        str(png),
        "--csv",
        str(csv),
    )
    assert status == 0, err
    assert "12 points (exact)" in out and "periodic 12" in out
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("linear_contact.K,kind,orbit,frequency_hz") and len(rows) == 13
    assert png.stat().st_size > 10_000
    status, out, _ = run_cli(
        "sweep", "--scenario", "fig6", "--param", "K", "--range", "1e4 mg/d:1e5 mg/d:3", "--json", "--workers", "1"
    )
    data = json.loads(out)
    assert next(round(p["frequency_hz"], 3) for p in data["points"]) == pytest.approx(19.963, abs=1e-3)


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["sweep", "--scenario", "fig6", "--param", "K", "--range", "1:2"], "START:STOP:COUNT"),
        (
            ["sweep", "--scenario", "fig6", "--param", "K", "--param", "phi", "--range", "1:2:3"],
            "one --range per --param",
        ),
        (["sweep", "--scenario", "fig4", "--param", "nu0", "--range", "0.5:1.5:3"], "nu0"),
        (["sweep", "--scenario", "fig6", "--param", "K", "--range", "1:2:3", "--unit", "furlong"], "furlong"),
        (["sweep", "--scenario", "fig6", "--param", "Q", "--range", "1:2:3"], "quantity to vary"),
        (["sweep", "--scenario", "fig6", "--param", "K", "--range", "1:2:3", "--workers", "0"], "--workers"),
        (["bifurcation", "--scenario", "fig6", "--param", "nu_star", "--range", "0.6005:1.2:3"], "nu_star"),
        (["bifurcation", "--scenario", "fig6", "--param", "K", "--range", "0:1:3", "--log"], "positive"),
        (
            ["sweep", "--scenario", "fig6", "--param", "K", "--range", "1:2:3", "--scheduler", "tcp://127.0.0.1:1"],
            "cannot connect",
        ),
    ],
)
def test_cli_sweep_bad_input(argv, fragment, capsys):
    status = cli_status(argv)
    err = capsys.readouterr().err
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granosc: error:") and fragment in lines[0], err


def test_cli_units_per_param_and_new_output_dirs(run_cli, tmp_path):
    csv = tmp_path / "new" / "dir" / "s.csv"
    status, _out, err = run_cli(
        "sweep",
        "--scenario",
        "fig6",
        "--param",
        "K",
        "--range",
        "1e4:1e5:2",
        "--unit",
        "mg/d",
        "--param",
        "phi",
        "--range",
        "16:18:2",
        "--unit",
        "deg",
        "--workers",
        "1",
        "--csv",
        str(csv),
    )
    assert status == 0, err
    assert len(csv.read_text().splitlines()) == 5
    status, _, err = run_cli(
        "sweep",
        "--scenario",
        "fig6",
        "--param",
        "K",
        "--range",
        "1e4:1e5:2",
        "--unit",
        "mg/d",
        "--param",
        "phi",
        "--range",
        "16:18:2",
        "--unit",
        "deg",
        "--unit",
        "rad",
    )
    assert status == 2 and "once per --param" in err


def test_contracted_sweep_explains(run_cli):
    status, _, err = run_cli("sweep", "--scenario", "fig6_contracted", "--param", "K", "--range", "2e4 mg/d:2e6 mg/d:3")
    assert status == 2 and "contracted" in err and "experiment" in err


def test_cli_unit_1_names_a_pure_number(capsys):
    from granosc import cli

    assert (
        cli.main(["bifurcation", "--scenario", "fig4", "--param", "nu0", "--range", "0.58:0.62:5", "--unit", "1"]) == 0
    )
    assert "nu0 from 0.58 to 0.62 (5 values)" in capsys.readouterr().out
