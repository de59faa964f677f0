"""The documentation site builds with warnings as errors, and holds what it says.

The build is the README's command, ``sphinx-build -W -b html docs OUT``,
into a temporary directory (never ``docs/_build``): the guides, the hook
reference, the API reference of every public name, the gallery and every
tutorial notebook, executed.  The build is the one execution of the tutorials
in a test run: what it executed (myst-nb writes it beside the site, in
``jupyter_execute/``) is checked with ``tests/test_tutorials.py``'s
assertions.  A second, small site (this conf.py with a throwaway index and
notebooks) shows that a notebook that raises, and a warning, each fail the
build, so a green build means something.

Each build's kernels keep their IPython and Jupyter state (history database,
connection files, configuration) in the build's own temporary directory, not
in the user's ``~/.ipython`` and ``~/.local/share/jupyter``: builds that run at
the same time (``pytest -n``) share no file.
"""

from __future__ import annotations

import html as html_module
import inspect
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

import granosc
import granosc.testing
from granosc.plugin.hookspecs import GranoscSpec

from . import test_tutorials as tutorials

DOCS = Path(__file__).resolve().parent.parent / "docs"
GUIDES = ("user-guide", "plugin-guide", "physics-notes", "reproduction", "architecture")
#: The gallery draws figs. 4 and 6 (time series and pressure laws), a bifurcation diagram and a sweep.
GALLERY_FIGURES = 6


def sphinx_build(source: Path, out: Path, **env: str) -> subprocess.CompletedProcess:
    """``sphinx-build -W -b html SOURCE OUT`` in a fresh process (its doctree cache and its
    kernels' IPython and Jupyter directories beside OUT), with ``env`` added to this process's
    environment."""
    kernels = {
        "IPYTHONDIR": str(out.parent / "ipython"),
        "JUPYTER_RUNTIME_DIR": str(out.parent / "jupyter-runtime"),
        "JUPYTER_CONFIG_DIR": str(out.parent / "jupyter-config"),
        "JUPYTER_PLATFORM_DIRS": "1",
    }
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-W",
            "-b",
            "html",
            "-d",
            str(out.parent / "doctrees"),
            "-q",
            str(source),
            str(out),
        ],
        capture_output=True,
        text=True,
        check=False,
        env={**os.environ, **kernels, **env},
    )


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site built from docs/ as the README says (warnings are errors)."""
    out = tmp_path_factory.mktemp("docs") / "html"
    done = sphinx_build(DOCS, out)
    assert done.returncode == 0, f"sphinx-build failed:\n{done.stdout}\n{done.stderr}"
    return out


def text(html: str) -> str:
    """What a reader sees of a page: its text, without tags (code is highlighted span by span)."""
    return html_module.unescape(re.sub(r"<[^>]+>", "", html))


def page(site: Path, name: str) -> str:
    return (site / f"{name}.html").read_text(encoding="utf-8")


def test_guides_are_pages_of_the_site(site):
    index = page(site, "index")
    for guide in (*GUIDES, "hooks", "gallery", "api/index"):
        assert (site / f"{guide}.html").is_file(), guide
        assert f'href="{guide}.html"' in index, f"{guide} is not in the index's table of contents"
    # a guide's own heading and section anchors are on its page
    assert 'id="the-layers-top-to-bottom"' in page(site, "architecture")


def test_api_reference_documents_every_public_name(site):
    for namespace, name in ((granosc, "api/granosc"), (granosc.testing, "api/testing")):
        html = page(site, name)
        module, public = namespace.__name__, list(namespace.__all__)
        assert public
        # an object's anchor is its public name; a module's, module-NAME
        missing = [n for n in public if f'id="{module}.{n}"' not in html and f'id="module-{module}.{n}"' not in html]
        assert not missing, f"{module}: not documented on {name}.html: {missing}"
    # the docstrings went through napoleon: numpy sections became field lists, examples code
    law = page(site, "api/granosc")
    assert re.search(r'id="granosc\.law".*?Parameters.*?construction', law, re.S)
    assert 'granosc.law("cubic", construction="slopes"' in text(law)


def test_hook_reference_has_every_hookspec_with_an_example(site):
    html = page(site, "hooks")
    hooks = [n for n, f in inspect.getmembers(GranoscSpec, inspect.isfunction) if hasattr(f, "granosc_spec")]
    assert len(hooks) == 3
    for hook in hooks:
        anchor = f'id="granosc.plugin.hookspecs.GranoscSpec.{hook}"'
        assert anchor in html, hook
        # its argument, generated from the spec's docstring, and a shipped plugin's implementation
        section = html[html.index(anchor) :]
        assert "register" in section[:3000]
        assert f'<span class="nf">{hook}</span>' in section, f"no shipped implementation of {hook} shown"


def test_gallery_figures_are_drawn_at_build_time(site):
    html = page(site, "gallery")
    images = set(re.findall(r'src="(_images/[^"]+\.png)"', html))
    assert len(images) >= GALLERY_FIGURES, images
    for image in images:
        assert (site / image).stat().st_size > 10_000, image  # a drawn figure, not an empty canvas
    # nothing under docs/ is a stored figure the gallery could be showing instead
    assert not [p for p in DOCS.rglob("*.png") if "_build" not in p.parts and "examples" not in p.parts]
    # the claims tables rendered as tables, with verdicts
    assert html.count("<table") >= 2 and "PASS" in html
    # a claim's evidence whole, its |nu1| not taken for a column's edge
    assert "(start |nu1| 0.001)" in text(html)


def test_every_tutorial_is_built_and_executed(site):
    tutorials = sorted((DOCS / "tutorials").glob("*.ipynb"))
    for notebook in tutorials:
        nb = nbformat.read(notebook, as_version=4)
        built = site / "tutorials" / f"{notebook.stem}.html"
        assert built.is_file(), f"{notebook.name} is not built"
        if any(c.cell_type == "code" and c.source.strip() for c in nb.cells):
            assert "cell_output" in built.read_text(encoding="utf-8"), f"{notebook.name} was not executed"
        assert f'href="tutorials/{notebook.stem}.html"' in page(site, "index"), notebook.name


@pytest.mark.parametrize("path", tutorials.NOTEBOOKS, ids=[p.stem for p in tutorials.NOTEBOOKS])
def test_every_tutorial_runs_as_a_reader_sees_it(site, path):
    # the notebook as the build executed it (myst-nb's copy beside the site): its outputs, not the HTML
    executed = site.parent / "jupyter_execute" / "tutorials" / path.name
    assert executed.is_file(), f"{path.name} was not executed by the build"
    tutorials.assert_executed_as_a_reader_sees_it(nbformat.read(executed, as_version=4), path)


def test_docs_build_directory_is_git_ignored():
    ignored = subprocess.run(["git", "check-ignore", "-q", "docs/_build/html/index.html"], cwd=DOCS.parent, check=False)
    assert ignored.returncode == 0


# -- the build's refusals, on a small site with this conf.py ----------------


def notebook(source: str) -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("# A throwaway tutorial"), nbformat.v4.new_code_cell(source)]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return nb


def small_site(tmp_path: Path, code: str, index_extra: str = "") -> Path:
    """docs/conf.py with an index whose toctree globs tutorials/*, and one tutorial running ``code``."""
    src = tmp_path / "src"
    (src / "tutorials").mkdir(parents=True)
    shutil.copy(DOCS / "conf.py", src / "conf.py")
    (src / "index.md").write_text(
        f"# Small site\n\n```{{toctree}}\n:glob:\n\ntutorials/*\n```\n{index_extra}", encoding="utf-8"
    )
    nbformat.write(notebook(code), src / "tutorials" / "throwaway.ipynb")
    return src


def test_a_tutorial_is_executed_at_build_time(tmp_path):
    code = (
        "import matplotlib.pyplot as plt\nimport granosc\n"
        "print('nu0 =', round(granosc.scenario_model('fig6').model.layer.number('nu0'), 3))\n"
        "fig, ax = plt.subplots()\nax.plot([0.0, 1.0], [0.6, 0.7])\nplt.show()"
    )
    # CI exports MPLBACKEND=Agg: the notebook's figure must still be its output
    done = sphinx_build(small_site(tmp_path, code), tmp_path / "html", MPLBACKEND="Agg")
    assert done.returncode == 0, done.stderr
    html = (tmp_path / "html" / "tutorials" / "throwaway.html").read_text(encoding="utf-8")
    assert "nu0 = 0.6" in html  # the output the kernel printed, not stored in the notebook
    images = re.findall(r'src="\.\./(_images/[^"]+\.png)"', html)
    assert len(images) == 1 and "Figure size" not in html
    assert (tmp_path / "html" / images[0]).is_file()


def test_a_tutorial_that_raises_fails_the_build(tmp_path):
    src = small_site(tmp_path, "import granosc\ngranosc.law('no_such_law')")
    done = sphinx_build(src, tmp_path / "html")
    assert done.returncode != 0
    assert "throwaway" in done.stdout + done.stderr  # the notebook that failed is named


def test_a_warning_fails_the_build(tmp_path):
    src = small_site(tmp_path, "1 + 1", index_extra="\n```{toctree}\nno-such-page\n```\n")
    done = sphinx_build(src, tmp_path / "html")
    assert done.returncode != 0
    assert "no-such-page" in done.stdout + done.stderr
