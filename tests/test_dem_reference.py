"""The DEM reference data set and the paper's DEM claims checked against it (issue 11, item 5).

Decks are written by :mod:`granosc.dem.deck` into tmp_path (fig. 6's grains
at 19.5 and 20.5 deg, ``K = 4e4 mg/d`` as the real reference runs, a small
cross-section and a short run), with synthetic ``series.dat`` and
``slabs.dat`` in LAMMPS's formats: a line of chosen frequency and amplitude
in the band's slabs (33-35 d) over noise, or noise alone.  The writer thins
them into a data set; the reader gives back the same samples; the thinned
run's analysis is the full run's; the claims come out PASS, FAIL or
undecided on data sets made for each; every error path is one message.  No
LAMMPS run here.
"""

from __future__ import annotations

import doctest
import gzip
import json
import math
import re
import shutil

import numpy as np
import pytest

import granosc
from granosc import cli
from granosc.dem import analyse as an
from granosc.dem import claims as cl
from granosc.dem import compare as cmp
from granosc.dem import deck as dk
from granosc.dem import reference as ref
from granosc.errors import ConfigError, ParameterError

from .conftest import cli_status

#: The synthetic band line's amplitude (of nu) and the slabs' noise.
AMPLITUDE, NOISE = 0.01, 0.002
#: The frequency of the run made to disagree with the model, sqrt(g/d) (fig6's own is about 0.15 there).
FAST = 0.45
#: The synthetic slabs: 40 of 1 d, grains up to 38 d.
CHUNKS, SURFACE = 40, 38.0


def _g(x: float) -> str:
    return f"{x:.6g}"  # LAMMPS's default format of fix ave/time and ave/chunk


def write_deck(where, angle: float):
    settings = dk.ChuteSettings(angle=angle, length=4.0, width=4.0, prep_time=20.0, run_time=200.0)
    dk.write_deck(dk.chute_setup(granosc.scenario_model("fig6"), settings, stiffness="4e4 mg/d"), where)
    return where


def write_run(directory, frequency: float, amplitude: float, *, seed: int = 1, last: int | None = None) -> None:
    """Synthetic outputs of the whole run (to its last step, or ``last``): a line of ``frequency``
    (sqrt(g/d)) and ``amplitude`` in the band's slabs and in z_com (none with amplitude 0), over noise."""
    meta = json.loads((directory / "deck.json").read_text())
    dt, every, total = meta["reduced"]["timestep"], meta["steps"]["sample_every"], meta["steps"]["total"]
    rng = np.random.default_rng(seed)
    steps = np.arange((total if last is None else last) // every + 1) * every
    t = steps * dt
    wave = np.sin(2 * np.pi * frequency * t + 0.3)
    z = 20.0 + 5 * amplitude * wave + rng.normal(0, 0.02, t.size)
    vx = 2.0 + rng.normal(0, 0.02, t.size)
    rows = [
        f"{s} {_g(a)} {_g(b)} {_g(c)} {_g(0.5 * c * c)} {_g(0.03)} {_g(3.4 + rng.normal(0, 0.1))}"
        for s, a, b, c in zip(steps, t, z, vx, strict=True)
    ]
    (directory / "series.dat").write_text(
        "# Time-averaged data for fix series\n# TimeStep v_t v_zcm v_vx v_ke v_erot c_coord\n" + "\n".join(rows) + "\n"
    )
    coords = np.arange(CHUNKS) + 0.5
    nu = np.where(coords < SURFACE, 0.58, 0.0)
    band = (coords > 33) & (coords < 35)
    area = meta["reduced"]["length"] * meta["reduced"]["width"]
    blocks = [
        "# Chunk-averaged data for fix slabs and group flow",
        "# Timestep Number-of-chunks Total-count",
        "# Chunk Coord1 Ncount density/number vx",
    ]
    for i, s in enumerate(steps):
        this = nu + np.where(band, amplitude * wave[i], 0.0) + np.where(nu > 0, rng.normal(0, NOISE, CHUNKS), 0.0)
        density = this / dk.GRAIN_VOLUME
        count = density * area
        blocks.append(f"{s} {CHUNKS} {_g(count.sum())}")
        blocks += [f"  {c + 1} {_g(coords[c])} {_g(count[c])} {_g(density[c])} {_g(vx[i])}" for c in range(CHUNKS)]
    (directory / "slabs.dat").write_text("\n".join(blocks) + "\n")


def make_run(factory, angle: float, frequency: float, amplitude: float, seed: int = 1):
    where = write_deck(factory.mktemp(f"run{angle:g}"), angle)
    write_run(where, frequency, amplitude, seed=seed)
    (where / "log.lammps").write_text("LAMMPS (29 Sep 2021 - Update 2)\n...\nTotal wall time: 0:49:10\n")
    return where


def make_data_set(where, *runs):
    for run in runs:
        ref.write_reference(run, where)
    return where


# -- the runs and the data sets ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fast19(tmp_path_factory):
    return make_run(tmp_path_factory, 19.5, FAST, AMPLITUDE)


@pytest.fixture(scope="module")
def quiet20(tmp_path_factory):
    return make_run(tmp_path_factory, 20.5, FAST, 0.0, seed=2)


@pytest.fixture(scope="module")
def model_frequency(fast19):
    """fig6's prediction at the deck's conditions, the one its verdict rests on, sqrt(g/d)."""
    reading = cmp.compare_run(fast19, [granosc.scenario_model("fig6")]).readings[0]
    return reading.prediction(reading.basis).frequency


@pytest.fixture(scope="module")
def own19(tmp_path_factory, model_frequency):
    return make_run(tmp_path_factory, 19.5, model_frequency, AMPLITUDE, seed=3)


@pytest.fixture(scope="module")
def passing(tmp_path_factory, own19, quiet20):
    return make_data_set(tmp_path_factory.mktemp("passing") / "ds", own19, quiet20)


@pytest.fixture(scope="module")
def failing(tmp_path_factory, fast19, quiet20):
    return make_data_set(tmp_path_factory.mktemp("failing") / "ds", fast19, quiet20)


# -- the format: written, read back ---------------------------------------------------------------------------


def test_round_trip(failing, fast19):
    ds = ref.read_data_set(failing)
    assert [r.name for r in ds.runs] == ["fig6_kn2e4_a19.5", "fig6_kn2e4_a20.5"]
    run = ds.run("fig6_kn2e4_a19.5")
    assert (run.angle, run.kn, run.seed) == (19.5, 20000.0, 11)
    assert run.lammps["banner"] == "29 Sep 2021 - Update 2" and run.lammps["package"] == dk.LAMMPS_VERSION
    assert run.lammps["wall_time"] == "0:49:10"
    assert run.commands["deck"].startswith("granosc dem deck --scenario fig6 --angle 19.5 --stiffness '4e4 mg/d' ")
    assert "--seed 11" in run.commands["deck"] and run.commands["run"] == "lmp -in in.chute"
    assert run.commands["reference"].startswith(f"granosc dem reference {fast19} --out {failing}")
    with ref.unpacked(run) as where:
        for name in ("in.chute", "deck.json", "grains.data"):  # the deck byte for byte
            assert (where / name).read_bytes() == (fast19 / name).read_bytes()
        full, thin = an.read_ave_time(fast19 / "series.dat"), an.read_ave_time(where / "series.dat")
        assert thin.names == ref.SERIES_COLUMNS and "v_erot" not in thin.names
        assert np.array_equal(thin.steps, full.steps)
        for name in thin.names:  # the same doubles
            assert np.array_equal(thin.values[name], full.values[name]), name
        full_s, thin_s = an.read_ave_chunk(fast19 / "slabs.dat"), an.read_ave_chunk(where / "slabs.dat")
        assert thin_s.names == ref.SLAB_COLUMNS and np.array_equal(thin_s.steps, full_s.steps)
        kept = [s["chunk"] - 1 for s in run.meta["thinning"]["slabs"]]
        assert np.array_equal(thin_s.column("density/number"), full_s.column("density/number")[:, kept])
        assert np.array_equal(thin_s.column("Coord1")[0], full_s.column("Coord1")[0, kept])


def test_the_slabs_kept_are_the_bands_and_those_of_the_heights(failing):
    run = ref.read_data_set(failing).runs[0]
    faces = [(s["z_low"], s["z_high"]) for s in run.meta["thinning"]["slabs"]]
    assert (33.0, 34.0) in faces and (34.0, 35.0) in faces
    assert [lo for lo, _ in faces] == sorted({*map(math.floor, ref.DEFAULT_SLAB_HEIGHTS), 33.0, 34.0})
    assert run.meta["source"]["slabs"] == CHUNKS


def test_the_same_run_gives_the_same_bytes(tmp_path, fast19, failing):
    again = make_data_set(tmp_path / "ds", fast19)
    for name in ("series.dat.gz", "slabs.dat.gz", "grains.data.gz"):
        assert (again / "fig6_kn2e4_a19.5" / name).read_bytes() == (failing / "fig6_kn2e4_a19.5" / name).read_bytes()


def test_the_thinned_run_gives_the_full_runs_analysis(failing, fast19):
    full = an.analyse_run(fast19)
    run = ref.read_data_set(failing).run("fig6_kn2e4_a19.5")
    thin = ref.analyse_reference(run)
    assert thin.directory == run.path and thin.finished
    for name in ("nu_band", "z_com", "vx_mean", "ke_per_grain", "coordination"):
        a, b = full.signals[name], thin.signals[name]
        assert a.significant == b.significant, name
        if a.line is not None:
            assert abs(a.line.frequency - b.line.frequency) <= math.hypot(a.line.uncertainty, b.line.uncertainty)
            assert abs(a.line.amplitude - b.line.amplitude) <= cmp.amplitude_uncertainty(a)
    line = thin.signals["nu_band"].line
    assert thin.signals["nu_band"].significant and abs(line.frequency - FAST) < 4 * line.uncertainty
    assert line.amplitude == pytest.approx(AMPLITUDE, rel=0.15)
    by_face = {s.z_low: s for s in full.slabs}
    for s in thin.slabs:  # the slabs kept are analysed as in the full run
        assert s.mean == pytest.approx(by_face[s.z_low].mean, rel=1e-12)
        assert s.amplitude == pytest.approx(by_face[s.z_low].amplitude, rel=1e-9)
    assert (
        run.meta["check"]["agree"]
        and run.meta["check"]["nu_band"]["full"]["frequency"] == run.meta["check"]["nu_band"]["thinned"]["frequency"]
    )


def test_a_thinned_run_unlike_the_full_one_is_refused(tmp_path, fast19, monkeypatch):
    real = ref._series_text

    def shifted(path):  # the writer's text of the series with z_com moved: the check must see it
        text, samples = real(path)
        rows = text.splitlines()
        bad = rows[:2] + [
            " ".join(r.split()[:2] + [repr(float(r.split()[2]) * 0 + 20.0)] + r.split()[3:]) for r in rows[2:]
        ]
        return "\n".join(bad) + "\n", samples

    monkeypatch.setattr(ref, "_series_text", shifted)
    with pytest.raises(Exception, match="the thinned run's z_com is not the full run's"):
        ref.write_reference(fast19, tmp_path / "ds")
    assert not any((tmp_path / "ds").glob("fig6*"))


# -- size ---------------------------------------------------------------------------------------------------------


def test_sizes_are_limited(tmp_path, fast19, quiet20, monkeypatch):
    ds = ref.read_data_set(make_data_set(tmp_path / "ds", fast19))
    run_size = ds.size
    assert 0 < run_size < ref.RUN_SIZE_LIMIT
    monkeypatch.setattr(ref, "RUN_SIZE_LIMIT", run_size // 2)
    with pytest.raises(ParameterError, match=r"more than the \d+ a run of the data set may take; keep fewer slabs"):
        ref.write_reference(quiet20, tmp_path / "ds")
    monkeypatch.setattr(ref, "RUN_SIZE_LIMIT", 10 * run_size)
    monkeypatch.setattr(ref, "DATA_SET_SIZE_LIMIT", int(1.5 * run_size))
    with pytest.raises(ParameterError, match="the data set would take"):
        ref.write_reference(quiet20, tmp_path / "ds")
    assert [r.name for r in ref.read_data_set(tmp_path / "ds").runs] == ["fig6_kn2e4_a19.5"]  # left as it was


def test_the_shipped_data_set_is_within_its_limits():
    if not (ref.SHIPPED / ref.INDEX_FILE).is_file():
        pytest.skip("no DEM reference data set shipped yet")
    ds = ref.read_data_set()
    total = sum(p.stat().st_size for p in ref.SHIPPED.rglob("*") if p.is_file())
    assert total <= ref.DATA_SET_SIZE_LIMIT
    for run in ds.runs:
        assert sum(p.stat().st_size for p in run.path.iterdir()) <= ref.RUN_SIZE_LIMIT
        assert run.meta["check"]["agree"] and run.meta["source"]["last_step"] == run.meta["source"]["total_steps"]
        assert run.kn == 2e4 and run.angle in (cl.OSCILLATING_ANGLE, cl.STEADY_ANGLE)


def test_the_shipped_data_set_is_package_data():
    import tomllib
    from pathlib import Path

    pyproject = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    patterns = pyproject["tool"]["setuptools"]["package-data"]["granosc.dem"]
    assert "reference_data/*.json" in patterns and "reference_data/*/*" in patterns
    assert ref.SHIPPED.name == "reference_data" and ref.SHIPPED.parent == Path(ref.__file__).resolve().parent


# -- errors: one message each -------------------------------------------------------------------------------------


def _copy(data_set, tmp_path):
    return shutil.copytree(data_set, tmp_path / "copy")


def test_a_missing_data_set(tmp_path):
    with pytest.raises(
        ConfigError,
        match=r"no DEM reference data set \(no dataset.json\); write one with "
        "granosc dem reference RUN --out",
    ):
        ref.read_data_set(tmp_path / "none")


@pytest.mark.parametrize(
    "damage, match",
    [
        (lambda d: (d / "fig6_kn2e4_a19.5" / "series.dat.gz").write_bytes(b"x"), "not the file reference.json records"),
        (lambda d: (d / "fig6_kn2e4_a19.5" / "slabs.dat.gz").unlink(), "slabs.dat.gz: missing"),
        (lambda d: shutil.rmtree(d / "fig6_kn2e4_a20.5"), "listed in dataset.json but missing"),
        (lambda d: (d / "dataset.json").write_text("{"), "not JSON"),
        (
            lambda d: (d / "dataset.json").write_text('{"format": "granosc-dem-reference", "version": 2, "runs": []}'),
            "version 2 of the granosc-dem-reference format; this granosc reads version 1",
        ),
        (lambda d: (d / "dataset.json").write_text('{"format": "other"}'), "its 'format' is not"),
        (
            lambda d: (d / "dataset.json").write_text(
                '{"format": "granosc-dem-reference", "version": 1, "runs": ["../x"]}'
            ),
            "'runs' are not a list of run names",
        ),
        (
            lambda d: (d / "fig6_kn2e4_a19.5" / "reference.json").write_text(
                '{"format": "granosc-dem-reference", "version": 1}'
            ),
            "its 'files' are not",
        ),
    ],
)
def test_a_corrupt_data_set_is_one_clear_error(tmp_path, failing, damage, match):
    copy = _copy(failing, tmp_path)
    damage(copy)
    with pytest.raises(ConfigError, match=match) as info:
        ref.read_data_set(copy)
    assert "\n" not in str(info.value)
    with pytest.raises(ConfigError, match=match):  # reproduce's check refuses it before any experiment
        cl.ReferenceClaims(copy)


def test_a_gzip_file_that_does_not_decompress(tmp_path, failing):
    copy = _copy(failing, tmp_path)
    run_dir = copy / "fig6_kn2e4_a19.5"
    broken = gzip.compress(b"abc")[:-6]  # cut: an end-of-stream error
    (run_dir / "series.dat.gz").write_bytes(broken)
    meta = json.loads((run_dir / "reference.json").read_text())
    meta["files"]["series.dat.gz"] = {"bytes": len(broken), "sha256": ref._sha256(run_dir / "series.dat.gz")}
    (run_dir / "reference.json").write_text(json.dumps(meta))
    run = ref.read_data_set(copy).run("fig6_kn2e4_a19.5")
    with pytest.raises(ConfigError, match=re.escape("series.dat.gz: not a gzip file that decompresses")):
        ref.analyse_reference(run)


def test_writer_errors(tmp_path, fast19):
    unfinished = write_deck(tmp_path / "unfinished", 19.5)
    meta = json.loads((unfinished / "deck.json").read_text())
    write_run(unfinished, FAST, AMPLITUDE, last=meta["steps"]["total"] - 20 * meta["steps"]["sample_every"])
    with pytest.raises(ConfigError, match=r"the run is not finished \(step \d+ of \d+\)"):
        ref.write_reference(unfinished, tmp_path / "ds")
    with pytest.raises(ConfigError, match="no such directory; expected a deck granosc dem deck wrote"):
        ref.write_reference(tmp_path / "nothing", tmp_path / "ds")
    with pytest.raises(ParameterError, match="inside the run's directory"):
        ref.write_reference(fast19, fast19 / "ds")
    with pytest.raises(ParameterError, match="slab height 45 d: no slab of"):
        ref.write_reference(fast19, tmp_path / "ds", slab_heights=(10.0, 45.0))
    with pytest.raises(ParameterError, match=re.escape("name = '../up': expected letters, digits")):
        ref.write_reference(fast19, tmp_path / "ds", name="../up")
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("mine")
    with pytest.raises(ParameterError, match=r"not a DEM reference data set .* and not an empty directory"):
        ref.write_reference(fast19, tmp_path / "busy")
    ref.write_reference(fast19, tmp_path / "ds")
    with pytest.raises(
        ParameterError, match=re.escape("the data set has a run 'fig6_kn2e4_a19.5' already; give --force")
    ):
        ref.write_reference(fast19, tmp_path / "ds")
    again = ref.write_reference(fast19, tmp_path / "ds", force=True)  # replaced, listed once
    assert [r.name for r in ref.read_data_set(tmp_path / "ds").runs] == [again.name]
    assert not [p for p in (tmp_path / "ds").iterdir() if p.name.startswith(".")]  # no staging left


# -- the paper's DEM claims --------------------------------------------------------------------------------------


def fig6_claim(check: cl.ReferenceClaims) -> granosc.Claim:
    return check.frequency(granosc.scenario_model("fig6"), "The frequencies are close to those of the DEM.", "paper")


def test_claims_pass_on_a_data_set_made_to_pass(passing, model_frequency):
    check = cl.ReferenceClaims(passing)
    osc = check.oscillation()
    assert osc.passed is True
    assert "19.5 deg, kn = 2e4 m g/d: nu(33-35 d) line at" in osc.evidence
    assert "20.5 deg, kn = 2e4 m g/d: nu(33-35 d) no significant line" in osc.evidence
    freq = fig6_claim(check)
    assert freq.passed is True, freq.evidence
    assert ": agrees" in freq.evidence and cmp.DemComparison.criterion.fget(None) in freq.evidence
    dem = check.analysis(check.data_set.run("fig6_kn2e4_a19.5")).signals["nu_band"].line
    assert f"{dem.frequency:.4g} +- {dem.uncertainty:.2g} sqrt(g/d)" in freq.evidence
    assert f"{model_frequency:.3g}"[:4] in freq.evidence  # the model's number is given beside


def test_claims_fail_on_data_sets_made_to_fail(tmp_path, failing, fast19, own19):
    freq = fig6_claim(cl.ReferenceClaims(failing))  # a line at three times the model's frequency
    assert freq.passed is False and ": does not agree" in freq.evidence
    ratio = float(freq.evidence.split("f_model/f_DEM = ")[1].split(":")[0])
    assert ratio < 1 / (1 + cmp.MODEL_TOLERANCE)
    both = make_data_set(tmp_path / "both", own19, make_run_like(tmp_path, 20.5, fast19))
    osc = cl.ReferenceClaims(both).oscillation()  # oscillations at 20.5 deg too
    assert osc.passed is False and "20.5 deg, kn = 2e4 m g/d: nu(33-35 d) line at" in osc.evidence


def make_run_like(tmp_path, angle, like):
    """A run at ``angle`` with the outputs of ``like`` (a line)."""
    where = write_deck(tmp_path / f"like{angle:g}", angle)
    for name in ("series.dat", "slabs.dat"):
        shutil.copyfile(like / name, where / name)
    return where


def test_claims_without_a_line_or_a_data_set_are_undecided_and_say_why(tmp_path, quiet20):
    quiet = make_data_set(tmp_path / "quiet", quiet20)
    check = cl.ReferenceClaims(quiet)
    freq = fig6_claim(check)
    assert freq.passed is None
    assert freq.evidence.startswith("not checkable: no run of the data set has a significant line: 20.5 deg")
    osc = check.oscillation()
    assert osc.passed is None and "kn = 20000 m g/d: no run at 19.5 deg in the data set" in osc.evidence
    absent = cl.ReferenceClaims(tmp_path / "none")
    for claim in (absent.oscillation(), fig6_claim(absent)):
        assert claim.passed is None
        assert claim.evidence.startswith(f"not checkable: {tmp_path / 'none'}: no DEM reference data set")


def test_the_undecided_dem_claim_is_replaced(passing):
    from granosc.analysis.experiment import Claim, ExperimentResult

    kept = Claim("The frequency rises with K.", "paper", True, "22 to 27 Hz")
    undecided = Claim(
        "The frequencies are close to those of the DEM simulations of Richard et al.",
        "paper, section 3.2 and fig. 6",
        None,
        "not checkable here",
    )
    other = Claim("Something else not checkable.", "paper", None, "no numbers")
    result = ExperimentResult("fig6", "fig6", "t", "linear_contact.K", "", (), claims=(kept, undecided, other))
    revised = cl.ReferenceClaims(passing)(result)
    assert revised[0] is kept and revised[-1] is other
    osc, freq = revised[1], revised[2]
    assert osc.statement.startswith("The DEM chute flow") and osc.passed is True
    assert freq.statement.startswith(undecided.statement + " Here checked against the runs of")
    assert freq.source.startswith(undecided.source) and freq.passed is True
    no_dem = ExperimentResult("fig4", "fig4", "t", "nu0", "", (), claims=(kept, other))
    assert cl.ReferenceClaims(passing)(no_dem) is None


def test_reproduce_takes_the_claims_as_data(tmp_path, passing, capsys):
    status = cli.main(
        ["reproduce", "--scenario", "fig6", "--dem-reference", str(passing), "--out", str(tmp_path / "rep")]
    )
    out = capsys.readouterr().out
    assert status == 0
    assert "[PASS] The DEM chute flow of fig. 6's grains and depth oscillates at 19.5 deg and not at 20.5 deg." in out
    assert "[PASS] The frequencies are close to those of the DEM simulations" in out
    assert "sqrt(g/d)" in out  # the numbers printed under the DEM claims
    md = (tmp_path / "rep" / "summary.md").read_text()
    assert "not checkable" not in md and "**PASS**: The DEM chute flow" in md
    claims = json.loads((tmp_path / "rep" / "summary.json").read_text())["experiments"][0]["claims"]
    assert [c["passed"] for c in claims if cl.SOURCE in c["source"]] == [True, True]


def test_reproduce_without_a_data_set_says_so(tmp_path, capsys):
    from granosc.output.reproduce import reproduce

    made = reproduce(tmp_path / "rep", ["fig6"], samples=100, revise_claims=cl.ReferenceClaims(tmp_path / "none"))
    dem = [c for c in made.experiments[0].claims if cl.SOURCE in c.source]
    assert len(dem) == 2 and all(c.passed is None and "no DEM reference data set" in c.evidence for c in dem)


# -- the command ------------------------------------------------------------------------------------------------


def run_cli(argv, capsys) -> tuple[int, str, str]:
    status = cli_status(argv)
    out, err = capsys.readouterr()
    return status, out, err


def test_cli_writes_a_run(tmp_path, fast19, capsys):
    status, out, err = run_cli(
        ["dem", "reference", str(fast19), "--out", str(tmp_path / "ds"), "--slabs", "5 20"], capsys
    )
    assert status == 0, err
    assert out.startswith(
        f"{tmp_path / 'ds' / 'fig6_kn2e4_a19.5'}: 19.5 deg, kn = 2e4 m g/d, seed 11, LAMMPS 29 Sep 2021 - Update 2"
    )
    assert "4 of 40 slabs" in out and "check: nu(33-35 d) line at 0.45" in out
    run = ref.read_data_set(tmp_path / "ds").runs[0]
    assert run.commands["reference"] == f"granosc dem reference {fast19} --out {tmp_path / 'ds'} --slabs '5 20'"
    status, out, _ = run_cli(
        ["dem", "reference", str(fast19), "--out", str(tmp_path / "ds"), "--name", "x", "--json"], capsys
    )
    assert status == 0 and json.loads(out)["name"] == "x"


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--slabs", "five"], "--slabs 'five': expected heights in d"),
        (["--slabs", "99"], "slab height 99 d: no slab of"),
        (["--name", "a/b"], "name = 'a/b': expected letters"),
    ],
)
def test_cli_errors_are_one_line_and_status_2(tmp_path, fast19, capsys, argv, match):
    status, _, err = run_cli(["dem", "reference", str(fast19), "--out", str(tmp_path / "ds"), *argv], capsys)
    assert status == 2 and err.count("\n") == 1 and match in err


def test_cli_reproduce_refuses_a_corrupt_data_set(tmp_path, failing, capsys):
    copy = _copy(failing, tmp_path)
    (copy / "fig6_kn2e4_a19.5" / "slabs.dat.gz").write_bytes(b"x")
    status, _, err = run_cli(
        ["reproduce", "--scenario", "fig4", "--dem-reference", str(copy), "--out", str(tmp_path / "rep")], capsys
    )
    assert status == 2 and err.count("\n") == 1 and "the DEM reference data set is corrupt" in err
    assert not (tmp_path / "rep").exists()  # refused before any experiment ran


def test_the_examples_in_the_docstrings_run():
    for module in (ref, cl):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.attempted > 5 and result.failed == 0, module.__name__
