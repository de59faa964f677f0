"""A sweep's progress bar is tqdm's (issue 12, item 4), shown only on a terminal and never with --json."""

from __future__ import annotations

import io
import sys

from granosc import cli
from granosc.analysis.sweep import terminal_progress

SWEEP = ["sweep", "--scenario", "fig6", "--param", "K", "--range", "1e4 mg/d:1e7 mg/d:4", "--log"]


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_bar_counts_points_to_the_end(monkeypatch):
    stream = _Terminal()
    monkeypatch.setattr(sys, "stderr", stream)
    for done in (0, 3, 7, 10):
        terminal_progress(done, 10)
    text = stream.getvalue()
    assert text.startswith("\r") and "sweep" in text and "10/10" in text and "point" in text
    assert text.endswith("\n") and text.count("\n") == 1  # one bar, closed at the last point, left on screen


def test_a_new_sweep_starts_a_new_bar(monkeypatch):
    stream = _Terminal()
    monkeypatch.setattr(sys, "stderr", stream)
    terminal_progress(5, 10)  # a sweep interrupted half-way
    terminal_progress(1, 4)  # the next one, of another size
    terminal_progress(4, 4)
    first, second, rest = stream.getvalue().split("\n")
    assert "5/10" in first and "1/4" in second and "4/4" in second and "/10" not in second and rest == ""


def test_a_resumed_store_starts_at_the_points_written(monkeypatch):
    stream = _Terminal()
    monkeypatch.setattr(sys, "stderr", stream)
    terminal_progress(6, 8)
    assert "6/8" in stream.getvalue()
    terminal_progress(8, 8)
    assert "8/8" in stream.getvalue()


def test_the_cli_draws_the_bar_on_a_terminal_only(monkeypatch, tmp_path, capsys):
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert cli.main([*SWEEP, "--csv", str(tmp_path / "k.csv")]) == 0
    assert "4/4" in terminal.getvalue()
    for stream, extra in ((io.StringIO(), []), (_Terminal(), ["--json"])):  # a pipe; --json on a terminal
        monkeypatch.setattr(sys, "stderr", stream)
        assert cli.main([*SWEEP, *extra]) == 0
        assert stream.getvalue() == ""
    capsys.readouterr()
