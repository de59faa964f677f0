"""Model files and the command line: happy paths and bad input."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

import granosc
from granosc.io.modelfile import loads
from granosc.units import ReducedUnits, parse_quantity

from .conftest import D, FIG6_TOML, G, RHO, cli_status

ROOT = Path(__file__).resolve().parents[1]


# -- units -------------------------------------------------------------------------------------

UNITS = ReducedUnits(d=D, g=G, m=RHO * math.pi * D**3 / 6)


@pytest.mark.parametrize(
    "text, unit, expected",
    [
        ("0.4 mm", "m", 0.4e-3),
        ("40 d", "m", 40 * D),
        ("17.5 deg", "rad", math.radians(17.5)),
        ("2e5 mg/d", "N/m", 2e5 * UNITS.m * G / D),
        ("0.5 s", "s", 0.5),
        ("3 sqrt(d/g)", "s", 3 * math.sqrt(D / G)),
        ("30 GPa", "Pa", 30e9),
        ("2.5 g/cm^3", "kg/m^3", 2500.0),
        ("4.9e-3 gd", "m^2/s^2", 4.9e-3 * G * D),
        (0.25, "1", 0.25),
        ("100 Hz", "1/s", 100.0),
    ],
)
def test_units(text, unit, expected):
    assert parse_quantity(text, unit, name="x", reduced=UNITS) == pytest.approx(expected, rel=1e-14)


@pytest.mark.parametrize(
    "text, unit, message",
    [
        ("0.4 wombat", "m", "unknown unit 'wombat'"),  # not furlong: pint knows it (a length)
        ("0.4 furlong", "Pa", "'furlong' measures a length (m), but x is a pressure (Pa)"),
        ("17.5 mm", "rad", "measures a length"),
        ("abc", "m", "expected a number followed by a unit"),
        ("40 d", "m", "needs the grains"),
        (True, "1", "boolean"),
        ([1, 2], "1", "got list"),
        (float("inf"), "1", "finite"),
        ("__import__('os').system('true')", "1", "expected a number"),
    ],
)
def test_bad_units(text, unit, message):
    with pytest.raises(granosc.ParameterError, match=re.escape(message)):
        parse_quantity(text, unit, name="x", reduced=None if message == "needs the grains" else UNITS)


# -- model files -----------------------------------------------------------------------------------


def test_fig6_file_reads_with_units():
    mf = loads(FIG6_TOML, source="fig6.toml")
    K = float(mf.model.laws[1].values["K"])
    assert K == pytest.approx(2e5 * UNITS.stiffness, rel=1e-12)
    assert float(mf.model.constant("H0")) == pytest.approx(40 * D)
    assert float(mf.model.constant("phi")) == pytest.approx(math.radians(17.5))
    assert mf.initial is None and mf.solve is None


def test_shipped_fig6_scenario_states_its_numbers():
    mf = granosc.scenario_model("fig6")
    cubic, chain = mf.model.laws
    a, b, c = (float(cubic.values[k]) for k in ("nu_a", "nu_b", "nu_c"))
    assert (a, b, c) == (0.566, 0.600, 0.667)
    # nu_star = nu_b + 0.05 (nu_b - nu_max), nu_max the local maximum of the cubic
    s1, s2 = a + b + c, a * b + b * c + a * c
    nu_max = (2 * s1 - math.sqrt(4 * s1**2 - 12 * s2)) / 6
    assert float(chain.values["nu_star"]) == pytest.approx(b + 0.05 * (b - nu_max), abs=1e-11)
    assert mf.initial.nu == pytest.approx(b + 0.75 * (float(chain.values["nu_star"]) - b), abs=1e-11)
    assert float(chain.values["K"]) == pytest.approx(2e5 * UNITS.stiffness, rel=1e-12)
    # C1 from the calibrated kinetic-theory slope at nu_a (physics.md section 3), nu_rcp = 0.636
    e, rcp = 0.6, 0.636

    def g0(n):
        return (2 - 0.49) / (2 * (1 - 0.49) ** 3) * (rcp - 0.49) / (rcp - n)

    def f1(n):
        return 4 * n * (n * g0(n)) * ((1 + e) / 2 + 1 / (4 * n * g0(n)))

    h = 1e-6
    dlnf1 = (math.log(f1(a + h)) - math.log(f1(a - h))) / (2 * h)
    T0 = float(mf.model.constant("T0"))
    H0, phi = float(mf.model.constant("H0")), float(mf.model.constant("phi"))
    s_a = (H0 / 2) * 0.6 * G * math.cos(phi) / T0 * dlnf1
    C1 = s_a / ((a - b) * (a - c))
    assert C1 == pytest.approx(1.16e7, rel=5e-3)
    assert cubic.construction.name == "calibrated"
    assert float(mf.model.substitute(cubic.derived["C1"])) == pytest.approx(C1, rel=1e-9)
    # fig4 states the same number for its global cubic
    assert float(granosc.scenario_model("fig4").model.laws[0].values["C1"]) == pytest.approx(C1, rel=1e-5)


def test_initial_and_solve_tables():
    text = (
        FIG6_TOML
        + '\n[initial]\nnu1 = 1e-4\nrate = "0 1/s"\n\n[solve]\nduration = "0.5 s"\nrtol = 1e-10\nmethod = "Radau"\n'
    )
    mf = loads(text)
    assert mf.initial.nu1 == 1e-4 and mf.initial.rate == 0.0
    assert mf.solve.duration == 0.5 and mf.solve.method == "Radau" and mf.solve.rtol == 1e-10


def test_construction_chosen_from_keys():
    text = FIG6_TOML.replace("nu_b = 0.600\nnu_c = 0.667\nC1 = 1.16326e7", "nu_c = 0.667\ns_a = 4e4\ns_c = 6e4")
    mf = loads(text)
    assert mf.model.laws[0].construction.name == "slopes"


BAD = {
    "unknown law": (
        FIG6_TOML.replace('law = "linear_contact"', 'law = "linear_contakt"'),
        ["[[laws]] #2", "unknown law 'linear_contakt'", "linear_contact"],
    ),
    "negative stiffness": (
        FIG6_TOML.replace('K = "2e5 mg/d"', "K = -5.0"),
        ["[[laws]] #2 (linear_contact)", "K = -5", "expected 0 < K"],
    ),
    "malformed TOML": (FIG6_TOML.replace("[flow]", "[flow"), ["not valid TOML", "line"]),
    "unknown unit": (FIG6_TOML.replace('"0.4 mm"', '"0.4 wombat"'), ["[grains]", "d = '0.4 wombat'", "unknown unit"]),
    "wrong dimension": (FIG6_TOML.replace('"17.5 deg"', '"17.5 mm"'), ["[flow]", "phi", "measures a length", "angle"]),
    "unordered roots": (
        FIG6_TOML.replace("nu_a = 0.566", "nu_a = 0.62"),
        ["[[laws]] #1 (cubic)", "nu_a < nu_b < nu_c", "0.62"],
    ),
    "unknown flow key": (
        FIG6_TOML.replace("nu0 = 0.600", "nu0 = 0.600\nnu_zero = 0.5"),
        ["[flow]", "unknown key 'nu_zero'", "nu0"],
    ),
    "missing grains": (
        FIG6_TOML.replace('[grains]\nd = "0.4 mm"\nrho_s = "2500 kg/m^3"\ng = 9.81\n', ""),
        ["[grains] is missing"],
    ),
    "missing grain key": (
        FIG6_TOML.replace('rho_s = "2500 kg/m^3"\n', ""),
        ["[grains]", "'rho_s' is missing", "kg/m^3"],
    ),
    "not a number": (FIG6_TOML.replace("nu0 = 0.600", 'nu0 = "abc"'), ["[flow]", "nu0 = 'abc'", "expected a number"]),
    "boolean": (FIG6_TOML.replace("nu0 = 0.600", "nu0 = true"), ["[flow]", "nu0", "boolean"]),
    "nu0 out of range": (FIG6_TOML.replace("nu0 = 0.600", "nu0 = 1.2"), ["[flow]", "nu0 = 1.2", "0 < nu0 < 1"]),
    "phi out of range": (FIG6_TOML.replace('"17.5 deg"', '"95 deg"'), ["[flow]", "phi = 1.65806", "0 < phi < 1.5708"]),
    "unknown table": (FIG6_TOML + "\n[solver]\nx = 1\n", ["unknown table or key 'solver'"]),
    "missing law parameter": (FIG6_TOML.replace("C1 = 1.16326e7\n", ""), ["[[laws]] #1 (cubic)", "C1 is required"]),
    "unknown law parameter": (
        FIG6_TOML.replace("nu_star = 0.6009335", "nu_star = 0.6009335\nK2 = 1"),
        ["[[laws]] #2 (linear_contact)", "K2"],
    ),
    "law without name": (FIG6_TOML.replace('law = "linear_contact"\n', ""), ["[[laws]] #2", "'law' is missing"]),
    "law name not a string": (FIG6_TOML.replace('law = "linear_contact"', "law = 3"), ["[[laws]] #2", "law = 3"]),
    "unknown construction": (
        FIG6_TOML.replace('law = "cubic"', 'law = "cubic"\nconstruction = "sloops"'),
        ["[[laws]] #1 (cubic)", "unknown construction", "'sloops'", "slopes"],
    ),
    "laws not a table array": (
        'laws = "cubic"\n' + FIG6_TOML.split("[[laws]]")[0],
        ["'laws' must be an array of tables"],
    ),
    "no laws": (FIG6_TOML.split("[[laws]]")[0], ["no [[laws]]"]),
    "initial twice": (FIG6_TOML + "\n[initial]\nnu = 0.6\nnu1 = 0.0\n", ["[initial]", "not both"]),
    "initial out of range": (FIG6_TOML + "\n[initial]\nnu = 1.5\n", ["[initial]", "nu = 1.5", "0 < nu < 1"]),
    "solve unknown method": (FIG6_TOML + '\n[solve]\nmethod = "Euler"\n', ["[solve]", "method = 'Euler'", "DOP853"]),
    "solve negative duration": (
        FIG6_TOML + '\n[solve]\nduration = "-1 s"\n',
        ["[solve]", "duration = -1", "0 < duration"],
    ),
    "relation parameter out of range": (
        FIG6_TOML.replace("nu0 = 0.600", "nu0 = 0.600\ne = 1.5"),
        ["[flow]", "e = 1.5", "0 < e < 1"],
    ),
    "code in a value": (
        FIG6_TOML.replace("nu0 = 0.600", "nu0 = \"__import__('os').getcwd()\""),
        ["[flow]", "nu0", "expected a number"],
    ),
    "needed quantity missing": (FIG6_TOML.replace('phi = "17.5 deg"\n', ""), ["phi", "T0"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_model_file_via_cli(case, run_cli, write_model):
    text, fragments = BAD[case]
    path = write_model(text)
    status, out, err = run_cli("analyze", path)
    assert status == 2, (case, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("granosc: error: ")
    assert "Traceback" not in err and out == ""
    if case not in ("code in a value",):
        for fragment in fragments:
            assert fragment in lines[0], (case, lines[0])
    assert path in lines[0] or (case == "needed quantity missing" and path in lines[0])


def test_missing_file_and_directory(run_cli, tmp_path):
    status, _, err = run_cli("analyze", str(tmp_path / "nope.toml"))
    assert status == 2 and "no such model file" in err and len(err.strip().splitlines()) == 1
    status, _, err = run_cli("analyze", str(tmp_path))
    assert status == 2 and "is a directory" in err


def _cli(*argv):
    return cli_status(argv)


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["show", "cubik"], "unknown law, relation or scenario 'cubik'"),
        (["run", "--scenario", "fig99"], "unknown scenario 'fig99'"),
        (["frobnicate"], "invalid choice"),
        (["laws", "--colour"], "unrecognized arguments"),
        (["analyze"], "needs a MODEL.toml"),
        ([], "required"),
    ],
)
def test_bad_command_lines_one_line(argv, fragment, capsys):
    status = _cli(*argv)
    err = capsys.readouterr().err
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granosc: error:") and fragment in lines[0], err


# -- happy paths --------------------------------------------------------------------------------


def test_run_default_model(run_cli, tmp_path):
    status, out, err = run_cli("run", "--out", str(tmp_path))
    assert status == 0, err
    for fragment in (
        "model: fig6",
        "cubic",
        "linear_contact",
        "2e+05 mg/d",
        "T0",
        "jenkins_berzi_temperature",
        "equilibria:",
        "centre",
        "saddle",
        "lower edge of linear_contact",
        "orbit (DOP853",
        "relative difference",
        "26.089",
        "energy drift",
    ):
        assert fragment in out
    figure = tmp_path / "fig6.png"
    assert f"figure: {figure}" in out and figure.stat().st_size > 10_000


def test_run_json_and_file(run_cli, write_model, tmp_path):
    status, out, _ = run_cli("run", "--json", "--out", str(tmp_path))
    assert status == 0
    data = json.loads(out)
    assert [e["kind"] for e in data["equilibria"]] == ["centre", "saddle", "centre"]
    assert data["trajectory"]["frequency_hz"] == pytest.approx(26.0894, rel=1e-4)
    status, out, _ = run_cli("run", write_model(FIG6_TOML), "--out", str(tmp_path))
    assert status == 0 and "equilibria:" in out and "orbit (" not in out  # no [initial]: no solve


def test_analyze_json_keys(run_cli, write_model):
    status, out, err = run_cli("analyze", write_model(FIG6_TOML), "--json")
    assert status == 0, err
    data = json.loads(out)
    for e in data["equilibria"]:
        assert {"nu", "kind", "eigenvalues", "omega", "frequency_hz", "branch", "frequency_reduced"} <= set(e)
    centre = data["equilibria"][0]
    assert centre["kind"] == "centre" and centre["omega"] > 0
    assert centre["frequency_hz"] == pytest.approx(centre["omega"] / (2 * math.pi))
    assert centre["eigenvalues"][0]["im"] == pytest.approx(centre["omega"])
    assert data["edges"][0]["law"] == "linear_contact"


def test_analyze_text(run_cli, write_model):
    status, out, _ = run_cli("analyze", write_model(FIG6_TOML))
    assert status == 0
    assert "cubic+linear_contact" in out and "f (Hz)" in out


def test_laws_listing(run_cli):
    status, out, _ = run_cli("laws")
    assert status == 0
    assert "cubic" in out and "from plugin cubic (granosc" in out and "jenkins_berzi_temperature" in out
    status, out, _ = run_cli("laws", "--json")
    data = json.loads(out)
    laws = {law["name"]: law for law in data["laws"]}
    assert {"cubic", "linear_contact", "hertz_chain", "hertz_nonlinear"} <= set(laws)
    lc = laws["linear_contact"]
    assert lc["plugin"] == "contact" and lc["distribution"] == "granosc"
    assert lc["parameters"]["K"]["unit"] == "N/m" and "description" in lc["parameters"]["K"]
    assert "default" in lc["parameters"]["K"]
    assert "nu_{star}" in lc["latex"] or "nu_star" in lc["latex"]
    assert [c["name"] for c in laws["cubic"]["constructions"]] == [
        "roots",
        "slopes",
        "spinodals",
        "calibrated",
        "branches",
    ]
    assert {r["name"] for r in data["relations"]} >= {
        "jenkins_berzi_temperature",
        "restitution_function",
        "hydrostatic_pressure",
        "particle_mass",
        "hertz_stiffness",
    }
    assert any(s["name"] == "fig6" and s["default"] for s in data["scenarios"])


def test_show(run_cli):
    status, out, _ = run_cli("show", "linear_contact")
    assert status == 0
    for fragment in ("LaTeX:", "K [N/m]", "0 < K", "nu >= nu_star", "nu_star: volume fraction"):
        assert fragment in out
    status, out, _ = run_cli("show", "cubic", "--json")
    assert json.loads(out)["name"] == "cubic"
    status, out, _ = run_cli("show", "jenkins_berzi_temperature")
    assert status == 0 and "T0 [m^2/s^2]" in out and "default 0.6" in out
    status, out, _ = run_cli("show", "fig6")
    assert status == 0 and "[[laws]]" in out


def test_plugins_listing(run_cli):
    status, out, _ = run_cli("plugins")
    assert status == 0 and "cubic  (granosc" in out
    status, out, _ = run_cli("plugins", "--json")
    assert {p["name"] for p in json.loads(out)} >= {"cubic", "contact", "kinetic", "hertz", "scenarios"}


@pytest.mark.parametrize("command", ["run", "analyze", "solve", "reproduce", "laws", "show", "plugins"])
def test_help_everywhere(command, capsys):
    assert _cli(command, "--help") == 0
    assert "usage: granosc " + command in capsys.readouterr().out


def test_console_script_exit_status_and_no_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(FIG6_TOML.replace("nu0 = 0.600", "nu0 = -1"))
    out = subprocess.run([sys.executable, "-m", "granosc", "analyze", str(bad)], capture_output=True, text=True)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert out.stderr.count("\n") == 1 and "nu0 = -1" in out.stderr
    ok = subprocess.run([sys.executable, "-m", "granosc", "run"], capture_output=True, text=True, cwd=tmp_path)
    assert ok.returncode == 0 and "equilibria:" in ok.stdout
    assert (tmp_path / "granosc-output" / "fig6.png").exists()


def test_readme_and_ci_run_the_same_test_command():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    match = re.search(r"^\s*(pip install -e \"\.\[test\]\".*)$", readme, re.M)
    assert match, "README shows no test command"
    assert match.group(1) in ci


def test_tiny_grain_diameter_is_a_clear_error(run_cli, write_model):
    text = FIG6_TOML.replace('d = "0.4 mm"', 'd = "1e-200 m"')
    status, _out, err = run_cli("run", write_model(text))
    assert status == 2 and "granosc: error:" in err and len(err.strip().splitlines()) == 1


def test_analysis_error_names_the_file(run_cli, write_model):
    only_chain = FIG6_TOML.split("[[laws]]")[0] + '[[laws]]\nlaw = "linear_contact"\nK = 400.0\nnu_star = 0.7\n'
    path = write_model(only_chain)
    status, _out, err = run_cli("run", path)
    assert status == 2 and path in err and "vanishes identically" in err


def test_explicit_construction_with_a_stray_key_names_the_place(run_cli, write_model):
    text = FIG6_TOML.replace('law = "cubic"', 'law = "cubic"\nconstruction = "branches"').replace(
        "nu_b = 0.600\n", "nu_b = 0.600\n"
    )
    path = write_model(text)
    status, _, err = run_cli("analyze", path)
    assert status == 2 and "[[laws]] #1 (cubic)" in err and "construction 'branches'" in err and "nu_b" in err
