"""The example notebook, executed in a Jupyter kernel: what a user sees.

``docs/examples/notebooks/symbolic_stability.ipynb`` runs under nbclient in a
kernel of this test's own Python (a kernelspec written to a temporary
directory, so that neither the user's Jupyter set-up nor the network is
needed), and its outputs are read as a browser would get them: the symbolic
``omega^2`` typeset by MathJax, never Python's ``**`` or ``sqrt(``.
"""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest
import sympy as sp

import granosc
from granosc import symbols

from . import kernel
from .test_display import HTML_LINE_LIMIT, is_math, math_cell, parse_table

NOTEBOOK = Path(__file__).resolve().parents[1] / "docs" / "examples" / "notebooks" / "symbolic_stability.ipynb"
KERNEL = "granosc-test-python"


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """The notebook after execution, its outputs by cell tag."""
    root = tmp_path_factory.mktemp("jupyter")
    nb = kernel.execute(nbformat.read(NOTEBOOK, as_version=4), root, cwd=root, kernel=KERNEL, backend="Agg")
    by_tag = {}
    for cell in nb.cells:
        for tag in cell.metadata.get("tags", []):
            by_tag[tag] = cell.get("outputs", [])
    return nb, by_tag


def _data(outputs, mime):
    found = [o["data"][mime] for o in outputs if o.get("output_type") == "execute_result" and mime in o["data"]]
    assert len(found) == 1, [o.get("data", o.get("text")) for o in outputs]
    return found[0]


def test_the_notebook_is_stored_without_outputs():
    # the example is what a user opens: no stale outputs, no execution counts
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)


def test_symbolic_omega_squared_is_mathjax(executed):
    _, out = executed
    page = _data(out["symbolic-analysis"], "text/html")
    assert "**" not in page and "sqrt(" not in page
    assert max(len(line) for line in page.splitlines()) <= HTML_LINE_LIMIT
    table = parse_table(page)
    w2_col = table.head.index("$\\omega^2$ ($\\mathrm{s^{-2}}$)")
    law = granosc.law("cubic", symbolic=True)
    nu_a, nu_b, nu_c, c1 = (law.values[k] for k in ("nu_a", "nu_b", "nu_c", "C1"))
    # the paper's result, omega^2 = T0 C1 (nu_a - nu_b)(nu_a - nu_c)/H0^2, as MathJax
    expected = symbols.T0 * c1 * (nu_a - nu_b) * (nu_a - nu_c) / symbols.H0**2
    assert table.rows[0][w2_col] == math_cell(sp.latex(sp.factor(expected)))
    assert all(is_math(r[w2_col]) for r in table.rows)
    # the plain-text fallback a front end without HTML shows is the block layout
    assert _data(out["symbolic-analysis"], "text/plain").startswith("3 equilibria, symbolic, in factor form")


def test_the_chosen_form_is_shown(executed):
    _, out = executed
    page = _data(out["expanded"], "text/html")
    assert "in expand form" in page and "**" not in page
    law = granosc.law("cubic", symbolic=True)
    nu_a, c1 = law.values["nu_a"], law.values["C1"]
    assert sp.latex(c1 * symbols.T0 * nu_a**2 / symbols.H0**2) in page


def test_long_expressions_are_broken_over_lines(executed):
    _, out = executed
    page = _data(out["long"], "text/html")
    assert "**" not in page and "sqrt(" not in page
    assert max(len(line) for line in page.splitlines()) <= HTML_LINE_LIMIT
    w2 = parse_table(page).rows[1][4]
    assert is_math(w2) and "\\begin{aligned}" in w2 and "\\Bigl(" in w2


def test_text_law_model_and_units(executed):
    nb, out = executed
    text = "".join(o["text"] for o in out["text"] if o.get("output_type") == "stream")
    assert "  omega^2      C1*T0*(nu_a - nu_b)*(nu_a - nu_c)/H0**2  [1/s^2]" in text
    assert _data(out["law"], "text/latex").startswith("$p_{\\mathrm{cubic}} = ")
    chain = _data(out["chain"], "text/latex")
    assert chain.endswith("\\quad \\text{for } \\nu \\ge 0.600934,\\ 0 \\text{ otherwise}$")
    assert (
        _data(out["equilibrium"], "text/latex")
        == "$\\nu = 0.6\\ (\\text{saddle}),\\quad \\omega^2 = -1990.62\\ \\mathrm{s^{-2}}$"
    )
    model = _data(out["model"], "text/latex")
    assert model.startswith("$\\begin{aligned}\np_1(\\nu) &=") and "0.600934" in model
    numeric = parse_table(_data(out["numeric-analysis"], "text/html"))
    assert [r[0] for r in numeric.rows] == [math_cell("0.566"), math_cell("0.6"), math_cell("0.600935")]
    # nothing anywhere in the notebook's rich outputs is Python syntax
    for cell in nb.cells:
        for o in cell.get("outputs", []):
            for mime in ("text/html", "text/latex"):
                assert "**" not in o.get("data", {}).get(mime, "")
