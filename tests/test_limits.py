"""Input that used to crash or run without bound: each is exit 2 with one
line naming the limit and how to raise it (issue 9, items 3 and 6)."""

from __future__ import annotations

import pytest

import granosc

BIG = "1" * 400


@pytest.fixture(scope="module")
def fig6_text():
    """The fig6 scenario as a file of its own, with a short [solve]."""
    text = granosc.get_registry().scenario("fig6").text
    text = text.split("[experiment]")[0]
    return text + "\n[solve]\nperiods = 2\n"


def one_line(status, out, err):
    assert status == 2, err
    assert out == "" and err.count("\n") == 1 and err.startswith("granosc: error: "), err
    assert "Traceback" not in err and "internal error" not in err
    return err


# -- item 6: crashes with exit 1 on input ------------------------------------------------------------

SWEEP = ("sweep", "--scenario", "fig6", "--param", "K", "--range", "1e4:2e4:2", "--unit", "mg/d")


@pytest.mark.parametrize(
    "address, message",
    [
        ("not a url!!", "--scheduler 'not a url!!': expected a scheduler address such as tcp://host:8786"),
        ("zzz://host", "--scheduler 'zzz://host': unknown address scheme 'zzz'; expected one of tcp, tls"),
        ("host:99999999", "expected a scheduler address"),
    ],
)
def test_a_scheduler_address_dask_cannot_read_is_one_line(run_cli, address, message):
    assert message in one_line(*run_cli(*SWEEP, "--scheduler", address))


def test_a_figure_with_an_unknown_extension_is_one_line(run_cli, write_model, fig6_text):
    err = one_line(*run_cli("solve", write_model(fig6_text), "--plot", "x.docx"))
    assert "x.docx" in err and "docx" in err


@pytest.mark.parametrize(
    "table, key, old, new",
    [
        ("solve", "periods", "periods = 2", f"periods = {BIG}"),
        ("flow", "H0", 'H0 = "40 d"', f"H0 = {BIG}"),
        ("flow", "nu0", "nu0 = 0.600", f"nu0 = {BIG}"),
        ("grains", "d", 'd = "0.4 mm"', f"d = {BIG}"),
        ("initial", "nu", "nu = 0.600700140441", f"nu = {BIG}"),
    ],
)
def test_a_400_digit_integer_anywhere_in_a_file_is_one_line(run_cli, write_model, fig6_text, table, key, old, new):
    assert old in fig6_text
    err = one_line(*run_cli("solve", write_model(fig6_text.replace(old, new, 1))))
    assert f"[{table}]" in err and key in err and "digits" in err
    assert BIG not in err


@pytest.mark.parametrize("where", ["start", "stop"])
def test_a_400_digit_integer_in_a_range_is_one_line(run_cli, where):
    text = f"{BIG}:2e4:2" if where == "start" else f"1e4:{BIG}:2"
    err = one_line(*run_cli("sweep", "--scenario", "fig6", "--param", "K", "--range", text, "--unit", "mg/d"))
    assert "--range" in err and "not a finite number" in err


@pytest.mark.parametrize("depth", [40, 5000])
def test_arrays_nested_deep_are_one_line(run_cli, write_model, depth):
    err = one_line(*run_cli("analyze", write_model("[model]\nname = " + "[" * depth + "]" * depth + "\n")))
    assert "nested more than 32 deep" in err


def test_arrays_nested_as_deep_as_a_model_needs_are_read():
    from granosc.io.extends import MAX_NESTING, nesting_depth

    assert nesting_depth({"laws": [{"values": [1, 2]}]}) == 4 < MAX_NESTING and nesting_depth(1) == 0


# -- item 8: tidy stderr ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "extra, message",
    [
        ("rtol = 1e-20", "rtol = 1e-20 is out of range; expected 2.22045e-14 <= rtol <= 0.1"),
        ("rtol = 0.9", "rtol = 0.9 is out of range"),
        ("atol = 1e-300", "atol = 1e-300 is out of range; expected 1e-30 <= atol <= 0.1"),
        ("atol = 1e300", "atol = 1e+300 is out of range"),
    ],
)
def test_tolerances_the_integrators_would_override_or_fail_on_are_one_line(
    run_cli, write_model, fig6_text, extra, message
):
    assert message in one_line(*run_cli("solve", write_model(fig6_text + extra + "\n")))


def test_tolerances_at_the_limits_run(run_cli, write_model, fig6_text):
    from granosc.numeric.integrators import RTOL_MAX, RTOL_MIN

    for rtol in (RTOL_MIN, RTOL_MAX):
        status, _out, err = run_cli("solve", write_model(fig6_text + f"rtol = {rtol!r}\n"))
        assert status == 0 and err == "", err


def test_api_tolerances_are_checked(fig6_text):
    from granosc.io.modelfile import loads

    mf = loads(fig6_text)
    with pytest.raises(granosc.ParameterError, match=r"rtol = 1e-20: expected 2.22e-14 <= rtol <= 0.1"):
        granosc.solve(mf.model, nu=mf.initial.nu, periods=1, rtol=1e-20)
    with pytest.raises(granosc.ParameterError, match=r"atol = 1e-300: expected 1e-30 <= atol <= 0.1"):
        granosc.solve(mf.model, nu=mf.initial.nu, periods=1, atol=1e-300)
    with pytest.raises(granosc.ParameterError, match=r"atol = \(1e-08, 1, 2\): expected one number or a pair"):
        granosc.solve(mf.model, nu=mf.initial.nu, periods=1, atol=(1e-8, 1, 2))


def test_a_huge_rate_is_one_line_not_an_overflow(run_cli, write_model, fig6_text):
    err = one_line(*run_cli("solve", write_model(fig6_text.replace("rate = 0.0", "rate = 1e200"))))
    assert "d nu/dt = 1e+200 1/s: expected |rate| <= 1e+100 1/s" in err


@pytest.mark.parametrize(
    "old, new",
    [
        ("nu0 = 0.600", 'nu0 = "{big}"'),
        ("nu0 = 0.600", 'nu0 = "1 {big}"'),
        ("nu0 = 0.600", "nu0 = 0.6\n{big} = 1"),
        ('law = "cubic"', 'law = "{big}"'),
        ("periods = 2", 'periods = 2\nmethod = "{big}"'),
        ("nu0 = 0.600", "nu0 = [{ones}]"),
    ],
)
def test_a_megabyte_value_is_not_echoed_in_full(run_cli, write_model, fig6_text, old, new):
    big = "x" * 10**6
    text = fig6_text.replace(old, new.format(big=big, ones=",".join(["1"] * 10**5)), 1)
    path = write_model(text)
    err = one_line(*run_cli("solve", path))
    # counted without the file's name, as long as the temporary directory makes it (pytest -n adds popen-gwN/)
    assert len(err.replace(path, "FILE")) < 400 and "characters)" in err


def test_a_long_range_value_is_clipped(run_cli):
    err = one_line(*run_cli("sweep", "--scenario", "fig6", "--param", "K", "--range", f"{BIG}:2e4:2", "--unit", "mg/d"))
    assert BIG not in err and "characters)" in err


def test_a_utf8_byte_order_mark_is_accepted(run_cli, tmp_path, fig6_text):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + fig6_text.encode("utf-8"))
    status, out, err = run_cli("analyze", str(path))
    assert status == 0 and err == "" and "equilibria" in out


def test_grains_too_small_for_a_float_blame_the_grains_not_a_law(run_cli, write_model, fig6_text):
    err = one_line(*run_cli("analyze", write_model(fig6_text.replace('d = "0.4 mm"', "d = 1e-320", 1))))
    assert "[grains]: d = " in err and "grain mass m = 0 kg" in err and "K = 0" not in err


def test_a_key_of_a_disabled_plugin_names_the_plugin(run_cli, write_model, fig6_text, monkeypatch):
    from granosc.plugin import registry as reg

    monkeypatch.setenv("GRANOSC_DISABLE_PLUGINS", "kinetic")
    monkeypatch.setattr(reg, "_REGISTRY", None)
    try:
        err = one_line(*run_cli("analyze", write_model(fig6_text)))
    finally:
        monkeypatch.setattr(reg, "_REGISTRY", None)
    assert "[flow]: unknown key 'e'" in err
    assert "not loaded: plugin kinetic (granosc, disabled by GRANOSC_DISABLE_PLUGINS)" in err


# -- item 3: unbounded work, refused before it starts -------------------------------------------------


@pytest.mark.parametrize(
    "old, new",
    [
        ("periods = 2", "periods = 1e9"),
        ("periods = 2", 'duration = "1e9 s"'),
        ("periods = 2", "periods = 2\nmax_step = 1e-12"),
        ("periods = 2", "periods = 1e6"),
    ],
)
def test_a_run_of_too_many_steps_is_refused_naming_max_steps(run_cli, write_model, fig6_text, old, new):
    err = one_line(*run_cli("solve", write_model(fig6_text.replace(old, new))))
    assert "steps" in err and "more than max_steps = 1000000; raise the limit with max_steps = N in [solve]" in err


def test_raising_max_steps_lets_the_run_start(run_cli, write_model, fig6_text, monkeypatch):
    from granosc.analysis import oscillator

    monkeypatch.setattr(oscillator, "MAX_STEPS", 10)  # the default, small enough for a tiny job to pass it
    err = one_line(*run_cli("solve", write_model(fig6_text)))
    assert "more than max_steps = 10" in err
    status, out, err = run_cli("solve", write_model(fig6_text.replace("periods = 2", "periods = 2\nmax_steps = 1000")))
    assert status == 0 and err == "" and "periodic" in out


def test_a_run_that_outgrows_its_estimate_is_stopped_at_max_steps(fig6_text):
    from granosc.io.modelfile import loads

    mf = loads(fig6_text)
    tr = granosc.solve(mf.model, nu=mf.initial.nu, periods=3)
    assert tr.steps > 40  # the estimate (at least 4 a period, 9 at rtol 1e-10) is below what it takes
    with pytest.raises(granosc.ParameterError, match=r"the integration took more than max_steps = 40 steps by t = "):
        granosc.solve(mf.model, nu=mf.initial.nu, periods=3, max_steps=40)


def test_the_step_estimate_is_below_what_each_method_takes(fig6_text):
    from granosc.analysis.oscillator import MIN_STEPS_PER_PERIOD, STEP_ESTIMATE_FACTOR
    from granosc.io.modelfile import loads
    from granosc.numeric.integrators import METHOD_ORDER

    mf = loads(fig6_text)
    for method, order in METHOD_ORDER.items():
        for rtol in (1e-6, 1e-10):
            tr = granosc.solve(mf.model, nu=mf.initial.nu, periods=3, method=method, rtol=rtol)
            assert 3 * max(MIN_STEPS_PER_PERIOD, STEP_ESTIMATE_FACTOR * rtol ** (-1 / order)) < tr.steps, method


@pytest.mark.parametrize("value", ["1.5", "0", "true", "10000000000"])
def test_max_steps_must_be_a_whole_number_in_range(run_cli, write_model, fig6_text, value):
    err = one_line(*run_cli("solve", write_model(fig6_text + f"max_steps = {value}\n")))
    assert "[solve]: max_steps = " in err and "expected a whole number from 1 to 1e+09" in err


def test_too_many_samples_are_refused_naming_max_samples(run_cli, write_model, fig6_text, tmp_path, monkeypatch):
    model = write_model(fig6_text)
    err = one_line(*run_cli("solve", model, "--samples", "100000000", "--csv", str(tmp_path / "a.csv")))
    assert "samples = 100000000: more than max_samples = 1000000 (32 bytes each, 3.2 GB" in err
    assert "--max-samples N" in err and not (tmp_path / "a.csv").exists()
    from granosc.analysis import oscillator

    monkeypatch.setattr(oscillator, "MAX_SAMPLES", 10)
    assert "more than max_samples = 10 " in one_line(
        *run_cli("solve", model, "--samples", "20", "--csv", str(tmp_path / "b.csv"))
    )
    status, _out, err = run_cli(
        "solve", model, "--samples", "20", "--max-samples", "20", "--csv", str(tmp_path / "c.csv")
    )
    assert status == 0 and err == "" and len((tmp_path / "c.csv").read_text().splitlines()) == 21


@pytest.mark.parametrize("command", ["sweep", "bifurcation"])
def test_a_range_of_too_many_points_is_refused_naming_max_points(run_cli, command):
    err = one_line(*run_cli(command, "--scenario", "fig6", "--param", "K", "--range", "1:2:1000000000"))
    assert "1e+09 points, more than max_points = 1000000" in err and "--max-points N" in err


def test_a_grid_of_too_many_points_is_refused_before_it_is_built(run_cli):
    err = one_line(
        *run_cli(
            "sweep",
            "--scenario",
            "fig6",
            "--param",
            "K",
            "--range",
            "1e4 mg/d:2e4 mg/d:100000",
            "--param",
            "nu0",
            "--range",
            "0.59:0.61:100000",
        )
    )
    assert "linear_contact.K (100000) x nu0 (100000): 1e+10 points, more than max_points = 1000000" in err
    fig6 = granosc.scenario_model("fig6")
    with pytest.raises(granosc.ParameterError, match=r"1e\+10 points, more than max_points = 1000000"):
        granosc.sweep(fig6.model, {"K": [1e4] * 10**5, "nu0": [0.6] * 10**5}, nu=0.6007)


def test_raising_max_points_lets_the_sweep_start(run_cli, monkeypatch):
    from granosc.analysis import sweep

    monkeypatch.setattr(sweep, "MAX_POINTS", 2)
    args = ("sweep", "--scenario", "fig6", "--param", "K", "--range", "1e4:2e4:3", "--unit", "mg/d", "--workers", "1")
    assert "3 points, more than max_points = 2" in one_line(*run_cli(*args))
    status, out, err = run_cli(*args, "--max-points", "3", "--json")
    assert status == 0 and err == "" and len(__import__("json").loads(out)["points"]) == 3


@pytest.mark.parametrize("option", ["--max-points", "--max-samples"])
@pytest.mark.parametrize("value", ["0", "10000000000"])
def test_a_limit_option_out_of_range_is_one_line(capsys, option, value):
    from granosc import cli

    command = ("solve", "--scenario", "fig6") if option == "--max-samples" else SWEEP
    with pytest.raises(SystemExit) as info:  # refused while the arguments are parsed
        cli.main([*command, option, value])
    captured = capsys.readouterr()
    err = one_line(info.value.code, captured.out, captured.err)
    assert f"{option} {value}: expected 1 to 1e+09" in err


# -- item 9: slow plugins ------------------------------------------------------------------------------


def test_a_plugin_slower_than_the_threshold_is_named_in_a_warning(tmp_path, monkeypatch):
    import warnings

    from granosc.plugin.registry import PluginWarning, Registry

    _slow_distribution(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.warns(
        PluginWarning,
        match=r"granosc plugin 'slow' from distribution slow-plugin took .* s to load "
        r"\(more than 0 s\); every command that reads laws waits for it: "
        r"GRANOSC_DISABLE_PLUGINS=slow turns it off",
    ):
        reg = Registry(builtins=(), slow_seconds=0.0).load()
    info = next(p for p in reg.plugins() if p.name == "slow")
    assert info.load_seconds > 0 and info.to_dict()["load_seconds"] == info.load_seconds
    with warnings.catch_warnings():
        warnings.simplefilter("error", PluginWarning)  # the default threshold: a fast plugin is not named
        Registry(builtins=()).load()


def test_granosc_plugins_shows_each_load_time(run_cli):
    status, out, _err = run_cli("plugins")
    assert status == 0
    lines = [line for line in out.splitlines() if not line.startswith(" ")]
    assert lines and all(line.endswith(" ms to load") for line in lines if "[disabled" not in line)


def _slow_distribution(tmp_path):
    """An installed-looking distribution whose plugin writes a marker when imported (and would sleep)."""
    (tmp_path / "slow_plugin_mod.py").write_text(
        "import pathlib\n"
        "pathlib.Path(__file__).with_name('imported').write_text('yes')\n"
        "import granosc\n"
        "@granosc.hookimpl\n"
        "def granosc_register_laws(register):\n"
        "    pass\n",
        encoding="utf-8",
    )
    info = tmp_path / "slow_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: slow-plugin\nVersion: 0.1\n", encoding="utf-8")
    (info / "entry_points.txt").write_text("[granosc]\nslow = slow_plugin_mod\n", encoding="utf-8")
    return tmp_path / "imported"


@pytest.mark.parametrize("argv", [["--help"], ["sweep", "--help"], ["show", "--help"], ["--version"]])
def test_help_does_not_load_plugins(tmp_path, argv):
    import os
    import subprocess
    import sys

    marker = _slow_distribution(tmp_path)
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    done = subprocess.run([sys.executable, "-m", "granosc", *argv], env=env, capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "" and not marker.exists()
    done = subprocess.run([sys.executable, "-m", "granosc", "plugins"], env=env, capture_output=True, text=True)
    assert done.returncode == 0 and marker.exists()
    assert "slow  (slow-plugin 0.1, slow_plugin_mod)" in done.stdout and "ms to load" in done.stdout
