"""Every hook and every public name of the plugin-author modules has a
complete docstring: each argument documented, an Examples section, and the
examples run.  Removing one makes these tests fail (shown below)."""

from __future__ import annotations

import ast
import enum
import importlib
import inspect
import re
import subprocess
import sys
import textwrap
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: The modules a plugin author reads (the API reference of the plugin
#: ecosystem); every name in their ``__all__`` is checked.
AUTHOR_MODULES = ("granosc.testing", "granosc.scaffold", "granosc.plugin.hookspecs", "granosc.plugin.registry")

_SECTION = re.compile(r"^(\w[\w ]*)\n-+\n", re.M)


def sections(doc: str) -> dict[str, str]:
    """A numpy-style docstring's sections by title (``"Parameters"``, ...)."""
    heads = list(_SECTION.finditer(doc))
    return {m.group(1): doc[m.end():heads[i + 1].start() if i + 1 < len(heads) else len(doc)]
            for i, m in enumerate(heads)}


def documented_names(section: str) -> set[str]:
    """The argument names a Parameters section documents (``a, b : float``,
    ``**values``, ``*plugins : module``)."""
    names: set[str] = set()
    for line in section.splitlines():
        if not line or line[0].isspace():
            continue
        head = line.split(" : ")[0]
        names.update(part.strip().lstrip("*") for part in head.split(","))
    return names


def arguments(obj: Any) -> list[str]:
    """The arguments a caller passes (no ``self``, ``cls``)."""
    if isinstance(obj, type) and issubclass(obj, BaseException):
        return ["message"]
    if isinstance(obj, type) and issubclass(obj, enum.Enum):
        return []
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return []
    return [p.name for p in sig.parameters.values() if p.name not in ("self", "cls")]


def problems(obj: Any, name: str) -> list[str]:
    """What is missing from the docstring of the function or class ``obj``."""
    doc = obj.__doc__ and inspect.cleandoc(obj.__doc__)
    if not doc:
        return [f"{name}: no docstring"]
    found = sections(doc)
    out = []
    if "Examples" not in found:
        out.append(f"{name}: no Examples section")
    args = arguments(obj)
    if args:
        if "Parameters" not in found:
            out.append(f"{name}: no Parameters section for {', '.join(args)}")
        else:
            missing = [a for a in args if a not in documented_names(found["Parameters"])]
            if missing:
                out.append(f"{name}: arguments not documented: {', '.join(missing)}")
    return out


def attribute_docstrings(source: str) -> dict[str, str]:
    """Module-level names with a docstring right after their assignment (the
    attribute-docstring convention Sphinx reads)."""
    body = ast.parse(source).body
    out = {}
    for node, after in zip(body, body[1:]):
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(
            node, ast.AnnAssign) else []
        if isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str):
            for t in targets:
                if isinstance(t, ast.Name):
                    out[t.id] = after.value.value
    return out


def module_problems(module: ModuleType, source: str | None = None) -> list[str]:
    """Every missing piece in ``module``'s public names, their methods, and
    its constants' attribute docstrings."""
    attributes = attribute_docstrings(source if source is not None else inspect.getsource(module))
    out = []
    for name in module.__all__:
        obj = getattr(module, name)
        qual = f"{module.__name__}.{name}"
        if inspect.isfunction(obj) or inspect.isclass(obj):
            out += problems(obj, qual)
            if inspect.isclass(obj) and not issubclass(obj, enum.Enum):
                for attr, member in vars(obj).items():
                    if attr.startswith("_") or not (inspect.isfunction(member) or isinstance(member, property)):
                        continue
                    target = member.fget if isinstance(member, property) else member
                    out += problems(target, f"{qual}.{attr}")
        else:
            doc = attributes.get(name)
            if not doc:
                out.append(f"{qual}: no attribute docstring after its assignment")
            elif "Examples" not in sections(inspect.cleandoc(doc)):
                out.append(f"{qual}: no Examples section")
    return out


@pytest.mark.parametrize("module_name", AUTHOR_MODULES)
def test_every_public_name_is_documented(module_name):
    module = importlib.import_module(module_name)
    assert module_problems(module) == []


def test_every_hook_documents_its_arguments_with_an_example():
    from granosc.plugin.hookspecs import GranoscSpec

    hooks = [n for n in vars(GranoscSpec) if n.startswith("granosc_")]
    assert len(hooks) == 3
    for name in hooks:
        hook = getattr(GranoscSpec, name)
        assert arguments(hook) == ["register"]
        assert problems(hook, name) == []
        assert "granosc.PluginError" in hook.__doc__  # what register raises


def test_the_examples_run():
    # in a subprocess: some examples reset the process-wide registry
    code = textwrap.dedent(f"""
        import doctest, importlib, sys
        failed = 0
        for name in {AUTHOR_MODULES!r}:
            result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
            failed += result.failed
            print(name, result.attempted, result.failed)
        sys.exit(1 if failed else 0)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]
    attempted = {line.split()[0]: int(line.split()[1]) for line in out.stdout.splitlines()}
    assert all(attempted[m] > 0 for m in AUTHOR_MODULES), attempted


# -- the checks can fail ---------------------------------------------------------------------


def test_a_removed_docstring_is_caught(monkeypatch):
    import granosc.testing

    monkeypatch.setattr(granosc.testing.check_law, "__doc__", None)
    assert module_problems(granosc.testing) == ["granosc.testing.check_law: no docstring"]


def test_an_undocumented_argument_or_missing_example_is_caught(monkeypatch):
    from granosc.plugin.hookspecs import GranoscSpec

    hook = GranoscSpec.granosc_register_laws
    doc = hook.__doc__
    monkeypatch.setattr(hook, "__doc__", doc.replace("register : callable", "callback : callable"))
    assert problems(hook, "laws") == ["laws: arguments not documented: register"]
    monkeypatch.setattr(hook, "__doc__", doc.split("        Examples")[0])
    assert problems(hook, "laws") == ["laws: no Examples section"]

    def bare(a, *rest, b=1, **more):
        """Does something.

        Parameters
        ----------
        a, b : float
            Lengths, m.
        """

    assert problems(bare, "bare") == ["bare: no Examples section", "bare: arguments not documented: rest, more"]


def test_a_removed_attribute_docstring_is_caught():
    import granosc.testing

    source = inspect.getsource(granosc.testing)
    start = source.index('EDGE_MATCH_TOL = 1e-12\n"""') + len("EDGE_MATCH_TOL = 1e-12\n")
    end = source.index('"""', start + 3) + 3
    assert module_problems(granosc.testing, source[:start] + source[end:]) == [
        "granosc.testing.EDGE_MATCH_TOL: no attribute docstring after its assignment"]
