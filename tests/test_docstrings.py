"""Every hook and every public name of the API reference has a complete
docstring: each argument documented, an Examples section, and the examples
run.  Removing one makes these tests fail (shown below).

Two groups of modules are checked: those a plugin author reads
(:data:`AUTHOR_MODULES`) and the public API of the framework
(:data:`API_MODULES`: everything ``granosc`` exports, lazy names included, and
the public names of the modules the API reference documents)."""

from __future__ import annotations

import ast
import enum
import functools
import importlib
import inspect
import itertools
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
AUTHOR_MODULES = (
    "granosc.testing",
    "granosc.scaffold",
    "granosc.plugin.hookspecs",
    "granosc.plugin.registry",
    "granosc.symbols",
    "granosc.kinds",
)

#: The modules of the framework's API reference, each with the names checked
#: (``None``: every name in its ``__all__``).  Of the oscillator only ``solve``
#: (``Trajectory`` is checked where it is defined); of the model-file reader
#: the entry points (the settings classes are read through ``ModelFile``).
API_MODULES: dict[str, tuple[str, ...] | None] = {
    "granosc": None,
    "granosc.laws": None,
    "granosc.model": None,
    "granosc.model.model": None,
    "granosc.model.layer": None,
    "granosc.model.contraction": None,
    "granosc.model.quantity": None,
    "granosc.model.composition": None,
    "granosc.analysis.equilibria": None,
    "granosc.analysis.results": None,
    "granosc.analysis.orbits": None,
    "granosc.analysis.oscillator": ("solve",),
    "granosc.analysis.trajectory": None,
    "granosc.analysis.sweep": None,
    "granosc.analysis.bifurcation": None,
    "granosc.analysis.columns": None,
    "granosc.analysis.frames": None,
    "granosc.analysis.experiment": None,
    "granosc.analysis.parametric": None,
    "granosc.analysis.booming": None,
    "granosc.errors": None,
    "granosc.units": None,
    "granosc.dimensions": None,
    "granosc.display": None,
    "granosc.io.modelfile": ("load", "loads", "load_scenario", "ModelFile"),
    "granosc.output.report": None,
    "granosc.output.plot": None,
    "granosc.output.reproduce": None,
}

#: Modules of :data:`API_MODULES` whose docstrings are not complete yet (none
#: now; a module added to the API reference before its docstrings goes here).
#: Their check is expected to fail, strictly: once a module is complete its
#: check passes, the test fails, and the module must leave this set.  Their
#: existing examples run all the same.
PENDING: set[str] = set()

#: Every module checked, with the names checked.
CHECKED: dict[str, tuple[str, ...] | None] = {**dict.fromkeys(AUTHOR_MODULES), **API_MODULES}

_SECTION = re.compile(r"^(\w[\w ]*)\n-+\n", re.M)


def sections(doc: str) -> dict[str, str]:
    """A numpy-style docstring's sections by title (``"Parameters"``, ...)."""
    heads = list(_SECTION.finditer(doc))
    return {
        m.group(1): doc[m.end() : heads[i + 1].start() if i + 1 < len(heads) else len(doc)] for i, m in enumerate(heads)
    }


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
    for node, after in itertools.pairwise(body):
        targets = (
            node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
        )
        if isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str):
            for t in targets:
                if isinstance(t, ast.Name):
                    out[t.id] = after.value.value
    return out


def defining_source(module: ModuleType, name: str) -> str:
    """The source of the module where ``name`` of ``module`` is assigned,
    following ``from .x import name`` re-exports (a constant's attribute
    docstring sits where it is assigned, not where it is re-exported)."""
    source = inspect.getsource(module)
    for node in ast.parse(source).body:
        if isinstance(node, ast.ImportFrom) and any((a.asname or a.name) == name for a in node.names):
            base = module.__name__ if module.__name__ == module.__package__ else module.__package__
            origin = (
                importlib.import_module("." * node.level + (node.module or ""), base)
                if node.level
                else importlib.import_module(node.module)
            )
            original = next(a.name for a in node.names if (a.asname or a.name) == name)
            return defining_source(origin, original) if original == name else source
    if "__getattr__" in vars(module):  # a name the package loads on first use: where a submodule assigns it
        value = getattr(module, name)
        for other_name, other in sorted(sys.modules.items()):
            if other_name.startswith(module.__name__ + ".") and vars(other).get(name) is value:
                found = defining_source(other, name)
                if name in attribute_docstrings(found):
                    return found
    return source


def unwrapped(obj: Any) -> Any:
    """The function a decorator wraps (``functools.lru_cache``), whose
    docstring the wrapper carries; anything else as it is."""
    return inspect.unwrap(obj) if callable(obj) and not inspect.isclass(obj) else obj


def parts(cls: type) -> list[type]:
    """``cls`` and the granosc classes it is built from, in the order of its
    MRO (``Model`` and its mixins, ``Lookup``, ``Formulas``, ...): their
    members are ``cls``'s own to a user, and documented as such."""
    return [c for c in cls.__mro__ if c is cls or c.__module__.split(".")[0] == "granosc"]


def members(cls: type) -> list[tuple[str, Any]]:
    """The public methods and properties of ``cls`` defined on it or on the
    granosc classes it is built from (:func:`parts`), each as the function
    whose docstring documents it (classmethods, staticmethods, properties and
    cached properties unwrapped)."""
    out = []
    seen: set[str] = set()
    for attr, member in (item for part in parts(cls) for item in vars(part).items()):
        if attr.startswith("_") or attr in seen:
            continue
        seen.add(attr)
        if isinstance(member, (classmethod, staticmethod)):
            member = member.__func__
        elif isinstance(member, property):
            member = member.fget
        elif isinstance(member, functools.cached_property):
            member = member.func
        if inspect.isfunction(member):
            out.append((attr, member))
    return out


def module_problems(module: ModuleType, source: str | None = None, names: tuple[str, ...] | None = None) -> list[str]:
    """Every missing piece in ``module``'s public names (``names``, or its
    ``__all__``), their methods, and its constants' attribute docstrings."""
    out = []
    for name in names if names is not None else module.__all__:
        obj = unwrapped(getattr(module, name))
        qual = f"{module.__name__}.{name}"
        if inspect.isfunction(obj) or inspect.isclass(obj):
            out += problems(obj, qual)
            if inspect.isclass(obj) and not issubclass(obj, enum.Enum):
                for attr, target in members(obj):
                    out += problems(target, f"{qual}.{attr}")
        elif inspect.ismodule(obj):
            if not obj.__doc__:
                out.append(f"{qual}: no module docstring")
            elif "Examples" not in sections(inspect.cleandoc(obj.__doc__)):
                out.append(f"{qual}: no Examples section")
        else:
            attributes = attribute_docstrings(source if source is not None else defining_source(module, name))
            doc = attributes.get(name)
            if not doc:
                out.append(f"{qual}: no attribute docstring after its assignment")
            elif "Examples" not in sections(inspect.cleandoc(doc)):
                out.append(f"{qual}: no Examples section")
    return out


def examples(module_name: str, names: tuple[str, ...] | None) -> list[tuple[str, str, str]]:
    """Every docstring :func:`module_problems` checks in ``module_name``, as
    ``(name, docstring, the module whose globals the example runs in)``."""
    module = importlib.import_module(module_name)
    out = []
    if module.__doc__:
        out.append((module_name, module.__doc__, module_name))
    for name in names if names is not None else module.__all__:
        obj = unwrapped(getattr(module, name))
        qual = f"{module_name}.{name}"
        if inspect.isfunction(obj) or inspect.isclass(obj):
            home = obj.__module__
            out.append((qual, obj.__doc__ or "", home))
            if inspect.isclass(obj) and not issubclass(obj, enum.Enum):
                out += [(f"{qual}.{attr}", target.__doc__ or "", home) for attr, target in members(obj)]
                out += [(f"{qual}({part.__name__})", part.__doc__ or "", part.__module__) for part in parts(obj)[1:]]
        elif inspect.ismodule(obj):
            out.append((qual, obj.__doc__ or "", obj.__name__))
        else:
            out.append((qual, attribute_docstrings(defining_source(module, name)).get(name, ""), module_name))
    return out


@pytest.mark.parametrize(
    "module_name",
    [
        pytest.param(m, marks=pytest.mark.xfail(strict=True, reason="docstrings under way")) if m in PENDING else m
        for m in CHECKED
    ],
)
def test_every_public_name_is_documented(module_name):
    module = importlib.import_module(module_name)
    assert module_problems(module, names=CHECKED[module_name]) == []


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
    # In a subprocess: some examples reset the process-wide registry.  Each
    # docstring checked runs once (a name re-exported by several modules runs
    # where it is first met), in a copy of its defining module's globals, as
    # doctest.testmod would; attribute docstrings run too, in the globals of
    # the module that lists them (so their examples import what they use).
    code = textwrap.dedent(f"""
        import doctest, importlib, sys
        sys.path.insert(0, "tests")
        from test_docstrings import examples
        parser, seen, failed = doctest.DocTestParser(), {{}}, 0
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
        for module_name, names in {CHECKED!r}.items():
            attempted = 0
            for name, doc, home in examples(module_name, names):
                if doc and doc not in seen:
                    test = parser.get_doctest(doc, dict(vars(importlib.import_module(home))), name, home, 0)
                    result = runner.run(test)
                    seen[doc] = result.attempted
                    failed += result.failed
                attempted += seen.get(doc, 0)
            print(module_name, attempted)
        sys.exit(1 if failed else 0)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout[-8000:] + out.stderr[-2000:]
    attempted = {
        line.split()[0]: int(line.split()[1]) for line in out.stdout.splitlines() if line.startswith("granosc")
    }
    assert all(attempted[m] > 0 for m in CHECKED if m not in PENDING), attempted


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
        "granosc.testing.EDGE_MATCH_TOL: no attribute docstring after its assignment"
    ]


def test_properties_classmethods_modules_and_reexports_are_checked(monkeypatch):
    import functools as ft

    class Thing:
        """A thing.

        Examples
        --------
        >>> Thing()  # doctest: +ELLIPSIS
        <...>
        """

        @ft.cached_property
        def size(self):
            return 1

        @classmethod
        def make(cls, n):
            """Makes one.

            Examples
            --------
            >>> Thing.make(1)  # doctest: +ELLIPSIS
            <...>
            """

    module = ModuleType("fake")
    module.__all__ = ["Thing", "textwrap"]
    module.Thing, module.textwrap = Thing, textwrap
    assert module_problems(module, source="") == [
        "fake.Thing.size: no docstring",
        "fake.Thing.make: no Parameters section for n",
        "fake.textwrap: no Examples section",
    ]
    # a constant re-exported by granosc is looked up where it is assigned
    import granosc

    assert "\nLAYER_PARAMETERS: dict" in defining_source(granosc, "LAYER_PARAMETERS")
    assert "\nhookimpl = " in defining_source(granosc, "hookimpl")


def test_a_cached_function_is_checked_as_the_function_it_wraps():
    @functools.lru_cache
    def cached(unit):
        """Cached.

        Examples
        --------
        >>> cached("m")
        """

    module = ModuleType("fake")
    module.__all__ = ["cached"]
    module.cached = cached
    assert module_problems(module, source="") == ["fake.cached: no Parameters section for unit"]
