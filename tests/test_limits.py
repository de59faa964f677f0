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
