"""Unit strings read by pint (issue 12, item 4): compound units, the grains'
reduced units, one clear error for a wrong or unknown unit, and a grammar that
lets nothing but units reach pint.  The old table's values are checked in
tests/test_units_compat.py."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc import cli
from granosc.units import (
    MAX_EXPONENT_CHARS,
    MAX_UNIT_CHARS,
    SI_DIMENSIONS,
    ReducedUnits,
    UnitReading,
    describe_dimension,
    parse_number,
    parse_quantity,
    unit_reading,
)

from .conftest import D, G, RHO, cli_status

GRAINS = ReducedUnits(d=D, g=G, m=RHO * math.pi * D**3 / 6)
#: Relative difference allowed between pint's value of a compound unit and the
#: same value written by hand: a few roundings of products of prefixes.
REL = 1e-15


@pytest.mark.parametrize(
    "text, si_unit, expected",
    [
        ("44 GPa", "Pa", 44e9),
        ("2.5 g/cm^3", "kg/m^3", 2500.0),  # g is the gram here: no d in the unit
        ("0.4 millimeter", "m", 0.4e-3),
        ("0.4 millimetres", "m", 0.4e-3),
        ("3e4 N/m", "N/m", 3e4),
        ("3 kN/m", "N/m", 3e3),
        ("2 J/m^2", "N/m", 2.0),  # the same dimension as N/m
        ("5 kg m^-1 s^-2", "Pa", 5.0),
        ("5 kg*m**-1*s**-2", "Pa", 5.0),
        ("1 inch", "m", 0.0254),
        ("250 µm", "m", 250e-6),
        ("250 μm", "m", 250e-6),  # the Greek mu too
        ("1 arcmin", "rad", math.pi / 180 / 60),
        ("0.25 turn", "rad", math.pi / 2),
        ("3 ms", "s", 3e-3),
        ("2 1/ms", "1/s", 2e3),
        ("9.81 m/s^2", "m/s^2", 9.81),
        ("1 m^(1/2) m^(1/2)", "m", 1.0),
        ("12 %", "1", 0.12),
        ("2e5 mg/d", "N/m", 2e5 * GRAINS.m * G / D),
        ("2e5 m g/d", "N/m", 2e5 * GRAINS.m * G / D),  # the field's spelling with a space
        ("2e5 m*g/d", "N/m", 2e5 * GRAINS.m * G / D),
        ("1 mg/mm", "N/m", GRAINS.m * G / 1e-3),  # reduced and SI in one unit
        ("3 sqrt(d/g)", "s", 3 * math.sqrt(D / G)),
        ("3 (d/g)^(1/2)", "s", 3 * math.sqrt(D / G)),
        ("2 sqrt(g/d)", "1/s", 2 * math.sqrt(G / D)),
        ("6.5e4 mg/d^2", "Pa", 6.5e4 * GRAINS.m * G / D**2),
        ("6.5e4 mg/d2", "Pa", 6.5e4 * GRAINS.m * G / D**2),
        ("4.9e-3 g d", "m^2/s^2", 4.9e-3 * G * D),
        ("40 d", "m", 40 * D),
        ("1 d/sqrt(d/g)^2", "m/s^2", G),  # d per reduced time squared is gravity
    ],
)
def test_compound_units_parse(text, si_unit, expected):
    assert parse_quantity(text, si_unit, name="x", reduced=GRAINS) == pytest.approx(expected, rel=REL)


def test_the_grain_symbols_are_pint_units_only_outside_a_reduced_unit():
    """With no d in it, g is the gram and m the metre; with d, they are the grain's."""
    assert parse_quantity("2 milligram", "kg", name="x") == pytest.approx(2e-6, rel=REL)
    assert parse_quantity("2 mg", "N", name="x", reduced=GRAINS) == pytest.approx(2 * GRAINS.m * G, rel=REL)
    assert parse_quantity("1 day", "s", name="x") == 86400.0
    with pytest.raises(granosc.ParameterError, match="measures a force"):
        parse_quantity("2 mg", "kg", name="x", reduced=GRAINS)  # mg is m g, not the milligram


@pytest.mark.parametrize(
    "text, si_unit, fragments",
    [
        ("44 GPa", "m", ["x = '44 GPa'", "'GPa' measures a pressure (Pa)", "x is a length (m)", "units accepted"]),
        ("0.4 mm", "Pa", ["'mm' measures a length (m)", "x is a pressure (Pa)"]),
        ("1 furlong", "N/m", ["'furlong' measures a length (m)", "x is a stiffness (N/m)"]),
        ("40 mm/s", "m", ["'mm/s' measures m s^-1", "x is a length (m)"]),
        ("2e5 mg/d", "Pa", ["'mg/d' measures a stiffness (N/m)", "x is a pressure (Pa)"]),
        ("1 rad/s", "1/s", ["'rad/s' measures a frequency (1/s) times rad", "x is a frequency"]),  # 2 pi off
        ("5 %", "rad", ["'%' measures a dimensionless number (1)", "x is an angle (rad)"]),
        ("17.5 deg", "1", ["'deg' measures an angle (rad)", "x is a dimensionless number (1)"]),
        ("0.3", "rad", ["'' measures a dimensionless number (1)", "x is an angle (rad)"]),
        ("20 degC", "m", ["'degC' measures temperature (K)", "x is a length (m)"]),
        ("2 A", "N", ["'A' measures current", "x is a force (N)"]),
        ("0.4 wombat", "m", ["unknown unit 'wombat'", "x is a length (m)", "units accepted: any unit of a length"]),
        ("0.4 wombat/s", "1/s", ["unknown unit 'wombat' in 'wombat/s'", "x is a frequency (1/s)"]),
        ("1 per s", "1/s", ["unknown unit 'per' in 'per s'", "x is a frequency (1/s)"]),
        ("1/2 kPa", "Pa", ["a ratio is read in the SI unit of x only, as '1/2 Pa'"]),
        ("40 d", "m", ["the reduced unit 'd' needs the grains (d, rho_s, g) to be known"]),
    ],
)
def test_a_wrong_or_unknown_unit_is_one_parameter_error(text, si_unit, fragments):
    with pytest.raises(granosc.ParameterError) as info:
        parse_quantity(text, si_unit, name="x", reduced=None if "grains" in fragments[0] else GRAINS)
    message = str(info.value)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message, (fragment, message)


@pytest.mark.parametrize(
    "unit, why",
    [
        ("m*10**10**10", "stands only as an exponent"),  # a power of a number: pint would compute it for ever
        ("10^10^10", "stands only as an exponent"),
        ("m^2^2", "unexpected '^'"),  # no power of a power
        ("m^(2^9)", "expected ')'"),
        ("m + cm", "'+' is not part of a unit"),  # no sums
        ("m - cm", "unexpected '-'"),
        ("__import__('os').system('true')", "is not part of a unit"),
        ("m.__class__", "is not part of a unit"),
        ("m; import os", "is not part of a unit"),
        ("inf", "unknown unit 'inf'"),  # pint's inf and nan names
        ("m*NaN", "unknown unit 'NaN'"),
        ("granosc_grain_diameter", "unknown unit 'granosc_grain_diameter'"),
        ("m^123456", f"longer than {MAX_EXPONENT_CHARS} characters"),
        ("m123", "is not a small number"),
        ("m^(1/0)", "denominator zero"),
        ("(" * 9 + "m" + ")" * 9, "nested more than 8 deep"),
        ("m" * (MAX_UNIT_CHARS + 1), f"expected at most {MAX_UNIT_CHARS}"),
        ("(m", "it ends where ')' was expected"),
        ("m)", "unexpected ')'"),
        ("sqrt", "unknown unit 'sqrt'"),
    ],
)
def test_the_grammar_lets_only_units_through(unit, why):
    with pytest.raises(granosc.ParameterError, match=re.escape(why)):
        unit_reading(unit)
    with pytest.raises(granosc.ParameterError, match=re.escape("x = ")):
        parse_quantity(f"1 {unit}", "m", name="x", reduced=GRAINS)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="mgdsNPa^*/()-+ 0123456789.%°µe_kqrt", max_size=30))
def test_any_text_is_a_number_or_one_parameter_error(unit):
    """Whatever the text, parsing gives a finite SI number or a ParameterError, nothing else."""
    try:
        value = parse_quantity(f"1.5 {unit}", "m", name="x", reduced=GRAINS)
    except granosc.ParameterError as exc:
        assert "\n" not in str(exc) and str(exc).startswith("x = ")
    else:
        assert math.isfinite(value) and unit_reading(unit).measures("m")


def test_exact_numbers_stay_exact_in_the_si_unit_however_it_is_written():
    assert parse_number("6/5 Pa", "Pa", name="x") == Fraction(6, 5)
    assert parse_number("3 kg m^-1 s^-2", "Pa", name="x") == 3 and isinstance(
        parse_number("3 kg m^-1 s^-2", "Pa", name="x"), int
    )
    assert isinstance(parse_number("3 kPa", "Pa", name="x"), float)


def test_percent_is_a_unit_never_pint_s_modulo():
    r = unit_reading("m % s")
    assert r.scale == 0.01 and r.si == (0, 1, 1)


def test_a_reading_is_the_unit_apart_from_the_grains():
    r = unit_reading("mg/mm")
    assert r.scale == 1000.0 and r.si == (0, -1, 0) and r.grain == (1, 1, 0) and r.reduced
    assert r.dimension == SI_DIMENSIONS["N/m"] and r.measures("N/m") and not r.measures("N")
    assert UnitReading.from_json(r.text, json.loads(json.dumps(r.to_json()))) == r
    with pytest.raises((ValueError, TypeError)):
        UnitReading.from_json("m", [1, ["0"], "0", []])


def test_reduced_factor_is_for_reduced_units_only():
    assert GRAINS.factor("mg/d") == GRAINS.m * G / D
    assert GRAINS.factor("m g/d") == GRAINS.factor("mg/d")
    for not_reduced in ("N/m", "wombat", "10**10"):
        with pytest.raises(KeyError):
            GRAINS.factor(not_reduced)
    with pytest.raises(granosc.ParameterError, match="not finite"):
        ReducedUnits(d=0.0, g=G, m=1.0).factor("mg/d")


def test_describe_dimension_names_known_dimensions():
    assert describe_dimension(Fraction(0), Fraction(1), Fraction(0)) == "a length (m)"
    assert describe_dimension(Fraction(0), Fraction(0), Fraction(0)) == "a dimensionless number (1)"
    assert describe_dimension(Fraction(0), Fraction(0), Fraction(-1), Fraction(1)) == "a frequency (1/s) times rad"
    assert describe_dimension(Fraction(0), Fraction(1), Fraction(-1)) == "m s^-1"


def _python(code: str, env: dict[str, str]) -> str:
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env={**os.environ, **env}, timeout=300
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_pint_is_imported_only_for_a_unit_never_read_before(tmp_path):
    """A bare number needs no pint; a unit read once is read back from the cache in the next process."""
    env = {"GRANOSC_CACHE_DIR": str(tmp_path / "cache")}
    bare = (
        "import sys; from granosc.units import parse_quantity; "
        "print(parse_quantity('0.5', '1', name='x'), 'pint' in sys.modules)"
    )
    assert _python(bare, env) == "0.5 False"
    parse = (
        "import sys; from granosc.units import parse_quantity; "
        "print(parse_quantity('2.5 g/cm^3', 'kg/m^3', name='x'), 'pint' in sys.modules)"
    )
    first, second = _python(parse, env), _python(parse, env)
    assert first == "2500.0 True"  # exactly (pint's factors as fractions, rounded once)
    assert second == "2500.0 False"  # the same, read back: no pint
    (entry,) = (tmp_path / "cache" / "units").glob("*.json")
    entry.write_text("{not json")  # a corrupt cache is a miss, never an error
    assert _python(parse, env) == first


def test_pint_parses_without_eval(tmp_path):
    """pint's parse_expression tokenizes and folds with operator functions: with eval and exec
    taken away, a unit never read before still parses (the registry built first: importing
    and building may use anything, the parsing may not)."""
    code = (
        "import builtins\n"
        "def refuse(*a, **k): raise AssertionError('eval called')\n"
        "from granosc.units import parse_quantity\n"
        "parse_quantity('1 m', 'm', name='H0')\n"
        "builtins.eval = builtins.exec = refuse\n"
        "print(parse_quantity('3 kN/m', 'N/m', name='K'))\n"
    )
    assert _python(code, {"GRANOSC_NO_CACHE": "1"}) == "3000.0"


def test_help_imports_no_pint():
    code = (
        "import sys, contextlib, io\n"
        "from granosc import cli\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit): cli.main(['--help'])\n"
        "print('pint' in sys.modules)\n"
    )
    assert _python(code, {}) == "False"


def test_cli_wrong_unit_is_exit_2(capsys):
    status = cli_status(["sweep", "--scenario", "fig6", "--param", "K", "--range", "1:2:3", "--unit", "GPa"])
    err = capsys.readouterr().err
    assert status == 2
    assert "'GPa' measures a pressure (Pa)" in err and "a stiffness (N/m)" in err and err.count("\n") == 1


def test_cli_unknown_unit_in_a_file_is_exit_2(tmp_path, capsys):
    from .conftest import FIG6_TOML

    path = tmp_path / "bad.toml"
    path.write_text(FIG6_TOML.replace('"17.5 deg"', '"17.5 wombats"'))
    assert cli.main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err
    assert "phi = '17.5 wombats': unknown unit 'wombats'" in err and "an angle (rad)" in err
