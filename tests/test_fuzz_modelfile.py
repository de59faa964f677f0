"""Fuzz the model-file format: files generated from its grammar (the tables,
their keys, the ``[[laws]]`` array) with random bad values keep the CLI's
contract (issue 9): exit 0, or exit 2 with exactly one stderr line starting
``granosc: error:`` and no traceback; the input file is never modified.

Most examples run in process (``granosc.cli.main`` with ``capsys``); a few
go through a subprocess, so that the real interpreter's exit status and
stderr are checked too.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from granosc import cli

#: The fig. 6 model (adopted reading) as a document, every table of the
#: grammar that the commands read; values as a user writes them.
BASE: dict = {
    "model": {"name": "fuzz", "description": "fig. 6 with random values"},
    "grains": {"d": "0.4 mm", "rho_s": "2500 kg/m^3", "g": "9.81 m/s^2"},
    "flow": {"phi": "17.5 deg", "H0": "40 d", "nu0": 0.6, "e": 0.6, "c_hat": 0.5},
    "laws": [
        {"law": "cubic", "construction": "calibrated", "nu_a": 0.566, "nu_b": 0.6, "nu_c": 0.667, "nu_rcp": 0.636},
        {"law": "linear_contact", "K": "2e5 mg/d", "nu_star": 0.600933520587},
    ],
    "initial": {"nu": 0.600700140441, "rate": 0.0},
    "solve": {"periods": 2, "rtol": 1e-8, "max_steps": 5000},
}

#: Keys a mutation may replace: every key of the tables above but the step
#: limit (a fuzzed limit would make a run of a million steps), plus keys the
#: grammar does not have.
KEYS = [(table, key) for table, keys in BASE.items() if isinstance(keys, dict) for key in keys if key != "max_steps"]
LAW_KEYS = sorted({key for law in BASE["laws"] for key in law})
UNITS = ["", "mm", "d", "mg/d", "Pa", "deg", "s", "1/s", "kg/m^3", "m/s^2", "sqrt(g/d)", "furlong", "%", "°"]

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.sampled_from([0, -1, 1, 0.5, 1e-320, 1e300, -0.0, 10**100, 2**63]),
)
unit_strings = st.builds(
    lambda x, u: f"{x!r} {u}".strip(), st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(UNITS)
)
texts = st.one_of(
    st.text(max_size=40),
    st.sampled_from(["", " ", "6/5", "1/0", "nu0", "cubic.K", "\x00", "x" * 5000, "1e4 mg/d:1e7 mg/d:3", "\ufeff0.6"]),
)
scalars = st.one_of(numbers, unit_strings, texts, st.booleans())
values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=3)),
    max_leaves=8,
)


def toml_value(value) -> str:
    """``value`` in TOML (strings as JSON strings, which TOML reads the same)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value) if abs(value) < 10**4000 else "0"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + "}"


def toml(document: dict) -> str:
    """The document as a TOML file: one table per key, ``[[laws]]`` for the laws."""
    out = []
    for table, body in document.items():
        if table == "laws" and isinstance(body, list) and all(isinstance(x, dict) for x in body):
            for law in body:
                out.append("[[laws]]")
                out += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in law.items()]
        elif isinstance(body, dict):
            out.append(f"[{json.dumps(table)}]")
            out += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in body.items()]
        else:
            out.insert(0, f"{json.dumps(table)} = {toml_value(body)}")  # a top-level key, before the tables
    return "\n".join(out) + "\n"


@st.composite
def documents(draw) -> dict:
    """The base document with some values replaced, keys dropped or added, a law changed."""
    doc = json.loads(json.dumps(BASE))
    for table, key in draw(st.lists(st.sampled_from(KEYS), max_size=3, unique=True)):
        doc[table][key] = draw(values)
    for table, key in draw(st.lists(st.sampled_from(KEYS), max_size=2, unique=True)):
        doc[table].pop(key, None)
    if draw(st.booleans()):
        law = doc["laws"][draw(st.integers(0, len(doc["laws"]) - 1))]
        law[draw(st.sampled_from(LAW_KEYS + ["C1", "s_a", "label", "subtract_steady", "nu_0"]))] = draw(values)
    if draw(st.integers(0, 9)) == 0:
        doc[draw(st.sampled_from(["flow", "grains", "solve", "initial"]))][draw(st.text(min_size=1, max_size=8))] = (
            draw(values)
        )
    if draw(st.integers(0, 9)) == 0:
        doc[draw(st.sampled_from(["laws", "flow", "extras", "experiment", "contraction", "booming"]))] = draw(values)
    return doc


def check_contract(status: int, out: str, err: str) -> None:
    assert "Traceback" not in err and "internal error" not in err, err
    if status == 0:
        return
    assert status == 2, (status, err)
    assert err.count("\n") == 1 and err.startswith("granosc: error: ") and err.endswith("\n"), err


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(doc=documents(), command=st.sampled_from(["analyze", "analyze", "solve"]))
def test_a_fuzzed_model_file_keeps_the_contract(tmp_path_factory, capsys, doc, command):
    path = tmp_path_factory.mktemp("fuzz") / "model.toml"
    text = toml(doc)
    path.write_text(text, encoding="utf-8")
    before = path.read_bytes()
    status = cli.main([command, str(path), "--json"] if command == "solve" else [command, str(path)])
    captured = capsys.readouterr()
    check_contract(status, captured.out, captured.err)
    assert path.read_bytes() == before


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    text=st.one_of(
        st.text(max_size=200),
        st.binary(max_size=200).map(lambda b: b.decode("latin-1")),
        st.builds(lambda doc, cut: toml(doc)[:cut], documents(), st.integers(0, 400)),
    )
)
def test_fuzzed_text_keeps_the_contract(tmp_path_factory, capsys, text):
    path = tmp_path_factory.mktemp("fuzz") / "model.toml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    before = path.read_bytes()
    status = cli.main(["analyze", str(path)])
    captured = capsys.readouterr()
    check_contract(status, captured.out, captured.err)
    assert path.read_bytes() == before


#: Inputs that broke the contract once, run through the real interpreter.
SUBPROCESS_CASES = {
    "nested": "[model]\nname = " + "[" * 5000 + "]" * 5000 + "\n",
    "huge_integer": toml({**BASE, "flow": {**BASE["flow"], "H0": 10**400}}),
    "bom": "\ufeff" + toml(BASE),
    "complex_unit": toml({**BASE, "flow": {**BASE["flow"], "nu0": "0.6 furlong"}}),
    "megabyte": toml({**BASE, "flow": {**BASE["flow"], "nu0": "x" * 10**6}}),
    "valid": toml(BASE),
}


@pytest.mark.parametrize("case", sorted(SUBPROCESS_CASES))
def test_through_a_subprocess(tmp_path, case):
    path = tmp_path / "model.toml"
    path.write_text(SUBPROCESS_CASES[case], encoding="utf-8")
    before = path.read_bytes()
    done = subprocess.run(
        [sys.executable, "-m", "granosc", "analyze", str(path)],
        capture_output=True,
        text=True,
        env={**os.environ, "GRANOSC_DEBUG": ""},
        timeout=300,
    )
    check_contract(done.returncode, done.stdout, done.stderr)
    assert (done.returncode == 0) == (case in ("bom", "valid"))
    assert path.read_bytes() == before


def test_the_generator_makes_the_base_file_valid(tmp_path, capsys):
    """The contract test could pass on files that never parse: the base one is a working model."""
    path = tmp_path / "model.toml"
    path.write_text(toml(BASE), encoding="utf-8")
    assert cli.main(["solve", str(path)]) == 0
    assert "periodic" in capsys.readouterr().out
