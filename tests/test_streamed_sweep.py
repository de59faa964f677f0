"""Grids beyond memory go to the chunked path (issue 9, item 3).

A sweep of more than ``memory_points`` points is computed piece by piece,
a few pieces in flight, and its rows written to the CSV file as they come,
in grid order: the file equals what the in-memory path writes, memory stays
that of the pieces in flight, and an interrupted run leaves no file.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import granosc
import granosc.analysis.sweep as sweep_module
from granosc.analysis.sweep import StreamedSweep
from granosc.io.atomic import TEMP_SUFFIX

K = np.geomspace(41.0, 4109.0, 7)  # N/m
PHI = np.radians([17.5, 18.0])
START = dict(nu=0.6007)


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6").model


@pytest.fixture
def small_pieces(monkeypatch):
    monkeypatch.setattr(sweep_module, "STREAM_PIECE", 3)  # 14 points: five pieces, the last one short


def test_the_streamed_csv_is_the_in_memory_one(fig6, tmp_path, small_pieces):
    whole = granosc.sweep(fig6, {"K": K, "phi": PHI}, **START, executor=ThreadPoolExecutor(1))
    whole.write_csv(tmp_path / "whole.csv")
    streamed = granosc.sweep(
        fig6,
        {"K": K, "phi": PHI},
        **START,
        executor=ThreadPoolExecutor(2),
        out=tmp_path / "streamed.csv",
        memory_points=5,
    )
    assert isinstance(streamed, StreamedSweep)
    assert (tmp_path / "streamed.csv").read_bytes() == (tmp_path / "whole.csv").read_bytes()
    assert streamed.count == 14 and streamed.kinds == {"periodic": 14}
    freq = whole.column("frequency_hz")
    assert streamed.frequency_range == (freq.min(), freq.max())
    assert streamed.to_dict()["count"] == 14


def test_a_grid_within_memory_is_returned_whole_and_written(fig6, tmp_path):
    result = granosc.sweep(fig6, {"K": K[:3]}, **START, executor=ThreadPoolExecutor(1), out=tmp_path / "k.csv")
    assert len(result.points) == 3 and len((tmp_path / "k.csv").read_text().splitlines()) == 4


def test_a_grid_beyond_memory_without_a_file_is_one_clear_error(fig6):
    with pytest.raises(granosc.ParameterError) as exc:
        granosc.sweep(fig6, {"K": K}, **START, executor=ThreadPoolExecutor(1), memory_points=5)
    msg = str(exc.value)
    assert "a grid of 7 points is more than memory_points = 5" in msg and "--csv FILE" in msg
    assert "--memory-points N" in msg


class CountingExecutor(ThreadPoolExecutor):
    """Records the most tasks pending at once."""

    def __init__(self, workers):
        super().__init__(workers)
        self.pending = self.most = 0
        self.lock = threading.Lock()

    def submit(self, fn, *args, **kwargs):
        with self.lock:
            self.pending += 1
            self.most = max(self.most, self.pending)
        fut = super().submit(fn, *args, **kwargs)
        fut.add_done_callback(self._done)
        return fut

    def _done(self, _):
        with self.lock:
            self.pending -= 1


def test_only_a_few_pieces_are_in_flight(fig6, tmp_path, small_pieces):
    executor = CountingExecutor(1)
    granosc.sweep(fig6, {"K": K, "phi": PHI}, **START, executor=executor, out=tmp_path / "s.csv", memory_points=5)
    assert 1 <= executor.most <= 2  # two per worker, not the five pieces of the grid


def test_an_interrupted_streamed_sweep_leaves_no_file(fig6, tmp_path, small_pieces, monkeypatch):
    real = sweep_module.run_chunk
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(sweep_module, "run_chunk", interrupted)
    target = tmp_path / "s.csv"
    with pytest.raises(KeyboardInterrupt):
        granosc.sweep(fig6, {"K": K, "phi": PHI}, **START, executor=ThreadPoolExecutor(1), out=target, memory_points=5)
    assert list(tmp_path.iterdir()) == []  # neither the CSV nor its temporary file
    assert not any(p.name.endswith(TEMP_SUFFIX) for p in tmp_path.iterdir())


def test_the_cli_streams_a_grid_beyond_memory(tmp_path, capsys):
    from granosc import cli

    csv = tmp_path / "k.csv"
    argv = [
        "sweep",
        "--scenario",
        "fig6",
        "--param",
        "K",
        "--range",
        "1e4 mg/d:1e6 mg/d:7",
        "--log",
        "--memory-points",
        "5",
        "--workers",
        "1",
    ]
    assert cli.main(argv + ["--csv", str(csv)]) == 0
    out = capsys.readouterr().out
    assert "7 points (exact), streamed; orbits: periodic 7" in out and f"wrote {csv}" in out
    assert len(csv.read_text().splitlines()) == 8
    for extra, fragment in (
        ((), "give --csv FILE"),
        (
            ("--csv", str(tmp_path / "b.csv"), "--plot", str(tmp_path / "b.png")),
            "--plot: a grid of more than --memory-points 5",
        ),
    ):
        assert cli.main(argv + list(extra)) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("granosc: error:") and fragment in err
