"""The model-file reader's pieces: the Table helper that words every message,
the extends merge, and the public units.is_quantity."""

from __future__ import annotations

import pytest

import granosc
from granosc.io.extends import parse
from granosc.io.modelfile import loads
from granosc.io.table import Table, suggestion
from granosc.laws import Parameter
from granosc.units import ReducedUnits, is_quantity

from .conftest import FIG6_TOML

NU = Parameter("nu", "1", "volume fraction", lower=0.0, upper=1.0)
LENGTH = Parameter("H0", "m", "depth", lower=0.0)


def table(**data):
    return Table("f.toml", "[solve]", data)


def message(exc_info) -> str:
    return str(exc_info.value)


# -- Table ------------------------------------------------------------------------------------------


def test_fail_names_source_and_place():
    assert str(table().fail("bad")) == "f.toml: [solve]: bad"
    assert str(Table("f.toml", "", {}).fail("bad")) == "f.toml: bad"
    assert isinstance(table().fail("x"), granosc.ConfigError)


def test_of_absent_missing_and_not_a_table():
    doc = {"flow": {"nu0": 0.6}, "solve": 3}
    assert not Table.of("f.toml", doc, "initial")  # absent and optional: an empty table
    assert Table.of("f.toml", doc, "flow").where == "[flow]"
    with pytest.raises(granosc.ConfigError) as exc:
        Table.of("f.toml", doc, "grains", required=True)
    assert message(exc) == "f.toml: the table [grains] is missing"
    with pytest.raises(granosc.ConfigError) as exc:
        Table.of("f.toml", doc, "solve")
    assert message(exc) == "f.toml: [solve] must be a table, got int 3"


def test_unknown_key_lists_the_allowed_and_suggests():
    with pytest.raises(granosc.ConfigError) as exc:
        table(duration=1, period=2).allow("duration", "periods", "rtol")
    assert (
        message(exc)
        == "f.toml: [solve]: unknown key 'period' (did you mean 'periods'?); expected duration, periods, rtol"
    )
    with pytest.raises(granosc.ConfigError) as exc:
        table(zzz=1).allow("duration", "periods")
    assert message(exc) == "f.toml: [solve]: unknown key 'zzz'; expected duration, periods"
    err = table().unknown("beta", ("scale", "about"), "with scale: about")
    assert str(err) == "f.toml: [solve]: unknown key 'beta'; with scale: about"


def test_items_reports_in_file_order():
    t = table(duration="x", foo=1)
    with pytest.raises(granosc.ConfigError, match="duration = 'x'"):
        for key, _ in t.items(("duration",)):
            t.quantity(key, Parameter("duration", "s", "time"), None)
    t = table(foo=1, duration="x")
    with pytest.raises(granosc.ConfigError, match="unknown key 'foo'"):
        for key, _ in t.items(("duration",)):
            t.quantity(key, Parameter("duration", "s", "time"), None)


def test_require_with_and_without_detail():
    with pytest.raises(granosc.ConfigError) as exc:
        table(a=1).require("a", "b")
    assert message(exc) == "f.toml: [solve]: key 'b' is missing"
    with pytest.raises(granosc.ConfigError) as exc:
        table().require("d", detail={"d": " (grain diameter, m)"})
    assert message(exc) == "f.toml: [solve]: key 'd' is missing (grain diameter, m)"


def test_one_of():
    assert table(nu=0.6).one_of("nu", "nu1") == "nu"
    assert table().one_of("a", "b", required=False) is None
    with pytest.raises(granosc.ConfigError) as exc:
        table(a=1, b=2).one_of("a", "b")
    assert message(exc) == "f.toml: [solve]: give a or b, not both"
    with pytest.raises(granosc.ConfigError) as exc:
        table().one_of("a", "b")
    assert message(exc) == "f.toml: [solve]: give a or b"
    with pytest.raises(granosc.ConfigError) as exc:
        table().one_of("a", "b", neither="say which")
    assert message(exc) == "f.toml: [solve]: say which"


def test_quantity_parses_units_and_checks_the_range():
    units = ReducedUnits(d=0.4e-3, g=9.81, m=1e-7)
    assert table(H0="40 d").quantity("H0", LENGTH, units) == pytest.approx(0.016)
    with pytest.raises(granosc.ConfigError) as exc:
        table(nu=1.5).quantity("nu", NU, None)
    assert message(exc) == "f.toml: [solve]: nu = 1.5 is out of range; expected 0 < nu < 1"
    with pytest.raises(granosc.ConfigError) as exc:
        table(H0="40 d").quantity("H0", LENGTH, None)
    assert (
        message(exc) == "f.toml: [solve]: H0 = '40 d': the reduced unit 'd' needs the grains (d, rho_s, g) to be known"
    )
    with pytest.raises(granosc.ConfigError) as exc:
        table().at("[experiment] values").number(True, NU, None)
    assert message(exc).startswith("f.toml: [experiment] values: nu = True: expected a number")


def test_string_boolean_identifier():
    t = table(name="x", n=3, flag=1, label="a b")
    assert t.string("name") == "x" and t.string("missing", "d") == "d"
    with pytest.raises(granosc.ConfigError) as exc:
        t.string("n")
    assert message(exc) == "f.toml: [solve]: n = 3: expected a string"
    assert table(flag=False).boolean("flag", True) is False and table().boolean("flag", True) is True
    with pytest.raises(granosc.ConfigError) as exc:
        t.boolean("flag", True)
    assert message(exc) == "f.toml: [solve]: flag = 1: expected true or false"
    assert t.identifier("name", "why") == "x"
    with pytest.raises(granosc.ConfigError) as exc:
        t.identifier("label", "letters, digits, _")
    assert message(exc) == "f.toml: [solve]: label = 'a b': expected an identifier (letters, digits, _)"


def test_suggestion():
    assert suggestion("nu_0", ["nu0", "H0"]) == " (did you mean 'nu0'?)"
    assert suggestion("zzz", ["nu0", "H0"]) == ""


# -- suggestions in whole files (each improved message of the split) ---------------------------------


@pytest.mark.parametrize(
    "replace, expected",
    [
        (
            ("[flow]", "[solver]\nx = 1\n\n[flow]"),
            "f.toml: unknown table or key 'solver' at the top level (did you mean 'solve'?); expected tables [model], "
            "[grains], [flow], [laws], [contraction], [initial], [solve], [experiment], [booming]",
        ),
        (
            ("g = 9.81", "g = 9.81\nrho = 3"),
            "f.toml: [grains]: unknown key 'rho' (did you mean 'rho_s'?); expected d, rho_s, g",
        ),
        (
            ("nu0 = 0.600", "nu0 = 0.600\nyoverH = 0.5"),
            "f.toml: [flow]: unknown key 'yoverH' (did you mean 'y_over_H'?); "
            "expected phi, H0, nu0, T0, p0, c_hat, e, y_over_H",
        ),
        (
            ("[grains]", '[model]\nnme = "x"\n\n[grains]'),
            "f.toml: [model]: unknown key 'nme' (did you mean 'name'?); expected name, description, extends",
        ),
    ],
)
def test_unknown_keys_in_files_suggest(replace, expected):
    with pytest.raises(granosc.ConfigError) as exc:
        loads(FIG6_TOML.replace(*replace), source="f.toml")
    assert message(exc) == expected


def test_unknown_keys_of_initial_and_solve_suggest():
    with pytest.raises(granosc.ConfigError) as exc:
        loads(FIG6_TOML + "\n[initial]\nnu = 0.6\nnu2 = 1\n", source="f.toml")
    assert message(exc) == "f.toml: [initial]: unknown key 'nu2' (did you mean 'nu'?); expected nu, nu1, rate"
    with pytest.raises(granosc.ConfigError) as exc:
        loads(FIG6_TOML + "\n[solve]\nperiod = 2\n", source="f.toml")
    assert message(exc) == (
        "f.toml: [solve]: unknown key 'period' (did you mean 'periods'?); "
        "expected duration, periods, rtol, atol, max_step, method, max_steps"
    )


# -- extends -------------------------------------------------------------------------------------------


def test_parse_without_extends_is_plain_toml(registry):
    assert parse('[model]\nname = "x"\n', "f.toml", registry) == {"model": {"name": "x"}}


def test_parse_merges_tables_and_swaps_alternatives(registry):
    doc = parse('[model]\nextends = "fig6"\nname = "y"\n\n[solve]\nperiods = 2\n', "f.toml", registry)
    assert "extends" not in doc["model"] and doc["model"]["name"] == "y"
    assert doc["solve"]["periods"] == 2 and "duration" not in doc["solve"]
    assert "experiment" not in doc  # an experiment names its own figure: not inherited


def test_parse_laws_entry_not_a_table(registry):
    with pytest.raises(granosc.ConfigError) as exc:
        parse('laws = [1]\n[model]\nextends = "fig6"\n', "f.toml", registry)
    assert message(exc) == "f.toml: 'laws' must be an array of tables, [[laws]], one per law"


# -- units ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, expected",
    [
        ("2e5 mg/d", True),
        ("0.5", True),
        ("-1.5e-3 s", True),
        (".5 Hz", True),
        ("linear_contact.K", False),
        ("nu0", False),
        ("", False),
        ("mg/d 2", False),
    ],
)
def test_is_quantity(text, expected):
    assert is_quantity(text) is expected
