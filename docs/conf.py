"""Sphinx configuration of granosc's documentation site.

Build it (warnings are errors)::

    pip install -e ".[docs]" && sphinx-build -W -b html docs docs/_build/html

The guides are the Markdown files of ``docs/`` (MyST); the notebooks under
``docs/tutorials/`` and the gallery (``gallery.md``, a MyST notebook) are
executed at every build by myst-nb, so their outputs and figures are what
granosc computes today; the API reference is generated from the docstrings
(autodoc, numpy style through napoleon) of every name in ``granosc.__all__``
and ``granosc.testing.__all__`` by the ``granosc-all`` directive below, so
that a public name added to ``__all__`` is on the site without a page to
edit.  Nothing here reaches the network: no intersphinx, MathJax is only a
script link in the pages.
"""

from __future__ import annotations

import importlib
import inspect
import json
import os
import sys
from pathlib import Path

import matplotlib
from docutils import nodes
from docutils.statemachine import StringList
from sphinx.ext.napoleon import Config as NapoleonConfig
from sphinx.ext.napoleon.docstring import NumpyDocstring
from sphinx.pycode import ModuleAnalyzer
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

# A figure drawn while autodoc imports the modules goes to no screen (the
# notebooks run in kernels of their own; their figures are their outputs).
matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parent.parent
# granosc is installed (editable) by `pip install -e ".[docs]"`; the checkout
# comes first anyway, so that the pages describe the code beside them.
sys.path.insert(0, str(ROOT))

import granosc  # noqa: E402  (after the path above)

logger = logging.getLogger(__name__)

project = "granosc"
author = "granosc developers"
copyright = "granosc developers"
release = version = granosc.__version__

extensions = [
    "myst_nb",  # MyST Markdown (the guides) and executed notebooks (tutorials, gallery)
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",  # numpy-style docstrings, as granosc writes them
    "sphinx.ext.mathjax",
]

# docs/examples/ is the example plugin distribution and the example notebook
# as they ship (linked from the plugin guide, not pages of the site); the
# build directory is output.
exclude_patterns = ["_build", "examples", "**.ipynb_checkpoints", "Thumbs.db", ".DS_Store"]
templates_path = ["_templates"]

# -- MyST and myst-nb -------------------------------------------------------
myst_enable_extensions = [
    "dollarmath",  # $...$ in notebooks' Markdown cells (the tutorials' mathematics)
    "amsmath",
    "colon_fence",
    "deflist",
]
# Headings get anchors, so that a page can link to another's section.
myst_heading_anchors = 4
# Every notebook (the tutorials, stored without outputs, and the gallery) is
# executed at each build: a notebook that no longer runs fails the build.
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_show_tb = True
# Seconds per cell; a tutorial is short (the slowest cell, a Dask sweep, runs in seconds).
nb_execution_timeout = 600
# A notebook runs in its own directory, as when a user opens it there (its
# relative paths, to docs/examples say, hold); one that writes files writes
# them into a temporary directory of its own.
nb_execution_in_temp = False
# Whatever kernel a notebook names, it runs in "python3", which setup() below
# points at the Python running the build (where granosc is installed).
nb_kernel_rgx_aliases = {".*": "python3"}
nb_merge_streams = True
nb_render_markdown_format = "myst"  # Markdown outputs (the claims tables) with tables, as the pages
# What a cell writes to stderr (a warning, a progress bar) is shown in its
# output as a reader running it would see it, not turned into a build warning.
nb_output_stderr = "show"

# -- autodoc and napoleon ---------------------------------------------------
autodoc_member_order = "bysource"
autodoc_typehints = "description"  # types beside the parameters, not in long signatures
autodoc_typehints_format = "short"
autodoc_typehints_description_target = "documented"  # no type lists for undocumented arguments
autodoc_preserve_defaults = True
autodoc_default_options = {"members": True, "show-inheritance": False}
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
napoleon_use_ivar = True

# Types named in docstrings ("callable", "float, optional", "sympy expression")
# are words for a reader, not references to resolve.
nitpicky = False

# -- HTML ------------------------------------------------------------------
html_theme = "alabaster"
html_title = f"granosc {release}"
html_static_path = []
html_theme_options = {
    "description": "Equation-of-state models of dense granular flows",
    "page_width": "1180px",
    "sidebar_width": "240px",
}


# -- the API reference: every name of a module's __all__ -------------------
def _attribute_doc(name: str, obj) -> list[str]:
    """The docstring written under the assignment of a module-level value
    (``X = ...`` then ``\"\"\"...\"\"\"``, or ``#:`` comments) in the granosc module
    that holds the same object under that name: values such as a dict or a
    float carry no docstring of their own."""
    for modname, module in sorted(sys.modules.items()):
        if not modname.startswith("granosc") or getattr(module, name, None) is not obj:
            continue
        try:
            docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
        except Exception:  # a module without source: look further
            continue
        if ("", name) in docs:
            return list(docs[("", name)])
    return []


def _first_paragraph(doc: list[str], first: str, rest: str) -> list[str]:
    """The first paragraph of a docstring as the lines of a list-table cell
    (whole, so that its inline markup stays balanced)."""
    lines: list[str] = []
    for line in doc:
        if not line.strip():
            if lines:
                break
            continue
        lines.append(line.strip())
    if not lines:
        return []
    return [first + lines[0], *(rest + line for line in lines[1:])]


class GranoscAll(SphinxDirective):
    """``.. granosc-all:: MODULE``: a table of the names with the first
    paragraph of each docstring, then the documentation
    (autodoc) of every name in ``MODULE.__all__``, each under its public
    name (``granosc.Law``, not ``granosc.laws.law.Law``)."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        modname = self.arguments[0]
        module = importlib.import_module(modname)
        names = list(module.__all__)
        napoleon = NapoleonConfig(napoleon_use_rtype=False)
        table = [".. list-table::", "   :widths: 25 75", ""]
        body = [f".. currentmodule:: {modname}", ""]
        for name in names:
            obj = getattr(module, name)
            full = f"{modname}.{name}"
            value = not (inspect.ismodule(obj) or inspect.isclass(obj) or inspect.isfunction(obj))
            doc = _attribute_doc(name, obj) if value else (inspect.getdoc(obj) or "").splitlines()
            summary = _first_paragraph(doc, "     - ", "       ")
            if not summary:  # a public name must say what it is: under -W, this fails the build
                logger.warning(
                    "%s is public (in %s.__all__) and has no docstring", full, modname, location=self.get_location()
                )
            table += [f"   * - :py:obj:`{name} <{full}>`", *(summary or ["     -"])]
            if inspect.ismodule(obj):
                # the module's docstring, then its documented members
                body += [f".. automodule:: {obj.__name__}", "   :members:", ""]
            elif inspect.isclass(obj) and issubclass(obj, BaseException):
                body += [f".. autoexception:: {full}", ""]
            elif inspect.isclass(obj):
                # an enum's members are its values, documented or not
                undoc = ["   :undoc-members:"] if hasattr(obj, "__members__") else []
                # a class made of granosc parts (Model and its mixins, granosc.model.lookup, ...):
                # their members are the class's own to a user
                bases = obj.__mro__[1:-1]  # neither the class itself nor object
                made_of_parts = bool(bases) and all(c.__module__.startswith("granosc") for c in bases)
                inherited = ["   :inherited-members:"] if made_of_parts else []
                body += [f".. autoclass:: {full}", *undoc, *inherited, ""]
            elif inspect.isfunction(obj):
                body += [f".. autofunction:: {full}", ""]
            else:
                # a value: its docstring is the one under its assignment, where it is defined
                parsed = str(NumpyDocstring(doc, napoleon, what="data")).splitlines() if doc else []
                body += [
                    f".. py:data:: {name}",
                    f"   :module: {modname}",
                    "",
                    *[f"   {line}" if line else "" for line in parsed],
                    "",
                ]
        lines = [*table, "", *body]
        container = nodes.container()
        self.state.nested_parse(StringList(lines, source=f"<granosc-all {modname}>"), self.content_offset, container)
        return container.children


def _kernel_of_this_python(app) -> None:
    """The kernelspec ``python3`` in a directory of this build, first on
    ``JUPYTER_PATH``: the notebooks execute in the Python that builds the
    site, whatever ``python`` is on ``PATH`` and whatever kernels the user
    has installed."""
    data = Path(app.doctreedir) / "jupyter"
    spec = data / "kernels" / "python3"
    spec.mkdir(parents=True, exist_ok=True)
    (spec / "kernel.json").write_text(
        json.dumps(
            {
                "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
                "display_name": "Python 3 (the build's)",
                "language": "python",
            }
        ),
        encoding="utf-8",
    )
    os.environ["JUPYTER_PATH"] = os.pathsep.join(filter(None, [str(data), os.environ.get("JUPYTER_PATH")]))
    # The kernels draw with ipykernel's inline backend, whose figures are the
    # cells' outputs: MPLBACKEND=Agg in the environment (CI exports it) would
    # leave a tutorial's figure as the text "<Figure size ...>".
    os.environ.pop("MPLBACKEND", None)


def setup(app):
    app.add_directive("granosc-all", GranoscAll)
    _kernel_of_this_python(app)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
