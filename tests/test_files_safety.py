"""Where granosc writes (issue 9, items 1 and 2): names from files are slugs
that stay in the output directory, inputs are never written over, a directory
with files granosc did not write is refused without --force, stale figures
are removed, and every write is atomic, with errors naming the file."""

from __future__ import annotations

import errno
import json
import os
import stat
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc.output import files
from granosc.output.files import MANIFEST, SLUG_MAX, TEMP_SUFFIX, OutputDir, atomic_open, atomic_path, slug

# a model with an orbit to draw: fig6 with [initial] and [solve], under a name chosen by the test
NAMED = '[model]\nextends = "fig6"\nname = {name}\n'


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granosc: error: "), err
    return lines[0]


def temps(directory: Path) -> list[str]:
    return [p.name for p in directory.iterdir() if p.name.endswith(TEMP_SUFFIX)]


# -- slugs and the resolved-path check ------------------------------------------------------


@pytest.mark.parametrize(
    "text, expected",
    [
        ("/elsewhere/x", "elsewhere_x"),
        ("../../x", "x"),
        ("fig6", "fig6"),
        ("fig 6\n", "fig_6"),
        ("a\nb", "a_b"),
        ("", "model"),
        ("..", "model"),
        (".hidden", "hidden"),
        ("C:\\x\\y", "C_x_y"),
        ("Young–Alder ν", "Young_Alder"),
        ("Carnahan-Stärling", "Carnahan-Starling"),
    ],
)
def test_slug_examples(text, expected):
    assert slug(text) == expected


@settings(max_examples=300, deadline=None)
@given(st.text())
def test_a_slug_is_one_safe_name_that_stays_in_its_directory(tmp_path_factory, text):
    name = slug(text)
    assert name and len(name) <= SLUG_MAX and name == Path(name).name
    assert not name.startswith(".") and all(c.isascii() and (c.isalnum() or c in "._-") for c in name)
    root = tmp_path_factory.getbasetemp().resolve()
    assert files.inside(root, name).parent == root


@pytest.mark.parametrize("name", ["../x", "/abs/x", "sub/../../x", "..", ""])
def test_inside_refuses_a_name_that_leaves_the_directory(tmp_path, name):
    with pytest.raises(granosc.ParameterError, match="outside the output directory"):
        files.inside(tmp_path, name)


@pytest.mark.parametrize("name", ['"/elsewhere/x"', '"../../x"', '"a\\nb"', '"..."'])
def test_run_keeps_a_figure_named_by_the_model_file_in_the_output_directory(run_cli, write_model, tmp_path, name):
    model = write_model(NAMED.format(name=name))
    out = tmp_path / "deep" / "out"
    status, stdout, err = run_cli("run", model, "--out", str(out))
    assert status == 0, err
    figures = sorted(p.name for p in out.iterdir() if p.suffix == ".png")
    assert len(figures) == 1 and figures[0] == slug(json.loads(name)) + ".png"
    assert f"figure: {out / figures[0]}" in stdout
    # nothing anywhere else: not beside the model, not above the output directory, not at the root
    assert sorted(p.name for p in tmp_path.iterdir()) == ["deep", "model.toml"]
    assert sorted(p.name for p in (tmp_path / "deep").iterdir()) == ["out"]
    assert not Path("/elsewhere").exists()
    assert json.loads((out / MANIFEST).read_text())["files"] == figures


# -- input files ----------------------------------------------------------------------------


@pytest.fixture
def fig6_file(write_model):
    path = Path(write_model('[model]\nextends = "fig6"\n'))
    return path, path.read_bytes()


@pytest.mark.parametrize("flag", ["--csv", "--plot"])
def test_solve_never_writes_over_its_model_file(run_cli, fig6_file, flag):
    path, before = fig6_file
    target = str(path) if flag == "--csv" else str(path.with_suffix(".png"))
    if flag == "--plot":  # the figure's name is the model file through a link
        os.symlink(path, target)
    status, out, err = run_cli("solve", str(path), flag, target)
    assert status == 2 and out == ""
    assert "is the input file" in one_line(err) and target in err
    assert path.read_bytes() == before and temps(path.parent) == []


def test_a_hard_link_to_the_model_file_is_the_model_file(run_cli, fig6_file):
    path, before = fig6_file
    link = path.with_name("other.csv")
    os.link(path, link)
    status, _, err = run_cli("solve", str(path), "--csv", str(link))
    assert status == 2 and "is the input file" in one_line(err)
    assert path.read_bytes() == before


@pytest.mark.parametrize(
    "command, extra",
    [
        ("bifurcation", ["--param", "nu0", "--range", "0.59:0.61:5"]),
        ("sweep", ["--param", "K", "--range", "1e5 mg/d:1e6 mg/d:3", "--workers", "1"]),
    ],
)
def test_bifurcation_and_sweep_never_write_over_the_model_file(run_cli, fig6_file, command, extra):
    path, before = fig6_file
    status, _, err = run_cli(command, str(path), *extra, "--csv", str(path))
    assert status == 2 and "is the input file" in one_line(err)
    assert path.read_bytes() == before


def test_run_never_writes_its_figure_over_the_model_file(run_cli, write_model, tmp_path):
    model = Path(write_model(NAMED.format(name='"fig6"'), name="fig6.png"))
    before = model.read_bytes()
    (tmp_path / MANIFEST).write_text(json.dumps({"files": ["fig6.png"]}))  # even listed as granosc's
    status, _, err = run_cli("run", str(model), "--out", str(tmp_path), "--force")
    assert status == 2 and "is the input file" in one_line(err)
    assert model.read_bytes() == before


def test_csv_and_plot_on_one_file_are_refused_before_solving(run_cli, fig6_file, tmp_path):
    path, _ = fig6_file
    target = tmp_path / "out.png"
    status, out, err = run_cli("solve", str(path), "--csv", str(target), "--plot", str(target))
    assert status == 2 and out == "" and "the same file as --csv" in one_line(err)
    assert not target.exists()


@pytest.mark.parametrize(
    "target, fragment",
    [
        ("/dev/null", "not a regular file"),
        ("/dev/stdout", "not a regular file"),
        (".", "is a directory"),
    ],
)
def test_a_stream_or_a_directory_is_no_output_file(run_cli, fig6_file, target, fragment):
    path, _ = fig6_file
    status, _, err = run_cli("solve", str(path), "--csv", target)
    assert status == 2 and fragment in one_line(err) and target in err


def test_an_unknown_figure_format_is_refused_before_solving(run_cli, fig6_file, tmp_path):
    path, _ = fig6_file
    status, out, err = run_cli("solve", str(path), "--plot", str(tmp_path / "orbit.xyz"))
    assert status == 2 and out == ""
    assert "unknown figure format 'xyz'" in one_line(err) and "png" in err


def test_solve_replaces_a_file_the_user_named(run_cli, fig6_file, tmp_path):
    path, _ = fig6_file
    target = tmp_path / "orbit.csv"
    target.write_text("old\n")
    target.chmod(0o640)
    status, _out, err = run_cli("solve", str(path), "--csv", str(target), "--samples", "50")
    assert status == 0, err
    rows = target.read_text().splitlines()
    assert rows[0] == "t_s,nu,nu1,rate_per_s" and len(rows) == 51
    assert stat.S_IMODE(target.stat().st_mode) == 0o640  # the file keeps its mode
    assert temps(tmp_path) == []


# -- output directories and their manifest ----------------------------------------------------


def test_reproduce_refuses_a_directory_with_the_users_files(run_cli, tmp_path):
    own = tmp_path / "summary.md"
    own.write_text("my notes\n")
    status, out, err = run_cli("reproduce", "--out", str(tmp_path), "--scenario", "fig4")
    line = one_line(err)
    assert status == 2 and out == "" and "'summary.md'" in line and "--force" in line
    assert own.read_text() == "my notes\n" and sorted(p.name for p in tmp_path.iterdir()) == ["summary.md"]


def test_reproduce_with_force_writes_and_removes_stale_figures_only_its_own(run_cli, tmp_path):
    (tmp_path / "notes.txt").write_text("mine\n")
    (tmp_path / "fig6.png").write_bytes(b"an earlier run's figure")
    (tmp_path / "summary.md").write_text("an earlier run's summary\n")
    (tmp_path / MANIFEST).write_text(json.dumps({"files": ["fig6.png", "summary.md", "summary.json"]}))
    status, out, err = run_cli("reproduce", "--out", str(tmp_path), "--scenario", "fig4", "--force")
    assert status == 0, err
    names = sorted(p.name for p in tmp_path.iterdir())
    # fig6.png was granosc's and is not made now: removed; the user's notes are left alone
    assert names == sorted([MANIFEST, "eos_fig4.png", "fig4.png", "notes.txt", "summary.json", "summary.md"])
    assert json.loads((tmp_path / MANIFEST).read_text())["files"] == [
        "eos_fig4.png",
        "fig4.png",
        "summary.json",
        "summary.md",
    ]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [e["figure"] for e in summary["experiments"]] == ["fig4"]
    assert "wrote " in out and "fig6" not in out
    # the notes are still not granosc's: without --force the directory is refused again
    status, _, err = run_cli("reproduce", "--out", str(tmp_path), "--scenario", "fig4")
    assert status == 2 and "'notes.txt'" in one_line(err)


def test_an_output_directory_granosc_wrote_is_reused_without_force(tmp_path):
    out = OutputDir(tmp_path / "out")
    files.write_text(out.file("a.txt"), "1")
    files.write_text(out.file("b.txt"), "2")
    out.finish(prune=True)
    again = OutputDir(tmp_path / "out")
    files.write_text(again.file("a.txt"), "3")
    assert again.finish(prune=True) == (tmp_path / "out" / "b.txt",)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [MANIFEST, "a.txt"]
    assert (tmp_path / "out" / "a.txt").read_text() == "3"


def test_run_accumulates_figures_of_several_models(run_cli, write_model, tmp_path):
    out = tmp_path / "figs"
    for name in ("one", "two"):
        status, _, err = run_cli(
            "run", write_model(NAMED.format(name=f'"{name}"'), name=f"{name}.toml"), "--out", str(out)
        )
        assert status == 0, err
    assert json.loads((out / MANIFEST).read_text())["files"] == ["one.png", "two.png"]


def test_a_manifest_cannot_reach_outside_its_directory(tmp_path):
    outside = tmp_path / "precious.txt"
    outside.write_text("keep\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / MANIFEST).write_text(json.dumps({"files": ["../precious.txt", "/etc/hostname", ".", "..", 3]}))
    d = OutputDir(out)
    files.write_text(d.file("a.txt"), "1")
    assert d.finish(prune=True) == ()
    assert outside.read_text() == "keep\n"


def test_a_damaged_manifest_is_refused_without_force(tmp_path):
    (tmp_path / MANIFEST).write_text("{not json")
    with pytest.raises(granosc.ParameterError, match=r"not a granosc manifest.*--force"):
        OutputDir(tmp_path).check()
    OutputDir(tmp_path, force=True).check()


def test_one_name_twice_in_one_run_is_refused(tmp_path):
    d = OutputDir(tmp_path)
    d.file("fig.png")
    with pytest.raises(granosc.ParameterError, match="two outputs of this run have the same file name"):
        d.file("fig.png")


def test_an_output_directory_that_is_a_file_is_refused(run_cli, tmp_path):
    not_dir = tmp_path / "out"
    not_dir.write_text("x")
    status, _, err = run_cli("reproduce", "--out", str(not_dir), "--scenario", "fig4")
    assert status == 2 and "is not a directory" in one_line(err)


def test_a_temporary_file_left_by_a_killed_run_is_cleared(tmp_path):
    left = tmp_path / f".summary.json.abc{TEMP_SUFFIX}"
    left.write_text("half")
    OutputDir(tmp_path).check()
    assert not left.exists()


# -- atomic writes ----------------------------------------------------------------------------


@pytest.mark.parametrize("failure", [OSError(errno.ENOSPC, "No space left on device"), KeyboardInterrupt()])
def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, failure):
    target = tmp_path / "summary.json"
    target.write_text("complete\n")
    with pytest.raises(type(failure)) as info:
        with atomic_open(target) as fh:
            fh.write("half of the new conte")
            raise failure
    assert target.read_text() == "complete\n" and temps(tmp_path) == []
    if isinstance(failure, OSError):
        assert info.value.filename == str(target) and info.value.errno == errno.ENOSPC


def test_a_new_file_gets_the_umask_mode(tmp_path):
    old = os.umask(0o027)
    try:
        with atomic_path(tmp_path / "a.csv") as tmp:
            tmp.write_text("x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.csv").stat().st_mode) == 0o640


def test_a_full_disk_names_the_file_and_leaves_no_partial_summary(run_cli, tmp_path, monkeypatch):
    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files.os, "fsync", full)
    status, _, err = run_cli("reproduce", "--out", str(tmp_path), "--scenario", "fig4")
    line = one_line(err)
    assert status == 2 and "cannot write" in line and "No space left on device" in line
    assert str(tmp_path) in line  # the file in the output directory, not a temporary name
    assert TEMP_SUFFIX not in line and temps(tmp_path) == []
    assert not (tmp_path / "summary.json").exists()


def test_a_full_disk_while_writing_a_csv_names_the_csv(run_cli, fig6_file, tmp_path, monkeypatch):
    path, _ = fig6_file
    target = tmp_path / "orbit.csv"
    monkeypatch.setattr(files.os, "fsync", lambda fd: (_ for _ in ()).throw(OSError(errno.ENOSPC, "No space")))
    status, _, err = run_cli("solve", str(path), "--csv", str(target), "--samples", "20")
    assert status == 2 and f"cannot write {target}: No space" in one_line(err)
    assert not target.exists() and temps(tmp_path) == []


def test_write_csv_of_a_result_is_complete_or_not_written(tmp_path, monkeypatch):
    # the results' own write_csv goes through granosc.io.atomic too: a write
    # that fails half-way leaves the file that was there, and no temporary file
    import csv

    import granosc
    from granosc.io.atomic import TEMP_SUFFIX

    run = granosc.solve(granosc.scenario_model("fig6").model, nu=0.6007, duration=0.02, samples=40)
    path = tmp_path / "run.csv"
    path.write_text("the user's own data\n")
    real_writer = csv.writer

    class Failing:
        def __init__(self, fh, **kw):
            self.w, self.rows = real_writer(fh, **kw), 0

        def writerow(self, row):
            self.rows += 1
            if self.rows > 5:
                raise OSError(28, "No space left on device")
            self.w.writerow(row)

    monkeypatch.setattr(csv, "writer", Failing)
    with pytest.raises(OSError) as exc:
        run.write_csv(path)
    assert exc.value.filename == str(path) and "No space left" in str(exc.value)
    assert path.read_text() == "the user's own data\n"
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(TEMP_SUFFIX)]
    monkeypatch.setattr(csv, "writer", real_writer)
    run.write_csv(path)
    assert path.read_text().splitlines()[0] == "t_s,nu,nu1,rate_per_s" and len(path.read_text().splitlines()) == 41
