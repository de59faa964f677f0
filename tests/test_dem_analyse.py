"""``granosc dem analyse``: LAMMPS's fix ave/time and ave/chunk files read, a run analysed (issue 11, item 3).

The readers are checked on the first lines of a real run's files (LAMMPS
20220106, verbatim) and on small synthetic files in the same formats: a last
line without its newline and an incomplete last block (a run still writing)
are left out, a resumed run's repeated steps keep their last rows, and
anything else off the format is one error naming the file and the line.
The analysis runs on a deck granosc wrote, with synthetic outputs of known
frequency, amplitude and trend: the frequencies come back within their
uncertainties (in ``sqrt(g/d)`` and, through ``deck.json``, in Hz), the slabs'
volume fractions are ``pi/6`` of their number densities, the band's slabs
carry the oscillation and the others not, the flow's state follows the
velocity's trend, and the preparation stage is left out.  Every error path
of the command is one line and status 2.  No LAMMPS run here.
"""

from __future__ import annotations

import doctest
import json
import math
import re

import numpy as np
import pytest

import granosc
from granosc import cli
from granosc.analysis.spectrum import MIN_SAMPLES
from granosc.dem import analyse as an
from granosc.dem import deck as dk
from granosc.errors import AnalysisError, ConfigError, ParameterError

from .conftest import cli_status

#: A frequency more than this many standard errors from the truth means a wrong uncertainty.
COVERAGE = 4.0
#: The synthetic line: frequency (sqrt(g/d)), amplitude of nu in the band, of z_com (d).
F0, NU_AMPLITUDE, Z_AMPLITUDE = 0.4, 0.01, 0.05
#: Samples at the target inclination in the synthetic run.
STAGE_SAMPLES = 2000

#: The head of a real series.dat (LAMMPS 20220106, fig6 at 20.5 deg, kn = 2e4 m g/d), verbatim.
REAL_SERIES = """\
# Time-averaged data for fix series
# TimeStep v_t v_zcm v_vx v_ke v_erot c_coord
0 0 44.2206 -6.76936e-18 0.371038 0 0
314 0.0999416 44.2161 0.0406499 0.355873 0.00429129 0.030541
628 0.199883 44.2024 0.0812998 0.324792 0.0154012 0.047993
942 0.299825 44.1796 0.121969 0.301517 0.0266046 0.0676265
"""
#: The head of the same run's slabs.dat (two of its 62 chunks per block kept, the count changed to match).
REAL_SLABS = """\
# Chunk-averaged data for fix slabs and group flow
# Timestep Number-of-chunks Total-count
# Chunk Coord1 Ncount density/number vx
0 2 64
  1 0.5 0 0 0
  2 1.5 64 0.64 0.00440838
314 2 62
  1 0.5 0 0 0
  2 1.5 62 0.62 0.0437718
"""


# -- the readers --------------------------------------------------------------------------------------------


def test_ave_time_real_head(tmp_path):
    path = tmp_path / "series.dat"
    path.write_text(REAL_SERIES)
    s = an.read_ave_time(path)
    assert s.names == ("v_t", "v_zcm", "v_vx", "v_ke", "v_erot", "c_coord")
    assert s.steps.tolist() == [0, 314, 628, 942] and s.steps.dtype == np.int64
    assert s.values["v_zcm"][1] == 44.2161 and s.values["c_coord"][3] == 0.0676265
    assert not s.partial


def test_ave_time_last_line_being_written(tmp_path):
    path = tmp_path / "series.dat"
    path.write_text(REAL_SERIES + "1256 0.399766 44.14")  # no newline: LAMMPS is writing it
    s = an.read_ave_time(path)
    assert s.partial and s.samples == 4
    path.write_text(REAL_SERIES + "1256 0.399766 44.1477 0.1627 0.304528 0.0320172 0.0615183\n")
    assert an.read_ave_time(path).samples == 5


def test_ave_time_a_resumed_run_keeps_the_last_rows(tmp_path):
    path = tmp_path / "series.dat"
    again = (
        "# Time-averaged data for fix series\n# TimeStep v_t v_zcm v_vx v_ke v_erot c_coord\n"
        "628 0.199883 50 0 0 0 0\n942 0.299825 51 0 0 0 0\n1256 0.399766 52 0 0 0 0\n"
    )
    path.write_text(REAL_SERIES + again)
    s = an.read_ave_time(path)
    assert s.steps.tolist() == [0, 314, 628, 942, 1256]
    assert s.values["v_zcm"].tolist() == [44.2206, 44.2161, 50.0, 51.0, 52.0]


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "no '# TimeStep ...' header"),
        ("0 1 2\n", "line 1: a row before the '# TimeStep ...' header"),
        (REAL_SERIES.replace("628 0.199883 44.2024", "628 0.199883"), "line 5: 6 fields; expected 7"),
        (REAL_SERIES.replace("44.2024", "44.2x"), "line 5: '628 0.199883 44.2x"),
    ],
)
def test_ave_time_errors(tmp_path, text, match):
    path = tmp_path / "series.dat"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match.replace("(", r"\(").replace(")", r"\)").replace(".", r"\.")):
        an.read_ave_time(path)


def test_ave_chunk_real_head(tmp_path):
    path = tmp_path / "slabs.dat"
    path.write_text(REAL_SLABS)
    c = an.read_ave_chunk(path)
    assert c.names == ("Coord1", "Ncount", "density/number", "vx")
    assert c.steps.tolist() == [0, 314] and c.chunks == 2
    assert c.column("density/number").tolist() == [[0.0, 0.64], [0.0, 0.62]]
    assert c.column("Coord1")[0].tolist() == [0.5, 1.5]
    with pytest.raises(ConfigError, match="no column 'vy'"):
        c.column("vy")


@pytest.mark.parametrize("tail", ["628 2 61\n  1 0.5 0 0 0\n", "628 2 61\n  1 0.5 0 0 0\n  2 1.5 61 0.6", "628 2 6"])
def test_ave_chunk_incomplete_last_block(tmp_path, tail):
    path = tmp_path / "slabs.dat"
    path.write_text(REAL_SLABS + tail)
    c = an.read_ave_chunk(path)
    assert c.partial and c.steps.tolist() == [0, 314]


def test_ave_chunk_resumed_run(tmp_path):
    path = tmp_path / "slabs.dat"
    path.write_text(
        REAL_SLABS + "314 2 63\n  1 0.5 1 0.01 0\n  2 1.5 62 0.62 0.5\n628 2 63\n  1 0.5 1 0.01 0\n"
        "  2 1.5 62 0.62 0.5\n"
    )
    c = an.read_ave_chunk(path)
    assert c.steps.tolist() == [0, 314, 628] and c.column("Ncount")[1].tolist() == [1.0, 62.0]


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "no '# Chunk ...' header"),
        (
            REAL_SLABS + "628 3 61\n  1 0.5 0 0 0\n  2 1.5 61 0.61 0\n  3 2.5 0 0 0\n",
            "line 10: 3 chunks at step 628, 2 before",
        ),
        (
            REAL_SLABS.replace("  2 1.5 62 0.62", "  3 1.5 62 0.62"),
            "line 8: the rows of step 314 are not chunks 1 to 2",
        ),
        (REAL_SLABS.replace("  2 1.5 62 0.62 0.0437718", "  2 1.5 62 0.62"), "line 9: 4 fields; expected 5"),
        (REAL_SLABS.replace("0.0437718", "nope"), "line 9: '2 1.5 62 0.62 nope' is not a row of numbers"),
        (REAL_SLABS.replace("314 2 62", "314 2"), "line 7: 2 fields; expected 3"),
    ],
)
def test_ave_chunk_errors(tmp_path, text, match):
    path = tmp_path / "slabs.dat"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match.replace("(", r"\(").replace(")", r"\)").replace(".", r"\.")):
        an.read_ave_chunk(path)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        an.read_ave_time(tmp_path / "nothing.dat")


# -- a synthetic run ------------------------------------------------------------------------------------------


def _g(x: float) -> str:
    return f"{x:.6g}"  # LAMMPS's default format of fix ave/time and ave/chunk


@pytest.fixture(scope="module")
def deck_dir(tmp_path_factory):
    where = tmp_path_factory.mktemp("deck")
    settings = dk.ChuteSettings(angle=19.5, length=4.0, width=4.0, prep_time=20.0, run_time=200.0)
    dk.write_deck(dk.chute_setup(granosc.scenario_model("fig6"), settings, stiffness="4e4 mg/d"), where)
    return where


def write_run(
    directory,
    *,
    trend: float = 0.0,
    seed: int = 1,
    stage_samples: int = STAGE_SAMPLES,
    cut: str = "",
    slowing: float = 0.0,
) -> dict:
    """Synthetic series.dat and slabs.dat for the deck in ``directory``: a line at F0 in z_com and in the
    band's slabs (33-34, 34-35 d), noise elsewhere, vx = 2 (1 + trend (t - t0) / T) after the preparation."""
    meta = json.loads((directory / "deck.json").read_text())
    dt, every, prep = meta["reduced"]["timestep"], meta["steps"]["sample_every"], meta["steps"]["prep_end"]
    rng = np.random.default_rng(seed)
    prep_samples = prep // every
    steps = np.arange(prep_samples + stage_samples) * every
    t = steps * dt
    t0, span = prep * dt, stage_samples * every * dt
    stage = steps >= prep
    wave = np.sin(2 * np.pi * F0 * t + 0.7)
    z = np.where(stage, 20.0, 25.0) + Z_AMPLITUDE * wave + rng.normal(0, 0.02, t.size)
    vx = np.where(stage, 2.0 * (1 + trend * (t - t0) / span), 4.0) + rng.normal(0, 0.02, t.size)
    vx += np.where(stage, slowing * np.exp(-(t - t0) / 10.0), 0.0)  # what the flow keeps of the preparation
    ke = 0.5 * vx**2 + rng.normal(0, 0.05, t.size)
    coord = 3.4 + 0.2 * wave + rng.normal(0, 0.1, t.size)
    rows = [
        f"{s} {_g(a)} {_g(b)} {_g(c)} {_g(d)} {_g(0.03)} {_g(e)}"
        for s, a, b, c, d, e in zip(steps, t, z, vx, ke, coord, strict=True)
    ]
    (directory / "series.dat").write_text(
        "# Time-averaged data for fix series\n"
        "# TimeStep v_t v_zcm v_vx v_ke v_erot c_coord\n" + "\n".join(rows) + "\n" + cut
    )
    chunks = 62
    coords = np.arange(chunks) + 0.5
    nu = np.where(coords < 41, 0.58, 0.0)
    area = meta["reduced"]["length"] * meta["reduced"]["width"]
    blocks = [
        "# Chunk-averaged data for fix slabs and group flow",
        "# Timestep Number-of-chunks Total-count",
        "# Chunk Coord1 Ncount density/number vx",
    ]
    for i, s in enumerate(steps):
        this = nu + np.where((coords > 33) & (coords < 35), NU_AMPLITUDE * wave[i], 0.0)
        this = this + np.where(nu > 0, rng.normal(0, 0.005, chunks), 0.0)
        density = this / dk.GRAIN_VOLUME
        count = density * area
        blocks.append(f"{s} {chunks} {_g(count.sum())}")
        blocks += [f"  {c + 1} {_g(coords[c])} {_g(count[c])} {_g(density[c])} {_g(vx[i])}" for c in range(chunks)]
    (directory / "slabs.dat").write_text("\n".join(blocks) + "\n" + cut)
    return {"dt": dt, "every": every, "prep": prep, "t0": t0, "unit_of_time": meta["si"]["unit_of_time"]}


@pytest.fixture(scope="module")
def steady_run(deck_dir):
    info = write_run(deck_dir)
    return info, an.analyse_run(deck_dir)


def test_frequencies_recovered_in_reduced_units_and_hz(steady_run):
    info, r = steady_run
    for name in ("nu_band", "z_com", "coordination"):
        s = r.signals[name]
        assert s.significant, name
        assert abs(s.line.frequency - F0) <= COVERAGE * s.line.uncertainty, name
    d = r.to_dict()
    line = d["signals"]["nu_band"]["line"]
    assert line["frequency_hz"] == pytest.approx(line["frequency"] / info["unit_of_time"], rel=1e-12)
    assert d["units"]["time_s"] == info["unit_of_time"]
    # fig. 6's grains: d = 0.4 mm, sqrt(g/d) = 156.6 Hz per unit
    assert 1 / d["units"]["time_s"] == pytest.approx(math.sqrt(9.81 / 0.4e-3), rel=1e-12)
    assert r.signals["nu_band"].line.amplitude == pytest.approx(NU_AMPLITUDE, rel=0.15)
    assert r.signals["z_com"].line.amplitude == pytest.approx(Z_AMPLITUDE, rel=0.15)
    assert json.dumps(d, allow_nan=False)


def test_the_preparation_is_left_out(steady_run):
    info, r = steady_run
    assert r.stage_start == pytest.approx(info["t0"], rel=1e-12)
    assert r.signals["z_com"].samples == STAGE_SAMPLES
    assert r.signals["z_com"].mean == pytest.approx(20.0, abs=0.01)  # the preparation's 25 left out
    assert r.time[0] == 0.0 and r.time[1] == pytest.approx(info["every"] * info["dt"], rel=1e-15)


def test_slabs_volume_fraction_and_amplitude(steady_run):
    _, r = steady_run
    by_chunk = {s.chunk: s for s in r.slabs}
    assert len(r.slabs) == 62 and by_chunk[34].z_low == 33.0 and by_chunk[35].z_high == 35.0
    for c in (34, 35):  # the band's slabs carry the line
        assert by_chunk[c].mean == pytest.approx(0.58, abs=0.002)
        assert by_chunk[c].amplitude == pytest.approx(NU_AMPLITUDE, rel=0.2)
    for c in (5, 20, 33, 36, 40):  # the others only noise
        assert by_chunk[c].mean == pytest.approx(0.58, abs=0.002)
        assert by_chunk[c].amplitude < 0.3 * NU_AMPLITUDE
    assert by_chunk[50].spectrum is None and by_chunk[50].mean == 0.0  # above the surface


def test_flow_steady(steady_run):
    _, r = steady_run
    assert r.flow.state == an.FlowState.STEADY
    assert r.flow.mean == pytest.approx(2.0, abs=0.01) and abs(r.flow.change) < an.TREND_TOLERANCE


@pytest.mark.parametrize(
    "trend, state",
    [
        (-0.3, an.FlowState.STOPPING),
        (0.3, an.FlowState.ACCELERATING),
        (-0.02, an.FlowState.STEADY),
        (-0.999, an.FlowState.STOPPING),
    ],
)
def test_flow_state_follows_the_trend(tmp_path, deck_dir, trend, state):
    run = tmp_path / "run"
    run.mkdir()
    for name in ("deck.json", "in.chute"):
        (run / name).write_text((deck_dir / name).read_text())
    write_run(run, trend=trend, seed=2)
    r = an.analyse_run(run)
    assert r.flow.state == state
    # the change over the window fitted (a line never settles: its second half), relative to its mean
    info = json.loads((run / "deck.json").read_text())
    span = STAGE_SAMPLES * info["steps"]["sample_every"] * info["reduced"]["timestep"]
    a, b = r.flow.start, r.flow.start + r.flow.duration
    mean = 2 * (1 + trend * ((a + b) / 2 - r.stage_start) / span)
    assert r.flow.change == pytest.approx(2 * trend / span * (b - a) / mean, abs=0.01)
    assert not r.flow.settled  # a trend is no transient: even 2 % over the stage is seen as one
    if state == an.FlowState.STEADY:  # ... yet within the tolerance, though 10 standard errors from zero
        assert abs(r.flow.slope) > an.TREND_SIGNIFICANCE * r.flow.slope_error


def test_the_flow_settles_when_all_its_series_have(tmp_path, deck_dir):
    """vx alone slows down from 4 to 2 (time constant 10 sqrt(d/g)): every series is analysed from where vx
    settles, not from where its own level did."""
    run = _bare(tmp_path, deck_dir)
    write_run(run, slowing=2.0)
    r = an.analyse_run(run)
    assert r.own_transients["vx_mean"] > r.stage_start + 30  # 2 exp(-3) = 0.1, five times the noise
    assert r.own_transients["z_com"] < r.stage_start + 5
    assert r.transient.end_time == r.own_transients["vx_mean"] and r.transient.settled
    for s in r.signals.values():
        assert s.transient is r.transient
    assert r.flow.start == r.transient.end_time and r.flow.state == an.FlowState.STEADY
    assert r.to_dict()["transient"]["own"]["vx_mean"] == r.own_transients["vx_mean"]


def test_a_run_still_writing(tmp_path, deck_dir):
    run = tmp_path / "run"
    run.mkdir()
    (run / "deck.json").write_text((deck_dir / "deck.json").read_text())
    write_run(run, cut="99999999 62 1")
    r = an.analyse_run(run)
    assert r.partial and not r.finished
    assert r.signals["z_com"].samples == STAGE_SAMPLES


def test_figures(tmp_path, steady_run):
    _, r = steady_run
    paths = an.plot_run(r, tmp_path / "figs")
    assert [p.name for p in paths] == ["series.png", "spectra.png", "slabs.png"]
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in paths)
    with pytest.raises(ParameterError, match="the run's own directory"):
        an.plot_run(r, r.directory)


def test_the_examples_in_the_docstrings_run():
    # the readers' examples run with their module's (granosc.dem.lammps_files: tests/test_lammps_files.py)
    result = doctest.testmod(an, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 15 and result.failed == 0


# -- the command ------------------------------------------------------------------------------------------------


def status(argv) -> int:
    return cli_status(argv)


def test_cli_text_json_and_plot(steady_run, tmp_path, capsys):
    _, r = steady_run
    assert cli.main(["dem", "analyse", str(r.directory), "--plot", str(tmp_path / "figs")]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"deck: {r.directory} (fig6, 19.5 deg, kn = 20000 m g/d)")
    assert "flow: steady: mean velocity 2" in out and "nu(33-35 d): " in out and "significant" in out
    assert "  33-34   " in out and f"wrote {tmp_path / 'figs' / 'slabs.png'}" in out
    assert cli.main(["dem", "analyse", str(r.directory), "--json", "--band", "34:35"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["band"] == [34.0, 35.0] and data["flow"]["state"] == "steady"
    assert (
        abs(data["signals"]["z_com"]["line"]["frequency"] - F0)
        < COVERAGE * data["signals"]["z_com"]["line"]["uncertainty"]
    )


def _bare(tmp_path, deck_dir, **files):
    run = tmp_path / "run"
    run.mkdir(exist_ok=True)
    (run / "deck.json").write_text((deck_dir / "deck.json").read_text())
    for name, text in files.items():
        (run / f"{name}.dat").write_text(text)
    return run


@pytest.mark.parametrize(
    "setup, extra, match",
    [
        (lambda p, d: p / "nowhere", [], "nowhere: no such directory; expected a deck granosc dem deck wrote"),
        (lambda p, d: p, [], "no deck.json; expected a directory granosc dem deck wrote"),
        (lambda p, d: _bare(p, d), [], "no series.dat yet; expected the outputs of a LAMMPS run"),
        (lambda p, d: _bare(p, d, series=REAL_SERIES), [], "no slabs.dat yet"),
        (lambda p, d: _bare(p, d, series=REAL_SERIES, slabs=REAL_SLABS), [], "samples at the target inclination"),
        (lambda p, d: _bare(p, d, series="# TimeStep v_t v_zcm\n0 0 1\n", slabs=REAL_SLABS), [], "no column 'v_vx'"),
        (
            lambda p, d: _bare(p, d, series=REAL_SERIES.replace("44.2024", "x"), slabs=REAL_SLABS),
            [],
            "series.dat: line 5",
        ),
        (lambda p, d: d, ["--band", "35:33"], "--band '35:33': expected finite LOW < HIGH"),
        (lambda p, d: d, ["--band", "33"], "--band '33': expected LOW:HIGH in d"),
        (lambda p, d: d, ["--band", "33.2:33.8"], "band = 33.2:33.8 d holds no whole slab"),
        (lambda p, d: d, ["--false-alarm", "2"], "false_alarm = 2 is out of range"),
        (lambda p, d: d, ["--plot", "{deck}"], "the run's own directory"),
    ],
)
def test_cli_bad_input_is_one_line_and_status_2(tmp_path, deck_dir, steady_run, capsys, setup, extra, match):
    where = setup(tmp_path, deck_dir)
    if where == tmp_path:
        (tmp_path / "series.dat").write_text(REAL_SERIES)
    extra = [e.format(deck=deck_dir) for e in extra]
    assert status(["dem", "analyse", str(where), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("granosc: error: ") and err.count("\n") == 1, err
    assert match in err, err


def test_bad_deck_json(tmp_path):
    (tmp_path / "deck.json").write_text("{not json")
    with pytest.raises(ConfigError, match=re.escape("deck.json: not JSON")):
        an.analyse_run(tmp_path)
    (tmp_path / "deck.json").write_text('{"si": {}}')
    with pytest.raises(ConfigError, match=re.escape("deck.json: no usable 'reduced' in it")):
        an.analyse_run(tmp_path)


def test_too_few_samples_is_an_analysis_error(tmp_path, deck_dir):
    run = _bare(tmp_path, deck_dir)
    write_run(run, stage_samples=MIN_SAMPLES - 1)
    with pytest.raises(AnalysisError, match=f"{MIN_SAMPLES - 1} samples at the target inclination"):
        an.analyse_run(run)


def _split(path, start: int, stale_to: int, blocks: bool) -> tuple[str, str]:
    """A file cut as a resumed run leaves it: the first part up to ``stale_to`` (its samples from ``start``
    on spoilt, as an interrupted part's past its restart file are), the resumed part from ``start``."""
    lines = path.read_text().splitlines(keepends=True)
    header = [x for x in lines[:3] if x.startswith("#")]
    body = lines[len(header) :]
    size = 63 if blocks else 1
    groups = [body[i : i + size] for i in range(0, len(body), size)]
    step = [int(g[0].split()[0]) for g in groups]
    first = [g for g, s in zip(groups, step, strict=True) if s <= stale_to]

    def spoil(group: list[str]) -> list[str]:
        if blocks:  # every slab's density 99
            return [group[0]] + [" ".join(r.split()[:3] + ["99", "0"]) + "\n" for r in group[1:]]
        return [" ".join(group[0].split()[:2] + ["99"] * 5) + "\n"]

    spoilt = [spoil(g) if s >= start else g for g, s in zip(first, step[: len(first)], strict=True)]
    later = [g for g, s in zip(groups, step, strict=True) if s >= start]
    return ("".join(header) + "".join("".join(g) for g in spoilt), "".join(header) + "".join("".join(g) for g in later))


def test_a_resumed_run_still_going_reads_its_parts(tmp_path, deck_dir, steady_run):
    _, whole = steady_run
    run = _bare(tmp_path, deck_dir)
    info = write_run(run)
    start = info["prep"] + 1000 * info["every"]
    for name, blocks in (("series", False), ("slabs", True)):
        first, part = _split(run / f"{name}.dat", start, start + 50 * info["every"], blocks)
        (run / f"{name}.dat").write_text(first)
        (run / f"{name}.{start}.dat").write_text(part)
    (run / "run.json").write_text(
        json.dumps({"parts": [{"from": start, "series": f"series.{start}.dat", "slabs": f"slabs.{start}.dat"}]})
    )
    r = an.analyse_run(run)
    for name in ("z_com", "vx_mean", "nu_band"):
        assert np.array_equal(r.series[name], whole.series[name]), name
    assert np.array_equal(r.time, whole.time)
    # without the parts, the spoilt samples and the missing end show
    (run / "run.json").unlink()
    cut = an.analyse_run(run)
    assert cut.time.size < whole.time.size and cut.series["z_com"].max() > 90
