"""Grids too large for memory, chunked and resumable into a Zarr store (issue 10, item 3).

:func:`granosc.analysis.store.sweep_to_store` computes a grid chunk by chunk
with ``run_chunk`` on any executor and writes each chunk's columns into a
Zarr v3 group as it arrives, marking the chunk done after its data.  These
tests show that the store holds the in-process sweep's numbers digit for
digit (on a Dask LocalCluster too), that an interrupted run resumes to the
arrays of an uninterrupted one, computing only what was not done, that a
different sweep on the same path is refused naming what differs, and every
error path of the API and the CLI.
"""

from __future__ import annotations

import csv
import math
import os
import re
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from fractions import Fraction

import numpy as np
import pytest

import granosc
import granosc.analysis.parametric as parametric_module
import granosc.analysis.sweep as sweep_module
from granosc.analysis.store import CATEGORIES, MAX_CHUNK_POINTS, MAX_CHUNKS, StoredSweep, open_store, sweep_to_store

zarr = pytest.importorskip("zarr")

K = np.geomspace(41.0, 4109.0, 7)  # N/m
PHI = np.radians([17.5, 18.0])  # rad
START = dict(nu=0.6007)


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6").model


def same(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal arrays, digit for digit (NaN equal to NaN), of the same kind."""
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        return a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True)
    return a.dtype == b.dtype and a.shape == b.shape and bool(np.all(a == b))


def raw_arrays(path) -> dict[str, np.ndarray]:
    """Every array of a store as stored (codes, flags, tallies), by its path in the group."""
    group = zarr.open_group(store=str(path), mode="r")
    return {name: arr[...] for name, arr in group.arrays()} | {
        f"{sub}/{name}": arr[...] for sub in ("axes", "chunks") for name, arr in group[sub].arrays()
    }


def assert_same_store(a, b) -> None:
    ra, rb = raw_arrays(a), raw_arrays(b)
    assert ra.keys() == rb.keys()
    for key in ra:
        assert same(ra[key], rb[key]), key


# -- the store holds the sweep's numbers ---------------------------------------------------------


def test_the_store_holds_the_in_memory_sweep(fig6, tmp_path):
    whole = granosc.sweep(fig6, {"K": K, "phi": PHI}, **START, executor=ThreadPoolExecutor(1))
    s = sweep_to_store(fig6, {"K": K, "phi": PHI}, **START, path=tmp_path / "s.zarr", chunk_points=3)
    assert isinstance(s, StoredSweep)
    assert (s.count, s.computed, s.shape, s.kinds) == (14, 14, (7, 2), {"periodic": 14})
    freq = whole.column("frequency_hz")
    assert s.frequency_range == (freq.min(), freq.max())
    store = open_store(tmp_path / "s.zarr")
    assert store.complete and len(store) == 14 and store.names == whole.names
    assert list(store.columns) == list(whole.columns)  # the same names, in the same order
    for key, col in whole.columns.items():
        assert same(store.column(key), col), key
    assert store.to_result().points == whole.points
    assert same(store.column("frequency_hz", 4, 9), freq[4:9])
    assert store.attributes["shape"] == [7, 2] and store.attributes["spec_hash"]
    assert [a["name"] for a in store.attributes["axes"]] == list(whole.names)
    axes = zarr.open_group(store=str(tmp_path / "s.zarr"), mode="r")["axes"]
    assert same(axes["linear_contact.K"][...], K) and same(axes["phi"][...], PHI)


def test_columns_are_typed_and_kind_is_coded(fig6, tmp_path):
    sweep_to_store(fig6, {"K": K[:3]}, nu=0.6, path=tmp_path / "s.zarr")  # at rest on the saddle
    group = zarr.open_group(store=str(tmp_path / "s.zarr"), mode="r")
    assert group["kind"].dtype == np.int8 and group["kind"].attrs["categories"] == list(CATEGORIES["kind"])
    assert group["orbit"].dtype == np.int8 and group["orbit"].attrs["categories"] == list(CATEGORIES["orbit"])
    assert group["near_separatrix"].dtype == bool and group["frequency_hz"].dtype == np.float64
    assert group["equilibria"].dtype == np.int64
    assert group["chunks/done"].dtype == bool and group["chunks/done"][...].all()
    store = open_store(tmp_path / "s.zarr")
    assert store.column("kind").tolist() == ["equilibrium"] * 3
    assert store.column("error").dtype == object and store.column("error").tolist() == [""] * 3


def test_failed_points_keep_their_place_and_reason(fig6, tmp_path):
    # nu0 + nu1 past the physical range at the last nu0: failed, with the reason
    params = {"nu0": [0.58, 0.6, 0.62]}
    whole = granosc.sweep(fig6, params, nu1=0.39, executor=ThreadPoolExecutor(1))
    s = sweep_to_store(fig6, params, nu1=0.39, path=tmp_path / "s.zarr", chunk_points=2)
    store = open_store(tmp_path / "s.zarr")
    for key, col in whole.columns.items():
        assert same(store.column(key), col), key
    kinds = store.column("kind").tolist()
    assert kinds[2] == "failed" and "outside the physical range" in store.column("error")[2]
    assert kinds[0] != "failed" and store.column("error")[0] == ""
    assert s.kinds == {k: kinds.count(k) for k in sorted(set(kinds))}


def test_the_model_is_built_once_per_worker_not_per_chunk(fig6, tmp_path, monkeypatch):
    built = []

    class Counting(parametric_module.ParametricModel):
        def __init__(self, *args, **kwargs):
            built.append(1)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(parametric_module, "ParametricModel", Counting)
    model = fig6.with_parameter("phi", math.radians(17.3))  # a model no other test has put in the cache
    s = sweep_to_store(
        model, {"K": K}, **START, path=tmp_path / "s.zarr", chunk_points=1, executor=ThreadPoolExecutor(1)
    )
    assert s.computed == 7 and len(built) == 1  # seven chunks, one model


# -- a 1e7-point grid on a LocalCluster ----------------------------------------------------------

#: Points of the LocalCluster test's grid (K x phi of fig. 6 from its [initial]
#: nu = 0.6007: every orbit the array engine's own): 1e7, as issue 10 asks.
#: Measured on this shared 2-core machine: 4e6 points took 34 s of CPU with the
#: Zarr writes (load 3), so 1e7 about 85 s of CPU, under a minute of wall time
#: on two threads of a quiet machine.
BIG_SHAPE = (4000, 2500)


def test_a_large_grid_on_a_local_cluster_equals_the_in_process_sweep(fig6, tmp_path):
    distributed = pytest.importorskip("distributed")
    k_values = np.geomspace(20.5, 20546.0, BIG_SHAPE[0])  # N/m (1e4 to 1e7 mg/d)
    phi_values = np.radians(np.linspace(16.0, 19.0, BIG_SHAPE[1]))
    params = {"K": k_values, "phi": phi_values}
    cpu = time.process_time()
    # in-process workers on tcp bound to 127.0.0.1: an inproc:// cluster still starts its HTTP
    # server (health and metrics routes) on every interface
    with (
        distributed.LocalCluster(
            n_workers=1,
            threads_per_worker=2,
            processes=False,
            protocol="tcp://",
            host="127.0.0.1",
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        s = sweep_to_store(
            fig6,
            params,
            **START,
            path=tmp_path / "big.zarr",
            executor=client.get_executor(),
            max_points=math.prod(BIG_SHAPE),
            in_flight=4,
        )
    print(f"{math.prod(BIG_SHAPE):.3g} points on a LocalCluster: {time.process_time() - cpu:.1f} s of CPU")
    assert s.count == s.computed == math.prod(BIG_SHAPE)
    store = open_store(tmp_path / "big.zarr")
    # a random sub-grid of 32 x 32 points, in process, against the same points of the store
    rng = np.random.default_rng(10)
    i = np.sort(rng.choice(BIG_SHAPE[0], 32, replace=False))
    j = np.sort(rng.choice(BIG_SHAPE[1], 32, replace=False))
    sub = granosc.sweep(fig6, {"K": k_values[i], "phi": phi_values[j]}, **START)
    index = (i[:, None] * BIG_SHAPE[1] + j[None, :]).ravel()
    for key, col in sub.columns.items():
        assert same(store.column(key)[index], col), key
    assert sum(s.kinds.values()) == s.count


# -- resuming --------------------------------------------------------------------------------------


@pytest.mark.parametrize("executor", [None, "threads"])
def test_an_interrupted_run_resumes_to_the_uninterrupted_arrays(fig6, tmp_path, monkeypatch, executor):
    params = {"K": K, "phi": PHI}
    whole = sweep_to_store(fig6, params, **START, path=tmp_path / "whole.zarr", chunk_points=3)
    real = sweep_module.run_chunk
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(len(args[2]))
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(sweep_module, "run_chunk", interrupted)
    pool = (lambda: ThreadPoolExecutor(1)) if executor else (lambda: None)
    with pytest.raises(KeyboardInterrupt):
        sweep_to_store(fig6, params, **START, path=tmp_path / "s.zarr", chunk_points=3, executor=pool())
    partial = open_store(tmp_path / "s.zarr", partial=True)
    assert not partial.complete and partial.done.tolist() == [True, True, False, False, False]
    assert partial.column("kind").tolist()[6:] == [""] * 8 and np.isnan(partial.column("frequency_hz")[6:]).all()
    with pytest.raises(granosc.ParameterError, match="2 of 5 chunks done; re-run the sweep"):
        open_store(tmp_path / "s.zarr")

    calls.clear()
    monkeypatch.setattr(sweep_module, "run_chunk", lambda *a, **k: calls.append(len(a[2])) or real(*a, **k))
    seen = []
    resumed = sweep_to_store(
        fig6,
        params,
        **START,
        path=tmp_path / "s.zarr",
        chunk_points=3,
        executor=pool(),
        progress=lambda done, total: seen.append((done, total)),
    )
    assert calls == [3, 3, 2]  # only the three chunks not done: 8 of 14 points
    assert resumed.computed == 8 and resumed.count == 14
    assert seen == [(9, 14), (12, 14), (14, 14)]  # the points done so far, the earlier run's included
    assert (resumed.kinds, resumed.frequency_range) == (whole.kinds, whole.frequency_range)
    assert_same_store(tmp_path / "s.zarr", tmp_path / "whole.zarr")
    calls.clear()
    again = sweep_to_store(fig6, params, **START, path=tmp_path / "s.zarr", chunk_points=3)
    assert calls == [] and again.computed == 0 and again.kinds == whole.kinds  # a finished store: no work


def test_a_chunk_whose_flag_was_not_written_is_computed_again(fig6, tmp_path, monkeypatch):
    """A run killed after a chunk's data but before its flag: that chunk is done again, nothing else."""
    params = {"K": K, "phi": PHI}
    sweep_to_store(fig6, params, **START, path=tmp_path / "whole.zarr", chunk_points=3)
    shutil.copytree(tmp_path / "whole.zarr", tmp_path / "s.zarr")
    (tmp_path / "s.zarr" / "chunks" / "done" / "c" / "2").unlink()  # chunk 2's flag: back to its fill, False
    group = zarr.open_group(store=str(tmp_path / "s.zarr"), mode="r+")
    group["frequency_hz"][6:9] = -1.0  # and its data half-written
    real = sweep_module.run_chunk
    calls = []
    monkeypatch.setattr(sweep_module, "run_chunk", lambda *a, **k: calls.append(a[2][:, 0].tolist()) or real(*a, **k))
    assert sweep_to_store(fig6, params, **START, path=tmp_path / "s.zarr", chunk_points=3).computed == 3
    assert calls == [[K[3], K[3], K[4]]]  # points 6, 7, 8 of the grid
    assert_same_store(tmp_path / "s.zarr", tmp_path / "whole.zarr")


# -- another sweep on the same path is refused -----------------------------------------------------


def test_a_different_sweep_on_the_same_path_is_refused(fig6, tmp_path):
    path = tmp_path / "s.zarr"
    sweep_to_store(fig6, {"K": K}, **START, path=path, chunk_points=3)
    before = raw_arrays(path)
    cases = [
        (dict(model=fig6.with_parameter("phi", math.radians(18.0)), params={"K": K}), "model (spec hash)"),
        (dict(params={"K": K[:6]}), "grid shape [7] in the store, [6] here"),
        (dict(params={"K": K * 1.001}), "values of linear_contact.K: 7 from 41"),
        (dict(params={"phi": PHI}), 'swept quantities ["linear_contact.K"] in the store, ["phi"] here'),
        (dict(nu=0.6008), '"nu": 0.6007'),
        (dict(chunk_points=4), "chunk_points 3 in the store, 4 here"),
    ]
    for change, fragment in cases:
        call = dict(model=fig6, params={"K": K}, **START, path=path, chunk_points=3) | change
        with pytest.raises(granosc.ParameterError) as exc:
            sweep_to_store(call.pop("model"), call.pop("params"), **call)
        msg = str(exc.value)
        assert msg.startswith(f"{path}: holds another sweep") and fragment in msg, msg
    after = raw_arrays(path)
    assert all(same(before[k], after[k]) for k in before)  # nothing written


def test_another_granosc_version_is_refused(fig6, tmp_path, monkeypatch):
    import granosc.plugin.registry as registry

    sweep_to_store(fig6, {"K": K[:2]}, **START, path=tmp_path / "s.zarr")
    monkeypatch.setattr(registry, "granosc_version", lambda: "9.9.9")
    with pytest.raises(granosc.ParameterError, match=re.escape('granosc version "0.1.0" in the store, "9.9.9" here')):
        sweep_to_store(fig6, {"K": K[:2]}, **START, path=tmp_path / "s.zarr")


# -- error paths -----------------------------------------------------------------------------------


def test_a_path_that_cannot_be_a_store_is_refused(fig6, tmp_path):
    (tmp_path / "file").write_text("x")
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder" / "notes.txt").write_text("mine")
    zarr.open_group(store=str(tmp_path / "other.zarr"), mode="w", zarr_format=3).attrs["x"] = 1
    (tmp_path / "broken.zarr").mkdir()
    (tmp_path / "broken.zarr" / "zarr.json").write_text("{not json")
    cases = [
        (tmp_path / "file" / "s.zarr", "cannot write a sweep store there: Not a directory"),
        (tmp_path / "file", "exists and is not a folder"),
        (tmp_path / "folder", "a folder of other files, not a sweep store"),
        (tmp_path / "other.zarr", "a Zarr store, but not a granosc sweep store"),
        (tmp_path / "broken.zarr", "not a readable sweep store"),
    ]
    for path, fragment in cases:
        with pytest.raises(granosc.ParameterError) as exc:
            sweep_to_store(fig6, {"K": K[:2]}, **START, path=path)
        assert str(exc.value).startswith(str(path)) and fragment in str(exc.value), str(exc.value)
    assert (tmp_path / "folder" / "notes.txt").read_text() == "mine"
    (tmp_path / "empty").mkdir()  # an empty folder takes a store
    assert sweep_to_store(fig6, {"K": K[:2]}, **START, path=tmp_path / "empty").count == 2


@pytest.mark.parametrize(
    "chunk_points, fragment",
    [
        (0, "chunk_points"),
        (-3, "chunk_points"),
        (2.5, "chunk_points"),
        ("many", "chunk_points"),
        (MAX_CHUNK_POINTS + 1, f"chunk_points = {MAX_CHUNK_POINTS + 1}: expected 1 to {MAX_CHUNK_POINTS}"),
    ],
)
def test_a_bad_chunk_size_is_refused(fig6, tmp_path, chunk_points, fragment):
    with pytest.raises(granosc.ParameterError, match=fragment):
        sweep_to_store(fig6, {"K": K}, **START, path=tmp_path / "s.zarr", chunk_points=chunk_points)
    assert not (tmp_path / "s.zarr").exists()


def test_too_many_chunks_and_too_many_points_are_refused_before_any_work(fig6, tmp_path):
    many = {"K": np.geomspace(41.0, 4109.0, 1001), "nu0": np.linspace(0.598, 0.6005, 1000)}
    with pytest.raises(granosc.ParameterError) as exc:
        sweep_to_store(fig6, many, nu1=1e-4, path=tmp_path / "s.zarr", chunk_points=1, max_points=10**7)
    assert f"1001000 points make 1001000 chunks, more than {MAX_CHUNKS}" in str(exc.value)
    assert "expected at least 2 points per chunk" in str(exc.value)
    with pytest.raises(granosc.ParameterError, match=r"1.001e\+06 points, more than max_points = 1000000"):
        sweep_to_store(fig6, many, nu1=1e-4, path=tmp_path / "s.zarr")
    assert not (tmp_path / "s.zarr").exists()


def test_bad_starts_quantities_and_values_are_refused(fig6, tmp_path):
    path = tmp_path / "s.zarr"
    for kwargs, fragment in (
        (dict(params={"K": K}), "not both"),
        (dict(params={"K": K}, nu=0.6, nu1=0.0), "not both"),
        (dict(params={}, nu=0.6), "non-empty mapping"),
        (dict(params={"K": [-1.0, 10.0]}, nu=0.6), "K"),
        (dict(params={"K": K, "linear_contact.K": K}, nu=0.6), "more than once"),
        (dict(params={"K": K}, nu=0.6, in_flight=0), "in_flight"),
    ):
        with pytest.raises(granosc.ParameterError, match=fragment):
            sweep_to_store(fig6, kwargs.pop("params"), path=path, **kwargs)
    with pytest.raises(granosc.UnknownNameError):
        sweep_to_store(fig6, {"Kk": K}, nu=0.6, path=path)
    assert not path.exists()


def test_open_store_errors(fig6, tmp_path):
    with pytest.raises(granosc.ParameterError, match="no sweep store there"):
        open_store(tmp_path / "nothing.zarr")
    sweep_to_store(fig6, {"K": K[:2]}, **START, path=tmp_path / "s.zarr")
    store = open_store(tmp_path / "s.zarr")
    with pytest.raises(granosc.ParameterError, match="column 'freq': expected one of"):
        store.column("freq")
    with pytest.raises(granosc.ParameterError, match="points 1 to 3: expected 0 <= lo <= hi <= 2"):
        store.column("kind", 1, 3)


def test_without_zarr_one_error_names_the_extra(fig6, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "zarr", None)  # import zarr raises ImportError
    for call in (
        lambda: sweep_to_store(fig6, {"K": K}, **START, path=tmp_path / "s.zarr"),
        lambda: open_store(tmp_path / "s.zarr"),
    ):
        with pytest.raises(granosc.GranoscError, match=r"pip install 'granosc\[dask\]'"):
            call()
    assert not (tmp_path / "s.zarr").exists()


# -- the command -----------------------------------------------------------------------------------

GRID_ARGV = [
    "sweep",
    "--scenario",
    "fig6",
    "--param",
    "K",
    "--range",
    "1e4 mg/d:1e6 mg/d:7",
    "--log",
    "--param",
    "phi",
    "--range",
    "17.5 deg:18 deg:2",
]


def test_the_cli_writes_a_store_equal_to_its_csv_and_resumes(run_cli, tmp_path):
    store_path, csv_path = tmp_path / "k.zarr", tmp_path / "k.csv"
    status, out, err = run_cli(*GRID_ARGV, "--workers", "1", "--csv", str(csv_path))
    assert status == 0, err
    status, out, err = run_cli(*GRID_ARGV, "--zarr", str(store_path))
    assert status == 0, err
    assert "14 points (exact), 14 computed now; orbits: periodic 14" in out and f"wrote {store_path}" in out
    with open(csv_path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, rows = rows[0], rows[1:]
    store = open_store(store_path)
    assert header == list(store.columns)
    for key, cells in zip(header, zip(*rows, strict=True), strict=True):
        col = store.column(key)
        if col.dtype == bool:
            assert [str(v) for v in col.tolist()] == list(cells), key
        elif col.dtype == object:
            assert col.tolist() == list(cells), key
        else:  # 17 digits in the CSV: the same double
            assert same(col.astype(float), np.array([float(c) for c in cells])), key
    # the same command again: nothing left to compute, the same summary
    status, again, _ = run_cli(*GRID_ARGV, "--zarr", str(store_path))
    assert status == 0 and "14 points (exact), 0 computed now; orbits: periodic 14" in again
    assert again.splitlines()[1:] == out.splitlines()[1:]
    status, js, _ = run_cli(*GRID_ARGV, "--zarr", str(store_path), "--json")
    assert status == 0 and '"computed": 0' in js and '"count": 14' in js


@pytest.mark.skipif(not hasattr(os, "fork"), reason="flock: POSIX")
def test_a_store_another_sweep_is_writing_is_refused_and_then_resumed(fig6, tmp_path, run_cli):
    """One writer at a time: while a process holds the store's lock (another
    sweep writing it), a second is refused with one line (exit 2 from the CLI);
    once the first has ended, however it ended, the store is written again."""
    import fcntl

    path = tmp_path / "k.zarr"
    params = {"K": K, "phi": PHI}
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            (
                "import fcntl, os, sys, time\n"
                f"os.makedirs({str(path)!r}, exist_ok=True)\n"
                f"fd = os.open({str(path)!r}, os.O_RDONLY)\n"
                "fcntl.flock(fd, fcntl.LOCK_EX)\n"
                "print('locked', flush=True)\n"
                "time.sleep(60)\n"
            ),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(granosc.ParameterError, match="another sweep is writing this store now"):
            sweep_to_store(fig6, params, **START, path=path, chunk_points=3)
        status, _out, err = run_cli(*GRID_ARGV, "--zarr", str(path))
        assert status == 2 and err.count("\n") == 1 and "another sweep is writing this store now" in err
    finally:
        holder.kill()  # killed: the kernel drops its lock
        holder.wait()
    s = sweep_to_store(fig6, params, **START, path=path, chunk_points=3)
    assert s.count == s.computed == len(K) * len(PHI)
    # the lock is not left behind by a run that ended: a new descriptor takes it at once
    fd = os.open(path, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    finally:
        os.close(fd)


def test_the_cli_refuses_another_sweep_and_bad_combinations(run_cli, tmp_path):
    store_path = tmp_path / "k.zarr"
    assert run_cli(*GRID_ARGV, "--zarr", str(store_path))[0] == 0
    (tmp_path / "notes.txt").write_text("x")
    eight = [("1e4 mg/d:1e6 mg/d:8" if a == "1e4 mg/d:1e6 mg/d:7" else a) for a in GRID_ARGV]
    cases = [
        ([*eight, "--zarr", str(store_path)], "holds another sweep (grid shape [7, 2] in the store, [8, 2]"),
        ([*GRID_ARGV, "--zarr", str(tmp_path / "notes.txt")], "exists and is not a folder"),
        (
            [*GRID_ARGV, "--zarr", str(tmp_path / "b.zarr"), "--csv", str(tmp_path / "b.csv")],
            "--csv cannot go with --zarr",
        ),
        ([*GRID_ARGV, "--zarr", str(tmp_path / "b.zarr"), "--integrate"], "--integrate cannot go with --zarr"),
    ]
    for argv, fragment in cases:
        status, _out, err = run_cli(*argv)
        assert status == 2 and err.count("\n") == 1 and err.startswith("granosc: error:") and fragment in err, err
    assert not (tmp_path / "b.zarr").exists() and not (tmp_path / "b.csv").exists()


def test_the_cli_without_zarr_names_the_extra(run_cli, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "zarr", None)
    status, _, err = run_cli(*GRID_ARGV, "--zarr", str(tmp_path / "k.zarr"), "--scheduler", "local")
    assert status == 2 and err.count("\n") == 1 and "pip install 'granosc[dask]'" in err, err
    assert not (tmp_path / "k.zarr").exists()


def test_the_cli_on_a_local_cluster(run_cli, tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    started = []
    real = distributed.LocalCluster

    def recording(*args, **kwargs):
        started.append(kwargs)
        return real(*args, **kwargs)

    monkeypatch.setattr(distributed, "LocalCluster", recording)
    status, out, err = run_cli(*GRID_ARGV, "--zarr", str(tmp_path / "k.zarr"), "--scheduler", "local", "--workers", "1")
    assert status == 0, err
    assert "14 computed now; orbits: periodic 14" in out
    assert started == [
        dict(
            n_workers=1,
            threads_per_worker=1,
            host="127.0.0.1",
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
            silence_logs=started[0]["silence_logs"],
        )
    ]  # 127.0.0.1 only, no dashboard
    store, mf = open_store(tmp_path / "k.zarr"), granosc.scenario_model("fig6")
    grid = {"K": store.column("linear_contact.K")[::2], "phi": store.column("phi")[:2]}
    reference = granosc.sweep(mf.model, grid, nu=mf.initial.nu, rate=mf.initial.rate, executor=ThreadPoolExecutor(1))
    for key, col in reference.columns.items():
        assert same(store.column(key), col), key


def test_a_store_read_back_keeps_the_swept_quantities_units_and_ranges(fig6, tmp_path):
    """Units, descriptions and ranges of law parameters and layer quantities survive the store
    (to_xarray() of a store read back, without the model, labels its axes as the sweep's did)."""
    path = tmp_path / "q.zarr"
    sweep_to_store(fig6, {"K": K[:3], "phi": PHI}, **START, path=path)
    store = open_store(path)
    wanted = {n: fig6.quantity(n) for n in ("linear_contact.K", "phi")}
    assert store.quantities == wanted  # the Parameter's every field
    result = store.to_result()
    assert result.quantities == wanted
    xr = pytest.importorskip("xarray")
    stored, computed = result.to_xarray(), granosc.sweep(fig6, {"K": K[:3], "phi": PHI}, **START).to_xarray()
    assert isinstance(stored, xr.Dataset)
    for name in ("linear_contact.K", "phi"):
        assert stored[name].attrs == computed[name].attrs
        assert stored[name].attrs["units"] == wanted[name].parameter.unit


def test_a_store_without_recorded_quantities_reads_back_without_them(fig6, tmp_path):
    """A store written before quantities were recorded (or with a damaged record) still opens;
    its quantities are simply not known."""
    path = tmp_path / "old.zarr"
    sweep_to_store(fig6, {"K": K[:2]}, **START, path=path)
    group = zarr.open_group(store=str(path), mode="r+")
    record = dict(group.attrs["granosc_sweep"])
    record.pop("quantities")
    group.attrs["granosc_sweep"] = record
    assert open_store(path).quantities == {} and open_store(path).to_result().quantities == {}
    record["quantities"] = [{"name": "linear_contact.K"}]  # no parameter: damaged
    group.attrs["granosc_sweep"] = record
    assert open_store(path).quantities == {}
    # and the sweep resumes on it as the same sweep (quantities are not compared)
    sweep_to_store(fig6, {"K": K[:2]}, **START, path=path)


@pytest.mark.parametrize("default", [Fraction(3, 2), 1.5, None])
def test_a_quantity_s_default_is_recorded_as_json_and_read_back_exactly(default):
    """JSON has no fraction: a parameter whose default is an exact fraction (a plugin may
    declare one) is kept as its text, and read back the same, of the same type."""
    import json

    from granosc.analysis.store import _quantity_of, _quantity_record
    from granosc.laws.parameter import Parameter
    from granosc.model.quantity import Quantity

    q = Quantity("wall.k", Parameter("k", "N/m", "wall stiffness", default=default, lower=0.0, shared=True), "wall")
    back = _quantity_of(json.loads(json.dumps(_quantity_record(q), allow_nan=False)))
    assert back == q and type(back.parameter.default) is type(default)
