"""Bad arguments to the Python API are granosc's documented errors naming the
argument, never a bare TypeError or a numpy error (issue 9, item 10)."""

from __future__ import annotations

import pytest
import sympy as sp

import granosc
from granosc.errors import ECHO_LIMIT, clip, expect_count, expect_real
from granosc.io import modelfile


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6")


def test_model_of_none_names_the_laws():
    with pytest.raises(granosc.ParameterError, match=r"Model: laws = None: expected a Law"):
        granosc.Model(None)


def test_model_without_a_layer_names_the_layer(fig6):
    with pytest.raises(granosc.ParameterError, match=r"Model: layer = None: expected a Layer"):
        granosc.Model(fig6.model.laws)


def test_model_with_a_dict_for_a_layer_says_how_to_make_one(fig6):
    with pytest.raises(
        granosc.ParameterError,
        match=r"layer = \{'d': 1\}: expected a Layer \(a dict of values: "
        r"Layer\(\*\*values\)\), got dict",
    ):
        granosc.Model(fig6.model.laws[0], {"d": 1})


@pytest.mark.parametrize("laws", ["cubic", 3, {"law": "cubic"}])
def test_model_of_something_that_is_not_laws(fig6, laws):
    with pytest.raises(granosc.ParameterError, match=r"Model: laws = .*: expected a Law"):
        granosc.Model(laws, fig6.model.layer)


def test_model_name_must_be_a_string(fig6):
    with pytest.raises(granosc.ParameterError, match=r"Model: name = 5: expected a string"):
        granosc.Model(fig6.model.laws, fig6.model.layer, name=5)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(samples=-5), r"samples = -5: expected a whole number >= 0"),
        (dict(samples=2.5), r"samples = 2.5: expected a whole number, got float"),
        (dict(samples=True), r"samples = True: expected a whole number, got bool"),
        (dict(rtol="x"), r"rtol = 'x': expected a number, got str"),
        (dict(duration=[1]), r"duration = \[1\]: expected a number, got list"),
        (dict(rate=None), r"rate = None: expected a number, got NoneType"),
        (dict(method=3), r"method = 3: expected an integrator name"),
    ],
)
def test_solve_arguments_are_checked(fig6, kwargs, message):
    args = {"nu": 0.6007, "duration": 0.01, **kwargs}
    with pytest.raises(granosc.ParameterError, match=message):
        granosc.solve(fig6.model, **args)


def test_solve_of_something_that_is_not_a_model():
    with pytest.raises(granosc.ParameterError, match=r"solve: model = 'fig6': expected a Model"):
        granosc.solve("fig6", nu=0.6, duration=1.0)


@pytest.mark.parametrize(
    "nu, rate, message",
    [
        ("abc", 0.0, r"nu = 'abc': expected a number"),
        (0.6007, "0", r"rate = '0': expected a number"),
        (10**400, 0.0, r"nu = 1000.*: not representable as a float"),
    ],
)
def test_orbit_arguments_are_checked(fig6, nu, rate, message):
    with pytest.raises(granosc.ParameterError, match=message):
        granosc.orbit(fig6.model, nu, rate)


def test_orbit_of_something_that_is_not_a_model():
    with pytest.raises(granosc.ParameterError, match=r"orbit: model = None: expected a Model"):
        granosc.orbit(None, 0.6)


def test_sweep_values_that_are_not_numbers(fig6):
    with pytest.raises(granosc.ParameterError, match=r"values of linear_contact.K = 'abc': expected a number"):
        granosc.sweep(fig6.model, {"K": ["abc"]}, nu=0.6007)
    with pytest.raises(granosc.ParameterError, match=r"values of linear_contact.K = 5: expected a list of numbers"):
        granosc.sweep(fig6.model, {"K": 5}, nu=0.6007)


def test_sweep_params_must_be_a_mapping(fig6):
    with pytest.raises(granosc.ParameterError, match=r"sweep: params = \['K'\]: expected a mapping"):
        granosc.sweep(fig6.model, ["K"], nu=0.6007)


def test_loads_of_bytes_says_to_decode():
    with pytest.raises(
        granosc.ConfigError,
        match=r"loads: text = b'\[model\]': expected the TOML text as a str "
        r"\(decode it first",
    ):
        modelfile.loads(b"[model]")
    with pytest.raises(granosc.ConfigError, match=r"loads: source = 3: expected a str"):
        modelfile.loads("", source=3)


@pytest.mark.parametrize("path", [None, 3, b"x.toml"])
def test_load_model_of_something_that_is_not_a_path(path):
    with pytest.raises(granosc.ConfigError, match=r"load: path = .*: expected a file name"):
        granosc.load_model(path)


def test_domain_of_a_string_that_is_not_an_edge():
    with pytest.raises(granosc.ParameterError, match=r"domain lower edge = 'abc'"):
        granosc.Domain(lower="abc")


def test_with_parameter_of_a_name_that_is_not_a_string(fig6):
    with pytest.raises(granosc.ParameterError, match=r"with_parameter: name = None: expected a quantity name"):
        fig6.model.with_parameter(None, 1.0)


def test_clip_cuts_long_values_and_says_how_long():
    assert clip("short") == "short"
    long = "x" * 10**6
    assert clip(long) == "x" * (ECHO_LIMIT - 3) + "... (1000000 characters)"
    assert len(clip(repr(long))) < 2 * ECHO_LIMIT


def test_expect_real_and_count():
    import numpy as np

    assert expect_real("x", np.float32(0.5)) == 0.5 and expect_real("x", 3) == 3.0
    assert expect_count("n", np.int64(4)) == 4
    with pytest.raises(granosc.ParameterError, match="n = 1: expected a whole number >= 2"):
        expect_count("n", 1, lower=2)
    with pytest.raises(granosc.ParameterError, match="x = True: expected a number, got bool"):
        expect_real("x", True)


# -- silently wrong or ignored (issue 9, item 7) -------------------------------------------------


def test_with_parameter_of_a_parameter_the_law_lacks_names_those_it_has(fig6):
    with pytest.raises(granosc.UnknownNameError) as info:
        fig6.model.with_parameter("cubic.K", 1)
    message = str(info.value)
    assert "'K'" in message and "known: " in message
    for name in ("nu_a", "nu_b", "nu_c"):
        assert name in message.split("known: ")[1]


@pytest.mark.parametrize("keyword, close", [("nu_0", "nu0"), ("c_hatt", "c_hat"), ("H_0", "H0")])
def test_a_layer_keyword_no_relation_takes_is_an_error_with_the_close_match(fig6, keyword, close):
    layer = fig6.model.layer.replace(**{keyword: 0.5})
    with pytest.raises(
        granosc.UnknownNameError,
        match=rf"unknown layer or relation parameter '{keyword}' "
        rf"\(did you mean '{close}'\?\)",
    ):
        granosc.Model(fig6.model.laws, layer)


def _complex_law(name, pressure):
    import types

    P = granosc.Parameter("A", "Pa", "pressure scale", lower=0.0)
    spec = granosc.LawSpec(name=name, summary="complex-valued test law", parameters=(P,), pressure=pressure)
    mod = types.ModuleType(f"test_plugin_{name}")

    @granosc.hookimpl
    def granosc_register_laws(register):
        register(spec)

    mod.granosc_register_laws = granosc_register_laws
    return mod


COMPLEX_FILE = """
[grains]
d = "0.4 mm"
rho_s = "2500 kg/m^3"
g = "9.81 m/s^2"
[flow]
phi = "17.5 deg"
H0 = "40 d"
T0 = 1e-5
nu0 = 0.6
[[laws]]
law = "{law}"
A = 100
"""


@pytest.mark.parametrize(
    "pressure, value",
    [
        (lambda A: A * (granosc.symbols.nu**2 - 4) ** __import__("sympy").Rational(1, 3), "76.9137 \\+ 133.218i Pa"),
        (lambda A: A * (granosc.symbols.nu + __import__("sympy").I), "60 \\+ 100i Pa"),
    ],
)
def test_a_law_complex_at_nu0_is_an_error_naming_law_nu0_and_value(run_cli, write_model, pressure, value):
    from granosc.testing import registered

    with registered(_complex_law("cplx", pressure), "cplx"):
        status, out, err = run_cli("analyze", write_model(COMPLEX_FILE.format(law="cplx")))
    assert status == 2 and out == "" and err.count("\n") == 1
    assert "law cplx is complex at nu0 = 0.6: its pressure there is" in err
    assert __import__("re").search(value, err)


def test_a_real_cube_root_passes_the_check(run_cli, write_model):
    import sympy as sp

    from granosc.testing import registered

    with registered(_complex_law("real_cbrt", lambda A: A * sp.real_root(granosc.symbols.nu**2 - 4, 3)), "cbrt"):
        _status, _out, err = run_cli("analyze", write_model(COMPLEX_FILE.format(law="real_cbrt")))
    assert "complex" not in err


def test_layer_with_positional_values_says_to_name_them():
    with pytest.raises(
        granosc.ParameterError,
        match=r"Layer takes its quantities by name .* got 2 positional "
        r"values: \(0.0004, 2500\)",
    ):
        granosc.Layer(0.4e-3, 2500)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(chunks="a"), r"chunks = 'a': expected a whole number"),
        (dict(chunks=0), r"chunks = 0: expected a whole number >= 1"),
        (dict(rate="a"), r"rate = 'a': expected a number"),
        (dict(nu="a"), r"nu = 'a': expected a number"),
        (dict(max_points="a"), r"max_points = 'a': expected a whole number"),
    ],
)
def test_sweep_arguments_are_checked(fig6, kwargs, message):
    with pytest.raises(granosc.ParameterError, match=message):
        granosc.sweep(fig6.model, {"K": [2e5]}, **{"nu": 0.6007, **kwargs})


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda m: granosc.contract(m, "abc"), r"contraction scale = 'abc': expected a number, got str"),
        (lambda m: granosc.contract(None, 0.5), r"contract: model = None: expected a granosc.Model"),
        (lambda m: granosc.contract(m, 0.5, about="x"), r"contraction origin \(about\) = 'x': expected a number"),
        (lambda m: granosc.bifurcation(m, "K", ["a"]), r"values of linear_contact.K = 'a': expected a number, got str"),
        (lambda m: granosc.bifurcation(m, "K", []), r"values of linear_contact.K: expected a non-empty list"),
        (lambda m: granosc.bifurcation(m, "K", 5.0), r"values of linear_contact.K = 5.0: expected a list of numbers"),
        (lambda m: granosc.run_experiment(None), r"run_experiment: model_file = None: expected a ModelFile"),
        (lambda m: granosc.Model.from_spec(None), r"model spec = None: expected the dict Model.to_spec\(\) gives"),
        (lambda m: granosc.Model.from_spec({}), r"model spec: missing laws, layer, relation_parameters"),
        (lambda m: granosc.Model.from_spec({**m.to_spec(), "laws": [{"law": "cubic"}]}), r"a law entry lacks"),
        (
            lambda m: granosc.Parameter("x", "1", "d", lower="abc"),
            r"parameter x: lower = 'abc': expected a number or None",
        ),
        (lambda m: granosc.Parameter("x", "1", "d", default=[1]), r"parameter x: default = \[1\]: expected a number"),
        (lambda m: granosc.Parameter("x", "1", "d", upper=float("inf")), r"upper = inf: expected a finite bound"),
        (lambda m: granosc.Parameter(3, "1", "d"), r"parameter name 3 is not an identifier"),
        (lambda m: granosc.law("linear_contact", label=5, K=1.0, nu_star=0.6), r"label = 5: expected an identifier"),
        (
            lambda m: granosc.law("linear_contact", label="a b", K=1.0, nu_star=0.6),
            r"label = 'a b': expected an identifier",
        ),
    ],
)
def test_more_api_errors_name_the_argument(fig6, call, message):
    with pytest.raises(granosc.ParameterError, match=message):
        call(fig6.model)


def test_a_spec_round_trips_where_it_is_whole(fig6):
    again = granosc.Model.from_spec(fig6.model.to_spec())
    assert again.to_spec() == fig6.model.to_spec()


@pytest.mark.parametrize(
    "call",
    [
        lambda: granosc.Domain(lower="x" * 100_000),
        lambda: granosc.scenario_model("fig6").model.quantity("y" * 100_000 + " z"),
        lambda: granosc.law("linear_contact", K=sp.Symbol("a") == 1, nu_star=0.6),
    ],
)
def test_a_huge_value_is_not_echoed_in_full(call):
    with pytest.raises(granosc.GranoscError) as exc:
        call()
    assert len(str(exc.value)) < 400 and "\n" not in str(exc.value)


def test_nearest_on_a_symbolic_analysis_is_one_clear_error():
    # it raised TypeError("Cannot convert expression to float") from sympy
    from granosc.errors import AnalysisError

    cubic = granosc.law("cubic", symbolic=True)
    analysis = granosc.Model(cubic, granosc.Layer.symbolic(nu0=cubic.values["nu_a"])).equilibria()
    with pytest.raises(AnalysisError, match=r"nearest\(0.6\) needs numeric equilibria: .*nu_a.*with_parameter"):
        analysis.nearest(0.6)


def test_nearest_with_no_equilibria_is_one_clear_error():
    from granosc.analysis.results import EquilibriumAnalysis
    from granosc.errors import AnalysisError

    empty = EquilibriumAnalysis(equilibria=())
    with pytest.raises(AnalysisError, match=r"nearest\(0.5\): this analysis has no equilibria"):
        empty.nearest(0.5)
