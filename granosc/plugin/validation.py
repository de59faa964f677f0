"""Validation of what plugins register: laws, relations and scenarios.

Each validator receives the item and a ``who`` naming the plugin and its
distribution, and raises :class:`~granosc.PluginError` with one line saying
what is malformed.  A law is built once with symbols (and once with its
defaults, where it has them), so that a broken builder is caught at
registration and not at the first model that uses it.

The checks of what a law built (its expressions' symbols and dimensions:
0.02-0.1 s of sympy for the cubic, at every process start) are a function of
what it built, and their outcome is kept in granosc's on-disk cache
(:mod:`granosc.cache`, namespace :data:`VALIDATION_CACHE`) when they pass,
never when they fail.  The key (:func:`_law_key`) is the law's full
definition: each construction's name, its parameters (name, unit, symbol
with its assumptions), its derived units, and the exact trees of its
pressure, its domain's edges and its derived quantities
(:func:`granosc.cache.expression_key`); granosc's and sympy's versions and
the content of granosc's modules that judge them; and the entry is a miss
once a file holding the law's builders changes.  The law is still built, its
names and units checked and its defaults made every time, so every error is
raised as it was, in the same order; ``GRANOSC_NO_CACHE=1`` checks everything
every time.
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
import time
import tomllib
from collections.abc import Callable
from typing import Any

import sympy as sp

from .. import cache, symbols
from ..dimensions import DimensionError, dimension_of, unit_dimension
from ..errors import GranoscError, PluginError
from ..laws import LAYER_PARAMETERS, Construction, Domain, LawSpec, Relation, Scenario
from ..units import QUANTITY_NAMES
from .environment import granosc_version

__all__ = ["RESERVED", "VALIDATORS", "VALIDATION_CACHE", "VALIDATION_FORMAT", "dimension_errors"]

#: When granosc's checks were read (ns): an outcome is not stored when a file it depends on changed since.
_LOADED_NS = time.time_ns()

VALIDATION_CACHE = "law_validation"
"""The on-disk cache namespace of the laws that passed the checks of what they built.

Examples
--------
>>> from granosc.plugin.validation import VALIDATION_CACHE
>>> VALIDATION_CACHE
'law_validation'
"""

VALIDATION_FORMAT = 1
"""The layout of a validation's key: a granosc that keys or checks otherwise
changes it, and never reads an older outcome.

Examples
--------
>>> from granosc.plugin.validation import VALIDATION_FORMAT
>>> VALIDATION_FORMAT
1
"""

#: granosc's modules whose code judges what a law built (their content is part of each key); also every
#: module of granosc.laws.
_JUDGES = ("granosc.plugin.validation", "granosc.dimensions", "granosc.units", "granosc.symbols", "granosc.kinds")

#: The one value stored: the checks passed (a failure is never stored).
_PASSED = "passed"

_ALLOWED = {symbols.nu} | set(symbols.LAYER_SYMBOLS.values())


def _check_expression(expr: Any, what: str, allowed: set[sp.Symbol]) -> None:
    if not isinstance(expr, sp.Expr):
        raise PluginError(f"{what} is {type(expr).__name__}, expected a sympy expression")
    stray = expr.free_symbols - allowed
    if stray:
        names = ", ".join(sorted(str(x) for x in stray))
        raise PluginError(f"{what} uses symbols that are neither nu, its parameters nor layer quantities: {names}")


#: Names a law parameter must not take: they are the state and the layer.
RESERVED = {symbols.nu.name, symbols.nu1.name, symbols.w.name, symbols.t.name, symbols.s.name} | set(
    symbols.LAYER_SYMBOLS
)


def _build(c: Construction) -> tuple[Any, Any, Any] | Exception:
    """What construction ``c`` builds with its symbols: its pressure, domain
    and derived quantities, or the exception a builder raised."""
    params = c.symbols()
    try:
        expr = sp.sympify(c.pressure(**params))
        dom = c.domain(**params) if c.domain is not None else Domain()
        derived = c.derived(**params) if c.derived is not None else {}
    except Exception as exc:
        return exc
    return expr, dom, derived


def _validate_law(spec: LawSpec, who: str) -> None:
    if not spec.constructions:
        raise PluginError(f"{who}: law {spec.name!r} has no pressure and no constructions")
    built = [_build(c) for c in spec.constructions]
    keyed = _law_key(spec, built)
    passed = keyed is not None and cache.read(VALIDATION_CACHE, keyed[0]) == _PASSED
    for c, made in zip(spec.constructions, built, strict=True):
        what = f"{who}: law {spec.name!r} construction {c.name!r}"
        clash = sorted(set(c.parameter_names) & RESERVED)
        if clash:
            raise PluginError(
                f"{what}: parameter name {clash[0]!r} is reserved for the state or the layer "
                f"({', '.join(sorted(RESERVED))})"
            )
        for k, unit in dict(c.derived_units).items():
            if unit not in QUANTITY_NAMES:
                raise PluginError(f"{what}: derived {k} has unit {unit!r}; use one of {', '.join(QUANTITY_NAMES)}")
        if isinstance(made, Exception):
            raise PluginError(f"{what} failed to build: {type(made).__name__}: {made}") from None
        if not passed:  # checks of what it built: a pure function of the key, known to pass on a hit
            _check_built(c, *made, what)
        if all(p.default is not None for p in c.parameters):
            try:
                spec.make(c.name)
            except GranoscError as exc:
                raise PluginError(f"{what}: its defaults are not valid: {exc}") from None
    if keyed is not None and not passed:
        cache.write(VALIDATION_CACHE, keyed[0], _PASSED, files=[(f, True) for f in keyed[1]], since=_LOADED_NS)


def _check_built(c: Construction, expr: Any, dom: Any, derived: Any, what: str) -> None:
    """The checks of what construction ``c`` built with its symbols: only ``nu``, its parameters and layer
    quantities appear, the domain is a Domain, and every dimension is right."""
    allowed = _ALLOWED | set(c.symbols().values())
    _check_expression(expr, f"{what}: pressure", allowed)
    if not isinstance(dom, Domain):
        raise PluginError(f"{what}: domain is {type(dom).__name__}, expected granosc.Domain")
    for side, edge in dom.edges:
        _check_expression(edge, f"{what}: domain {side} edge", allowed - {symbols.nu})
    for k, v in dict(derived).items():
        _check_expression(sp.sympify(v), f"{what}: derived {k}", allowed - {symbols.nu})
    problem = _dimension_error(c, expr, dom, derived, what)
    if problem is not None:
        raise PluginError(problem)


@functools.lru_cache(maxsize=1)
def _judges() -> dict[str, Any]:
    """What judges a law besides its definition: granosc's and sympy's versions, and granosc's modules
    that check it (:data:`_JUDGES` and granosc.laws), each with its file's SHA-256.  Read once per
    process, as the code that runs was read once."""
    names = sorted({*_JUDGES, *(m for m in sys.modules if m == "granosc.laws" or m.startswith("granosc.laws."))})
    modules = []
    for name in names:
        path = getattr(sys.modules.get(name), "__file__", None)
        assert path is not None, name  # granosc's own modules, imported and from files
        with open(path, "rb") as fh:  # granosc's own modules, present: an error here is a broken install
            modules.append([name, hashlib.sha256(fh.read()).hexdigest()])
    return {"granosc": granosc_version(), "sympy": sp.__version__, "modules": modules}


def _sources(spec: LawSpec) -> list[str] | None:
    """The files holding the code of the law's builders (pressure, domain, derived, check), or None when
    one is not a function read from a file (a builtin, a partial, a doctest's or notebook's lambda)."""
    files = set()
    for c in spec.constructions:
        for builder in (c.pressure, c.domain, c.derived, c.check):
            if builder is None:
                continue
            name = getattr(getattr(builder, "__code__", None), "co_filename", None)
            if not isinstance(name, str) or not os.path.isfile(name):
                return None
            files.add(os.path.abspath(name))
    return sorted(files)


def _law_key(spec: LawSpec, built: list) -> tuple[dict[str, Any], list[str]] | None:
    """The key material of the checks of what ``spec`` built (see the module's docstring), and the files
    of its builders; None when the cache is off, something failed to build or is not a Domain, or
    an expression has no exact key: then every check runs, as without a cache."""
    try:
        if not cache.enabled():
            return None
    except GranoscError:  # GRANOSC_NO_CACHE neither on nor off: the commands that read it say so; here, no cache
        return None
    files = _sources(spec)
    if files is None or any(isinstance(made, Exception) or not isinstance(made[1], Domain) for made in built):
        return None
    key = cache.expression_key
    constructions = []
    try:
        for c, (expr, dom, derived) in zip(spec.constructions, built, strict=True):
            constructions.append(
                {
                    "name": c.name,
                    "parameters": [[p.name, p.unit, key(p.symbol)] for p in c.parameters],
                    "derived_units": sorted([repr(k), repr(v)] for k, v in dict(c.derived_units).items()),
                    "pressure": key(expr),
                    "domain": [str(dom.outside), [[side, key(edge)] for side, edge in dom.edges]],
                    "derived": [[repr(k), key(v)] for k, v in dict(derived).items()],  # repr: 1 and '1' differ
                }
            )
    except Exception:  # no exact key (a Dummy, a foreign class, derived values that are not a mapping): no cache
        return None
    material = {"format": VALIDATION_FORMAT, "judges": _judges(), "law": spec.name, "constructions": constructions}
    return material, files


#: The SI unit of each symbol a law may use besides its own parameters.
_LAYER_UNITS = {symbols.nu: "1", **{symbols.LAYER_SYMBOLS[k]: p.unit for k, p in LAYER_PARAMETERS.items()}}


def _dimension_error(c: Construction, pressure: sp.Expr, dom: Domain, derived: dict, what: str) -> str | None:
    """What is dimensionally wrong with one construction, in one line, or
    ``None``: the pressure must be a pressure, the edges volume fractions,
    each derived quantity of its declared unit."""
    units = {**_LAYER_UNITS, **{p.symbol: p.unit for p in c.parameters}}
    given = ", ".join(f"{p.name} {p.unit}" for p in c.parameters) or "none"
    checks = [(pressure, "Pa", "pressure")]
    checks += [(edge, "1", f"domain {side} edge") for side, edge in dom.edges]
    checks += [(sp.sympify(v), dict(c.derived_units).get(k, "1"), f"derived {k}") for k, v in dict(derived).items()]
    for expr, unit, name in checks:
        try:
            found = dimension_of(expr, units, f"{what}: {name}")
        except DimensionError as exc:
            return f"{exc}; parameter units: {given}"
        if found != unit_dimension(unit):
            return (
                f"{what}: {name} {expr} has the dimension of {found.text()}, expected "
                f"{QUANTITY_NAMES[unit]} ({unit}); parameter units: {given}"
            )
    return None


def dimension_errors(spec: LawSpec) -> list[str]:
    """Each construction of ``spec`` whose pressure is not a pressure (or
    whose edges are not volume fractions, or derived quantities not of
    their declared units), one line each: what registration refuses.

    Parameters
    ----------
    spec : LawSpec
        The law, as a plugin registers it.

    Returns
    -------
    list of str
        Empty when every construction is dimensionally right.

    Examples
    --------
    >>> import granosc
    >>> from granosc.symbols import T0, nu
    >>> wrong = granosc.LawSpec(name="t_nu", summary="T0 nu", pressure=lambda: T0 * nu)
    >>> print(dimension_errors(wrong)[0])  # doctest: +ELLIPSIS
    law 't_nu' construction 'default': pressure T0*nu has the dimension of a granular temperature (m^2/s^2), ...
    """
    out = []
    for c in spec.constructions:
        params = c.symbols()
        what = f"law {spec.name!r} construction {c.name!r}"
        try:
            expr = sp.sympify(c.pressure(**params))
            dom = c.domain(**params) if c.domain is not None else Domain()
            derived = c.derived(**params) if c.derived is not None else {}
        except Exception as exc:
            out.append(f"{what} failed to build: {type(exc).__name__}: {exc}")
            continue
        problem = _dimension_error(c, expr, dom, derived, what)
        if problem is not None:
            out.append(problem)
    return out


def _validate_relation(rel: Relation, who: str) -> None:
    what = f"{who}: relation {rel.name!r}"
    allowed = {p.symbol for p in rel.parameters}
    try:
        expr = rel.expression()
    except Exception as exc:
        raise PluginError(f"{what} failed to build: {type(exc).__name__}: {exc}") from None
    _check_expression(expr, what, allowed)
    if rel.provides and rel.quantity not in symbols.LAYER_SYMBOLS:
        raise PluginError(
            f"{what} provides {rel.quantity!r}, which is not a layer quantity ({', '.join(symbols.LAYER_SYMBOLS)})"
        )


def _validate_scenario(sc: Scenario, who: str) -> None:
    if not isinstance(sc.text, str):
        raise PluginError(f"{who}: scenario {sc.name!r} text is not a string")
    if sc.claims is not None and not callable(sc.claims):
        raise PluginError(
            f"{who}: scenario {sc.name!r} claims is {type(sc.claims).__name__}, expected a function "
            "of the experiment result"
        )
    try:
        tomllib.loads(sc.text)
    except tomllib.TOMLDecodeError as exc:
        raise PluginError(f"{who}: scenario {sc.name!r} is not valid TOML: {exc}") from None


#: The check run on each kind of item a plugin registers.
VALIDATORS: dict[str, Callable[[Any, str], None]] = {
    "law": _validate_law,
    "relation": _validate_relation,
    "scenario": _validate_scenario,
}
