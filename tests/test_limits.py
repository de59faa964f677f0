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


@pytest.mark.parametrize("address, message", [
    ("not a url!!", "--scheduler 'not a url!!': expected a scheduler address such as tcp://host:8786"),
    ("zzz://host", "--scheduler 'zzz://host': unknown address scheme 'zzz'; expected one of tcp, tls"),
    ("host:99999999", "expected a scheduler address"),
])
def test_a_scheduler_address_dask_cannot_read_is_one_line(run_cli, address, message):
    assert message in one_line(*run_cli(*SWEEP, "--scheduler", address))


def test_a_figure_with_an_unknown_extension_is_one_line(run_cli, write_model, fig6_text):
    err = one_line(*run_cli("solve", write_model(fig6_text), "--plot", "x.docx"))
    assert "x.docx" in err and "docx" in err


@pytest.mark.parametrize("table, key, old, new", [
    ("solve", "periods", "periods = 2", f"periods = {BIG}"),
    ("flow", "H0", 'H0 = "40 d"', f"H0 = {BIG}"),
    ("flow", "nu0", "nu0 = 0.600", f"nu0 = {BIG}"),
    ("grains", "d", 'd = "0.4 mm"', f"d = {BIG}"),
    ("initial", "nu", "nu = 0.600700140441", f"nu = {BIG}"),
])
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

@pytest.mark.parametrize("extra, message", [
    ("rtol = 1e-20", "rtol = 1e-20 is out of range; expected 2.22045e-14 <= rtol <= 0.1"),
    ("rtol = 0.9", "rtol = 0.9 is out of range"),
    ("atol = 1e-300", "atol = 1e-300 is out of range; expected 1e-30 <= atol <= 0.1"),
    ("atol = 1e300", "atol = 1e+300 is out of range"),
])
def test_tolerances_the_integrators_would_override_or_fail_on_are_one_line(run_cli, write_model, fig6_text, extra,
                                                                           message):
    assert message in one_line(*run_cli("solve", write_model(fig6_text + extra + "\n")))


def test_tolerances_at_the_limits_run(run_cli, write_model, fig6_text):
    from granosc.numeric.integrators import RTOL_MAX, RTOL_MIN

    for rtol in (RTOL_MIN, RTOL_MAX):
        status, out, err = run_cli("solve", write_model(fig6_text + f"rtol = {rtol!r}\n"))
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


@pytest.mark.parametrize("old, new", [("nu0 = 0.600", 'nu0 = "{big}"'), ("nu0 = 0.600", 'nu0 = "1 {big}"'),
                                      ("nu0 = 0.600", "nu0 = 0.6\n{big} = 1"), ('law = "cubic"', 'law = "{big}"'),
                                      ("periods = 2", 'periods = 2\nmethod = "{big}"'),
                                      ("nu0 = 0.600", "nu0 = [{ones}]")])
def test_a_megabyte_value_is_not_echoed_in_full(run_cli, write_model, fig6_text, old, new):
    big = "x" * 10**6
    text = fig6_text.replace(old, new.format(big=big, ones=",".join(["1"] * 10**5)), 1)
    err = one_line(*run_cli("solve", write_model(text)))
    assert len(err) < 400 and "characters)" in err


def test_a_long_range_value_is_clipped(run_cli):
    err = one_line(*run_cli("sweep", "--scenario", "fig6", "--param", "K", "--range", f"{BIG}:2e4:2", "--unit",
                            "mg/d"))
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
