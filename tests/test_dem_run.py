"""``granosc dem run``: a deck run in LAMMPS with progress, resumably (issue 11, item 2).

Without LAMMPS: every error path of the command (no ``lmp``, a
``GRANOSC_LMP`` that names nothing, a program that is not LAMMPS or lacks
the GRANULAR package, ``--np 2`` without ``mpirun``, a directory that is no
deck, an old deck, a deck changed under its run, a run going on, a state
that cannot be resumed) is one line and status 2; the stitching of a run's
parts by step, on synthetic files (a killed part's extra samples and cut
last line, parts repeated or empty, and for any restart and kill points, a
hypothesis property: the stitched file is the uninterrupted one); the
parsing of LAMMPS's screen output and the progress it gives (rates and
times left by hand, redraws and plain lines at their intervals on a given
clock).  A stand-in LAMMPS (a script that writes what the deck would, as a
function of the step) runs the whole command in CI: killed after a restart
file and resumed, its series and slabs are the uninterrupted run's.

Where ``lmp`` is installed, a tiny real deck (330 grains, 20000 steps, about
a second) is run once uninterrupted and twice interrupted after a restart
file (a SIGKILL of granosc and LAMMPS together, as a machine that stops; a
Ctrl-C to both) and resumed: series.dat and slabs.dat are the uninterrupted
run's byte for byte.
"""

from __future__ import annotations

import doctest
import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc.dem import deck as dk
from granosc.dem import run as rn
from granosc.errors import ConfigError, GranoscError

from .conftest import cli_status

LMP = shutil.which("lmp")
needs_lammps = pytest.mark.skipif(LMP is None, reason="LAMMPS (lmp) is not installed")


def status(argv) -> int:
    return cli_status(argv)


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("granosc: error: ")]
    assert len(lines) == 1 and err.endswith(lines[0] + "\n"), err
    return lines[0]


def write_tiny_deck(where: Path, **changes) -> dk.Deck:
    """330 grains, 20000 steps (6000 of preparation), a restart file every 2000 and a sample every 20 steps."""
    model = where.parent / f"{where.name}.toml"
    model.write_text('[model]\nextends = "fig6"\n[flow]\nH0 = "8 d"\n')
    base = dict(
        angle=19.5, length=6.0, width=6.0, prep_time=2.7, run_time=6.3, sample_interval=0.009, restart_interval=0.9
    )
    setup = dk.chute_setup(granosc.load_model(model), dk.ChuteSettings(**{**base, **changes}), stiffness="2e4 mg/d")
    return dk.write_deck(setup, where)


@pytest.fixture(scope="module")
def deck_dir(tmp_path_factory):
    where = tmp_path_factory.mktemp("deck") / "tiny"
    write_tiny_deck(where)
    return where


@pytest.fixture
def deck(deck_dir, tmp_path):
    """A fresh copy of the tiny deck."""
    target = tmp_path / "run"
    shutil.copytree(deck_dir, target)
    return target


def executable(path: Path, text: str) -> Path:
    path.write_text(text)
    path.chmod(0o755)
    return path


# -- a stand-in for LAMMPS: what the deck writes, as a function of the step -----------------------------------

FAKE_LMP = f"""\
#!{sys.executable}
# A stand-in for LAMMPS running a granosc deck: the outputs are functions of the step, the restart files
# hold their step, the screen has LAMMPS's thermo lines and the deck's markers.  FAKE_LMP_KILL_AFTER=STEP
# makes it write half a segment more after that step's restart file (and half a line) and kill itself.
import math, os, re, signal, sys
from granosc.dem.deck import segment_ends, restart_file
args = sys.argv[1:]
if args == ["-h"]:
    print("\\nLarge-scale Atomic/Molecular Massively Parallel Simulator - 1 Jan 2099 - fake\\n")
    print("Installed packages:\\n\\n" + os.environ.get("FAKE_LMP_PACKAGES", "ASPHERE GRANULAR KSPACE") + "\\n")
    print("List of individual style options included in this LAMMPS executable")
    sys.exit(0)
var = {{}}
i = 0
while i < len(args):
    if args[i] == "-var":
        var[args[i + 1]] = args[i + 2]
        i += 3
    else:
        var[args[i]] = args[i + 1]
        i += 2
text = open(var["-in"]).read()
deck = {{k: int(v) for k, v in re.findall(r"^variable\\s+(\\w+) equal (\\d+)$", text, re.M)}}
start = int(var.get("resume_from", 0))
print("LAMMPS (fake)", flush=True)
if start:
    if open(var["restart_file"]).read() != f"step {{start}}\\n":
        print(f"ERROR: restart file {{var['restart_file']}} is not at step {{start}}", flush=True)
        sys.exit(1)
kill_after = int(os.environ.get("FAKE_LMP_KILL_AFTER", "-1"))
series = open(var.get("series_file", "series.dat"), "w")
slabs = open(var.get("slabs_file", "slabs.dat"), "w")
series.write("# Time-averaged data for fix series\\n# TimeStep v_t v_zcm\\n")
slabs.write("# Chunk-averaged data for fix slabs and group flow\\n# Timestep Number-of-chunks Total-count\\n"
            "# Chunk Coord1 Ncount density/number vx\\n")
def sample(s):
    series.write(f"{{s}} {{s * 0.25!r}} {{math.sin(s * 1e-3)!r}}\\n")
    slabs.write(f"{{s}} 2 {{s % 7}}\\n  1 0.5 {{s % 3}} {{math.cos(s)!r}} 0.1\\n  2 1.5 1 {{s * 1e-4!r}} 0.2\\n")
    series.flush(); slabs.flush()
ends = segment_ends(deck["prep_steps"], deck["total_steps"], deck["restart_every"])
written = set()
begin = start
for index, end in enumerate(ends):
    if end <= start:
        continue
    print("Step Time v_zcm v_vx v_ke c_coord", flush=True)
    for s in range(begin, end + 1):
        if s % deck["sample_every"] == 0 and s not in written:
            sample(s); written.add(s)
        if s % deck["thermo_every"] == 0 or s == begin or s == end:
            print(f"{{s:8d}} {{s * 0.25:12g}} 1.0 2.0 3.0 4.0", flush=True)
        if kill_after >= 0 and s >= kill_after + deck["restart_every"] // 2:
            series.write("999999 0.5")  # cut short by the kill
            series.flush()
            os.kill(os.getpid(), signal.SIGKILL)
    print("Loop time of 0.1 on 1 procs for 10 steps with 10 atoms", flush=True)
    with open(restart_file(index), "w") as fh:
        fh.write(f"step {{end}}\\n")
    if end == deck["prep_steps"]:
        open("prepared.restart", "w").write(f"step {{end}}\\n")
    print(f"granosc-restart {{restart_file(index)}} {{end}}", flush=True)
    begin = end
open("final.restart", "w").write(f"step {{ends[-1]}}\\n")
"""

FAKE_MPIRUN = f"""\
#!{sys.executable}
# A stand-in for mpirun: records its arguments, runs what follows -np N.
import os, sys
args = sys.argv[1:]
open(os.environ["FAKE_MPIRUN_LOG"], "a").write(" ".join(args) + "\\n")
at = args.index("-np")
os.execv(args[at + 2], args[at + 2:])
"""


@pytest.fixture
def fake_bin(tmp_path, monkeypatch):
    """A PATH holding only the stand-in ``lmp`` (and GRANOSC_LMP unset)."""
    where = tmp_path / "bin"
    where.mkdir()
    executable(where / "lmp", FAKE_LMP)
    monkeypatch.setenv("PATH", str(where))
    monkeypatch.delenv(rn.LMP_ENV, raising=False)
    monkeypatch.delenv("FAKE_LMP_KILL_AFTER", raising=False)
    return where


# -- finding LAMMPS and MPI: every error one line, status 2 ---------------------------------------------------


def test_no_lammps_on_path(deck, tmp_path, capsys, monkeypatch):
    empty = tmp_path / "empty"
    empty.mkdir()
    monkeypatch.setenv("PATH", str(empty))
    monkeypatch.delenv(rn.LMP_ENV, raising=False)
    assert status(["dem", "run", str(deck)]) == 2
    line = one_error_line(capsys)
    assert "LAMMPS not found: no 'lmp' on PATH and GRANOSC_LMP not set" in line
    assert "apt-get install lammps" in line and "conda install -c conda-forge lammps" in line
    assert not (deck / rn.STATE_FILE).exists()  # nothing started


def test_granosc_lmp_naming_nothing(deck, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv(rn.LMP_ENV, str(tmp_path / "no-such-lmp"))
    assert status(["dem", "run", str(deck)]) == 2
    line = one_error_line(capsys)
    assert f"GRANOSC_LMP={tmp_path / 'no-such-lmp'}: no such executable" in line


def test_granosc_lmp_is_used_before_path(deck, fake_bin, tmp_path, monkeypatch):
    other = tmp_path / "other"
    other.mkdir()
    executable(other / "my-lammps", FAKE_LMP)
    monkeypatch.setenv(rn.LMP_ENV, str(other / "my-lammps"))
    assert rn.find_lammps().executable == str(other / "my-lammps")
    monkeypatch.setenv(rn.LMP_ENV, "lmp")  # a name is looked up on PATH
    assert rn.find_lammps().executable == str(fake_bin / "lmp")
    monkeypatch.chdir(other)  # a relative path is made absolute: LAMMPS runs in the deck's directory
    monkeypatch.setenv(rn.LMP_ENV, "./my-lammps")
    assert rn.find_lammps().executable == str(other / "my-lammps")


def test_a_program_that_is_not_lammps(deck, fake_bin, capsys):
    executable(fake_bin / "lmp", "#!/bin/sh\necho hello\n")
    assert status(["dem", "run", str(deck)]) == 2
    assert "does not answer '-h' as LAMMPS does" in one_error_line(capsys)


def test_lammps_without_granular(deck, fake_bin, capsys, monkeypatch):
    monkeypatch.setenv("FAKE_LMP_PACKAGES", "KSPACE MANYBODY")
    assert status(["dem", "run", str(deck)]) == 2
    line = one_error_line(capsys)
    assert "has no GRANULAR package (installed: KSPACE MANYBODY)" in line and "apt-get install lammps" in line


def test_np_without_mpirun(deck, fake_bin, capsys):
    assert status(["dem", "run", str(deck), "--np", "2"]) == 2
    assert "--np 2 needs 'mpirun', not found on PATH" in one_error_line(capsys)
    assert status(["dem", "run", str(deck), "--np", "0"]) == 2
    assert "--np 0: expected a whole number of processes >= 1" in one_error_line(capsys)


def test_mpi_prefix_root_or_not():
    assert rn.mpi_prefix(1) == []
    assert rn.mpi_prefix(3, mpirun="mpirun", root=False) == ["mpirun", "-np", "3"]
    assert rn.mpi_prefix(3, mpirun="mpirun", root=True) == ["mpirun", "--allow-run-as-root", "-np", "3"]
    with pytest.raises(GranoscError, match="--np True"):
        rn.mpi_prefix(True)


def test_np_runs_through_mpirun(deck, fake_bin, tmp_path, capsys, monkeypatch):
    executable(fake_bin / "mpirun", FAKE_MPIRUN)
    log = tmp_path / "mpirun.log"
    monkeypatch.setenv("FAKE_MPIRUN_LOG", str(log))
    assert status(["dem", "run", str(deck), "--np", "2"]) == 0
    root = ["--allow-run-as-root"] if os.geteuid() == 0 else []
    assert log.read_text().split() == [
        *root,
        "-np",
        "2",
        str(fake_bin / "lmp"),
        "-in",
        "in.chute",
        "-log",
        "log.lammps",
    ]
    assert json.loads((deck / rn.STATE_FILE).read_text())["np"] == 2


def test_a_resume_keeps_the_runs_processes_unless_told(deck, fake_bin, tmp_path, capsys, monkeypatch):
    executable(fake_bin / "mpirun", FAKE_MPIRUN)
    monkeypatch.setenv("FAKE_MPIRUN_LOG", str(tmp_path / "mpirun.log"))
    monkeypatch.setenv("FAKE_LMP_KILL_AFTER", "4000")
    assert status(["dem", "run", str(deck), "--np", "2"]) == 2
    monkeypatch.setenv("FAKE_LMP_KILL_AFTER", "8000")
    capsys.readouterr()
    assert status(["dem", "run", str(deck)]) == 2  # no --np: the run's own 2
    assert "-np 2" in (tmp_path / "mpirun.log").read_text().splitlines()[-1]
    assert "warning" not in capsys.readouterr().err
    monkeypatch.delenv("FAKE_LMP_KILL_AFTER")
    assert status(["dem", "run", str(deck), "--np", "1"]) == 0
    assert (
        "dem run: warning: the run was started on 2 processes, goes on with 1: the series will not be the "
        "uninterrupted run's bit for bit"
    ) in capsys.readouterr().err
    assert len((tmp_path / "mpirun.log").read_text().splitlines()) == 2


# -- the directory: every error one line, status 2 --------------------------------------------------------------


def test_not_a_deck(tmp_path, capsys, fake_bin):
    assert status(["dem", "run", str(tmp_path / "none")]) == 2
    assert "none: no such directory" in one_error_line(capsys)
    (tmp_path / "empty").mkdir()
    assert status(["dem", "run", str(tmp_path / "empty")]) == 2
    assert "empty: not a granosc deck (no in.chute and deck.json" in one_error_line(capsys)
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "in.chute").write_text("units lj\n")
    (tmp_path / "other" / "deck.json").write_text("{}\n")
    assert status(["dem", "run", str(tmp_path / "other")]) == 2
    assert "not a deck granosc dem deck wrote" in one_error_line(capsys)


def test_an_old_deck_is_refused(deck, capsys, fake_bin):
    """A deck of the first dem deck (one run per stage, the restart command) cannot be resumed bit for bit."""
    text = (deck / "in.chute").read_text()
    (deck / "in.chute").write_text(text.replace("variable        resume_from index 0\n", ""))
    assert dk.read_deck(deck).resumable is False
    assert status(["dem", "run", str(deck)]) == 2
    assert "written by an older granosc dem deck" in one_error_line(capsys)


def test_outputs_of_a_run_granosc_did_not_start(deck, capsys, fake_bin):
    (deck / "log.lammps").write_text("LAMMPS (29 Sep 2021)\n")
    assert status(["dem", "run", str(deck)]) == 2
    assert "holds outputs of a LAMMPS run that granosc dem run did not start (log.lammps)" in one_error_line(capsys)


def test_a_bad_state_file(deck, capsys, fake_bin):
    (deck / rn.STATE_FILE).write_text("{not json")
    assert status(["dem", "run", str(deck)]) == 2
    assert "run.json: not the state of a granosc dem run" in one_error_line(capsys)
    (deck / rn.STATE_FILE).write_text('{"total_steps": 5}')
    assert status(["dem", "run", str(deck)]) == 2
    assert "missing or bad 'deck_sha256'" in one_error_line(capsys)


def test_a_deck_changed_under_its_run(deck, capsys, fake_bin):
    rn.RunState(deck_sha256="0" * 64, total_steps=20000).save(deck / rn.STATE_FILE)
    assert status(["dem", "run", str(deck)]) == 2
    assert "in.chute: changed since the run" in one_error_line(capsys)


def test_a_run_going_on_is_left_alone(deck, capsys, fake_bin):
    import fcntl

    with open(deck / rn.LOCK_FILE, "w") as held:
        held.write("12345\n")
        held.flush()
        fcntl.flock(held, fcntl.LOCK_EX)
        assert status(["dem", "run", str(deck)]) == 2
        assert "a granosc dem run is going on in it (pid 12345)" in one_error_line(capsys)
    assert not (deck / rn.STATE_FILE).exists()


def test_a_finished_run_needs_no_lammps(deck, tmp_path, capsys, monkeypatch):
    state = rn.RunState(
        deck_sha256="whatever",
        total_steps=20000,
        steps_done=20000,
        restart="restart.b",
        finished=True,
        lammps={"executable": "/usr/bin/lmp", "version": "29 Sep 2021"},
    )
    state.save(deck / rn.STATE_FILE)
    monkeypatch.setenv("PATH", str(tmp_path))  # no LAMMPS anywhere
    assert status(["dem", "run", str(deck)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{deck}: the run is finished (step 20000 of 20000, t = ")
    assert status(["dem", "run", str(deck), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "already finished" and data["steps_run"] == 0


def test_a_restart_file_gone_or_written_over(deck, fake_bin, capsys, monkeypatch):
    monkeypatch.setenv("FAKE_LMP_KILL_AFTER", "4000")
    assert status(["dem", "run", str(deck)]) == 2
    capsys.readouterr()
    state = json.loads((deck / rn.STATE_FILE).read_text())
    assert state["steps_done"] == 4000 and state["restart"] == "restart.b"
    (deck / "restart.b").write_text("step 8000\n")  # as if written again after the state recorded it
    assert status(["dem", "run", str(deck)]) == 2
    assert "restart.b: written again since run.json recorded it at step 4000" in one_error_line(capsys)
    (deck / "restart.b").unlink()
    assert status(["dem", "run", str(deck)]) == 2
    assert "restart.b: the restart file of step 4000 is gone" in one_error_line(capsys)


# -- the whole command on a stand-in LAMMPS ---------------------------------------------------------------------


def test_stand_in_run_killed_and_resumed_equals_the_uninterrupted_one(
    deck_dir, tmp_path, fake_bin, capsys, monkeypatch
):
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    shutil.copytree(deck_dir, whole)
    shutil.copytree(deck_dir, cut)
    assert status(["dem", "run", str(whole)]) == 0
    out = capsys.readouterr().out
    assert f"{whole}: finished: step 20000" in out and "series.dat 1001, slabs.dat 1001" in out

    monkeypatch.setenv("FAKE_LMP_KILL_AFTER", "8000")
    assert status(["dem", "run", str(cut)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"dem run: {cut}: from the start to step 20000, LAMMPS 1 Jan 2099 - fake")
    line = next(li for li in err.splitlines() if li.startswith("granosc: error: "))
    assert "LAMMPS was ended by signal SIGKILL at step 9000 of 20000" in line
    assert f"'granosc dem run {cut}' goes on from step 8000" in line
    # what the killed run left: its samples past the restart file, and a cut line
    assert (cut / "series.dat").read_text().endswith("999999 0.5")

    monkeypatch.delenv("FAKE_LMP_KILL_AFTER")
    assert status(["dem", "run", str(cut), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["status"] == "finished" and summary["resumed_from"] == 8000 and summary["steps_run"] == 12000
    # the segment ending at 8000 is the fourth (2000, 4000, 6000, 8000): it wrote restart.b
    assert summary["command"] == [
        str(fake_bin / "lmp"),
        "-in",
        "in.chute",
        "-log",
        "log.8000.lammps",
        "-var",
        "resume_from",
        "8000",
        "-var",
        "restart_file",
        "restart.b",
        "-var",
        "series_file",
        "series.8000.dat",
        "-var",
        "slabs_file",
        "slabs.8000.dat",
    ]
    for name in ("series.dat", "slabs.dat"):
        assert (cut / name).read_bytes() == (whole / name).read_bytes(), name
    assert not (cut / "series.8000.dat").exists() and not (cut / "slabs.8000.dat").exists()  # stitched, removed
    state = json.loads((cut / rn.STATE_FILE).read_text())
    assert state["finished"] and [h["outcome"] for h in state["history"]] == ["was ended by signal SIGKILL", "finished"]
    assert status(["dem", "run", str(cut)]) == 0
    assert "the run is finished" in capsys.readouterr().out


def test_a_killed_granosc_leaves_its_part_to_the_next_run(deck_dir, tmp_path, fake_bin, capsys, monkeypatch):
    """granosc itself killed while a resumed part ran: the next run stitches that part first."""
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    shutil.copytree(deck_dir, whole)
    shutil.copytree(deck_dir, cut)
    assert status(["dem", "run", str(whole)]) == 0
    monkeypatch.setenv("FAKE_LMP_KILL_AFTER", "4000")
    assert status(["dem", "run", str(cut)]) == 2
    monkeypatch.setenv("FAKE_LMP_KILL_AFTER", "12000")
    assert status(["dem", "run", str(cut)]) == 2
    # as granosc killed at that moment would leave it: the part named in the state, not stitched
    state = json.loads((cut / rn.STATE_FILE).read_text())
    state["parts"] = [{"from": 4000, "series": "series.4000.dat", "slabs": "slabs.4000.dat", "log": "log.4000.lammps"}]
    (cut / "series.dat").write_text(re.split(r"^4000 ", (cut / "series.dat").read_text(), flags=re.M)[0])
    shutil.copy(whole / "series.dat", cut / "series.4000.dat")
    (cut / rn.STATE_FILE).write_text(json.dumps(state))
    monkeypatch.delenv("FAKE_LMP_KILL_AFTER")
    capsys.readouterr()
    assert status(["dem", "run", str(cut)]) == 0
    assert "from step 12000" in capsys.readouterr().out
    assert (cut / "series.dat").read_bytes() == (whole / "series.dat").read_bytes()


def test_a_run_whose_granosc_was_killed_after_lammps_finished(deck_dir, tmp_path, fake_bin, capsys):
    """LAMMPS wrote its last restart file and granosc was killed before it noted the end: nothing is run again."""
    cut = tmp_path / "cut"
    shutil.copytree(deck_dir, cut)
    assert status(["dem", "run", str(cut)]) == 0
    state = json.loads((cut / rn.STATE_FILE).read_text())
    state["finished"] = False
    (cut / rn.STATE_FILE).write_text(json.dumps(state))
    (fake_bin / "lmp").unlink()  # LAMMPS is not needed, nor started
    capsys.readouterr()
    assert status(["dem", "run", str(cut)]) == 0
    assert "the run is finished (step 20000 of 20000" in capsys.readouterr().out
    assert json.loads((cut / rn.STATE_FILE).read_text())["finished"] is True


def test_a_resumed_lammps_that_fails_at_once_loses_nothing(deck_dir, tmp_path, fake_bin, capsys, monkeypatch):
    cut = tmp_path / "cut"
    shutil.copytree(deck_dir, cut)
    monkeypatch.setenv("FAKE_LMP_KILL_AFTER", "8000")
    assert status(["dem", "run", str(cut)]) == 2
    before = (cut / "series.dat").read_text()
    executable(
        fake_bin / "lmp",
        FAKE_LMP.replace(
            'print("LAMMPS (fake)", flush=True)',
            'print("LAMMPS (fake)", flush=True)\nif "resume_from" in var:\n'
            '    print("ERROR: Invalid run command upto value (src/run.cpp:117)")'
            "\n    sys.exit(1)",
        ),
    )
    capsys.readouterr()
    assert status(["dem", "run", str(cut)]) == 2
    line = one_error_line(capsys)
    assert "LAMMPS stopped with status 1 at step 8000 of 20000: ERROR: Invalid run command upto value" in line
    # the failed part had no sample: the samples the killed run wrote are kept (its cut line is not)
    assert (cut / "series.dat").read_text() == before.rsplit("\n", 1)[0] + "\n"


# -- stitching the parts of a run -------------------------------------------------------------------------------

SERIES_HEADER = "# Time-averaged data for fix series\n# TimeStep v_t v_zcm\n"
SLABS_HEADER = (
    "# Chunk-averaged data for fix slabs and group flow\n# Timestep Number-of-chunks Total-count\n"
    "# Chunk Coord1 Ncount density/number vx\n"
)


def series_text(steps) -> str:
    return SERIES_HEADER + "".join(f"{s} {s * 0.1!r} {s % 13 * 0.37!r}\n" for s in steps)


def slabs_text(steps) -> str:
    return SLABS_HEADER + "".join(f"{s} 2 {s % 5}\n  1 0.5 {s % 3} {s * 0.01!r} 0\n  2 1.5 0 0 {s!r}\n" for s in steps)


def test_stitch_replaces_a_killed_parts_extra_samples():
    first = rn.read_blocks(series_text(range(0, 160, 10)) + "160 16.0", chunked=False)  # killed at 160
    assert first.dropped == 1 and first.steps[-1] == 150
    resumed = rn.read_blocks(series_text(range(100, 310, 10)), chunked=False)  # from the restart at 100
    whole = rn.stitch([(100, resumed), (0, first)])
    assert whole.header + "".join(whole.texts) == series_text(range(0, 310, 10))


def test_stitch_chunk_blocks_and_a_cut_block():
    text = slabs_text(range(0, 60, 20))
    cut = text + "60 2 4\n  1 0.5 0 0.6 0\n"  # a block short of one row
    blocks = rn.read_blocks(cut, chunked=True)
    assert blocks.steps == (0, 20, 40) and blocks.dropped == 2
    assert blocks.header + "".join(blocks.texts) == text
    resumed = rn.read_blocks(slabs_text(range(40, 120, 20)), chunked=True)
    whole = rn.stitch([(0, blocks), (40, resumed)])
    assert whole.header + "".join(whole.texts) == slabs_text(range(0, 120, 20))


def test_stitch_a_repeated_start_keeps_the_later_part():
    first = rn.read_blocks(series_text(range(0, 50, 10)), chunked=False)
    stale = rn.read_blocks(series_text(range(20, 40, 10)), chunked=False)
    again = rn.read_blocks(series_text(range(20, 90, 10)), chunked=False)
    assert rn.stitch([(0, first), (20, stale), (20, again)]).steps == tuple(range(0, 90, 10))


def test_read_blocks_refuses_steps_that_do_not_rise():
    with pytest.raises(ConfigError, match="step 10 after step 20"):
        rn.read_blocks(series_text([0, 20, 10]), chunked=False)


def test_read_blocks_drops_a_line_of_too_few_fields_and_what_follows():
    blocks = rn.read_blocks(SERIES_HEADER + "0 0.0 1.0\n10 1.0\n20 2.0 3.0\n", chunked=False)
    assert blocks.steps == (0,) and blocks.dropped == 2


def test_stitch_files_in_a_directory(tmp_path):
    (tmp_path / "series.dat").write_text(series_text(range(0, 100, 10)))
    (tmp_path / "series.50.dat").write_text(series_text(range(50, 200, 10)))
    (tmp_path / "series.150.dat").write_text(SERIES_HEADER)  # failed before its first sample: replaces nothing
    assert (
        rn.stitch_files(tmp_path, "series", [(50, "series.50.dat"), (150, "series.150.dat"), (170, "missing.dat")])
        == 20
    )
    assert (tmp_path / "series.dat").read_text() == series_text(range(0, 200, 10))
    (tmp_path / "slabs.dat").write_text(slabs_text([0, 20]) + "40 2 1\n")
    assert rn.stitch_files(tmp_path, "slabs", []) == 2
    assert (tmp_path / "slabs.dat").read_text() == slabs_text([0, 20])


@settings(max_examples=80, deadline=None)
@given(data=st.data())
def test_stitched_parts_are_the_uninterrupted_series(data):
    """Any chain of resumes: each part starts at a restart step not after the step its predecessor was killed
    at, goes on past its own later restarts, and is killed anywhere (with a cut line); the last one finishes."""
    sample, restart, total = 10, 50, 600
    restarts = list(range(0, total, restart))
    chunked = data.draw(st.booleans())
    make = slabs_text if chunked else series_text
    parts, start = [], 0
    while True:
        finished = data.draw(st.booleans()) or len(parts) > 6
        killed = total if finished else data.draw(st.integers(start + 1, total - 1))
        text = make(range(start, killed + 1, sample))
        if not finished and data.draw(st.booleans()):
            text += f"{killed + sample} 1.0"  # a line cut short
        parts.append((start, rn.read_blocks(text, chunked=chunked)))
        if finished:
            break
        start = data.draw(st.sampled_from([r for r in restarts if start <= r <= killed]))
    whole = rn.stitch(parts)
    assert whole.header + "".join(whole.texts) == make(range(0, total + 1, sample))


# -- LAMMPS's screen output and the progress it gives -----------------------------------------------------------

SCREEN = """\
LAMMPS (29 Sep 2021 - Update 2)
Setting up Verlet run ...
  Current step  : 6000
Per MPI rank memory allocation (min/avg/max) = 10.35 | 10.35 | 10.35 Mbytes
Step Time v_zcm v_vx v_ke c_coord 
    6000    2.7007395    10.578863   0.97840170    2.9715762   0.12727273 
    6200    2.7907642    10.398863   0.99840170    3.0715762   0.22727273 
Loop time of 0.0845 on 1 procs for 2000 steps with 353 atoms

granosc-restart restart.a 8000
ERROR: Lost atoms: original 353 current 352 (src/thermo.cpp:481)
Last command: run 10000 upto
"""  # noqa: W291 (LAMMPS ends its thermo lines with a space, as copied here)


def test_output_parser_on_lammps_screen_output():
    parser = rn.OutputParser()
    events = [e for e in map(parser.feed, SCREEN.splitlines(keepends=True)) if e is not None]
    assert events == [rn.ThermoStep(6000), rn.ThermoStep(6200), rn.RestartWritten("restart.a", 8000)]
    assert parser.error == "ERROR: Lost atoms: original 353 current 352 (src/thermo.cpp:481)"
    assert parser.tail[-1] == "Last command: run 10000 upto"


def test_output_parser_ignores_numbers_outside_thermo_output():
    parser = rn.OutputParser()
    lines = [
        "  1 by 1 by 1 MPI processor grid",
        "353 atoms",
        "12 34 56 78 90 12",
        "Step Time v_zcm",
        "100 0.1",
        "100 0.1 5.0",
        "echo granosc-restart restart.a 100",
    ]
    assert [parser.feed(line) for line in lines] == [None] * 5 + [rn.ThermoStep(100), None]


class Clock:
    def __init__(self):
        self.now = 1000.0

    def __call__(self):
        return self.now


def test_progress_rate_and_time_left_by_hand():
    clock, out = Clock(), io.StringIO()
    report = rn.ProgressReport(100000, 1e-4, out, terminal=False, clock=clock)
    assert report.update(20000) is None  # no rate yet: no plain line
    assert report.text(20000, clock.now) == "step 20000 of 100000 (20.0%), t = 2 of 10 sqrt(d/g), measuring steps/s"
    clock.now += 40.0
    # 10000 steps in 40 s: 250 steps/s, 70000 steps left: 280 s
    assert report.update(30000) == ("step 30000 of 100000 (30.0%), t = 3 of 10 sqrt(d/g), 250 steps/s, 4 min 40 s left")
    assert out.getvalue() == "dem run: " + report.text(30000, clock.now) + "\n"


def test_progress_plain_lines_not_too_often():
    clock, out = Clock(), io.StringIO()
    report = rn.ProgressReport(10**6, 1e-4, out, terminal=False, clock=clock)
    shown = []
    for k in range(200):  # a thermo line every second for 200 s
        shown.append(report.update(1000 * k, restart=k % 7 == 0) is not None)
        clock.now += 1.0
    assert sum(shown) == 199 // rn.PLAIN_INTERVAL == 6  # one per PLAIN_INTERVAL s, the first after one
    assert "\r" not in out.getvalue() and out.getvalue().count("\n") == sum(shown)
    report.close()
    assert out.getvalue().count("\n") == sum(shown)


def test_progress_on_a_terminal_redraws_one_line():
    clock, out = Clock(), io.StringIO()
    report = rn.ProgressReport(10**6, 1e-4, out, terminal=True, clock=clock)
    assert rn.TERMINAL_REFRESH == 0.5
    for k in range(20):  # eight a second from 0 to 2.375 s: drawn at 0, 0.5, 1, 1.5 and 2 s
        report.update(100 * k)
        clock.now += 0.125
    report.update(2000, restart=True)  # a restart file: drawn at once
    text = out.getvalue()
    assert text.count("\r") == 5 + 1 and "\n" not in text
    assert text.endswith("\x1b[K")
    report.close()
    assert out.getvalue().endswith("\n")


@pytest.mark.parametrize(
    "seconds, text",
    [
        (0, "0 s"),
        (59.4, "59 s"),
        (60, "1 min 00 s"),
        (3599, "59 min 59 s"),
        (3600, "1 h 00 min"),
        (90061, "25 h 01 min"),
    ],
)
def test_format_duration(seconds, text):
    assert rn.format_duration(seconds) == text


def test_module_examples_run():
    result = doctest.testmod(rn, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 8 and result.failed == 0


# -- a real tiny run, interrupted and resumed (where LAMMPS is installed) -----------------------------------------

WRAPPER = f"""\
#!{sys.executable}
# LAMMPS with its screen output passed on; once the restart file of step STOP_AT is written (its line passed
# on), the whole process group gets the signal STOP_WITH: a machine that stops (SIGKILL), a Ctrl-C (SIGINT).
import os, signal, subprocess, sys
if sys.argv[1:] == ["-h"]:
    os.execv({LMP!r}, [{LMP!r}, "-h"])
stop_at, how = os.environ["STOP_AT"], getattr(signal, os.environ["STOP_WITH"])
lmp = subprocess.Popen([{LMP!r}, *sys.argv[1:]], stdout=subprocess.PIPE, text=True)
for line in lmp.stdout:
    sys.stdout.write(line)
    sys.stdout.flush()
    if line.split()[:1] == ["granosc-restart"] and line.split()[2] == stop_at:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        os.killpg(os.getpgid(0), how)
sys.exit(lmp.wait())
"""


def granosc_run(directory: Path, env: dict) -> subprocess.CompletedProcess:
    """``granosc dem run DIR`` as a program of its own session (its group is what a signal is sent to)."""
    return subprocess.run(
        [sys.executable, "-m", "granosc", "dem", "run", str(directory)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        start_new_session=True,
    )


#: The bases of the real runs: the deck's own (grains never reach the floor), and one so sparse (5 % of the
#: area) that grains fall through to the floor, whose shear history must come back from the restart file.
BASES = {"dense": dk.BASE_AREA_FRACTION, "sparse": 0.05}


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """Each base's deck and its uninterrupted run: base -> (deck directory, run directory)."""
    runs = {}
    for name, fraction in BASES.items():
        where = tmp_path_factory.mktemp(name)
        write_tiny_deck(where / "deck", base_area_fraction=fraction)
        shutil.copytree(where / "deck", where / "run")
        done = granosc_run(where / "run", dict(os.environ))
        assert done.returncode == 0, done.stderr
        runs[name] = where / "deck", where / "run"
    return runs


@needs_lammps
@pytest.mark.parametrize(
    "base, how, code, stop_at",
    [
        # a machine that stops, in the target stage past the preparation's end (6000); with sorting left on, the
        # resumed series differ in their last bits (measured: this fails)
        ("dense", "SIGKILL", -signal.SIGKILL, 8000),
        # a Ctrl-C where the ghost atoms were renumbered at the boundary: without the contact computes made again
        # at each segment, the uninterrupted run's coordination is stale there (measured: this fails)
        ("sparse", "SIGINT", 130, 10000),
    ],
)
def test_lammps_run_interrupted_and_resumed_equals_the_uninterrupted_run(
    uninterrupted, tmp_path, base, how, code, stop_at
):
    deck_dir, whole = uninterrupted[base]
    cut = tmp_path / "run"
    shutil.copytree(deck_dir, cut)
    wrapper = executable(tmp_path / "lmp-then-stop", WRAPPER)
    done = granosc_run(cut, {**os.environ, rn.LMP_ENV: str(wrapper), "STOP_AT": str(stop_at), "STOP_WITH": how})
    assert done.returncode == code, done.stderr
    state = json.loads((cut / rn.STATE_FILE).read_text())
    ends = dk.read_deck(cut).segment_ends
    before, file = ends[ends.index(stop_at) - 1], dk.restart_file(ends.index(stop_at))
    assert not state["finished"] and state["steps_done"] in (before, stop_at)  # a kill may beat the state's update
    if how == "SIGINT":  # a Ctrl-C: granosc stops LAMMPS, stitches and says how to go on
        assert state["steps_done"] == stop_at
        assert f"'granosc dem run {cut}' goes on from step {stop_at} ({file})" in done.stderr
        assert done.stderr.rstrip().endswith("granosc: interrupted")
    again = granosc_run(cut, {k: v for k, v in os.environ.items() if k != rn.LMP_ENV})
    assert again.returncode == 0, again.stderr
    assert f"going on from step {state['steps_done']}" in again.stderr
    for name in ("series.dat", "slabs.dat"):
        assert (cut / name).read_bytes() == (whole / name).read_bytes(), name
    assert len((cut / "series.dat").read_text().splitlines()) == 2 + 20000 // 20 + 1


FAKE_MPI_ENV = f"""\
#!{sys.executable}
# A stand-in for mpirun that records the Open MPI settings it is given, then runs what follows -np N.
import json, os, sys
args = sys.argv[1:]
with open(os.environ["FAKE_MPIRUN_LOG"], "w") as fh:
    json.dump({{k: v for k, v in os.environ.items() if k.startswith("OMPI_MCA_")}}, fh)
at = args.index("-np")
os.execv(args[at + 2], args[at + 2:])
"""


@pytest.mark.parametrize("np_", [1, 2])
def test_lammps_runs_with_open_mpi_kept_off_the_network(deck, fake_bin, tmp_path, monkeypatch, np_):
    """Open MPI's daemon and LAMMPS listened on 0.0.0.0 (measured): the run gives LAMMPS
    shared-memory transport, the loopback, and for one process no daemon; a user's own
    setting is kept."""
    import json

    log = tmp_path / "env.json"
    monkeypatch.setenv("FAKE_MPIRUN_LOG", str(log))
    monkeypatch.setenv("OMPI_MCA_btl_tcp_if_include", "eth7")  # the user's: kept
    seen = {}
    real_popen = rn.subprocess.Popen

    def popen(command, *args, env=None, **kwargs):
        if "-in" in command:  # the run itself (not the 'lmp -h' probe, which is one process)
            seen.update({k: v for k, v in (env or {}).items() if k.startswith("OMPI_MCA_")})
        return real_popen(command, *args, env=env, **kwargs)

    monkeypatch.setattr(rn.subprocess, "Popen", popen)
    if np_ > 1:
        executable(fake_bin / "mpirun", FAKE_MPI_ENV)
    assert status(["dem", "run", str(deck), "--np", str(np_)]) == 0
    assert seen["OMPI_MCA_btl"] == "self,vader" and seen["OMPI_MCA_oob_tcp_if_include"] == "lo"
    assert seen["OMPI_MCA_btl_tcp_if_include"] == "eth7"
    assert seen.get("OMPI_MCA_ess_singleton_isolated") == ("1" if np_ == 1 else None)
    if np_ > 1:
        assert json.loads(log.read_text()) == seen  # what mpirun itself was given


@needs_lammps
def test_a_real_one_process_lammps_run_listens_on_no_port(tmp_path):
    """The real ``lmp`` of this machine, run as granosc runs it: no socket of its own,
    and no Open MPI daemon (which listened on every interface)."""
    import subprocess
    import time

    spin = tmp_path / "spin.in"
    spin.write_text("variable a loop 2000000\nlabel l\nnext a\njump SELF l\n")
    proc = subprocess.Popen(
        [LMP, "-in", str(spin), "-log", "none", "-screen", "none"],
        env=rn.local_mpi(dict(os.environ), 1),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        time.sleep(1.0)
        assert proc.poll() is None
        kids = Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()
        assert kids == []  # no orted
        inodes = {
            os.readlink(f"/proc/{proc.pid}/fd/{fd}")
            for fd in os.listdir(f"/proc/{proc.pid}/fd")
            if os.readlink(f"/proc/{proc.pid}/fd/{fd}").startswith("socket:")
        }
        listening = [
            line
            for table in ("/proc/net/tcp", "/proc/net/tcp6")
            for line in Path(table).read_text().splitlines()[1:]
            if line.split()[3] == "0A" and f"socket:[{line.split()[9]}]" in inodes
        ]
        assert listening == []
    finally:
        proc.kill()
        proc.wait()
