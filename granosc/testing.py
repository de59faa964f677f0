"""Helpers for testing granosc plugins.

``check_law(spec, **values)``
    the conformance check every law plugin can run in its own tests: the
    compiled pressure equals the symbolic one, its derivative matches finite
    differences, it vanishes outside a switching domain, it is finite, real
    and continuous inside its declared domain (no pole, no branch point:
    found symbolically), and out-of-range parameter values are rejected.
    Raises ``AssertionError`` listing every failure; warns with
    :class:`LawWarning` about singularities inside ``0 < nu < 1`` that its
    declared domain leaves out, or that a law declaring no domain has.

``registered(plugin)``
    registers a plugin object in the process-wide registry for the length of
    a ``with`` block (strictly: a broken plugin raises), then removes it.

``isolated_registry(plugin)``
    a fresh process-wide registry for the length of a ``with`` block, without
    the installed copy of ``plugin`` (its distribution's entry point), so that
    a test means the same whether the plugin's distribution is installed or
    only importable.

``plugin_fixture(plugin)``
    the pytest fixture a plugin's test module needs, in one line: every test
    runs in :func:`isolated_registry` with ``plugin`` :func:`registered`.
    pytest is imported only when this is called: granosc does not need it.

``LawWarning``
    the warning ``check_law`` gives for what is legal but worth a look.

``TEST_LAYER``, ``EDGE_MATCH_TOL``
    the layer ``check_law`` puts into a law, and how close (in ``nu``) a
    singularity must be to a declared domain edge to count as that edge.
"""

from __future__ import annotations

import contextlib
import math
import os
import types
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping
from importlib import metadata
from typing import Any

import numpy as np
import sympy as sp

from . import symbols
from .errors import GranoscError
from .laws import Domain, LawSpec, as_value
from .model.layer import Layer
from .model.terms import continuous_set_of
from .numeric.compile import compile_expression
from .plugin.hookspecs import PROJECT
from .plugin.registry import PluginInfo, PluginStatus, Registry, get_registry, reset_registry
from .plugin.validation import dimension_errors

__all__ = [
    "registered",
    "isolated_registry",
    "plugin_fixture",
    "installed_copies",
    "check_law",
    "LawWarning",
    "TEST_LAYER",
    "EDGE_MATCH_TOL",
]

TEST_LAYER = Layer(d=0.4e-3, rho_s=2500.0, g=9.81, phi=math.radians(17.5), H0=0.016, nu0=0.6, T0=1.92308e-5, p0=112.2)
"""The layer :func:`check_law` puts into a law: the paper's fig. 6 flow with
every quantity given, so that law checks do not depend on relations.

Grain diameter ``d = 0.4e-3`` m, grain density ``rho_s = 2500`` kg/m^3,
gravity ``g = 9.81`` m/s^2, inclination ``phi = 17.5`` deg (in rad), depth
``H0 = 0.016`` m (40 d), steady volume fraction ``nu0 = 0.6``, granular
temperature ``T0 = 1.92308e-5`` m^2/s^2 (Jenkins-Berzi for fig. 6) and
steady pressure ``p0 = 112.2`` Pa.

Examples
--------
>>> from granosc.testing import TEST_LAYER
>>> float(TEST_LAYER.values["d"]), float(TEST_LAYER.values["nu0"])
(0.0004, 0.6)
"""


class LawWarning(UserWarning):
    """A law passes :func:`check_law` but has something worth a look.

    Its pressure is singular (a pole, a branch point, not real) inside
    ``0 < nu < 1`` away from its declared domain, or singular there and no
    domain declared (granosc then acts on the piece that holds ``nu0``, see
    :mod:`granosc.model.singularities`), or sympy cannot tell where it is
    singular.  Declare a domain that ends at the singularity to silence it.

    Parameters
    ----------
    message : str
        What is singular and where, naming the law (``nu`` is
        dimensionless).

    Examples
    --------
    Turn it into an error for a whole test run with ``python -m pytest -W
    error::granosc.testing.LawWarning``, or expect it in one test:

    >>> import warnings
    >>> from granosc.testing import LawWarning
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warnings.warn(LawWarning("law 'x': pole at nu = 0.7"))
    >>> caught[0].category.__name__
    'LawWarning'
    """


@contextlib.contextmanager
def registered(plugin: Any, name: str | None = None, *, distribution: str = "(test)") -> Iterator[PluginInfo]:
    """Register ``plugin`` in the process-wide registry for the length of a
    ``with`` block, strictly, then remove everything it registered.

    Parameters
    ----------
    plugin : module or object
        A module, class or instance whose functions are marked with
        :data:`granosc.hookimpl` (the object your entry point names).
    name : str, optional
        The plugin's name in the registry (``granosc plugins``); default the
        module's ``__name__`` (or the class name).
    distribution : str
        The distribution recorded as its origin (``Registry.origin``);
        default ``"(test)"``.

    Yields
    ------
    PluginInfo
        ``name``, ``distribution``, ``status`` and ``provides`` (the names it
        registered, by kind).

    Raises
    ------
    granosc.PluginError
        When the plugin is broken (it raises in a hook, registers something
        malformed or a taken name) or ``name`` is registered already: the
        registry is strict inside this helper whatever
        ``GRANOSC_STRICT_PLUGINS`` says.

    Examples
    --------
    >>> import granosc
    >>> from granosc.symbols import nu
    >>> from granosc.testing import registered
    >>> WALL = granosc.LawSpec(name="doc_wall", summary="a quadratic wall past nu_w, p = k_w (nu - nu_w)^2",
    ...                        parameters=(granosc.Parameter("k_w", "Pa", "stiffness", default=1e5, lower=0.0),
    ...                                    granosc.Parameter("nu_w", "1", "onset", default=0.62,
    ...                                                      lower=0.0, upper=1.0)),
    ...                        pressure=lambda k_w, nu_w: k_w * (nu - nu_w) ** 2,
    ...                        domain=lambda k_w, nu_w: granosc.Domain(lower=nu_w))
    >>> class WallPlugin:
    ...     @granosc.hookimpl
    ...     def granosc_register_laws(self, register):
    ...         register(WALL)
    >>> with registered(WallPlugin(), "doc_wall_plugin") as info:
    ...     print(info.provides["law"], granosc.law("doc_wall").values["nu_w"])
    ['doc_wall'] 0.620000000000000
    >>> "doc_wall" in granosc.get_registry().names("law")
    False
    """
    reg = get_registry()
    strict = reg.strict
    reg.strict = True
    try:
        info = reg.add_plugin(plugin, name, distribution=distribution)
    finally:
        reg.strict = strict
    try:
        yield info
    finally:
        reg.remove_plugin(info.name)


def _module_of(plugin: Any) -> str:
    """The module an entry point would name to load ``plugin``."""
    if isinstance(plugin, str):
        return plugin
    if isinstance(plugin, types.ModuleType):
        return plugin.__name__
    return (plugin if isinstance(plugin, type) else type(plugin)).__module__


def installed_copies(plugin: Any) -> list[str]:
    """Names of the installed entry points (group ``granosc``) that load
    ``plugin``: the copy the registry would load once its distribution is
    installed.

    Parameters
    ----------
    plugin : module, object or str
        A plugin module, a plugin class or instance (matched by the module
        that defines it), or a module name.

    Returns
    -------
    list of str
        Entry-point (plugin) names, sorted; empty when the distribution is
        not installed (its module only importable, from ``PYTHONPATH`` or the
        test's folder).

    Examples
    --------
    >>> from granosc.testing import installed_copies
    >>> installed_copies("a_module_no_distribution_installs")
    []
    """
    module = _module_of(plugin)
    return sorted({ep.name for ep in metadata.entry_points(group=PROJECT) if ep.module == module})


#: The environment variable the registry reads the plugins not to load from.
_DISABLE = "GRANOSC_DISABLE_PLUGINS"


@contextlib.contextmanager
def isolated_registry(*plugins: Any, block: Iterable[str] = ()) -> Iterator[Registry]:
    """A fresh process-wide registry for the length of a ``with`` block,
    without the installed copies of ``plugins``.

    Once a plugin's distribution is installed, its entry point registers the
    plugin's laws when the registry loads, and :func:`registered` of the same
    module would then be a duplicate.  Inside this block the installed copy
    is never imported (it is added to ``GRANOSC_DISABLE_PLUGINS``, which
    subprocesses started in the block inherit too) and leaves no trace in the
    registry, so a test means the same installed or not.  Afterwards the
    environment is restored and the registry reset (the next
    :func:`granosc.get_registry` reloads).

    Parameters
    ----------
    *plugins : module, object or str
        Plugins whose installed entry points to block (see
        :func:`installed_copies`).
    block : iterable of str
        Further plugin (entry-point) or distribution names not to load.

    Yields
    ------
    Registry
        The process-wide registry, loaded.

    Raises
    ------
    granosc.PluginError
        When loading the other plugins fails and the registry is strict
        (``GRANOSC_STRICT_PLUGINS=1``).

    Examples
    --------
    >>> import granosc
    >>> from granosc.testing import isolated_registry
    >>> with isolated_registry(block=["granosc-example-plugin"]) as reg:
    ...     reg is granosc.get_registry(), "cubic" in reg.names("law")
    (True, True)
    """
    names = [n for p in plugins for n in installed_copies(p)] + list(block)
    before = os.environ.get(_DISABLE)
    kept = [x.strip() for x in (before or "").split(",") if x.strip()]
    if names:
        os.environ[_DISABLE] = ",".join(kept + names)
    reset_registry()
    try:
        reg = get_registry()
        for info in reg.plugins():
            # a disabled entry point keeps its name taken: free it for registered()
            if info.status == PluginStatus.DISABLED and (info.name in names or info.distribution in names):
                reg.remove_plugin(info.name)
        yield reg
    finally:
        if before is None:
            os.environ.pop(_DISABLE, None)
        else:
            os.environ[_DISABLE] = before
        reset_registry()


def plugin_fixture(
    plugin: Any = None,
    name: str | None = None,
    *,
    distribution: str = "(test)",
    block: Iterable[str] = (),
    autouse: bool = True,
) -> Callable[..., Any]:
    """The pytest fixture of a plugin's tests, in one line.

    Each test that uses it (every test of the module, with ``autouse``) runs
    in an :func:`isolated_registry` without the installed copy of ``plugin``,
    with ``plugin`` :func:`registered` (strictly) for the length of the test;
    the fixture's value is its :class:`PluginInfo`.  pytest is imported when
    this is called, not when :mod:`granosc.testing` is: granosc does not
    depend on it.

    Parameters
    ----------
    plugin : module or object, optional
        The plugin to register (the module your entry point names).  Without
        it, each test only gets a fresh registry (without ``block``) and the
        fixture's value is ``None``.
    name : str, optional
        Its name in the registry; default the module's ``__name__``.
    distribution : str
        The distribution recorded as its origin; default ``"(test)"``.
    block : iterable of str
        Further plugin or distribution names not to load.
    autouse : bool
        Use it in every test of the module that assigns it (default), or only
        in tests that name it as an argument.

    Returns
    -------
    function
        A pytest fixture; its name is the name you assign it to.

    Raises
    ------
    ModuleNotFoundError
        When pytest is not installed.

    Examples
    --------
    In a test module (or ``conftest.py``) of a plugin whose entry point
    names ``my_laws``::

        import my_laws
        from granosc.testing import plugin_fixture

        plugin = plugin_fixture(my_laws)

        def test_registered(plugin):
            assert plugin.provides["law"] == ["my_law"]

    >>> import types
    >>> from granosc.testing import plugin_fixture
    >>> callable(plugin_fixture(types.ModuleType("my_laws")))
    True
    """
    import pytest  # a test dependency of the plugin, not of granosc

    blocked = tuple(block)

    def fixture() -> Iterator[PluginInfo | None]:
        with isolated_registry(*(() if plugin is None else (plugin,)), block=blocked):
            if plugin is None:
                yield None
                return
            with registered(plugin, name, distribution=distribution) as info:
                yield info

    return pytest.fixture(autouse=autouse)(fixture)


def _bad_values(p) -> list[float]:
    out = []
    if p.lower is not None:
        out.append(p.lower if p.lower_open else p.lower - max(1.0, abs(p.lower)))
    if p.upper is not None:
        out.append(p.upper if p.upper_open else p.upper + max(1.0, abs(p.upper)))
    out.append(float("nan"))
    return out


def _check_values(expr, f, df, xs, width) -> list[str]:
    """Compiled against symbolic values, and the derivative against finite differences."""
    failures = []
    for x in xs:
        exact = complex(expr.evalf(30, subs={symbols.nu: sp.Float(x, 30)}))
        if abs(exact.imag) > 1e-12 * max(1.0, abs(exact.real)) or not math.isfinite(exact.real):
            failures.append(f"pressure at nu = {x:.6g} is not a finite real number ({exact})")
            continue
        got = float(f(x))
        if not math.isclose(got, exact.real, rel_tol=1e-10, abs_tol=1e-12 * max(1.0, abs(exact.real))):
            failures.append(f"compiled pressure {got!r} != symbolic {exact.real!r} at nu = {x:.6g}")
        h = 1e-6 * width
        fd = (float(f(x + h)) - float(f(x - h))) / (2 * h)
        slope = float(df(x))
        scale = max(abs(slope), abs(fd), abs(got) / width, 1e-300)
        if abs(fd - slope) > 1e-5 * scale:
            failures.append(f"dp/dnu = {slope!r} but finite differences give {fd!r} at nu = {x:.6g}")
    return failures


EDGE_MATCH_TOL = 1e-12
"""How close (in ``nu``, dimensionless) a singularity of the pressure must be
to a declared domain edge for :func:`check_law` to take it as that edge's:
the author declared the domain to end there (``kinetic_random``'s pole at
``nu_rcp``), so it is neither a failure nor a :class:`LawWarning`.

Examples
--------
>>> from granosc.testing import EDGE_MATCH_TOL
>>> EDGE_MATCH_TOL
1e-12
"""


def _check_singularities(
    name: str, expr: sp.Expr, dom: Domain, lo: float, hi: float, layer: Layer
) -> tuple[list[str], tuple[float, float]]:
    """Failures for singularities inside the declared domain ``lo < nu < hi``, a
    :class:`LawWarning` for those outside it (or for a law that declares
    none), and the interval the value checks should sample."""
    failures: list[str] = []
    inside = continuous_set_of(expr, lo, hi)
    if isinstance(inside, str):
        warnings.warn(
            LawWarning(
                f"law {name!r}: cannot tell where its pressure is singular ({inside}); "
                "the value checks below still sample it"
            ),
            stacklevel=3,
        )
        return failures, (lo, hi)
    points = ", ".join(x.text() for x in inside.singularities)
    if dom.edges and not inside.regular:
        what = f"has {points}" if points else "is nowhere finite and real"
        failures.append(f"pressure {what} inside its declared domain {dom.text()}; declare a domain that ends there")
        return failures, (lo, hi)
    if not dom.edges:
        if inside.regular:
            return failures, (lo, hi)
        x0 = as_value(layer.values.get("nu0")) if layer.values.get("nu0") is not None else None
        piece = inside.piece_at(x0) if x0 is not None else None
        if piece is None:
            failures.append(
                f"pressure has {points} and is not finite and real at the layer's nu0 = {x0}; declare its domain"
            )
            return failures, (lo, hi)
        warnings.warn(
            LawWarning(
                f"law {name!r} declares no domain and its pressure has {points} inside 0 < nu < 1: a model acts on "
                f"{piece.text()}, the piece that holds nu0 (= {x0:g} here); declare a domain that ends there"
            ),
            stacklevel=3,
        )
        return failures, (piece.lower, piece.upper)
    whole = continuous_set_of(expr, 0.0, 1.0)
    if not isinstance(whole, str):
        edges = [v for v in (lo, hi) if 0.0 < v < 1.0]
        away = [x for x in whole.singularities if all(abs(x.nu - e) > EDGE_MATCH_TOL for e in edges)]
        if away:
            warnings.warn(
                LawWarning(
                    f"law {name!r}: its pressure has {', '.join(x.text() for x in away)} inside 0 < nu < 1, "
                    f"outside its declared domain {dom.text()}"
                ),
                stacklevel=3,
            )
    return failures, (lo, hi)


def check_law(
    spec: LawSpec, construction: str | None = None, *, layer: Layer = TEST_LAYER, samples: int = 25, **values: Any
) -> None:
    """Check that a law behaves as granosc expects: the conformance check
    every law plugin runs in its own tests.

    The law is made with ``values``, the ``layer`` is put in, and then: the
    compiled pressure equals the symbolic one (relative 1e-10) at ``samples``
    volume fractions inside the domain; ``dp/dnu`` matches centred finite
    differences (relative 1e-5); the law adds nothing just outside an
    ``outside="zero"`` domain; the pressure has no pole or branch point and
    is real inside its declared domain (found symbolically, as the model
    does); every construction's pressure has the dimension of a pressure,
    from the units of its parameters and the layer, as registration
    requires (:func:`granosc.plugin.validation.dimension_errors`); and values
    just outside every parameter's range, and NaN, are rejected with
    :class:`granosc.ParameterError`.

    Parameters
    ----------
    spec : LawSpec
        The law to check.
    construction : str, optional
        Which construction (default: chosen from ``values``, as
        :meth:`LawSpec.make` does).
    layer : Layer
        Layer quantities to put in (default :data:`TEST_LAYER`; SI units).
    samples : int
        Volume fractions tried inside the domain (default 25).
    **values
        Parameter values in SI units (Pa for a pressure scale, N/m for a
        stiffness, 1 for a volume fraction) for those without defaults.

    Raises
    ------
    AssertionError
        Listing every check that failed, one per line.
    granosc.ParameterError
        When ``values`` themselves are out of range or one is missing.

    Warns
    -----
    LawWarning
        For singularities of the pressure inside ``0 < nu < 1`` outside its
        declared domain, or anywhere there when it declares none.

    Examples
    --------
    >>> import granosc
    >>> from granosc.testing import check_law
    >>> chain = granosc.get_registry().law_spec("linear_contact")
    >>> check_law(chain, K=410.92, nu_star=0.6009)          # K in N/m: passes silently
    >>> import sympy as sp
    >>> root = granosc.LawSpec(name="root_wall", summary="not real below nu = 0.7, yet declared from 0.5",
    ...                        parameters=(granosc.Parameter("A", "Pa", "pressure scale", default=1e3, lower=0.0),),
    ...                        pressure=lambda A: A * sp.sqrt(granosc.symbols.nu - sp.Rational(7, 10)),
    ...                        domain=lambda A: granosc.Domain(lower=0.5))
    >>> try:
    ...     check_law(root)
    ... except AssertionError as exc:
    ...     print(str(exc).splitlines()[0])
    law 'root_wall' (default) fails conformance:
    """
    failures: list[str] = list(dimension_errors(spec))
    law = spec.make(construction, **values)
    c = law.construction
    layer_sub = {symbols.LAYER_SYMBOLS[k]: v for k, v in layer.values.items()}
    expr = law.pressure.xreplace(layer_sub)
    stray = expr.free_symbols - {symbols.nu}
    if stray:
        raise AssertionError(
            f"{spec.name}: pressure still has symbols {sorted(map(str, stray))} "
            "after putting in the parameters and the layer"
        )
    dom = law.domain
    # the edges are sympy numbers once a Domain is made (sp.S only tells the type checker so)
    lower = as_value(sp.S(dom.lower).xreplace(layer_sub)) if dom.lower is not None else 0.0
    upper = as_value(sp.S(dom.upper).xreplace(layer_sub)) if dom.upper is not None else 1.0
    if lower is None or upper is None:
        raise AssertionError(
            f"{spec.name}: the domain {dom.text()} has an edge that is not a number once the "
            "parameters and the layer are put in"
        )
    lo, hi = max(lower, 0.0), min(upper, 1.0)
    if not lo < hi:
        raise AssertionError(f"{spec.name}: the domain {dom.text()} is empty inside 0 < nu < 1")
    failures_found, (lo, hi) = _check_singularities(spec.name, expr, dom, lo, hi, layer)
    failures += failures_found
    f = compile_expression(expr)
    df = compile_expression(sp.diff(expr, symbols.nu))
    width = hi - lo
    xs = np.linspace(lo + 0.02 * width, hi - 0.02 * width, samples)
    with np.errstate(all="ignore"):  # failures are reported below, not as warnings
        failures += _check_values(expr, f, df, xs, width)
    if dom.outside == "zero" and dom.edges:
        from .model import Term

        term = Term(
            law=law,
            pressure=expr,
            domain=Domain(
                lower=None if dom.lower is None else sp.S(dom.lower).xreplace(layer_sub),
                upper=None if dom.upper is None else sp.S(dom.upper).xreplace(layer_sub),
            ),
        )
        pw = term.piecewise()
        outside = [x for x in (lo - 0.01, hi + 0.01) if 0 < x < 1 and not (lo <= x < hi)]
        for x in outside:
            v = float(pw.xreplace({symbols.nu: sp.Float(x)}))
            if v != 0.0:
                failures.append(f"law contributes {v!r} Pa at nu = {x:.6g}, outside its domain {dom.text()}")
    given = dict(law.values)
    for p in c.parameters:
        for bad in _bad_values(p):
            trial: Mapping[str, Any] = {**{k: float(v) for k, v in given.items()}, p.name: bad}
            try:
                spec.make(c.name, **trial)
            except GranoscError:
                continue
            failures.append(f"{p.name} = {bad!r} was accepted, outside {p.range_text()}")
    if failures:
        raise AssertionError(f"law {spec.name!r} ({c.name}) fails conformance:\n  " + "\n  ".join(failures))
