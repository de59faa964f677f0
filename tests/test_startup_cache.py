"""Start-up (issue 10, item 5): what registration keeps in the on-disk cache.

The cubic's calibrated slopes (namespace ``cubic_slopes``) and the outcome of
the checks of what a law built (``law_validation``) are read back only for
the exact inputs they were computed from: a changed formula, calibration
input or source file is a miss, computed again; a corrupt or hostile entry
is ignored; ``GRANOSC_NO_CACHE`` turns both off; a failure is never stored
and every validation error is the one it was without a cache.  The sympy
expressions' keys and values (``granosc.cache.expression_key``,
``expression_text``, ``expression_from_text``) are exact, and text is
parsed, never evaluated.  A sweep on the array engine imports no scipy, and
a second run with a warm cache writes nothing.  Times are in
``benchmarks/bench_startup.py``, not here.
"""

from __future__ import annotations

import importlib.util
import itertools
import json
import os
import re
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc import cache
from granosc.errors import PluginError
from granosc.plugin import validation
from granosc.plugin.registry import Registry
from granosc.symbols import T0, p0, rho_s
from granosc_plugins import cubic
from granosc_plugins.branches import kinetic_f1, young_alder_z

#: d ln f1/d nu of the random branch at fig. 6's nu_a = 0.566 (e = 0.6, nu_rcp = 0.636), as the
#: fig6 scenario documents it (s_a = 3.99464e4 = 2335.24 x 17.1059).
FIG6_LOG_SLOPE = 17.1059
#: The documented value's digits (6 significant).
DOCUMENTED_RTOL = 5e-6
#: How far back a source file written by a test is dated (s), so that its entry is stored: a file
#: modified after granosc's checks or the cubic were read is never trusted (granosc.cache.write, since).
AGED_SECONDS = 3600


@pytest.fixture
def store(tmp_path, monkeypatch):
    """This test's own cache directory (the suite's is shared by every test)."""
    monkeypatch.setenv("GRANOSC_CACHE_DIR", str(tmp_path / "store"))
    monkeypatch.delenv("GRANOSC_NO_CACHE", raising=False)
    return tmp_path / "store"


def entries(store: Path, namespace: str) -> list[Path]:
    return sorted((store / namespace).glob("*.json"))


def _text(*nodes) -> str:
    """Text as granosc.cache.expression_text writes it, of the nodes given."""
    return json.dumps(["granosc-expression-1", list(nodes)])


def random_branch(e=0.6, nu_rcp=0.636):
    return lambda x: kinetic_f1(e, nu_rcp, x)


@pytest.fixture
def diffs(monkeypatch):
    """Counts sympy.diff calls (the cubic's slope is one derivative): 0 on a cache hit."""
    calls = []
    original = sp.diff

    def counted(*args, **kwargs):
        calls.append(args)
        return original(*args, **kwargs)

    monkeypatch.setattr(sp, "diff", counted)
    return calls


# -- the cubic's calibrated slopes -------------------------------------------------------------------


def test_a_slope_is_computed_once_then_read_back_exactly(store, diffs):
    first = cubic.calibrated_slope(random_branch(), 0.566)
    assert len(diffs) == 1 and len(entries(store, cubic.SLOPE_CACHE)) == 1
    again = cubic.calibrated_slope(random_branch(), 0.566)
    assert len(diffs) == 1  # from the cache
    assert again == first and sp.srepr(again) == sp.srepr(first)
    coefficient = float(again / (p0 / (rho_s * T0)))
    assert coefficient == pytest.approx(FIG6_LOG_SLOPE, rel=DOCUMENTED_RTOL)


def test_a_symbolic_slope_round_trips(store, diffs):
    nu_a, e, nu_rcp = sp.symbols("nu_a e nu_rcp", positive=True)
    first = cubic.calibrated_slope(random_branch(e, nu_rcp), nu_a)
    again = cubic.calibrated_slope(random_branch(e, nu_rcp), nu_a)
    assert len(diffs) == 1 and again == first and again.has(sp.Piecewise)
    assert float(again.subs({nu_a: 0.566, e: 0.6, nu_rcp: 0.636}) / (p0 / (rho_s * T0))) == pytest.approx(
        FIG6_LOG_SLOPE, rel=DOCUMENTED_RTOL
    )


@pytest.mark.parametrize(
    "branch, at",
    [
        (random_branch(), 0.570),  # another point
        (random_branch(e=0.7), 0.566),  # another restitution
        (random_branch(nu_rcp=0.64), 0.566),  # another random close packing
        (random_branch(), sp.Rational(283, 500)),  # the same point, exact
        (lambda x: x * young_alder_z(0.7405, x), 0.566),  # another branch law
    ],
)
def test_another_calibration_input_is_a_miss(store, diffs, branch, at, monkeypatch):
    cubic.calibrated_slope(random_branch(), 0.566)
    got = cubic.calibrated_slope(branch, at)
    assert len(diffs) == 2  # computed, not the fig. 6 slope read back
    monkeypatch.setenv("GRANOSC_NO_CACHE", "1")
    assert got == cubic.calibrated_slope(branch, at)  # what no cache gives
    assert got != cubic.calibrated_slope(random_branch(), 0.566)


def test_the_cubic_source_changed_is_a_miss(store, diffs, tmp_path, monkeypatch):
    source = tmp_path / "cubic.py"
    source.write_text("# the cubic, version one\n")
    os.utime(source, (time.time() - AGED_SECONDS,) * 2)
    monkeypatch.setattr(cubic, "_SOURCE", str(source))
    first = cubic.calibrated_slope(random_branch(), 0.566)
    cubic.calibrated_slope(random_branch(), 0.566)
    assert len(diffs) == 1
    source.write_text("# the cubic, version two\n")  # the code that computed the slope changed
    assert cubic.calibrated_slope(random_branch(), 0.566) == first and len(diffs) == 2


def test_a_slope_computed_after_its_source_changed_is_not_stored(store, diffs, tmp_path, monkeypatch):
    source = tmp_path / "cubic.py"
    source.write_text("# edited after the module was read\n")  # newer than cubic._LOADED_NS
    monkeypatch.setattr(cubic, "_SOURCE", str(source))
    cubic.calibrated_slope(random_branch(), 0.566)
    assert entries(store, cubic.SLOPE_CACHE) == []


@pytest.mark.parametrize(
    "content",
    [
        "not json at all",
        "{}",
        json.dumps({"format": 1, "key": "another", "files": [], "value": [_text(["a", "Integer(1)"])]}),
    ],
)
def test_a_corrupt_slope_entry_is_computed_again_and_replaced(store, diffs, content):
    want = cubic.calibrated_slope(random_branch(), 0.566)
    [path] = entries(store, cubic.SLOPE_CACHE)
    path.write_text(content)
    assert cubic.calibrated_slope(random_branch(), 0.566) == want and len(diffs) == 2
    assert cubic.calibrated_slope(random_branch(), 0.566) == want and len(diffs) == 2  # repaired


@pytest.mark.parametrize(
    "value",
    [
        [_text(["a", "__import__('pathlib').Path({marker!r}).touch()"])],
        [_text(["a", "Symbol(__import__('pathlib').Path({marker!r}).touch())"])],
        [_text(["a", "Symbol('x')"], ["sin", [0]], ["a", "Integer(1)"])[:-2] + ',["eval",[0]]]]'],
        [_text(["a", "sin('__import__(\"pathlib\").Path({marker!r}).touch()')"])],
        ["__import__('pathlib').Path({marker!r}).touch()"],  # not the cache's text at all
        [_text(["a", "Integer(1"])],
        "Integer(1)",
        42,
    ],
)
def test_a_hostile_slope_value_is_never_evaluated(store, diffs, tmp_path, value):
    marker = tmp_path / "evaluated"
    want = cubic.calibrated_slope(random_branch(), 0.566)
    [path] = entries(store, cubic.SLOPE_CACHE)
    entry = json.loads(path.read_text())
    entry["value"] = [v.replace("{marker!r}", repr(str(marker))) for v in value] if isinstance(value, list) else value
    path.write_text(json.dumps(entry))
    assert cubic.calibrated_slope(random_branch(), 0.566) == want and len(diffs) == 2
    assert not marker.exists()


@pytest.mark.parametrize("switch", ["1", "maybe"])
def test_no_cache_computes_every_time_and_writes_nothing(store, diffs, monkeypatch, switch):
    monkeypatch.setenv("GRANOSC_NO_CACHE", switch)  # 'maybe' is refused by the commands that read it; here: off
    first = cubic.calibrated_slope(random_branch(), 0.566)
    assert cubic.calibrated_slope(random_branch(), 0.566) == first
    assert len(diffs) == 2 and not store.exists()


def test_the_registered_cubic_gives_the_documented_c1_cold_and_warm(store, diffs):
    def c1():
        _clear_cubic()
        law = granosc.law("cubic", construction="calibrated", nu_a=0.566, nu_b=0.600, nu_c=0.667, e=0.6, nu_rcp=0.636)
        return law.derived["C1"]

    cold = c1()
    computed = len(diffs)
    warm = c1()
    assert len(diffs) == computed and warm == cold
    # C1 = s_a / ((nu_a - nu_b)(nu_a - nu_c)), s_a = 2335.24 x 17.1059 at fig. 6's steady level (the scenario's note)
    assert float(warm / (p0 / (rho_s * T0))) == pytest.approx(
        FIG6_LOG_SLOPE / ((0.566 - 0.600) * (0.566 - 0.667)), rel=DOCUMENTED_RTOL
    )


def _clear_cubic():
    for fn in (cubic.random_slope, cubic.ordered_slope, cubic._calibrated_values, cubic._branches_values):
        fn.cache_clear()  # as a new process


def test_the_symbolic_branches_construction_is_read_back_and_follows_its_inputs(store, monkeypatch):
    calls = []
    for name in ("middle_root", "cubic_pressure"):
        original = getattr(cubic, name)
        monkeypatch.setattr(cubic, name, lambda *a, _f=original, _n=name: calls.append(_n) or _f(*a))
    spec = cubic.LAW.construction("branches")

    def pressure(**renamed):
        _clear_cubic()
        values = {**spec.symbols(), **renamed}
        return spec.pressure(**values)

    cold = pressure()
    assert calls == ["middle_root", "cubic_pressure"]
    assert pressure() == cold and calls == ["middle_root", "cubic_pressure"]  # read back
    other = pressure(nu_cp=sp.Symbol("nu_cp_other", positive=True))  # another input: computed
    assert calls[2:] == ["middle_root", "cubic_pressure"] and other != cold
    monkeypatch.setenv("GRANOSC_NO_CACHE", "1")
    assert pressure() == cold and pressure(nu_cp=sp.Symbol("nu_cp_other", positive=True)) == other


# -- the checks of what a law built -------------------------------------------------------------------

_counter = itertools.count()


def plugin_module(tmp_path: Path, body: str, aged: bool = True):
    """A plugin module written to a file (dated AGED_SECONDS back unless ``aged`` is False) and imported;
    ``body`` defines LAW, registered by its hook."""
    name = f"granosc_test_startup_law_{next(_counter)}"
    path = tmp_path / f"{name}.py"
    path.write_text(
        textwrap.dedent("""
        import granosc
        from granosc.symbols import T0, nu, rho_s
    """)
        + textwrap.dedent(body)
        + textwrap.dedent("""
        @granosc.hookimpl
        def granosc_register_laws(register):
            register(LAW)
    """)
    )
    if aged:
        os.utime(path, (time.time() - AGED_SECONDS,) * 2)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module, path


def register(module) -> None:
    """Register ``module``'s laws in a registry of its own, strictly: a broken law raises PluginError."""
    Registry(builtins=(), entry_points=False, strict=True, disabled=()).add_plugin(module, "under_test")


@pytest.fixture
def checks(monkeypatch):
    """Counts the checks of what a law built (a construction each): 0 on a cache hit."""
    calls = []
    original = validation._check_built

    def counted(c, *args):
        calls.append(c.name)
        return original(c, *args)

    monkeypatch.setattr(validation, "_check_built", counted)
    return calls


WALL = """
LAW = granosc.LawSpec(name="tmp_wall", summary="a wall", pressure=lambda B, nu_w: B * (nu - nu_w),
                      domain=lambda B, nu_w: granosc.Domain(lower=nu_w),
                      parameters=(granosc.Parameter("B", "Pa", "scale", default=1e3, lower=0.0),
                                  granosc.Parameter("nu_w", "1", "onset", default=0.6, lower=0.0, upper=1.0)))
"""


def test_a_law_that_passed_is_not_checked_again(store, tmp_path, checks):
    module, _ = plugin_module(tmp_path, WALL)
    register(module)
    assert checks == ["default"] and len(entries(store, validation.VALIDATION_CACHE)) == 1
    register(module)
    assert checks == ["default"]  # the outcome read back
    entry = json.loads(entries(store, validation.VALIDATION_CACHE)[0].read_text())
    assert entry["value"] == "passed" and entry["key"]["law"] == "tmp_wall"
    judges = entry["key"]["judges"]
    assert judges["sympy"] == sp.__version__ and judges["granosc"] == granosc.__version__


@pytest.mark.parametrize(
    "changed",
    [
        WALL.replace("B * (nu - nu_w)", "B * (nu - nu_w)**2"),  # the formula, same name
        WALL.replace("lower=nu_w", "lower=nu_w / 2"),  # the domain
        WALL.replace('"B", "Pa"', '"B", "kg/m^3"').replace("B * (nu", "B * T0 * (nu"),  # a unit (still a pressure)
        WALL.replace("lower=0.0)", "lower=None)", 1),  # B's symbol: no longer positive
    ],
)
def test_a_changed_definition_of_the_same_law_is_checked_again(store, tmp_path, checks, changed):
    register(plugin_module(tmp_path, WALL)[0])
    register(plugin_module(tmp_path, changed)[0])
    assert checks == ["default", "default"] and len(entries(store, validation.VALIDATION_CACHE)) == 2


def test_a_changed_formula_that_is_wrong_is_refused_after_a_pass(store, tmp_path):
    register(plugin_module(tmp_path, WALL)[0])
    wrong = plugin_module(tmp_path, WALL.replace("B * (nu - nu_w)", "B * T0 * (nu - nu_w)"))[0]
    with pytest.raises(PluginError, match=r"pressure B\*T0\*.* has the dimension of .*expected a pressure"):
        register(wrong)


def test_the_builders_source_changed_is_a_miss(store, tmp_path, checks):
    module, path = plugin_module(tmp_path, WALL)
    register(module)
    path.write_text(path.read_text() + "\n# edited\n")
    register(module)
    assert checks == ["default", "default"]


def test_a_law_whose_source_changed_since_granosc_read_its_checks_is_not_stored(store, tmp_path, checks):
    register(plugin_module(tmp_path, WALL, aged=False)[0])  # written after validation was imported
    assert checks == ["default"] and entries(store, validation.VALIDATION_CACHE) == []


def test_a_law_without_a_source_file_is_checked_every_time(store, checks):
    namespace: dict = {}
    exec(compile("import granosc\nfrom granosc.symbols import nu\n" + WALL, "<notebook cell>", "exec"), namespace)
    module = type(sys)("granosc_test_cell")
    module.LAW = namespace["LAW"]

    @granosc.hookimpl
    def granosc_register_laws(register):
        register(module.LAW)

    module.granosc_register_laws = granosc_register_laws
    register(module)
    register(module)
    assert checks == ["default", "default"] and entries(store, validation.VALIDATION_CACHE) == []


@pytest.mark.parametrize("content", ["garbage", "{}", '{"format": 1, "key": null, "files": [], "value": "passed"}'])
def test_a_corrupt_validation_entry_is_checked_again(store, tmp_path, checks, content):
    module, _ = plugin_module(tmp_path, WALL)
    register(module)
    [path] = entries(store, validation.VALIDATION_CACHE)
    path.write_text(content)
    register(module)
    assert checks == ["default", "default"]
    register(module)
    assert checks == ["default", "default"]  # repaired


@pytest.mark.parametrize("switch", ["1", "maybe"])
def test_no_cache_checks_every_time_and_writes_nothing(store, tmp_path, checks, monkeypatch, switch):
    monkeypatch.setenv("GRANOSC_NO_CACHE", switch)
    module, _ = plugin_module(tmp_path, WALL)
    register(module)
    register(module)
    assert checks == ["default", "default"] and not store.exists()


#: Broken laws, each with what its registration must say (the same with the cache cold, warm and off).
BROKEN = {
    "wrong dimension": (WALL.replace("B * (nu - nu_w)", "B * T0 * (nu - nu_w)"), "has the dimension of"),
    "stray symbol": (WALL.replace("B * (nu - nu_w)", "B * (nu - nu_w) * granosc.symbols.w"), "uses symbols"),
    "reserved name": (WALL.replace('"nu_w", "1"', '"H0", "1"').replace("nu_w", "H0"), "is reserved"),
    "failing builder": (
        WALL.replace("lambda B, nu_w: B * (nu - nu_w)", "lambda B, nu_w: 1 / 0"),
        "failed to build: ZeroDivisionError",
    ),
    "not a domain": (WALL.replace("granosc.Domain(lower=nu_w)", "(nu_w, 1)"), "domain is tuple"),
    "bad defaults": (
        WALL
        + """
def check(owner, **values):
    raise granosc.ParameterError(f"{owner}: B too small")

LAW = granosc.LawSpec(name="tmp_wall", summary="a wall", constructions=(granosc.Construction(
    name="default", parameters=LAW.parameters, pressure=LAW.constructions[0].pressure,
    domain=LAW.constructions[0].domain, check=check),))
""",
        "its defaults are not valid: tmp_wall: B too small",
    ),
}


def _error(module) -> str:
    with pytest.raises(PluginError) as caught:
        register(module)
    return str(caught.value)


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_a_broken_law_says_the_same_cold_warm_and_without_cache_and_is_never_stored(store, tmp_path, monkeypatch, case):
    body, expected = BROKEN[case]
    module, _ = plugin_module(tmp_path, body)
    cold, warm = _error(module), _error(module)
    monkeypatch.setenv("GRANOSC_NO_CACHE", "1")
    off = _error(module)
    assert cold == warm == off and expected in cold
    assert entries(store, validation.VALIDATION_CACHE) == []


def test_defaults_are_made_even_when_the_checks_are_read_back(store, tmp_path):
    module, _ = plugin_module(
        tmp_path,
        WALL
        + """
FAIL = []

def check(owner, **values):
    if FAIL:
        raise granosc.ParameterError(f"{owner}: refused by its check")

LAW = granosc.LawSpec(name="tmp_wall", summary="a wall", constructions=(granosc.Construction(
    name="default", parameters=LAW.parameters, pressure=LAW.constructions[0].pressure,
    domain=LAW.constructions[0].domain, check=check),))
""",
    )
    register(module)
    module.FAIL.append(True)  # the same definition; its check (not in the key) now refuses the defaults
    with pytest.raises(PluginError, match="its defaults are not valid: tmp_wall: refused by its check"):
        register(module)


def test_the_first_error_in_construction_order_is_raised_as_before(store, tmp_path):
    # construction 'first' has the wrong dimension, 'second' fails to build: the first one's error, as before
    module, _ = plugin_module(
        tmp_path,
        WALL
        + """
LAW = granosc.LawSpec(name="tmp_wall", summary="a wall", constructions=(
    granosc.Construction(name="first", parameters=LAW.parameters, pressure=lambda B, nu_w: B * T0 * nu),
    granosc.Construction(name="second", parameters=LAW.parameters, pressure=lambda B, nu_w: 1 / 0)))
""",
    )
    assert "construction 'first': pressure B*T0*nu has the dimension of" in _error(module)


def test_the_shipped_laws_are_read_back_in_a_new_registry(store, checks):
    laws = Registry(entry_points=False).load().names("law")
    cold = len(checks)
    assert cold >= len(laws) and len(entries(store, validation.VALIDATION_CACHE)) == len(laws)
    _clear_cubic()
    assert Registry(entry_points=False).load().names("law") == laws
    assert len(checks) == cold  # every law read back: no construction checked again


# -- sympy expressions as keys and values -------------------------------------------------------------

_SYMBOLS = [sp.Symbol("x"), sp.Symbol("x", positive=True), sp.Symbol("y", real=True), sp.Symbol("nu_a", positive=True)]
_leaves = (
    st.sampled_from(_SYMBOLS)
    | st.integers(-5, 5).map(sp.Integer)
    | st.fractions(max_denominator=7).map(lambda f: sp.Rational(f.numerator, f.denominator))
    | st.floats(-10, 10, allow_nan=False).map(sp.Float)
    | st.sampled_from([sp.pi, sp.E, sp.oo, -sp.oo, sp.Float("0.1", 30)])
    | st.sampled_from(_SYMBOLS).map(lambda x: sp.exp(-x))
)  # exp of symbols only: exp(exp(Float)) evaluates for ever


def _combine(children):
    two = st.tuples(children, children)
    return (
        two.map(lambda ab: ab[0] + ab[1])
        | two.map(lambda ab: ab[0] * ab[1])
        | st.tuples(children, st.integers(-2, 2)).map(lambda ab: ab[0] ** ab[1])
        | children.map(sp.Abs)
        | two.map(lambda ab: sp.Max(ab[0], ab[1]))
        | st.tuples(children, children, st.sampled_from(_SYMBOLS)).map(
            lambda abx: sp.Piecewise((abx[0], abx[2] < sp.Rational(1, 2)), (abx[1], True))
        )
    )


_expressions = st.recursive(_leaves, _combine, max_leaves=10)


@settings(max_examples=80, deadline=None)
@given(expr=_expressions)
def test_an_expression_is_rebuilt_from_its_text_exactly_or_refused(expr):
    try:
        text = cache.expression_text(expr)
    except TypeError:  # sympy left it in a form its own constructors would change (Abs(Abs(x*x))): no value
        assert sp.srepr(sp.sympify(sp.srepr(expr))) != sp.srepr(expr)
        return
    back = cache.expression_from_text(text)
    assert back == expr and sp.srepr(back) == sp.srepr(expr)
    assert cache.expression_key(back) == cache.expression_key(expr)


@settings(max_examples=80, deadline=None)
@given(a=_expressions, b=_expressions)
def test_two_expressions_share_a_key_exactly_when_they_are_one_tree(a, b):
    assert (cache.expression_key(a) == cache.expression_key(b)) == (sp.srepr(a) == sp.srepr(b))


def test_the_key_tells_apart_what_srepr_tells_apart():
    x, xp = sp.Symbol("x"), sp.Symbol("x", positive=True)
    different = [
        x,
        xp,
        sp.Float(0.1),
        sp.Float("0.1", 30),
        sp.Rational(1, 10),
        x + 1,
        x + sp.Float(1.0),
        x * 2,
        2 * xp,
        sp.Piecewise((x, x < 1), (0, True)),
        sp.Piecewise((x, x <= 1), (0, True)),
        sp.Max(x, 1),
        sp.Min(x, 1),
    ]
    assert len({cache.expression_key(e) for e in different}) == len(different)
    assert cache.expression_key(0.5) == cache.expression_key(sp.Float(0.5))  # a number as sympy takes it


@pytest.mark.parametrize("expr", [sp.Dummy("x"), sp.Wild("w"), sp.Function("f")(sp.Symbol("x")), "x + 1"])
def test_what_has_no_exact_key_is_refused(expr):
    with pytest.raises(TypeError):
        cache.expression_key(expr)


@pytest.mark.parametrize(
    "text, why",
    [
        (_text(["a", "__import__('os').getcwd()"]), "a call of Attribute"),
        (_text(["a", "eval('1')"]), "the call eval"),
        (_text(["a", "Symbol"]), "the name Symbol"),
        (_text(["a", "x + 1"]), "BinOp"),
        (_text(["a", "Add(Symbol('x'), Integer(1))"]), "the call Add"),  # a composite is a node, never an atom
        (_text(["a", "Symbol('x')"], ["sin", [0]], ["a", "'x + 1'"]), "Constant"),  # a string where no atom is
        (_text(["a", "Symbol('x')"], ["eval", [0]]), "the class eval"),
        (_text(["a", "Symbol('x')"], ["Dummy", [0]]), "the class Dummy"),
        (_text(["a", "Symbol('x')"], ["Function", [0]]), "the class Function"),
        (_text(["a", "Symbol('x')"], ["exp", [1]]), "children are not earlier nodes"),
        (_text(["a", "Symbol('x')"], ["exp", [-1]]), "children are not earlier nodes"),
        (_text(["a", "Symbol('x')"], ["exp", [True]]), "children are not earlier nodes"),
        (_text(["a", "Symbol('x', positive='yes')"]), "Constant"),
        (_text(["a", "Float('1e5; import os', precision=53)"]), "Float("),
        (_text(["a", "Float('1.5', dps=3)"]), "the keyword dps of Float"),
        (_text(["a", "Integer('1')"]), "Constant"),
        (_text(["a", "Integer(1"]), "SyntaxError"),
        (_text(["a", 1]), "an atom is not text"),
        (_text(), "expected ['granosc-expression-1', nodes]"),
        (json.dumps(["another-format", [["a", "Integer(1)"]]]), "expected ['granosc-expression-1', nodes]"),
        ("Integer(1)", "not JSON"),
    ],
)
def test_text_that_is_not_the_caches_is_refused_unevaluated(text, why):
    with pytest.raises(ValueError, match=re.escape(why)):
        cache.expression_from_text(text)


def test_text_that_does_not_rebuild_is_no_value():
    with pytest.raises(TypeError, match="does not rebuild"):
        cache.expression_text(sp.Dummy("y") + 1)


# -- whole processes -----------------------------------------------------------------------------------

# Runs the CLI and reports on stderr, last, whether scipy was imported.
_CLI = textwrap.dedent("""
    import sys
    from granosc import cli
    status = cli.main(sys.argv[1:])
    sys.stdout.flush()
    print("SCIPY " + str("scipy" in sys.modules), file=sys.stderr)
    sys.exit(status)
""")


def sweep_process(env: dict[str, str], csv: Path, cwd: Path) -> bool:
    """A 200-point fig. 6 sweep over K in a fresh process; whether it imported scipy."""
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            _CLI,
            "sweep",
            "--scenario",
            "fig6",
            "--param",
            "K",
            "--range",
            "1e4 mg/d:1e7 mg/d:200",
            "--log",
            "--csv",
            str(csv),
        ],
        env=env,
        cwd=cwd,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    return done.stderr.rpartition("SCIPY ")[2].strip() == "True"


def test_a_sweep_gives_the_same_rows_cold_warm_and_without_cache_and_a_warm_one_writes_nothing(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.startswith("GRANOSC_")}
    env["GRANOSC_CACHE_DIR"] = str(tmp_path / "store")
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    # cold, the units are read by pint, which imports scipy where it is installed (pint.compat);
    # warm, they come from the cache: no pint, and the array engine needs no scipy
    sweep_process(env, tmp_path / "cold.csv", cwd)
    written = {p: (p.stat().st_ino, p.stat().st_mtime_ns) for p in (tmp_path / "store").rglob("*.json")}
    assert {p.parent.name for p in written} >= {cubic.SLOPE_CACHE, validation.VALIDATION_CACHE}
    assert not sweep_process(env, tmp_path / "warm.csv", cwd)
    assert {p: (p.stat().st_ino, p.stat().st_mtime_ns) for p in (tmp_path / "store").rglob("*.json")} == written
    sweep_process({**env, "GRANOSC_NO_CACHE": "1"}, tmp_path / "off.csv", cwd)
    cold = (tmp_path / "cold.csv").read_bytes()
    assert cold == (tmp_path / "warm.csv").read_bytes() == (tmp_path / "off.csv").read_bytes()
    assert cold.count(b"\n") == 201
