"""What a notebook shows: LaTeX and HTML of laws, models and equilibria.

Symbolic results must read as mathematics (MathJax between ``$``, no Python
``**`` or ``sqrt(``), long expressions broken over lines in the form the user
picks, numbers with their units, a law with its domain.
"""

from __future__ import annotations

import math
import re
from html.parser import HTMLParser

import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc import display, symbols
from granosc.analysis.results import DISPLAY_STYLE, TEXT_WIDTH

from .conftest import D, G, H0, RHO

# An HTML source line of the table: one cell, or one line of a broken
# expression (WRAP_WIDTH symbols shown are some 80 to 250 characters of LaTeX).
HTML_LINE_LIMIT = 300


class _Table(HTMLParser):
    """The header and body cells of an HTML table, as their text."""

    def __init__(self) -> None:
        super().__init__()
        self.head: list[str] = []
        self.rows: list[list[str]] = []
        self.caption = ""
        self._cell: list[str] | None = None
        self._in_caption = False

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th"):
            self._cell = []
        elif tag == "caption":
            self._in_caption = True

    def handle_endtag(self, tag):
        if tag == "th":
            self.head.append("".join(self._cell))
            self._cell = None
        elif tag == "td":
            self.rows[-1].append("".join(self._cell))
            self._cell = None
        elif tag == "caption":
            self._in_caption = False

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)
        elif self._in_caption:
            self.caption += data


def parse_table(text: str) -> _Table:
    t = _Table()
    t.feed(text)
    t.rows = [r for r in t.rows if r]  # the header's row has no td
    return t


def math_cell(tex: str) -> str:
    """A mathematical cell of the equilibria table, as html.parser reads it."""
    return "$" + DISPLAY_STYLE + tex + "$"


def is_math(cell: str) -> bool:
    return cell.startswith("$") and cell.endswith("$") and cell.count("$") == 2


def lines_of(tex: str) -> list[str]:
    """The displayed lines of a (possibly aligned) LaTeX block."""
    body = tex.replace("\\begin{aligned}", "").replace("\\end{aligned}", "")
    return [ln.strip() for ln in body.split("\\\\\n") if ln.strip()]


def balanced(line: str) -> bool:
    return line.count("\\left") == line.count("\\right") and line.count("{") == line.count("}")


@pytest.fixture(scope="module")
def symbolic_cubic():
    """The cubic with every parameter and the layer symbolic; nu0 is the root nu_a."""
    law = granosc.law("cubic", symbolic=True)
    return law, granosc.Model(law, granosc.Layer.symbolic(nu0=law.values["nu_a"])).equilibria()


@pytest.fixture(scope="module")
def symbolic_steady_state():
    """The symbolic cubic about a symbolic nu0: two roots with square roots, long omega^2."""
    law = granosc.law("cubic", symbolic=True)
    return granosc.Model(law, granosc.Layer.symbolic()).equilibria()


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6").model.equilibria()


# -- numbers and units ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "x, tex",
    [
        (260127.0, "260127"),
        (1298592.2840787214, "1.29859 \\cdot 10^{6}"),
        (-3.4e-2, "-0.034"),
        (1e-5, "10^{-5}"),
        (-1e-5, "-10^{-5}"),
        (complex(0, 54.7794), "54.7794\\,i"),
        (complex(0, -54.7794), "-54.7794\\,i"),
        (complex(1.5, -2.0), "1.5 - 2\\,i"),
        (complex(3.0, 0.0), "3"),
        (float("inf"), "\\infty"),
        (float("-inf"), "-\\infty"),
        (float("nan"), "\\mathrm{NaN}"),
    ],
)
def test_number_latex(x, tex):
    assert display.number_latex(x) == tex


@pytest.mark.parametrize(
    "unit, tex",
    [
        ("1/s^2", "\\mathrm{s^{-2}}"),
        ("1/s", "\\mathrm{s^{-1}}"),
        ("m^2/s^2", "\\mathrm{m^{2}\\,s^{-2}}"),
        ("N/m", "\\mathrm{N\\,m^{-1}}"),
        ("rad/s", "\\mathrm{rad\\,s^{-1}}"),
        ("kg/m^3", "\\mathrm{kg\\,m^{-3}}"),
        ("Pa", "\\mathrm{Pa}"),
        ("Hz", "\\mathrm{Hz}"),
        ("1", ""),
    ],
)
def test_unit_latex(unit, tex):
    assert display.unit_latex(unit) == tex


@pytest.mark.parametrize("unit", ["m//s", "m/s/s", "s^x", "", "   ", "m-2", "sqrt(g/d)"])
def test_unit_latex_refuses_what_is_not_a_unit(unit):
    with pytest.raises(granosc.ParameterError, match="unit"):
        display.unit_latex(unit)


def test_quantity_with_its_unit():
    # the example: a number, a thin space, the upright unit
    assert display.quantity_latex("\\omega^2", 260127.0, "1/s^2") == "\\omega^2 = 260127\\ \\mathrm{s^{-2}}"
    assert display.quantity_latex("\\nu", 0.6, "1") == "\\nu = 0.6"
    # a sympy number is a number
    assert display.quantity_latex("f", sp.Float(8.71842), "Hz") == "f = 8.71842\\ \\mathrm{Hz}"
    # an expression: the unit in brackets after it, never read as a factor
    x = sp.Symbol("C1", positive=True) * symbols.T0 / symbols.H0**2
    assert (
        display.quantity_latex("\\omega^2", x, "1/s^2") == "\\omega^2 = " + sp.latex(x) + " \\quad [\\mathrm{s^{-2}}]"
    )


# -- forms and wrapping ----------------------------------------------------------------------


def test_forms_are_sympys():
    a, b, x = sp.symbols("a b x")
    expr = (x - a) * (x - b)
    assert display.latex(expr, "factor") == sp.latex(sp.factor(expr))
    assert display.latex(expr, "expand") == sp.latex(sp.expand(expr))
    assert display.latex(expr, "simplify") == sp.latex(sp.simplify(expr))
    assert display.latex(sp.expand(expr), None) == sp.latex(sp.expand(expr))  # as written
    assert display.latex(expr, "expand") != display.latex(expr, "factor")
    assert display.as_form("expand") is display.Form.EXPAND and repr(display.Form.EXPAND) == "'expand'"


@pytest.mark.parametrize("form", ["bogus", "", "Factor", None])
def test_unknown_form_is_refused(form, fig6):
    with pytest.raises(granosc.ParameterError, match=r"display form .*expected one of factor, expand, simplify"):
        display.as_form(form)
    with pytest.raises(granosc.ParameterError, match="display form"):
        fig6.display(form=form)


@pytest.mark.parametrize("width", [0, 5, display.MIN_WIDTH - 1, 40.0, True, "40"])
def test_bad_width_is_refused(width, fig6):
    with pytest.raises(granosc.ParameterError, match="display width"):
        display.latex(symbols.nu, width=width)
    with pytest.raises(granosc.ParameterError, match="display width"):
        fig6.display(width=width)


def test_floats_shown_to_six_digits_inside_expressions():
    # a product with a symbol, so that sympy does not distribute the float over the sum
    expr = sp.Float("1849141.43590295") * symbols.d * (symbols.nu - sp.Float("0.600933520587"))
    tex = display.latex(expr, None)
    assert "0.600934" in tex and "1.84914 \\cdot 10^{6}" in tex
    assert "0.600933520587" not in tex


def test_a_short_expression_stays_on_one_line():
    law = granosc.law("cubic", symbolic=True)
    assert "aligned" not in display.latex(law.pressure, None)


def test_a_long_expression_is_broken_at_its_sums(symbolic_steady_state):
    w2 = symbolic_steady_state.equilibria[1].omega_squared
    tex = display.latex(w2, lhs="\\omega^2")
    assert tex.startswith("\\begin{aligned}\n\\omega^2 &= ") and tex.endswith("\\end{aligned}")
    lines = lines_of(tex)
    assert len(lines) > 3
    for line in lines:
        assert balanced(line), line
        assert display.shown_width(line) <= display.WRAP_WIDTH + 8, line  # + the "&\quad {}" markup
    # the opened brackets close, across lines
    assert tex.count("\\Bigl(") == tex.count("\\Bigr)") > 0
    # narrower: more lines
    assert len(lines_of(display.latex(w2, width=20))) > len(lines)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(-9, 9).filter(bool), st.lists(st.sampled_from("abcdef"), min_size=1, max_size=4)),
        min_size=1,
        max_size=25,
    ),
    st.integers(display.MIN_WIDTH, 80),
)
def test_wrapping_keeps_every_term_and_the_width(terms, width):
    syms = {c: sp.Symbol(c, positive=True) for c in "abcdef"}
    expr = sp.Add(*[k * sp.Mul(*[syms[c] for c in cs]) for k, cs in terms])
    tex = display.latex(expr, None, width=width)
    lines = lines_of(tex)
    for line in lines:
        assert balanced(line)
        assert display.shown_width(line) <= width + 3  # "{}" before a leading sign, "&" of the line
    # every term of the sum is written, with its sign, in order
    flat = " ".join(re.sub(r"^&(\\quad )?(\{\})?", "", ln).strip() for ln in lines)
    assert flat == sp.latex(expr)


# -- a law shows its domain ---------------------------------------------------------------------


def _quadratic_chain(lower=None, upper=None, outside="zero"):
    A = granosc.Parameter("A", "Pa", "stiffness", lower=0.0)
    return granosc.LawSpec(
        name="chain",
        summary="A (nu - 0.65)^2 past 0.65 (test only)",
        parameters=(A,),
        pressure=lambda A: A * (symbols.nu - sp.Float(0.65)) ** 2,
        domain=lambda A: granosc.Domain(lower=lower, upper=upper, outside=outside),
    ).make(A=1000)


def test_law_latex_shows_its_domain():
    # the example: p = 1000 (nu - 0.65)^2 for nu >= 0.65
    law = _quadratic_chain(lower=0.65)
    assert law.latex() == (
        "p_{\\mathrm{chain}} = 1000 \\left(\\nu - 0.65\\right)^{2} "
        "\\quad \\text{for } \\nu \\ge 0.65,\\ 0 \\text{ otherwise}"
    )
    assert law._repr_latex_() == "$" + law.latex() + "$"
    both = _quadratic_chain(lower=0.5, upper=0.7, outside="undefined").latex()
    assert both.endswith("\\quad \\text{for } 0.5 \\le \\nu < 0.7\\text{ (undefined outside)}")
    assert "\\text{for }" not in _quadratic_chain().latex()  # everywhere: no condition


def test_shipped_laws_show_their_domains():
    chain = granosc.law("linear_contact", K=410.92, nu_star=0.6009335)
    assert chain.latex().endswith("\\quad \\text{for } \\nu \\ge 0.600934,\\ 0 \\text{ otherwise}")
    # the kind of law, with its parameters as symbols
    spec = chain.spec.latex()
    assert spec.startswith("p_{\\mathrm{linear\\_contact}} = " + sp.latex(chain.spec.symbolic_pressure()))
    assert spec.endswith("\\text{for } \\nu \\ge \\nu_{star},\\ 0 \\text{ otherwise}")
    assert chain.spec._repr_latex_().startswith("$p_{\\mathrm{linear\\_contact}}")
    assert "\\nu < 0.636\\text{ (undefined outside)}" in granosc.law("kinetic_random").latex()
    # one line for JSON, whatever its length
    assert "\n" not in granosc.get_registry().law_spec("kinetic_random").to_dict()["latex"]


def test_model_latex_rounds_and_wraps(layer, fig6_cubic):
    chain = granosc.law("linear_contact", K=410.92, nu_star=0.6009335)
    tex = granosc.Model(fig6_cubic + chain, layer)._repr_latex_()
    assert tex.startswith("$") and tex.endswith("\\nu_0 = 0.6$")
    assert "0.600934" in tex and "0.6009335\\right" not in tex and "**" not in tex
    law = granosc.law("cubic", symbolic=True)
    assert granosc.Model(law, granosc.Layer.symbolic())._repr_latex_().startswith("$\\begin{aligned}\np_1(\\nu) &=")


# -- equilibria -------------------------------------------------------------------------------


def test_equilibrium_latex_has_units(fig6):
    saddle = fig6.nearest(0.6)
    assert saddle._repr_latex_() == "$\\nu = 0.6\\ (\\text{saddle}),\\quad \\omega^2 = -1990.62\\ \\mathrm{s^{-2}}$"
    chain = fig6.nearest(0.601)
    assert "\\omega^2 = 1.29859 \\cdot 10^{6}\\ \\mathrm{s^{-2}}" in chain.latex()


def test_symbolic_html_is_mathjax(symbolic_cubic):
    law, analysis = symbolic_cubic
    page = analysis._repr_html_()
    assert "**" not in page and "sqrt(" not in page
    assert max(len(line) for line in page.splitlines()) <= HTML_LINE_LIMIT
    table = parse_table(page)
    assert table.caption == "3 equilibria, symbolic, in factor form"
    assert table.head[:4] == ["$\\nu$", "$\\nu_1$", "kind", "branch"]
    assert table.head[4] == "$\\omega^2$ ($\\mathrm{s^{-2}}$)" and table.head[-1] == "holds for"
    assert len(table.rows) == 3
    col = {h: i for i, h in enumerate(table.head)}
    nu_a, nu_b, nu_c, c1 = (law.values[k] for k in ("nu_a", "nu_b", "nu_c", "C1"))
    first = table.rows[0]
    for h, cell in zip(table.head, first, strict=True):
        assert is_math(cell) or h in ("kind", "branch"), (h, cell)
    assert first[col["$\\nu$"]] == math_cell(sp.latex(nu_a))
    assert first[col["kind"]] == "centre"
    # omega^2 at nu_a is T0 C1 (nu_a - nu_b)(nu_a - nu_c)/H0^2, as sympy writes it
    w2 = symbols.T0 * c1 * (nu_a - nu_b) * (nu_a - nu_c) / symbols.H0**2
    assert first[col["$\\omega^2$ ($\\mathrm{s^{-2}}$)"]] == math_cell(sp.latex(sp.factor(w2)))
    assert first[col["holds for"]] == math_cell("0 < \\nu < 1")  # html.parser undoes the &lt;
    assert "&lt;" in page and " < " not in page.replace("<td", "").replace("<th", "").replace("</", "")
    eig = table.rows[1][table.head.index("eigenvalues ($\\mathrm{s^{-1}}$)")]
    assert eig.startswith(math_cell("\\pm ")[:-1]) and "\\sqrt{" in eig  # a saddle: +-sqrt(-omega^2), real


def test_symbolic_html_of_long_expressions(symbolic_steady_state):
    page = symbolic_steady_state._repr_html_()
    assert "**" not in page and "sqrt(" not in page
    assert max(len(line) for line in page.splitlines()) <= HTML_LINE_LIMIT
    table = parse_table(page)
    w2 = table.rows[1][4]
    assert is_math(w2) and w2.startswith(math_cell("\\begin{aligned}")[:-1]) and w2.count("\\\\\n") >= 3
    assert all(balanced(line) for line in lines_of(w2.strip("$")))


def test_the_user_chooses_the_form(symbolic_cubic):
    law, analysis = symbolic_cubic
    nu_a, nu_b, nu_c, c1 = (law.values[k] for k in ("nu_a", "nu_b", "nu_c", "C1"))
    w2 = symbols.T0 * c1 * (nu_a - nu_b) * (nu_a - nu_c) / symbols.H0**2
    # one monomial of the expanded omega^2 at nu_a
    monomial = sp.latex(c1 * symbols.T0 * nu_a**2 / symbols.H0**2)
    expanded = analysis.display(form="expand")
    assert expanded.form == "expand"
    html_expand = expanded._repr_html_()
    assert monomial in html_expand and "in expand form" in html_expand
    assert monomial not in analysis._repr_html_()  # the default is factor
    tex = expanded._repr_latex_()
    for term in sp.expand(w2).as_ordered_terms():  # the sum may be broken over lines: each term is there
        assert sp.latex(-term if term.could_extract_minus_sign() else term) in tex
    assert analysis.display(form="expand", width=1000)._repr_latex_().count(sp.latex(sp.expand(w2))) == 1
    assert "C1*T0*nu_a**2/H0**2" in str(expanded) and "C1*T0*nu_a**2/H0**2" in analysis.table(form="expand")
    assert sp.latex(sp.simplify(w2)) in analysis.display(form="simplify")._repr_latex_()


def test_symbolic_latex_table(symbolic_cubic):
    _, analysis = symbolic_cubic
    tex = analysis._repr_latex_()
    assert tex.startswith("$$\n\\begin{array}{llllllll}\n") and tex.endswith("\\end{array}\n$$")
    assert "\\omega^2\\ [\\mathrm{s^{-2}}]" in tex and tex.count("\\text{centre}") == 2
    assert "**" not in tex


def test_symbolic_text_is_blocks_not_a_wide_table(symbolic_steady_state, symbolic_cubic):
    text = str(symbolic_steady_state)
    assert text.splitlines()[0] == "3 equilibria, symbolic, in factor form"
    assert max(len(line) for line in text.splitlines()) <= TEXT_WIDTH
    assert text.count("\nnu = ") == 3 and text.count("  omega^2      ") == 3
    short = str(symbolic_cubic[1])
    assert "  omega^2      C1*T0*(nu_a - nu_b)*(nu_a - nu_c)/H0**2  [1/s^2]" in short
    assert "  eigenvalues  ±I*sqrt(C1)*sqrt(T0)*sqrt((nu_a - nu_b)*(nu_a - nu_c))/H0  [1/s]" in short
    assert "  kind         saddle, branch cubic, holds for 0 < nu_b < 1" in short


def test_numeric_html_and_text(fig6):
    page = fig6._repr_html_()
    table = parse_table(page)
    assert table.caption == "3 equilibria, numeric" and "holds for" not in table.head
    eig = table.head.index("eigenvalues ($\\mathrm{s^{-1}}$)")
    assert [r[eig] for r in table.rows] == [
        math_cell("\\pm 54.7794\\,i"),
        math_cell("\\pm 44.6164"),
        math_cell("\\pm 1139.56\\,i"),
    ]
    assert [r[4] for r in table.rows] == [
        math_cell("3000.79"),
        math_cell("-1990.62"),
        math_cell("1.29859 \\cdot 10^{6}"),
    ]
    assert table.rows[1][-1] == math_cell("\\text{\u2013}")  # a saddle has no frequency
    # the text table of the CLI is unchanged
    assert str(fig6).splitlines()[0].split() == [
        "nu",
        "nu1",
        "kind",
        "branch",
        "eigenvalues",
        "(1/s)",
        "omega",
        "(rad/s)",
        "f",
        "(Hz)",
        "f",
        "(sqrt(g/d))",
    ]
    assert "0.600935  +9.350e-04  centre  cubic+linear_contact  +1140i, -1140i" in str(fig6)


def test_boundary_equilibrium_shows_both_sides(fig6_cubic, layer):
    # chains from the saddle on: a saddle below the edge, a centre above
    chain = granosc.law("linear_contact", K=2e5 * RHO * math.pi * D**3 / 6 * G / D, nu_star=0.600)
    analysis = granosc.Model(fig6_cubic + chain, layer).equilibria()
    row = parse_table(analysis._repr_html_()).rows[1]
    assert row[2] == "boundary (linear_contact lower edge)"
    assert re.fullmatch(
        r"\$\\displaystyle \\text\{below \} \\pm 44\.616\d;\\ \\text\{above \} \\pm 1139\.\d+\\,i\$", row[5]
    ), row[5]


def test_no_equilibrium():
    k = granosc.Parameter("k", "Pa", "scale", lower=0.0)
    slope = granosc.LawSpec(
        name="rising_test",
        summary="p = k (nu + 1) (test only)",
        parameters=(k,),
        pressure=lambda k: k * (symbols.nu + 1),
    )
    analysis = granosc.EquilibriumAnalysis(equilibria=())
    assert analysis._repr_html_() == "<p>no equilibrium in the physical range</p>"
    assert str(analysis) == "no equilibrium in the physical range"
    assert "no equilibrium" in analysis._repr_latex_()
    assert slope.make(k=2).latex() == "p_{\\mathrm{rising\\_test}} = 2 \\nu + 2"


def test_half_symbolic_frequencies_are_numbers_times_symbols():
    half = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, symbolic=True)
    layer = granosc.Layer(d=D, rho_s=RHO, g=G, phi="17.5 deg", H0=H0, nu0=0.600)
    page = granosc.Model(half, layer).equilibria()._repr_html_()
    rows = parse_table(page).rows
    assert rows[0][0] == math_cell("0.566")  # a sympy Float is a number, to six digits
    assert "\\sqrt{C_{1}}" in rows[0][6] and "**" not in page


# -- orbits and trajectories: a summary with units, not every array -------------------------


def test_orbit_and_trajectory_show_their_quantities_with_units():
    from IPython.lib.pretty import pretty

    model = granosc.scenario_model("fig6").model
    orbit = granosc.orbit(model, 0.6012)
    table = parse_table(orbit._repr_html_())
    assert table.caption == "periodic orbit"
    rows = dict(table.rows)
    assert rows["$T$"] == "$" + display.number_latex(orbit.period) + "\\ \\mathrm{s}$"
    assert rows["$f$"] == "$" + display.number_latex(orbit.frequency_hz) + "\\ \\mathrm{Hz}$"
    assert rows["$E$"].endswith("\\ \\mathrm{s^{-2}}$")
    trajectory = granosc.solve(model, nu=0.6012, periods=2)
    page = trajectory._repr_html_()
    assert "[" not in page and max(len(line) for line in page.splitlines()) <= HTML_LINE_LIMIT  # no arrays
    rows = dict(parse_table(page).rows)
    assert rows["$T_{\\mathrm{exact}}$"] == "$" + display.number_latex(orbit.period) + "\\ \\mathrm{s}$"
    assert (
        rows["$\\text{edge crossings}$"]
        == f"linear_contact lower edge: {trajectory.crossings['linear_contact lower edge']}"
    )
    text = pretty(trajectory)
    assert text.startswith("Trajectory(DOP853, ") and f"period {trajectory.period:.10g} s" in text
    assert "\n" not in text and "array" not in text


def test_an_unbounded_orbit_shows_dashes_without_units():
    from granosc.analysis.orbits import Orbit

    orbit = Orbit(
        kind="unbounded",
        energy=1.0,
        nu_min=None,
        nu_max=0.7,
        amplitude=None,
        period=float("nan"),
        frequency_hz=float("nan"),
        frequency_reduced=None,
    )
    rows = dict(parse_table(orbit._repr_html_()).rows)
    assert rows["$\\nu_{\\min}$"] == "$\\text{\u2013}$" and rows["$T$"] == "$\\mathrm{NaN}\\ \\mathrm{s}$"


def test_an_incomplete_analysis_says_so_wherever_it_is_shown(symbolic_cubic):
    import dataclasses

    _, analysis = symbolic_cubic
    cut = dataclasses.replace(analysis, incomplete=("branch cubic: roots",))
    note = "(incomplete: not solved within the time budget: branch cubic: roots)"
    assert parse_table(cut._repr_html_()).caption == "3 equilibria, symbolic, in factor form " + note
    head = str(cut).split("\n\n")[0]  # wrapped at TEXT_WIDTH like the rest
    assert " ".join(head.splitlines()) == "3 equilibria, symbolic, in factor form " + note
    assert max(len(line) for line in head.splitlines()) <= TEXT_WIDTH
    empty = dataclasses.replace(cut, equilibria=())
    assert note in empty._repr_html_() and note in str(empty) and "incomplete" in empty._repr_latex_()
    assert "incomplete" not in analysis._repr_html_() + str(analysis)


def test_a_sum_in_front_of_an_opened_factor_keeps_its_brackets():
    # (a - b) (x1 + ... + x12)^(-1/3), broken over lines: the sum multiplies the whole opened factor, so it
    # must not lose its brackets ("a - b \Bigl(...": the fig. 6 chain root with K symbolic read wrong that way)
    a, b = sp.symbols("a b", positive=True)
    xs = sp.symbols("x1:13", positive=True)
    tex = display.latex((a - b) * sp.Add(*xs) ** sp.Rational(-1, 3), width=20)
    assert "aligned" in tex
    assert lines_of(tex)[0].startswith("& \\left(a - b\\right) \\Bigl(x_{1}")
    # a monomial in front needs none
    assert lines_of(display.latex(a * sp.Add(*xs) ** sp.Rational(-1, 3), width=20))[0].startswith("& a \\Bigl(")
