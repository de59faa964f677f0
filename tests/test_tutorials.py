"""The tutorial notebooks of ``docs/tutorials/``, executed as a reader runs them.

Every notebook there is executed once per test run, by the documentation
build (``tests/test_docs_build.py``, the README's ``sphinx-build``: myst-nb
runs each in a kernel of this test's own Python, with ipykernel's inline
backend, its folder as the working directory, and stops at any error); what
the build executed is checked here (:func:`assert_executed_as_a_reader_sees_it`,
called by ``test_docs_build.test_every_tutorial_runs_as_a_reader_sees_it``):
no error, every code cell run in order, figures as images, mathematics as
LaTeX/MathJax.  Running the notebooks a second time, under nbclient here,
would check the same cells in the same kernel and cost about 45 s.  The
notebooks are stored without outputs, and their Markdown is what the
documentation site (MyST) renders.  The reproduction tutorial asserts the
fig. 6 frequencies itself; a test shows that its check fails on a wrong
reference value (that one runs the notebook here, with the value changed, in a
kernel of this Python (:func:`tests.kernel.execute`: a kernelspec written to
a temporary directory, so that neither the user's Jupyter set-up nor the
network is needed)).
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest
from nbclient.exceptions import CellExecutionError

from . import kernel

TUTORIALS = Path(__file__).resolve().parents[1] / "docs" / "tutorials"
NOTEBOOKS = sorted(TUTORIALS.glob("*.ipynb"))
KERNEL = "granosc-tutorial-python"
REPRODUCTION = TUTORIALS / "01_reproducing_figs_4_and_6.ipynb"
#: The cell of the reproduction tutorial that asserts the fig. 6 frequencies.
FREQUENCY_TAG = "fig6-frequencies"

# What the documentation site's Markdown (MyST) cannot take or would misplace:
# raw HTML tags in a Markdown cell.
_HTML_TAG = re.compile(r"</?[A-Za-z][A-Za-z0-9]*(\s[^>]*)?/?>")


def execute(nb: nbformat.NotebookNode, root: Path) -> nbformat.NotebookNode:
    """Run ``nb`` in place in a fresh kernel of this Python (:func:`tests.kernel.execute`), in
    the tutorials' folder as the documentation build runs it; ``root`` a new directory."""
    return kernel.execute(nb, root, cwd=TUTORIALS, kernel=KERNEL)


def _ids(paths):
    return [p.stem for p in paths]


def test_the_tutorials_are_there():
    # one notebook per tutorial of issue 12: figs. 4 and 6, symbolic stability,
    # composing a model, a plugin distribution, sweeps and bifurcations
    assert [p.stem[:2] for p in NOTEBOOKS] == ["01", "02", "03", "04", "05"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_stored_without_outputs(path):
    # what a reader opens and what the docs build executes: no stale outputs, no execution counts
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_markdown_is_myst_friendly(path):
    # one title per page (the site's table of contents takes it), sections below it, no raw HTML
    nb = nbformat.read(path, as_version=4)
    assert {c.cell_type for c in nb.cells} <= {"markdown", "code"}
    first = nb.cells[0]
    assert first.cell_type == "markdown" and first.source.startswith("# ")
    headings = [
        line for c in nb.cells if c.cell_type == "markdown" for line in c.source.splitlines() if line.startswith("#")
    ]
    assert sum(h.startswith("# ") for h in headings) == 1
    assert all(h.startswith(("# ", "## ", "### ")) for h in headings), headings
    for c in nb.cells:
        if c.cell_type == "markdown":
            assert not _HTML_TAG.search(c.source), c.source


def _outputs(nb, mime):
    return [
        o
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.outputs
        if o.get("output_type") in ("execute_result", "display_data") and mime in o.get("data", {})
    ]


def assert_executed_as_a_reader_sees_it(nb: nbformat.NotebookNode, path: Path) -> None:
    """``nb``, the tutorial ``path`` after its execution, ran without error and shows its
    results as a reader should see them."""
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.get("output_type") == "error"]
    assert not errors
    # every code cell ran, in order
    counts = [c.execution_count for c in nb.cells if c.cell_type == "code"]
    assert counts == list(range(1, len(counts) + 1))
    # the results show as a reader should see them: figures as images, mathematics as LaTeX/MathJax
    if path.stem.startswith(("01", "03", "05")):
        assert _outputs(nb, "image/png"), "no figure came out as an image"
    if path.stem.startswith("02"):
        assert _outputs(nb, "text/latex") and _outputs(nb, "text/html")
        for o in _outputs(nb, "text/html") + _outputs(nb, "text/latex"):
            page = o["data"].get("text/html", "") + o["data"].get("text/latex", "")
            assert "**" not in page, "Python syntax in a rendered result"


def test_a_notebook_not_executed_or_failed_is_caught():
    # the check can fail: a notebook as stored (never run), and one whose cell raised
    stored = nbformat.read(REPRODUCTION, as_version=4)
    with pytest.raises(AssertionError):
        assert_executed_as_a_reader_sees_it(stored, REPRODUCTION)
    failed = nbformat.read(REPRODUCTION, as_version=4)
    code = [c for c in failed.cells if c.cell_type == "code"]
    for i, c in enumerate(code, start=1):
        c.execution_count = i
        c.outputs = [nbformat.v4.new_output("display_data", data={"image/png": "iVBORw0KGgo="})]
    code[-1].outputs.append(nbformat.v4.new_output("error", ename="AssertionError", evalue="", traceback=[]))
    with pytest.raises(AssertionError):
        assert_executed_as_a_reader_sees_it(failed, REPRODUCTION)
    code[-1].outputs.pop()
    assert_executed_as_a_reader_sees_it(failed, REPRODUCTION)  # the same, without its error, passes


def test_the_reproduction_tutorial_asserts_the_fig6_frequencies(tmp_path):
    # the tagged cell holds the notebook's own check against docs/reproduction.md: it must fail on a
    # wrong reference value (22.076 Hz made 22.176 Hz), so that passing means the numbers agree
    nb = nbformat.read(REPRODUCTION, as_version=4)
    (cell,) = [c for c in nb.cells if FREQUENCY_TAG in c.metadata.get("tags", [])]
    assert "assert math.isclose" in cell.source and '"K = 2e4 mg/d": 22.076' in cell.source
    cell.source = cell.source.replace('"K = 2e4 mg/d": 22.076', '"K = 2e4 mg/d": 22.176')
    with pytest.raises(CellExecutionError, match="AssertionError"):
        execute(nb, tmp_path)
