"""Bad input that used to be accepted silently is one clear error (issue 9, item 7)."""

from __future__ import annotations

import math

import pytest

import granosc
from granosc.plugin.registry import Registry


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6")


@pytest.mark.parametrize(
    "bounds", [dict(lower=1.0, upper=0.0), dict(lower=0.5, upper=0.5), dict(lower=0.5, upper=0.5, lower_open=False)]
)
def test_a_parameter_range_that_leaves_no_value_is_refused(bounds):
    with pytest.raises(granosc.ParameterError, match=r"parameter x: lower = .* upper = .* leave no value"):
        granosc.Parameter("x", "1", "a quantity", **bounds)


def test_a_one_point_range_with_both_bounds_included_is_allowed():
    p = granosc.Parameter("x", "1", "a quantity", lower=0.5, upper=0.5, lower_open=False, upper_open=False)
    assert p.admits(0.5) and not p.admits(0.5000001)


@pytest.mark.parametrize("nu, rate", [(0.59, math.inf), (0.59, -math.inf), (0.59, math.nan), (math.nan, 0.0)])
def test_an_orbit_through_a_non_finite_state_is_refused(fig6, nu, rate):
    with pytest.raises(granosc.ParameterError, match="expected finite numbers"):
        granosc.orbit(fig6.model, nu, rate)
    with pytest.raises(granosc.GranoscError):
        granosc.solve(fig6.model, nu=nu, rate=rate, duration=0.1)


def test_with_parameter_of_a_parameter_the_law_does_not_have_is_an_error(fig6):
    with pytest.raises(granosc.UnknownNameError, match="parameter of law 'cubic' 'K'"):
        fig6.model.with_parameter("cubic.K", 1.0)


@pytest.mark.parametrize(
    "value, strict", [("1", True), ("yes", True), ("ON", True), ("0", False), ("off", False), ("", False)]
)
def test_strict_plugins_switch_reads_on_and_off(monkeypatch, value, strict):
    monkeypatch.setenv("GRANOSC_STRICT_PLUGINS", value)
    assert Registry(entry_points=False).strict is strict


@pytest.mark.parametrize("value", ["2", "maybe"])
def test_strict_plugins_switch_with_another_value_is_an_error(monkeypatch, run_cli, value):
    monkeypatch.setenv("GRANOSC_STRICT_PLUGINS", value)
    with pytest.raises(granosc.PluginError, match=f"GRANOSC_STRICT_PLUGINS = '{value}': expected one of"):
        Registry(entry_points=False)
    from granosc.plugin import registry as reg

    monkeypatch.setattr(reg, "_REGISTRY", None)
    status, _, err = run_cli("laws")
    assert status == 2 and err.count("\n") == 1 and "GRANOSC_STRICT_PLUGINS" in err
    monkeypatch.setattr(reg, "_REGISTRY", None)


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--param", "K", "--range", "3:4:2"], "--param K: linear_contact.K is given more than once"),
        (["--param", "linear_contact.K", "--range", "3:4:2"], "linear_contact.K is given more than once"),
        (["--scheduler", ""], "--scheduler '': expected a scheduler address"),
        (["--scheduler", "   "], "--scheduler '': expected a scheduler address"),
    ],
)
def test_sweep_arguments_that_would_be_dropped_are_errors(run_cli, extra, message):
    status, out, err = run_cli(
        "sweep", "--scenario", "fig6", "--param", "K", "--range", "1e4:2e4:2", "--unit", "mg/d", *extra
    )
    assert status == 2 and out == "" and err.count("\n") == 1 and message in err.replace("'   '", "''")
