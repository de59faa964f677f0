"""The paper's figures 4 and 6 reproduced, the solve and reproduce commands,
and experiment/extends model files."""

from __future__ import annotations

import json
import math

import pytest

import granosc
from granosc.analysis.experiment import run_experiment
from granosc.io.modelfile import loads

from .conftest import FIG6_TOML


@pytest.fixture(scope="module")
def experiments():
    reg = granosc.get_registry()
    out = {}
    for name in ("fig4", "fig6", "fig6_literal", "fig6_literal_near"):
        out[name] = run_experiment(granosc.scenario_model(name), reg.scenario(name).claims, samples=200)
    return out


def test_fig4_excursions(experiments):
    res = experiments["fig4"]
    by = {(round(float(c.model.nu0), 3), c.nu1 > 0): c for c in res.curves}
    assert len(by) == 6
    # below the local maximum: a small oscillation in a small band about nu0
    for up in (False, True):
        c = by[(0.58, up)]
        assert c.trajectory.nu_min > 0.578 and c.trajectory.nu_max < 0.582
        assert c.trajectory.amplitude == pytest.approx(0.001, rel=0.05)
    # past it: a small decrease swings below nu_a, a small increase to and beyond nu_c
    for nu0 in (0.605, 0.62):
        down, up = by[(nu0, False)], by[(nu0, True)]
        nu_a, nu_c = down.equilibrium("centre", 0), up.equilibrium("centre", 1)
        assert down.equilibrium("saddle") == pytest.approx(nu0, abs=1e-12)
        assert down.trajectory.nu_min < nu_a
        assert up.trajectory.nu_max > nu_c
        assert down.trajectory.amplitude > 5 * abs(down.nu1)
    assert all(cl.passed for cl in res.claims)


def test_fig6_adopted_reading(experiments):
    res = experiments["fig6"]
    curves = sorted(res.curves, key=lambda c: c.value)
    freqs = [c.trajectory.frequency_hz for c in curves]
    amps = [c.trajectory.amplitude for c in curves]
    assert freqs[0] < freqs[1] < freqs[2]
    assert amps[0] > amps[1] > amps[2]
    # physics.md: about 22 -> 27.5 Hz, amplitude a few 1e-4
    assert freqs[0] == pytest.approx(22.08, abs=0.05) and freqs[2] == pytest.approx(27.51, abs=0.05)
    assert all(1e-4 < a < 1e-3 for a in amps)
    verdicts = {
        cl.statement.split(" gives ")[-1] if " gives " in cl.statement else cl.statement: cl.passed for cl in res.claims
    }
    assert verdicts["a higher oscillation frequency."] is True
    assert verdicts["a smaller oscillation amplitude."] is True
    assert [cl.passed for cl in res.claims if "DEM" in cl.statement] == [None]


def test_fig6_crosses_chain_edge_twice_per_period():
    mf = granosc.scenario_model("fig6")
    from granosc.analysis.oscillator import solve

    for factor in (0.1, 1.0, 10.0):
        model = mf.model.with_parameter("linear_contact.K", float(mf.model.laws[1].values["K"]) * factor)
        tr = solve(model, nu=mf.initial.nu, periods=10, rtol=1e-10)
        assert tr.crossings == {"linear_contact lower edge": 20}


def test_fig6_literal_readings_reported_honestly(experiments):
    for name in ("fig6_literal", "fig6_literal_near"):
        res = experiments[name]
        curves = sorted(res.curves, key=lambda c: c.value)
        freqs = [c.trajectory.frequency_hz for c in curves]
        amps = [c.trajectory.amplitude for c in curves]
        assert freqs[0] < freqs[1] < freqs[2]
        assert amps[0] < amps[1] < amps[2]  # the amplitude grows with K: against the paper
        nu_a = curves[0].equilibrium("centre", 0)
        assert all(c.trajectory.nu_min < nu_a for c in curves)  # swings well below nu_a
        amplitude_claim = next(cl for cl in res.claims if "smaller oscillation amplitude" in cl.statement)
        assert amplitude_claim.passed is False
    # the literal reading of physics.md: tens to about 100 Hz
    lit = sorted(experiments["fig6_literal"].curves, key=lambda c: c.value)
    assert 20 < lit[0].trajectory.frequency_hz < 40 and 80 < lit[2].trajectory.frequency_hz < 120


def test_literal_scenario_numbers_follow_their_rule():
    base = granosc.scenario_model("fig6").model
    cubic = base.laws[0]
    a, b, c = (float(cubic.values[k]) for k in ("nu_a", "nu_b", "nu_c"))
    s1, s2 = a + b + c, a * b + b * c + a * c
    nu_max = (2 * s1 - math.sqrt(4 * s1**2 - 12 * s2)) / 6
    for name, nu_star in (
        ("fig6_literal", nu_max + 0.05 * (b - nu_max)),
        ("fig6_literal_near", b - 0.05 * (b - nu_max)),
    ):
        mf = granosc.scenario_model(name)
        chain = mf.model.laws[1]
        assert float(chain.values["nu_star"]) == pytest.approx(nu_star, abs=1e-11)
        assert chain.subtract_steady is False
        assert mf.initial.nu == pytest.approx(b + 0.75 * (b - nu_star), abs=1e-11)
        # inherited from fig6 unchanged
        assert float(chain.values["K"]) == float(base.laws[1].values["K"])
        assert mf.model.laws[0].values == cubic.values


def test_reproduce_writes_everything(run_cli, tmp_path):
    status, out, err = run_cli("reproduce", "--out", str(tmp_path))
    assert status == 0, err
    for name in ("fig4", "fig6", "fig6_literal", "fig6_literal_near"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
        assert (tmp_path / f"eos_{name}.png").stat().st_size > 10_000
    summary = json.loads((tmp_path / "summary.json").read_text())
    figures = [e["figure"] for e in summary["experiments"]]
    assert figures[:2] == ["fig4", "fig6"]
    for exp in summary["experiments"]:
        assert exp["assumptions"] and exp["claims"]
        for claim in exp["claims"]:
            assert claim["passed"] in (True, False, None) and claim["evidence"] and claim["source"]
        for curve in exp["curves"]:
            assert {"frequency_hz", "amplitude", "nu_min", "nu_max", "frequency_hz_exact"} <= set(curve)
    md = (tmp_path / "summary.md").read_text()
    # the DEM claims are checked against the shipped DEM reference data set (granosc.dem.claims), not undecided
    assert "**FAIL**" in md and "**PASS**" in md and "DEM reference data set" in md and "not checkable" not in md
    assert "[PASS]" in out and "[FAIL]" in out


def test_solve_command(run_cli, tmp_path):
    csv, png = tmp_path / "o.csv", tmp_path / "o.png"
    status, out, err = run_cli("solve", "--scenario", "fig6", "--csv", str(csv), "--plot", str(png), "--samples", "300")
    assert status == 0, err
    assert "integrated 0.03832972" in out and "exact 0.03832972" in out and "relative difference" in out
    assert "linear_contact lower edge: 10" in out
    assert len(csv.read_text().splitlines()) == 301 and png.stat().st_size > 10_000
    status, out, _ = run_cli("solve", "--scenario", "fig6", "--json")
    data = json.loads(out)
    assert abs(data["period_relative_difference"]) < 1e-8 and data["exact"]["kind"] == "periodic"


SOLVE_BAD = {
    "no initial": (FIG6_TOML + "\n[solve]\nperiods = 3\n", "needs an [initial] table"),
    "no solve": (FIG6_TOML + "\n[initial]\nnu = 0.6007\n", "needs an [solve] table"),
    "both starts": (FIG6_TOML + "\n[initial]\nnu = 0.6007\nnu1 = 0.0\n[solve]\nperiods = 3\n", "not both"),
    "no start": (FIG6_TOML + "\n[initial]\nrate = 0.0\n[solve]\nperiods = 3\n", "give the starting volume fraction"),
    "bad method": (
        FIG6_TOML + '\n[initial]\nnu = 0.6007\n[solve]\nperiods = 3\nmethod = "Euler"\n',
        "method = 'Euler'",
    ),
    "both lengths": (FIG6_TOML + '\n[initial]\nnu = 0.6007\n[solve]\nperiods = 3\nduration = "1 s"\n', "not both"),
    "no length": (FIG6_TOML + "\n[initial]\nnu = 0.6007\n[solve]\nrtol = 1e-9\n", "duration or periods"),
    "bad rtol": (FIG6_TOML + "\n[initial]\nnu = 0.6007\n[solve]\nperiods = 3\nrtol = 5\n", "rtol = 5"),
    "rate in wrong unit": (FIG6_TOML + '\n[initial]\nnu = 0.6007\nrate = "1 mm"\n[solve]\nperiods = 3\n', "rate"),
    "start outside": (FIG6_TOML + "\n[initial]\nnu1 = -0.7\n[solve]\nperiods = 3\n", "outside the physical range"),
    "periods of escaping orbit": (
        FIG6_TOML + '\n[initial]\nnu = 0.566\nrate = "1000 1/s"\n[solve]\nperiods = 3\n',
        "bounded periodic orbit",
    ),
    "escape within duration": (
        FIG6_TOML + '\n[initial]\nnu = 0.566\nrate = "1000 1/s"\n[solve]\nduration = "1 s"\n',
        "left the physical range",
    ),
}


@pytest.mark.parametrize("case", sorted(SOLVE_BAD))
def test_solve_rejects_bad_tables(case, run_cli, write_model):
    text, fragment = SOLVE_BAD[case]
    path = write_model(text)
    status, out, err = run_cli("solve", path)
    assert status == 2, (case, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granosc: error:") and fragment in lines[0], err
    assert path in lines[0]


EXPERIMENT_BAD = {
    "unknown vary": (
        '[experiment]\nfigure = "x"\nvary = "chain.K"\nvalues = [1.0]\nperturbations = [0.001]\n',
        "vary = 'chain.K'",
    ),
    "unknown parameter": (
        '[experiment]\nfigure = "x"\nvary = "linear_contact.Q"\nvalues = [1.0]\nperturbations = [0.001]\n',
        "Q",
    ),
    "empty values": ('[experiment]\nfigure = "x"\nvary = "nu0"\nvalues = []\nperturbations = [0.001]\n', "non-empty"),
    "value out of range": (
        '[experiment]\nfigure = "x"\nvary = "nu0"\nvalues = [1.5]\nperturbations = [0.001]\n',
        "nu0 = 1.5",
    ),
    "bad figure name": (
        '[experiment]\nfigure = "../x"\nvary = "nu0"\nvalues = [0.6]\nperturbations = [0.001]\n',
        "identifier",
    ),
    "no starts": ('[experiment]\nfigure = "x"\nvary = "nu0"\nvalues = [0.6]\n', "perturbations"),
    "unknown key": ('[experiment]\nfigure = "x"\nvary = "nu0"\nvalues = [0.6]\nfoo = 1\n', "unknown key 'foo'"),
    "unit of K": (
        '[experiment]\nfigure = "x"\nvary = "linear_contact.K"\nvalues = ["3 mm"]\nperturbations = [0.001]\n',
        "stiffness",
    ),
}


@pytest.mark.parametrize("case", sorted(EXPERIMENT_BAD))
def test_bad_experiment_tables(case):
    text, fragment = EXPERIMENT_BAD[case]
    with pytest.raises(granosc.ConfigError, match=None) as exc:
        loads(FIG6_TOML + "\n" + text, source="exp.toml")
    assert fragment in str(exc.value) and "[experiment]" in str(exc.value)


def test_extends_merges_and_guards(registry):
    text = '[model]\nextends = "fig6"\nname = "softer"\n\n[[laws]]\nlaw = "linear_contact"\nK = "2e4 mg/d"\n'
    mf = loads(text, source="softer.toml")
    base = granosc.scenario_model("fig6")
    assert mf.name == "softer" and mf.experiment is None
    assert float(mf.model.laws[1].values["K"]) == pytest.approx(float(base.model.laws[1].values["K"]) / 10, rel=1e-12)
    assert mf.model.laws[1].values["nu_star"] == base.model.laws[1].values["nu_star"]
    assert mf.initial == base.initial
    with pytest.raises(granosc.ConfigError, match="unknown scenario 'fig7'"):
        loads('[model]\nextends = "fig7"\n', source="x.toml")
    with pytest.raises(granosc.ConfigError, match="expected a scenario name"):
        loads("[model]\nextends = 3\n", source="x.toml")


def test_extends_cycle_is_an_error():
    import types

    from granosc import Scenario, hookimpl
    from granosc.testing import registered

    mod = types.ModuleType("cycle_scenarios")

    @hookimpl
    def granosc_register_scenarios(register):
        register(Scenario(name="cycle_a", summary="a", text='[model]\nextends = "cycle_b"\n'))
        register(Scenario(name="cycle_b", summary="b", text='[model]\nextends = "cycle_a"\n'))

    mod.granosc_register_scenarios = granosc_register_scenarios
    with registered(mod):
        with pytest.raises(granosc.ConfigError, match="cycle"):
            granosc.scenario_model("cycle_a")


def test_extends_swaps_alternatives_and_removes_laws():
    text = (
        '[model]\nextends = "fig6"\n\n[initial]\nnu1 = 0.0005\n\n[solve]\nperiods = 3\n\n'
        '[[laws]]\nlaw = "linear_contact"\nremove = true\n'
    )
    mf = loads(text, source="ext.toml")
    assert mf.initial.nu is None and mf.initial.nu1 == 0.0005
    assert mf.solve.periods == 3 and mf.solve.duration is None
    assert [law.name for law in mf.model.laws] == ["cubic"]
    with pytest.raises(granosc.ConfigError, match="no such law"):
        loads('[model]\nextends = "fig6"\n\n[[laws]]\nlaw = "hertz_chain"\nremove = true\n', source="x.toml")


def test_run_reports_analysis_before_a_failed_orbit(run_cli, write_model, tmp_path):
    path = write_model('[model]\nextends = "fig6"\n\n[initial]\nrate = "-250 1/s"\n')
    status, out, err = run_cli("run", path, "--out", str(tmp_path))
    assert status == 2 and "equilibria:" in out
    assert "left the physical range" in err and len(err.strip().splitlines()) == 1


def test_scenario_claims_must_be_callable():
    import types

    from granosc import Scenario, hookimpl
    from granosc.testing import registered

    mod = types.ModuleType("bad_claims")

    @hookimpl
    def granosc_register_scenarios(register):
        register(Scenario(name="bad_claims", summary="x", text="[model]\n", claims="fig6"))

    mod.granosc_register_scenarios = granosc_register_scenarios
    with pytest.raises(granosc.PluginError, match="claims is str"):
        with registered(mod):
            pass
