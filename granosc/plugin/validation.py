"""Validation of what plugins register: laws, relations and scenarios.

Each validator receives the item and a ``who`` naming the plugin and its
distribution, and raises :class:`~granosc.PluginError` with one line saying
what is malformed.  A law is built once with symbols (and once with its
defaults, where it has them), so that a broken builder is caught at
registration and not at the first model that uses it.
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable
from typing import Any

import sympy as sp

from .. import symbols
from ..dimensions import DimensionError, dimension_of, unit_dimension
from ..errors import GranoscError, PluginError
from ..laws import LAYER_PARAMETERS, Construction, Domain, LawSpec, Relation, Scenario
from ..units import QUANTITY_NAMES

__all__ = ["RESERVED", "VALIDATORS", "dimension_errors"]

_ALLOWED = {symbols.nu} | set(symbols.LAYER_SYMBOLS.values())


def _check_expression(expr: Any, what: str, allowed: set[sp.Symbol]) -> None:
    if not isinstance(expr, sp.Expr):
        raise PluginError(f"{what} is {type(expr).__name__}, expected a sympy expression")
    stray = expr.free_symbols - allowed
    if stray:
        names = ", ".join(sorted(str(x) for x in stray))
        raise PluginError(f"{what} uses symbols that are neither nu, its parameters nor layer quantities: {names}")


#: Names a law parameter must not take: they are the state and the layer.
RESERVED = {symbols.nu.name, symbols.nu1.name, symbols.w.name, symbols.t.name, symbols.s.name} | set(symbols.LAYER_SYMBOLS)


def _validate_law(spec: LawSpec, who: str) -> None:
    if not spec.constructions:
        raise PluginError(f"{who}: law {spec.name!r} has no pressure and no constructions")
    for c in spec.constructions:
        what = f"{who}: law {spec.name!r} construction {c.name!r}"
        clash = sorted(set(c.parameter_names) & RESERVED)
        if clash:
            raise PluginError(f"{what}: parameter name {clash[0]!r} is reserved for the state or the layer "
                              f"({', '.join(sorted(RESERVED))})")
        for k, unit in dict(c.derived_units).items():
            if unit not in QUANTITY_NAMES:
                raise PluginError(f"{what}: derived {k} has unit {unit!r}; use one of {', '.join(QUANTITY_NAMES)}")
        params = c.symbols()
        allowed = _ALLOWED | set(params.values())
        try:
            expr = sp.sympify(c.pressure(**params))
            dom = c.domain(**params) if c.domain is not None else Domain()
            derived = c.derived(**params) if c.derived is not None else {}
        except Exception as exc:
            raise PluginError(f"{what} failed to build: {type(exc).__name__}: {exc}") from None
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
        if all(p.default is not None for p in c.parameters):
            try:
                spec.make(c.name)
            except GranoscError as exc:
                raise PluginError(f"{what}: its defaults are not valid: {exc}") from None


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
            return (f"{what}: {name} {expr} has the dimension of {found.text()}, expected "
                    f"{QUANTITY_NAMES[unit]} ({unit}); parameter units: {given}")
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
        raise PluginError(f"{what} provides {rel.quantity!r}, which is not a layer quantity "
                          f"({', '.join(symbols.LAYER_SYMBOLS)})")


def _validate_scenario(sc: Scenario, who: str) -> None:
    if not isinstance(sc.text, str):
        raise PluginError(f"{who}: scenario {sc.name!r} text is not a string")
    if sc.claims is not None and not callable(sc.claims):
        raise PluginError(f"{who}: scenario {sc.name!r} claims is {type(sc.claims).__name__}, expected a function "
                          "of the experiment result")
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
