"""Helpers for testing granosc plugins.

``registered(plugin)``
    registers a plugin object in the process-wide registry for the length of
    a ``with`` block (strictly: a broken plugin raises), then removes it.

``check_law(spec, **values)``
    the conformance check every law plugin can run in its own tests: the
    compiled pressure equals the symbolic one, its derivative matches finite
    differences, it vanishes outside a switching domain, it is finite, real
    and continuous inside its declared domain (no pole, no branch point:
    found symbolically), and out-of-range parameter values are rejected.
    Raises ``AssertionError`` listing every failure; warns with
    :class:`LawWarning` about singularities inside ``0 < nu < 1`` that its
    declared domain leaves out, or that a law declaring no domain has.

``LawWarning``
    the warning ``check_law`` gives for what is legal but worth a look.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
import sympy as sp

from . import symbols
from .errors import GranoscError
from .laws import Domain, LawSpec, as_value
from .model.layer import Layer
from .model.terms import continuous_set_of
from .numeric.compile import compile_expression
from .plugin.registry import PluginInfo, get_registry

__all__ = ["registered", "check_law", "LawWarning", "TEST_LAYER"]

#: A layer like the paper's fig. 6 flow, with every quantity given, so that
#: law checks do not depend on relations.
TEST_LAYER = Layer(d=0.4e-3, rho_s=2500.0, g=9.81, phi=math.radians(17.5), H0=0.016, nu0=0.6,
                   T0=1.92308e-5, p0=112.2)


class LawWarning(UserWarning):
    """A law passes :func:`check_law` but has something worth a look: its
    pressure is singular (a pole, a branch point, not real) inside
    ``0 < nu < 1`` away from its declared domain, or singular there and no
    domain declared (granosc then acts on the piece that holds ``nu0``, see
    :mod:`granosc.model.singularities`), or sympy cannot tell where it is
    singular.  Declare a domain that ends at the singularity to silence it."""


@contextlib.contextmanager
def registered(plugin: Any, name: str | None = None, *, distribution: str = "(test)") -> Iterator[PluginInfo]:
    """Register ``plugin`` for the length of the block; raise if it is broken."""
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


#: A singularity this close (in nu) to a declared edge is that edge's: the
#: author declared the domain to end there (kinetic_random at nu_rcp).
EDGE_MATCH_TOL = 1e-12


def _check_singularities(name: str, expr: sp.Expr, dom: Domain, lo: float, hi: float,
                         layer: Layer) -> tuple[list[str], tuple[float, float]]:
    """Failures for singularities inside the declared domain ``lo < nu < hi``, a
    :class:`LawWarning` for those outside it (or for a law that declares
    none), and the interval the value checks should sample."""
    failures: list[str] = []
    inside = continuous_set_of(expr, lo, hi)
    if isinstance(inside, str):
        warnings.warn(LawWarning(f"law {name!r}: cannot tell where its pressure is singular ({inside}); "
                                 "the value checks below still sample it"), stacklevel=3)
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
            failures.append(f"pressure has {points} and is not finite and real at the layer's nu0 = {x0}; "
                            "declare its domain")
            return failures, (lo, hi)
        warnings.warn(LawWarning(
            f"law {name!r} declares no domain and its pressure has {points} inside 0 < nu < 1: a model acts on "
            f"{piece.text()}, the piece that holds nu0 (= {x0:g} here); declare a domain that ends there"),
            stacklevel=3)
        return failures, (piece.lower, piece.upper)
    whole = continuous_set_of(expr, 0.0, 1.0)
    if not isinstance(whole, str):
        edges = [v for v in (lo, hi) if 0.0 < v < 1.0]
        away = [x for x in whole.singularities if all(abs(x.nu - e) > EDGE_MATCH_TOL for e in edges)]
        if away:
            warnings.warn(LawWarning(
                f"law {name!r}: its pressure has {', '.join(x.text() for x in away)} inside 0 < nu < 1, "
                f"outside its declared domain {dom.text()}"), stacklevel=3)
    return failures, (lo, hi)


def check_law(spec: LawSpec, construction: str | None = None, *, layer: Layer = TEST_LAYER,
              samples: int = 25, **values: Any) -> None:
    """Check that a law behaves as granosc expects.

    Parameters
    ----------
    spec : LawSpec
        The law to check.
    construction : str, optional
        Which construction (default: chosen from ``values``).
    layer : Layer
        Layer quantities to put in (default :data:`TEST_LAYER`).
    samples : int
        Volume fractions tried inside the domain.
    **values
        Parameter values (SI) for those without defaults.

    Raises
    ------
    AssertionError
        Listing every check that failed.

    Warns
    -----
    LawWarning
        For singularities of the pressure inside ``0 < nu < 1`` outside its
        declared domain, or anywhere there when it declares none.
    """
    failures: list[str] = []
    law = spec.make(construction, **values)
    c = law.construction
    layer_sub = {symbols.LAYER_SYMBOLS[k]: v for k, v in layer.values.items()}
    expr = law.pressure.xreplace(layer_sub)
    stray = expr.free_symbols - {symbols.nu}
    if stray:
        raise AssertionError(f"{spec.name}: pressure still has symbols {sorted(map(str, stray))} "
                             "after putting in the parameters and the layer")
    dom = law.domain
    lo = as_value(dom.lower.xreplace(layer_sub)) if dom.lower is not None else 0.0
    hi = as_value(dom.upper.xreplace(layer_sub)) if dom.upper is not None else 1.0
    lo, hi = max(lo, 0.0), min(hi, 1.0)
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

        term = Term(law=law, pressure=expr, domain=Domain(
            lower=None if dom.lower is None else dom.lower.xreplace(layer_sub),
            upper=None if dom.upper is None else dom.upper.xreplace(layer_sub)))
        pw = term.piecewise()
        outside = [x for x in (lo - 0.01, hi + 0.01) if 0 < x < 1 and not (lo <= x < hi)]
        for x in outside:
            v = float(pw.xreplace({symbols.nu: sp.Float(x)}))
            if v != 0.0:
                failures.append(f"law contributes {v!r} Pa at nu = {x:.6g}, outside its domain {dom.text()}")
    given = {k: v for k, v in law.values.items()}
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
