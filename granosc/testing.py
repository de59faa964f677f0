"""Helpers for testing granosc plugins.

``registered(plugin)``
    registers a plugin object in the process-wide registry for the length of
    a ``with`` block (strictly: a broken plugin raises), then removes it.

``check_law(spec, **values)``
    the conformance check every law plugin can run in its own tests: the
    compiled pressure equals the symbolic one, its derivative matches finite
    differences, it vanishes outside a switching domain, and out-of-range
    parameter values are rejected.  Raises ``AssertionError`` listing every
    failure.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
import sympy as sp

from . import symbols
from .errors import GranoscError
from .laws import Domain, LawSpec, as_value
from .model.layer import Layer
from .numeric.compile import compile_expression
from .plugin.registry import PluginInfo, get_registry

__all__ = ["registered", "check_law", "TEST_LAYER"]

#: A layer like the paper's fig. 6 flow, with every quantity given, so that
#: law checks do not depend on relations.
TEST_LAYER = Layer(d=0.4e-3, rho_s=2500.0, g=9.81, phi=math.radians(17.5), H0=0.016, nu0=0.6,
                   T0=1.92308e-5, p0=112.2)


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
    f = compile_expression(expr)
    df = compile_expression(sp.diff(expr, symbols.nu))
    width = hi - lo
    xs = np.linspace(lo + 0.02 * width, hi - 0.02 * width, samples)
    with np.errstate(all="ignore"):  # failures are reported below, not as warnings
        failures += _check_values(expr, f, df, xs, width)
    if dom.outside == "zero" and dom.edges:
        from .model.model import Term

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
