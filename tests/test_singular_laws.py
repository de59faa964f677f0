"""Laws with singularities (poles, branch points, where the pressure is not
real) and steady states outside a law's domain (issue 8, items 1 and 2).

The test plugin is a van der Waals equation of state in volume fraction,
``p = rho_s T0 (nu/(1 - b nu) - a nu^2)``, with a pole at ``1/b``: as
``vdw`` with no domain (granosc must find the pole), as ``vdw_capped`` with
the domain ``nu < 1/b`` declared undefined outside, and as ``vdw_declared``
with a declared upper edge ``nu_top`` anywhere (to put the pole inside or
outside the declared domain).
"""

from __future__ import annotations

import json
import math
import re
import warnings
from concurrent.futures import ThreadPoolExecutor

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import granosc
from granosc.analysis.bifurcation import bifurcation
from granosc.model.singularities import SingularityKind
from granosc.numeric.roots import sample_points
from granosc.symbols import nu
from granosc.testing import LawWarning, check_law, registered

from .vdw import A, B, plugin, vdw_pressure, vdw_spec

D, RHO, G, H0 = 0.4e-3, 2500.0, 9.81, 0.016
T0_VALUE = 1.92308e-5

NU_TOP = granosc.Parameter("nu_top", "1", "declared upper edge", lower=0.0, upper=1.0)
C = granosc.Parameter("c", "1", "branch point", lower=0.0, upper=1.0)
NU_M = granosc.Parameter("nu_m", "1", "where the logarithm diverges", lower=0.0, upper=1.0)
P_REF = granosc.Parameter("A", "Pa", "pressure scale", lower=0.0)


VDW = vdw_spec("vdw")
VDW_CAPPED = vdw_spec("vdw_capped", capped=True)
VDW_DECLARED = granosc.LawSpec(
    name="vdw_declared",
    summary="van der Waals in volume fraction, declared nu < nu_top (test plugin)",
    parameters=(A, B, NU_TOP),
    pressure=vdw_pressure,
    domain=lambda a, b, nu_top: granosc.Domain(upper=nu_top, outside="undefined"),
)

SQRT_LAW = granosc.LawSpec(
    name="sqrt_law",
    summary="A sqrt(nu - c), no domain (test plugin)",
    parameters=(C, P_REF),
    pressure=lambda c, A: A * sp.sqrt(nu - c),
)
LOG_LAW = granosc.LawSpec(
    name="log_law",
    summary="-A log(nu_m - nu), no domain (test plugin)",
    parameters=(NU_M, P_REF),
    pressure=lambda nu_m, A: -A * sp.log(nu_m - nu),
)


@pytest.fixture
def vdw_laws():
    with registered(plugin(VDW, VDW_CAPPED, VDW_DECLARED, SQRT_LAW, LOG_LAW), "singular_laws"):
        yield


def layer(nu0):
    return granosc.Layer(d=D, rho_s=RHO, g=G, phi=math.radians(17.5), H0=H0, nu0=nu0, T0=T0_VALUE)


VDW_FILE = """
[model]
name = "vdw test"
[grains]
d = "0.4 mm"
rho_s = "2500 kg/m^3"
g = "9.81 m/s^2"
[flow]
phi = "17.5 deg"
H0 = "40 d"
T0 = {T0}
nu0 = {nu0}
[[laws]]
law = "{law}"
a = {a}
b = {b}
"""


# -- item 2: the steady state against every law's domain ----------------------------------------


def test_nu0_past_declared_undefined_edge_is_one_clear_error(vdw_laws):
    with pytest.raises(granosc.ParameterError) as exc:
        granosc.Model(granosc.law("vdw_capped", a=5.0, b=1.2), layer(0.9))
    msg = str(exc.value)
    assert "vdw_capped" in msg and "nu0 = 0.9" in msg and "1/b = 0.833333" in msg and "upper edge" in msg
    assert "\n" not in msg


def test_nu0_past_nu_rcp_of_kinetic_random_is_one_clear_error():
    with pytest.raises(granosc.ParameterError) as exc:
        granosc.Model(granosc.law("kinetic_random"), layer(0.65))
    msg = str(exc.value)
    assert "kinetic_random" in msg and "nu0 = 0.65" in msg and "nu_rcp = 0.636" in msg
    # inside the domain, the same law is accepted
    assert granosc.Model(granosc.law("kinetic_random"), layer(0.6)).physical_range.upper == 0.636


def test_nu0_on_the_upper_edge_is_outside():
    with pytest.raises(granosc.ParameterError, match=re.escape("nu0 = 0.636")):
        granosc.Model(granosc.law("kinetic_random"), layer(0.636))


@pytest.mark.parametrize(
    "law, values, nu0, words",
    [
        ("vdw_capped", {"a": 5.0, "b": 1.2}, 0.9, ("vdw_capped", "1/b = 0.833333", "nu0 = 0.9")),
        ("kinetic_random", {}, 0.65, ("kinetic_random", "nu_rcp = 0.636", "nu0 = 0.65")),
    ],
)
def test_nu0_past_edge_through_the_cli(vdw_laws, run_cli, write_model, law, values, nu0, words):
    if law == "kinetic_random":
        text = VDW_FILE.replace("a = {a}\nb = {b}\n", "").format(T0=T0_VALUE, nu0=nu0, law=law)
    else:
        text = VDW_FILE.format(T0=T0_VALUE, nu0=nu0, law=law, **values)
    status, _out, err = run_cli("analyze", write_model(text))
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert all(w in lines[0] for w in words), lines[0]


@pytest.mark.parametrize(
    "law, values, past",
    [
        ("vdw_capped", {"a": 5.0, "b": 1.2}, [0.5, 0.9]),
        ("kinetic_random", {}, [0.55, 0.65]),
    ],
)
def test_bifurcation_past_the_edge_refused_before_any_work(vdw_laws, law, values, past):
    model = granosc.Model(granosc.law(law, **values), layer(0.5))
    with pytest.raises(granosc.ParameterError, match=f"law {law} is undefined at nu0 = {past[-1]:g}"):
        bifurcation(model, "nu0", past)


# -- item 1: singular laws are safe -------------------------------------------------------------

#: A sample node of the branch 0 < nu < 1 that the vdW law would be analysed on
#: without its derived edge: with b = 1/node the pole lands exactly on it (the
#: case that crashed brentq with a ZeroDivisionError).
NODE = next(float(x) for x in sample_points(0.0, 1.0) if x > 0.8 and 1 / (1 / float(x)) == float(x))
B_VALUES = (1.1, 1.2, 1.25, 1.3, 1 / NODE)
A_VALUE, NU0 = 5.0, 0.3  # two or three equilibria below the pole for every b above


def reference_roots(a, b, nu0):
    """Roots in 0 < nu < 1/b of p1/(rho_s T0) times (1 - b nu), a cubic:
    ``a b nu^3 - a nu^2 + (1 + c b) nu - c``, ``c = nu0/(1 - b nu0) - a nu0^2``,
    by numpy.roots and polished to 30 digits with mpmath."""
    c = nu0 / (1 - b * nu0) - a * nu0**2
    out = []
    with mpmath.workdps(30):
        am, bm, nu0m = mpmath.mpf(a), mpmath.mpf(b), mpmath.mpf(nu0)
        cm = nu0m / (1 - bm * nu0m) - am * nu0m**2
        for r in np.roots([a * b, -a, 1 + c * b, -c]):
            if abs(r.imag) > 1e-9 or not 0 < r.real < 1 / b:
                continue
            x = mpmath.findroot(lambda z: am * bm * z**3 - am * z**2 + (1 + cm * bm) * z - cm, mpmath.mpf(r.real))
            out.append(float(x))
    return sorted(out)


@pytest.mark.parametrize("b", B_VALUES)
def test_pole_without_domain_cuts_the_range(vdw_laws, b):
    model = granosc.Model(granosc.law("vdw", a=A_VALUE, b=b), layer(NU0))
    pole = 1 / b
    rng = model.physical_range
    assert rng.upper == pytest.approx(pole, rel=1e-15, abs=0) and rng.upper_open
    assert model.edges[-1].singularity == SingularityKind.POLE and model.edges[-1].side == "upper"
    eqs = model.equilibria()
    found = sorted(float(e.nu) for e in eqs.equilibria)
    assert all(x < pole for x in found)
    expected = reference_roots(A_VALUE, b, NU0)
    assert len(found) == len(expected) >= 2
    for got, want in zip(found, expected, strict=True):
        assert abs(got - want) <= 1e-10
    assert all(e.frequency_hz is None or e.frequency_hz < 1.0 for e in eqs.equilibria)  # no 1e12 Hz "centre"


def test_pole_lands_on_a_sample_node(vdw_laws):
    b = 1 / NODE
    assert 1 / b == NODE  # the pole is exactly the node, in floating point
    model = granosc.Model(granosc.law("vdw", a=A_VALUE, b=b), layer(NU0))
    assert max(float(e.nu) for e in model.equilibria().equilibria) < NODE


def test_pole_with_a_contact_law(vdw_laws):
    """The pole cuts the range of a composed model too; the contact law's edge stays an edge."""
    contact = granosc.law("linear_contact", K=100.0, nu_star=0.7)
    model = granosc.Model(granosc.law("vdw", a=A_VALUE, b=1.2) + contact, layer(NU0))
    assert model.physical_range.upper == pytest.approx(1 / 1.2)
    assert [e.nu for e in model.equilibria().edges] == [0.7]
    assert all(float(e.nu) < 1 / 1.2 for e in model.equilibria().equilibria)


def test_orbit_below_the_pole_never_passes_it(vdw_laws):
    model = granosc.Model(granosc.law("vdw", a=A_VALUE, b=1.2), layer(NU0))
    centre = model.equilibria().centres[-1]
    for nu1 in (0.02, 0.1, 0.25, 0.3):
        orbit = granosc.orbit(model, nu=float(centre.nu) + nu1)
        assert orbit.kind in ("periodic", "unbounded")
        assert orbit.nu_max is None or orbit.nu_max < 1 / 1.2
        if orbit.kind == "periodic":
            assert orbit.nu_max < 1 / 1.2 and orbit.period > 0


def test_nu0_past_the_pole_acts_on_the_piece_above(vdw_laws):
    model = granosc.Model(granosc.law("vdw", a=A_VALUE, b=1.2), layer(0.9))
    rng = model.physical_range
    assert rng.lower == pytest.approx(1 / 1.2) and rng.lower_open and rng.upper == 1.0
    assert all(float(e.nu) > 1 / 1.2 for e in model.equilibria().equilibria)


def test_cli_analyze_with_a_pole(vdw_laws, run_cli, write_model):
    status, out, err = run_cli(
        "analyze", write_model(VDW_FILE.format(T0=T0_VALUE, nu0=NU0, law="vdw", a=A_VALUE, b=1.2))
    )
    assert status == 0, err
    table = out[out.index("equilibria:") :]
    rows = [line.split() for line in table.splitlines()[3:] if line.strip()]
    assert len(rows) == 3 and all(float(r[0]) < 1 / 1.2 for r in rows)
    assert "a pole of its pressure (nu = 0.833333)" in out
    status, out, err = run_cli(
        "analyze", "--json", write_model(VDW_FILE.format(T0=T0_VALUE, nu0=NU0, law="vdw", a=A_VALUE, b=1.2), "j.toml")
    )
    derived = json.loads(out)["model"]["laws"][0]["domain_from_singularities"]
    assert derived["upper"] == pytest.approx(1 / 1.2) and derived["singularities"][0]["kind"] == "pole"


def test_square_root_branch_point(vdw_laws):
    model = granosc.Model(granosc.law("sqrt_law", c=0.4, A=100.0), layer(0.6))
    rng = model.physical_range
    assert (rng.lower, rng.lower_open, rng.upper) == (0.4, False, 1.0)
    (edge,) = model.edges
    assert (edge.nu, edge.side, edge.singularity) == (0.4, "lower", SingularityKind.BRANCH_POINT)
    assert [float(e.nu) for e in model.equilibria().equilibria] == [pytest.approx(0.6, abs=1e-12)]
    with pytest.raises(
        granosc.AnalysisError,
        match=r"law sqrt_law is not defined at nu0 = 0.3.*branch point at "
        r"nu = 0.4",
    ):
        granosc.Model(granosc.law("sqrt_law", c=0.4, A=100.0), layer(0.3)).equilibria()


def test_logarithm_branch_point(vdw_laws):
    model = granosc.Model(granosc.law("log_law", nu_m=0.7, A=100.0), layer(0.5))
    rng = model.physical_range
    assert rng.upper == pytest.approx(0.7) and rng.upper_open
    assert model.edges[-1].singularity == SingularityKind.BRANCH_POINT
    eqs = model.equilibria().equilibria
    assert [float(e.nu) for e in eqs] == [pytest.approx(0.5, abs=1e-12)] and eqs[0].kind == "centre"
    orbit = granosc.orbit(model, nu=0.69)
    assert orbit.kind == "periodic" and orbit.nu_max < 0.7


def test_pole_inside_a_declared_domain_is_one_clear_error(vdw_laws):
    model = granosc.Model(granosc.law("vdw_declared", a=A_VALUE, b=1.2, nu_top=0.9), layer(NU0))
    with pytest.raises(granosc.AnalysisError) as exc:
        model.equilibria()
    msg = str(exc.value)
    assert "vdw_declared" in msg and "pole at nu = 0.833333" in msg and "declare a domain that ends there" in msg
    assert "\n" not in msg


def test_declared_domain_ending_at_the_pole_is_accepted(vdw_laws):
    model = granosc.Model(granosc.law("vdw_capped", a=A_VALUE, b=1.2), layer(NU0))
    assert model.physical_range.upper == pytest.approx(1 / 1.2)
    assert all(e.singularity is None for e in model.edges)  # declared, not derived
    assert repr(model.edges[0]).startswith("LawEdge(nu=0.833") and "singularity" not in repr(model.edges[0])


def test_symbolic_pole_is_refused_naming_the_law(vdw_laws):
    model = granosc.Model(granosc.law("vdw", a=A_VALUE, b=sp.Symbol("b", positive=True)), layer(NU0))
    with pytest.raises(
        granosc.AnalysisError,
        match="law vdw: cannot find where its pressure is singular or not "
        "real in 0 < nu < 1 with b symbolic; give b a number",
    ):
        _ = model.branches
    numeric = granosc.Model(granosc.law("vdw", a=A_VALUE, b=1.2), layer(NU0))
    with pytest.raises(granosc.ParameterError, match=r"cannot vary vdw.b: .*with b symbolic"):
        bifurcation(numeric, "b", [1.1, 1.2])


def test_a_symbol_away_from_the_pole_is_fine(vdw_laws):
    """The attraction -a nu^2 is regular: a may stay symbolic, and be swept."""
    model = granosc.Model(granosc.law("vdw", a=sp.Symbol("a", positive=True), b=1.2), layer(NU0))
    assert model.physical_range.upper == pytest.approx(1 / 1.2)
    numeric = granosc.Model(granosc.law("vdw", a=A_VALUE, b=1.2), layer(NU0))
    with ThreadPoolExecutor(1) as pool:
        points = granosc.sweep(numeric, {"a": [4.0, 6.0]}, nu1=0.05, executor=pool).points
    assert [p.kind for p in points] == ["periodic", "periodic"]


def test_bifurcation_in_nu0_needs_the_side_declared(vdw_laws):
    model = granosc.Model(granosc.law("vdw", a=A_VALUE, b=1.2), layer(NU0))
    with pytest.raises(
        granosc.ParameterError,
        match=r"pole at nu = 0.833333, and with nu0 symbolic .* declare a "
        r"domain that ends there",
    ):
        bifurcation(model, "nu0", [0.25, 0.35])
    capped = granosc.Model(granosc.law("vdw_capped", a=A_VALUE, b=1.2), layer(NU0))
    diagram = bifurcation(capped, "nu0", [0.25, 0.3, 0.35])
    assert all(e.nu < 1 / 1.2 for eqs in diagram.equilibria for e in eqs) and diagram.count().min() >= 2


def test_check_law_fails_a_pole_inside_the_declared_domain():
    with pytest.raises(AssertionError, match=r"pole at nu = 0.833333 inside its declared domain nu < 0.9"):
        check_law(VDW_DECLARED, a=A_VALUE, b=1.2, nu_top=0.9)


def test_check_law_warns_about_a_pole_outside_the_declared_domain():
    with pytest.warns(LawWarning, match=r"pole at nu = 0.833333 inside 0 < nu < 1, outside its declared domain"):
        check_law(VDW_DECLARED, a=A_VALUE, b=1.2, nu_top=0.8)
    with pytest.warns(LawWarning, match="declares no domain"):
        check_law(VDW, a=A_VALUE, b=1.2)


def test_check_law_is_quiet_for_an_edge_at_the_pole():
    with warnings.catch_warnings():
        warnings.simplefilter("error", LawWarning)
        check_law(VDW_CAPPED, a=A_VALUE, b=1.2)
        check_law(granosc.get_registry().law_spec("kinetic_random"))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(b=st.floats(1.05, 1.9), a=st.floats(0.01, 30.0), where=st.floats(0.05, 0.95))
def test_equilibria_below_the_pole_are_roots(vdw_laws, b, a, where):
    nu0 = where / b
    model = granosc.Model(granosc.law("vdw", a=a, b=b), layer(nu0))
    for e in model.equilibria().equilibria:
        x = float(e.nu)
        assert x < 1 / b
        with mpmath.workdps(40):
            xm, am, bm, n0 = (mpmath.mpf(v) for v in (x, a, b, nu0))
            terms = (xm / (1 - bm * xm), am * xm**2, n0 / (1 - bm * n0), am * n0**2)
            p1 = terms[0] - terms[1] - terms[2] + terms[3]
            assert abs(p1) <= 1e-9 * sum(abs(t) for t in terms)


def test_a_law_real_nowhere_in_the_physical_range_is_one_clear_error():
    spec = granosc.LawSpec(
        name="sqrt_past_two",
        summary="A sqrt(nu - 2): real nowhere in (0, 1) (test plugin)",
        parameters=(P_REF,),
        pressure=lambda A: A * sp.sqrt(nu - 2),
    )
    with registered(plugin(spec), "nowhere_real"):
        with pytest.raises(granosc.GranoscError) as exc:
            granosc.Model(granosc.law("sqrt_past_two", A=1.0), layer(0.6)).equilibria()
    msg = str(exc.value)
    assert "sqrt_past_two" in msg and ("nowhere finite and real in 0 < nu < 1" in msg or "complex at nu0" in msg)
    assert "has  and" not in msg and "\n" not in msg
