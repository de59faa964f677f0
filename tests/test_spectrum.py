"""``granosc spectrum``: the settling transient, the dominant line, its uncertainty and significance
(issue 11, item 3).

Synthetic series with a known frequency, amplitude, noise and decaying
transient: the frequency is recovered within its stated uncertainty, the
uncertainty shrinks as the record grows, the amplitude is the sinusoid's,
pure noise (white or red) gives no significant line at about the stated
false-alarm rate, a trend is reported as never settled.  Every error path of
the command is one line and status 2.  The random series are seeded: each
test is deterministic, and each can fail (a wrong uncertainty, a background
that follows the line, a transient left in).
"""

from __future__ import annotations

import doctest
import json
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granosc import cli
from granosc.analysis import spectrum as sp
from granosc.errors import AnalysisError, ConfigError, ParameterError, UnknownNameError

from .conftest import cli_status

#: Samples more than this many standard errors from the truth would mean a wrong uncertainty
#: (a normal deviate beyond 4 has probability 6e-5).
COVERAGE = 4.0
#: The amplitude of a line of amplitude 0.3 in noise of 1 (ratio about 10 to the background) is recovered
#: to this fraction (its scatter over seeds is 9 %: the noise in the line's bins adds or takes power).
AMPLITUDE_TOLERANCE = 0.3
#: ... and of a clear line (amplitude 1 in noise 0.3) to this one.
CLEAR_AMPLITUDE_TOLERANCE = 0.03
#: Doubling the record twice shortens the uncertainty at least this many times (theory: 8 for a clean
#: line, N^(-3/2); 2 for a line whose width dominates, N^(-1/2)).
SHRINK = 2.0
STEP = 0.1


def sine(
    n: int,
    f0: float = 0.4,
    amplitude: float = 0.3,
    noise: float = 1.0,
    seed: int = 0,
    tau: float = 20.0,
    offset: float = 5.0,
    mean: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """``mean + A sin(2 pi f0 t + phase) + offset exp(-t/tau) + white noise``, sampled every STEP."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * STEP
    x = (
        mean
        + amplitude * np.sin(2 * np.pi * f0 * t + rng.uniform(0, 2 * np.pi))
        + offset * np.exp(-t / tau)
        + rng.normal(0, noise, n)
    )
    return t, x


def red_noise(n: int, seed: int, rho: float = 0.95) -> np.ndarray:
    """AR(1) noise: a red spectrum with no line."""
    rng = np.random.default_rng(seed)
    e = rng.normal(0, 1, n)
    x = np.empty(n)
    x[0] = e[0]
    for i in range(1, n):
        x[i] = rho * x[i - 1] + e[i]
    return x


# -- the line -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_frequency_recovered_within_its_uncertainty_after_a_transient(seed):
    t, x = sine(4000, seed=seed)
    r = sp.analyse_series(t, x, "x")
    assert r.verdict == sp.LineVerdict.LINE and r.significant
    assert abs(r.line.frequency - 0.4) <= COVERAGE * r.line.uncertainty
    # the uncertainty is a standard error, not the resolution: well below the bin width
    assert r.line.uncertainty < 0.2 * r.resolution
    assert r.line.amplitude == pytest.approx(0.3, rel=AMPLITUDE_TOLERANCE)
    assert r.line.ratio > r.line.threshold and r.line.false_alarm < 1e-6


@pytest.mark.parametrize("seed", range(3))
def test_amplitude_of_a_clear_line(seed):
    t, x = sine(4000, seed=seed, amplitude=1.0, noise=0.3)
    assert sp.analyse_series(t, x, "x").line.amplitude == pytest.approx(1.0, rel=CLEAR_AMPLITUDE_TOLERANCE)


def test_the_transient_is_detected_and_removed():
    """The offset 5 exp(-t/20) lies above the noise of a batch mean (1/sqrt(5)) until t = 20 ln(11) = 48;
    MSER cuts near there, and the mean of what remains is the level the signal settles to."""
    t, x = sine(4000, seed=1, mean=2.0)
    r = sp.analyse_series(t, x, "x")
    assert r.transient.settled
    assert 25 < r.transient.end_time < 90
    assert r.mean == pytest.approx(2.0, abs=0.05)
    # without a transient there is nothing (or almost nothing) to cut
    t, x = sine(4000, seed=1, offset=0.0)
    assert sp.analyse_series(t, x, "x").transient.end_time < 5


def test_a_transient_left_in_would_bias_the_mean():
    """The check above can fail: analysed from the start, the mean carries the transient."""
    t, x = sine(4000, seed=1, mean=2.0)
    r = sp.analyse_series(t, x, "x", transient=sp.Transient(0, 0.0, True))
    assert r.mean > 2.2


def test_the_uncertainty_is_a_standard_error_on_the_safe_side():
    """Over 30 seeds the errors over their stated uncertainties have an rms below 1 (the segments'
    frequency errors are anticorrelated where they overlap: measured 0.43) and not far below (an
    uncertainty 5 times too small, or 5 times too large, fails)."""
    z = []
    for seed in range(30):
        t, x = sine(4000, amplitude=0.5, seed=seed, offset=0.0)
        r = sp.analyse_series(t, x, "x")
        z.append((r.line.frequency - 0.4) / r.line.uncertainty)
    rms = float(np.sqrt(np.mean(np.square(z))))
    assert 0.2 < rms < 1.2


def resonator(n: int, quality: float, seed: int, f0: float = 0.4) -> tuple[np.ndarray, float]:
    """White noise through a damped oscillator (AR(2) with poles at f0, decay rate pi f0 / Q): a
    quasi-periodic line, as a granular flow's; and the frequency of its spectrum's peak."""
    from scipy import signal

    w0 = 2 * np.pi * f0 * STEP
    r = math.exp(-w0 / (2 * quality))
    a = [1.0, -2 * r * math.cos(w0), r * r]
    grid = np.linspace(0.01, 1.0, 100001)
    _, h = signal.freqz([1.0], a, worN=grid, fs=1 / STEP)
    x = signal.lfilter([1.0], a, np.random.default_rng(seed).normal(0, 1, n))
    return x, float(grid[np.argmax(np.abs(h))])


@pytest.mark.parametrize("quality, limit", [(15.0, 1.3), (5.0, 1.6)])
def test_the_uncertainty_of_a_quasi_periodic_line(quality, limit):
    """A line that wanders (measured rms 1.02 at Q = 15, 1.24 at Q = 5): counting half-overlapping
    segments as independent gave 1.45, a search of one half width about the candidate 3.2 at Q = 5."""
    z = []
    for seed in range(30):
        x, peak = resonator(6000, quality, seed)
        r = sp.analyse_series(np.arange(x.size) * STEP, x, "x")
        if r.significant:  # a broad line (Q = 5: a tenth of its frequency wide) is now and then missed
            z.append((r.line.frequency - peak) / r.line.uncertainty)
    assert len(z) >= 27
    rms = float(np.sqrt(np.mean(np.square(z))))
    assert 0.5 < rms < limit


def test_the_uncertainty_shrinks_with_the_length_of_the_record():
    widths = []
    for n in (2000, 8000, 32000):
        t, x = sine(n, seed=3, offset=0.0)
        r = sp.analyse_series(t, x, "x")
        assert abs(r.line.frequency - 0.4) <= COVERAGE * r.line.uncertainty
        widths.append(r.line.uncertainty)
    assert widths[0] > SHRINK * widths[1] > SHRINK**2 * widths[2]


def test_a_clean_sinusoid_is_exact_to_its_bias_bound():
    t = np.arange(3000) * STEP
    for f0 in (0.1, 0.4, 1.234, 4.5):
        r = sp.analyse_series(t, 2.0 * np.sin(2 * np.pi * f0 * t + 0.3), "x")
        assert abs(r.line.frequency - f0) <= r.line.uncertainty
        assert r.line.uncertainty == pytest.approx(sp.PEAK_BIAS * r.resolution, rel=0.01)
        assert r.line.amplitude == pytest.approx(2.0, rel=0.01)
        assert r.line.width == pytest.approx(sp.HANN_HALF_WIDTH * r.resolution, rel=0.5)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(f0=st.floats(0.15, 4.0), amplitude=st.floats(0.5, 5.0), seed=st.integers(0, 2**32 - 1))
def test_property_frequency_and_amplitude_recovered(f0, amplitude, seed):
    t, x = sine(4000, f0=f0, amplitude=amplitude, seed=seed, offset=0.0)
    r = sp.analyse_series(t, x, "x")
    assert r.significant
    assert abs(r.line.frequency - f0) <= COVERAGE * r.line.uncertainty
    assert r.line.amplitude == pytest.approx(amplitude, rel=0.25)


@settings(max_examples=15, deadline=None, derandomize=True)
@given(scale=st.floats(1e-3, 1e3), shift=st.floats(-1e3, 1e3), seed=st.integers(0, 1000))
def test_property_the_analysis_does_not_depend_on_units_or_level(scale, shift, seed):
    """``a x + b``: the same transient and line, the amplitude times a."""
    t, x = sine(2000, seed=seed)
    r0 = sp.analyse_series(t, x, "x")
    r1 = sp.analyse_series(t, scale * x + shift, "x")
    assert r1.transient.end_index == r0.transient.end_index
    assert r1.line.frequency == pytest.approx(r0.line.frequency, rel=1e-9)
    assert r1.line.ratio == pytest.approx(r0.line.ratio, rel=1e-6)
    assert r1.line.amplitude == pytest.approx(scale * r0.line.amplitude, rel=1e-6)


def test_band_amplitude_at_another_frequency():
    t = np.arange(4000) * STEP
    rng = np.random.default_rng(0)
    r = sp.analyse_series(t, 0.5 * np.sin(2 * np.pi * 0.4 * t) + rng.normal(0, 0.1, t.size), "x")
    assert sp.band_amplitude(r, 0.35, 0.45) == pytest.approx(0.5, rel=0.05)
    assert sp.band_amplitude(r, 1.0, 1.5) < 0.05


# -- no line ------------------------------------------------------------------------------------------------


def test_white_noise_gives_no_significant_line_at_about_the_stated_rate():
    """40 series at 1 %: more than 3 alarms has probability 8e-4 if the level is right."""
    t = np.arange(4000) * STEP
    alarms = [sp.analyse_series(t, np.random.default_rng(s).normal(0, 1, t.size), "n").significant for s in range(40)]
    assert sum(alarms) <= 3
    r = sp.analyse_series(t, np.random.default_rng(99).normal(0, 1, t.size), "n")
    assert r.verdict == sp.LineVerdict.NO_LINE and r.line.ratio < r.line.threshold and r.line.false_alarm > 0.01


def test_red_noise_gives_no_significant_line():
    """A red spectrum (AR(1), 0.95) falls by 20 dB over the band: a background that did not follow it would
    declare its low end a line."""
    t = np.arange(4000) * STEP
    alarms = [sp.analyse_series(t, red_noise(t.size, s), "n").significant for s in range(20)]
    assert sum(alarms) <= 2


def test_a_weak_line_in_red_noise_is_found():
    t = np.arange(8000) * STEP
    x = red_noise(t.size, 4) + 1.0 * np.sin(2 * np.pi * 1.3 * t)
    r = sp.analyse_series(t, x, "x")
    assert r.significant and abs(r.line.frequency - 1.3) <= COVERAGE * r.line.uncertainty


def test_a_stricter_false_alarm_level_raises_the_threshold():
    t, x = sine(4000, seed=2, amplitude=0.12)
    loose = sp.analyse_series(t, x, "x", false_alarm=0.1)
    strict = sp.analyse_series(t, x, "x", false_alarm=1e-6)
    assert strict.line.threshold > loose.line.threshold
    assert strict.line.ratio == loose.line.ratio


def test_a_constant_signal():
    t = np.arange(500) * STEP
    r = sp.analyse_series(t, np.full(t.size, 3.0), "c")
    assert r.verdict == sp.LineVerdict.CONSTANT and r.line is None and not r.significant
    assert json.dumps(r.to_dict(), allow_nan=False)


def test_a_trend_never_settles():
    t = np.arange(3000) * STEP
    x = 3.0 - 0.002 * t + np.random.default_rng(0).normal(0, 0.05, t.size)
    tr = sp.settling_transient(x, t)
    assert not tr.settled and tr.end_index == t.size // 2
    assert sp.settling_transient(np.random.default_rng(0).normal(0, 1, 3000)).end_index < 300


def test_to_dict_is_json():
    t, x = sine(2000)
    d = sp.analyse_series(t, x, "x").to_dict(spectrum=True)
    text = json.dumps(d, allow_nan=False)
    assert json.loads(text)["line"]["significant"] is True
    assert len(d["frequencies"]) == len(d["power"]) == len(d["background"])


# -- sampling and the API's errors --------------------------------------------------------------------------


def test_times_printed_with_few_digits_are_even():
    """LAMMPS prints six digits: from t = 1000 on, times every 0.0999416 are off by up to 0.005."""
    t = np.array([float(f"{1000 + 0.0999416 * k:.6g}") for k in range(3000)])
    assert sp.sampling_step(t) == pytest.approx(0.0999416, rel=1e-4)


@pytest.mark.parametrize(
    "times, match",
    [
        ([0.0, 0.1, 0.3, 0.4, 0.5], "sample 2 at 0.3 is 0.2 after sample 1, the usual step is 0.1"),
        ([0.0, 0.1, 0.1, 0.2, 0.3], "sample 2 at 0.1 does not follow sample 1 at 0.1; expected increasing times"),
        ([0.0, 0.1, float("nan"), 0.3], "sample 2 is nan; expected finite times"),
        ([0.0], "1 sample(s); expected at least 2"),
    ],
)
def test_sampling_errors(times, match):
    with pytest.raises(AnalysisError, match=match.replace("(", r"\(").replace(")", r"\)")):
        sp.sampling_step(times, "t")


def test_slow_drift_of_the_step_is_uneven():
    t = np.arange(1000) * 0.1
    t = t + 0.04 * t * t / t[-1]  # each gap within tolerance, the grid 4 steps off by the end
    with pytest.raises(AnalysisError, match="steps off the even grid"):
        sp.sampling_step(t, "t")


def test_api_errors():
    t = np.arange(400) * STEP
    with pytest.raises(AnalysisError, match=f"100 samples; expected at least {sp.MIN_SAMPLES}"):
        sp.analyse_series(t[:100], t[:100], "x")
    x = np.sin(t)
    x[7] = np.nan
    with pytest.raises(AnalysisError, match=r"x: sample 7 .* is nan; expected finite values"):
        sp.analyse_series(t, x, "x")
    with pytest.raises(ParameterError, match=re.escape("false_alarm = 1.5 is out of range")):
        sp.analyse_series(t, np.sin(t), "x", false_alarm=1.5)
    with pytest.raises(ParameterError, match="399 values for 400 times"):
        sp.analyse_series(t, np.sin(t)[1:], "x")
    with pytest.raises(AnalysisError, match="samples after the settling transient"):
        sp.analyse_series(t, np.sin(t), "x", transient=sp.Transient(300, 30.0, True))


# -- the CSV reader and the command -------------------------------------------------------------------------


def write_csv(path, t, columns: dict, header=None) -> str:
    names = header or ["t", *columns]
    lines = [",".join(names)]
    for i, ti in enumerate(t):
        lines.append(",".join([repr(float(ti))] + [repr(float(c[i])) for c in columns.values()]))
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def status(argv) -> int:
    return cli_status(argv)


@pytest.fixture
def series_csv(tmp_path):
    t, x = sine(3000, seed=5)
    noise = np.random.default_rng(7).normal(0, 1, t.size)
    return write_csv(tmp_path / "s.csv", t, {"x": x, "noise": noise})


def test_cli_text(series_csv, capsys):
    assert cli.main(["spectrum", series_csv]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(f"{series_csv}: 3000 samples of 2 signal(s), t = 0 to 299.9 (step 0.1)")
    assert "x: " in out[1] and "line at 0.4" in out[1] and ": significant" in out[1]
    assert "noise: " in out[2] and "no significant line" in out[2]


def test_cli_json_columns_and_time(series_csv, tmp_path, capsys):
    assert cli.main(["spectrum", series_csv, "--json", "--column", "x"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [s["name"] for s in data["signals"]] == ["x"] and data["time"] == "t"
    line = data["signals"][0]["line"]
    assert abs(line["frequency"] - 0.4) <= COVERAGE * line["uncertainty"]
    # time in another column, named
    t, x = sine(1000, seed=1, offset=0)
    path = tmp_path / "other.csv"
    path.write_text("x,time\n" + "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in zip(x, t, strict=True)) + "\n")
    assert cli.main(["spectrum", str(path), "--time", "time", "--json"]) == 0
    assert [s["name"] for s in json.loads(capsys.readouterr().out)["signals"]] == ["x"]


def test_cli_plot(series_csv, tmp_path, capsys):
    target = tmp_path / "s.png"
    assert cli.main(["spectrum", series_csv, "--plot", str(target)]) == 0
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {target}" in capsys.readouterr().out


def test_comments_and_blank_lines_are_skipped(tmp_path):
    t, x = sine(400, offset=0)
    body = "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in zip(t, x, strict=True))
    path = tmp_path / "c.csv"
    path.write_text(f"# measured on the chute\n\nt,x\n{body}\n\n")
    s = sp.read_series_csv(path)
    assert s.names == ("x",) and s.time.size == 400


@pytest.mark.parametrize("sep", [",", ";", "\t"])
def test_separators(tmp_path, sep):
    t, x = sine(300, offset=0)
    path = tmp_path / "s.csv"
    path.write_text(
        f"t{sep}x{sep}y\n" + "\n".join(f"{float(a)!r}{sep}{float(b)!r}{sep}1" for a, b in zip(t, x, strict=True))
    )
    s = sp.read_series_csv(path)
    assert s.names == ("x", "y") and s.signals["x"][5] == x[5]


def _csv(tmp_path, text: str) -> str:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    return str(path)


def _rows(n: int = 200, step: float = 0.1) -> list[str]:
    return [f"{i * step!r},{math.sin(i)!r}" for i in range(n)]


@pytest.mark.parametrize(
    "make, extra, match",
    [
        (lambda p: str(p / "missing.csv"), [], "missing.csv: no such file"),
        (lambda p: _csv(p, ""), [], "no header row; expected a first row naming the columns"),
        (lambda p: _csv(p, "t\n0\n1\n"), [], "only the time column 't'; expected one or more signal columns"),
        (lambda p: _csv(p, "t,x,x\n0,1,2\n"), [], "column 'x' appears twice in the header"),
        (lambda p: _csv(p, "t,,x\n0,1,2\n"), [], "the header has an empty column name"),
        (
            lambda p: _csv(p, "t,x\n" + "\n".join(_rows())),
            ["--column", "y"],
            "bad.csv: unknown column 'y'; known: t, x",
        ),
        (
            lambda p: _csv(p, "t,x\n" + "\n".join(_rows())),
            ["--time", "time"],
            "bad.csv: unknown time column 'time'; known: t, x",
        ),
        (lambda p: _csv(p, "t,x\n" + "\n".join(_rows())), ["--column", "t"], "column 't' is the time column"),
        (
            lambda p: _csv(p, "t,x\n0,1\n0.1,abc\n0.2,3\n"),
            [],
            ("line 3, column 'x': 'abc' is not a number; expected a finite number"),
        ),
        (
            lambda p: _csv(p, "t,x\n0,1\n0.1,\n0.2,3\n"),
            [],
            "line 3, column 'x': an empty cell; expected a finite number",
        ),
        (
            lambda p: _csv(p, "t,x\n0,1\n0.1,nan\n0.2,3\n"),
            [],
            ("line 3, column 'x': 'nan'; expected a finite number (no NaN or infinity)"),
        ),
        (lambda p: _csv(p, "t,x\n0,1\n0.1,inf\n"), [], "'inf'; expected a finite number"),
        (lambda p: _csv(p, "t,x\n0,1\n0.1,2,3\n"), [], "line 3: 3 cells; expected 2 (one per column)"),
        (
            lambda p: _csv(p, "t,x\n" + "\n".join(_rows()[:50] + _rows()[51:])),
            [],
            ("column 't': uneven sampling: sample 50 at 5.1"),
        ),
        (lambda p: _csv(p, "t,x\n" + "\n".join(_rows(100))), [], f"100 samples; expected at least {sp.MIN_SAMPLES}"),
        (
            lambda p: _csv(p, "t,x\n" + "\n".join(_rows())),
            ["--false-alarm", "1.5"],
            "false_alarm = 1.5 is out of range",
        ),
        (lambda p: _csv(p, "t,x\n" + "\n".join(_rows())), ["--false-alarm", "often"], "invalid float value"),
        (lambda p: _csv(p, "t,x\n" + "\n".join(_rows())), ["--plot", "out.xyz"], "unknown figure format 'xyz'"),
        (lambda p: _csv(p, "t,x\n" + "\n".join(_rows())), ["--plot", "{file}"], "is the input file"),
        (lambda p: _csv(p, "t,x\n" + "\n".join(_rows())), ["--plot", "{dir}"], "is a directory; expected a file name"),
    ],
)
def test_cli_bad_input_is_one_line_and_status_2(tmp_path, capsys, monkeypatch, make, extra, match):
    monkeypatch.chdir(tmp_path)
    path = make(tmp_path)
    extra = [e.format(file=path, dir=tmp_path) for e in extra]
    assert status(["spectrum", path, *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("granosc: error: ") and err.count("\n") == 1, err
    assert match in err, err
    assert not (tmp_path / "out.xyz").exists()


def test_reader_error_types(tmp_path):
    with pytest.raises(UnknownNameError):
        sp.read_series_csv(_csv(tmp_path, "t,x\n0,1\n"), columns=["y"])
    with pytest.raises(ConfigError):
        sp.read_series_csv(_csv(tmp_path, "t,x\n0,a\n"))
    with pytest.raises(AnalysisError):
        sp.read_series_csv(_csv(tmp_path, "t,x\n0,1\n0.2,1\n0.3,1\n"))


def test_the_examples_in_the_docstrings_run():
    result = doctest.testmod(sp, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 20 and result.failed == 0


def test_the_spectrum_command_needs_nothing_of_the_dem_layer(series_csv, tmp_path):
    """``granosc spectrum`` is for any measured series: a fresh process that
    analyses and plots one loads no module of :mod:`granosc.dem` (its figure is
    :mod:`granosc.output.plot`'s)."""
    import subprocess
    import sys

    code = (
        "import sys; from granosc import cli; "
        f"status = cli.main(['spectrum', {str(series_csv)!r}, '--plot', {str(tmp_path / 'f.png')!r}]); "
        "print(status, sorted(m for m in sys.modules if m.startswith('granosc.dem')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env={**__import__("os").environ, "MPLBACKEND": "Agg"},
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "0 []"
    assert (tmp_path / "f.png").stat().st_size > 0
