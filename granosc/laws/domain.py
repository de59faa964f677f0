"""Domains: where a law acts on the volume-fraction axis, and what it does outside."""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import sympy as sp

from .. import symbols
from ..errors import ParameterError, clip
from ..kinds import Kind
from .parameter import Value, _fmt, as_value, exact_number

__all__ = ["Domain", "Outside"]


class Outside(Kind):
    """What a law does outside its domain.

    Examples
    --------
    >>> Outside("zero") is Outside.ZERO
    True
    >>> str(Outside.UNDEFINED)
    'undefined'
    """

    #: It switches off (a force-chain law below ``nu_star`` adds nothing).
    ZERO = "zero"
    #: It is not defined there (a branch law that diverges at close packing).
    UNDEFINED = "undefined"


@dataclass(frozen=True)
class Domain:
    """Where a law acts: ``lower <= nu < upper``.

    Parameters
    ----------
    lower, upper : sympy expression or float, optional
        Edges in volume fraction (``None``: unbounded on that side, i.e. the
        physical range ``0 < nu < 1`` bounds it).
    outside : {"zero", "undefined"}
        ``"zero"``: the law switches off outside (a force-chain law below
        ``nu_star`` adds nothing); the model is continuous or has a kink at
        the edge.  ``"undefined"``: the law is not defined outside (a
        branch law that diverges at close packing); the state must stay inside.

    Raises
    ------
    granosc.ParameterError
        ``outside`` is neither, or an edge is not a finite number or a sympy
        expression.

    Examples
    --------
    >>> Domain(lower=0.6).text()
    'nu >= 0.6 (zero outside)'
    >>> Domain(upper=0.64, outside="undefined").text()
    'nu < 0.64 (undefined outside)'
    """

    lower: Value | None = None
    upper: Value | None = None
    outside: Outside = Outside.ZERO

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "outside", Outside(self.outside))
        except ValueError:
            raise ParameterError(f"domain outside must be 'zero' or 'undefined', not {self.outside!r}") from None
        for side in ("lower", "upper"):
            v = getattr(self, side)
            if v is not None and not isinstance(v, sp.Expr):
                object.__setattr__(self, side, _edge_value(v, side))

    @property
    def edges(self) -> tuple[tuple[str, sp.Expr], ...]:
        """The finite edges as ``(side, value)`` pairs, volume fractions.

        Examples
        --------
        >>> Domain(lower=0.6).edges
        (('lower', 0.600000000000000),)
        """
        return tuple((side, getattr(self, side)) for side in ("lower", "upper") if getattr(self, side) is not None)

    def condition(self, x: sp.Expr = symbols.nu) -> sp.Basic:
        """The sympy condition of being inside.

        Parameters
        ----------
        x : sympy expression, optional
            The volume fraction tested (default ``nu``), dimensionless.

        Returns
        -------
        sympy boolean
            ``lower <= x < upper`` (``True`` without edges).

        Examples
        --------
        >>> Domain(lower=0.6, upper=0.7).condition()
        (nu >= 0.6) & (nu < 0.7)
        """
        cond: sp.Basic = sp.true
        if self.lower is not None:
            cond = sp.And(cond, x >= self.lower)
        if self.upper is not None:
            cond = sp.And(cond, x < self.upper)
        return cond

    def text(self) -> str:
        """``nu >= nu_star`` style description, with what the law does outside.

        Examples
        --------
        >>> Domain().text()
        'everywhere (0 < nu < 1)'
        >>> Domain(lower=0.6, upper=0.7).text()
        'nu >= 0.6 and nu < 0.7 (zero outside)'
        """
        parts = []
        if self.lower is not None:
            parts.append(f"nu >= {_short(self.lower)}")
        if self.upper is not None:
            parts.append(f"nu < {_short(self.upper)}")
        if not parts:
            return "everywhere (0 < nu < 1)"
        text = " and ".join(parts)
        if self.outside == "undefined":
            text += " (undefined outside)"
        else:
            text += " (zero outside)"
        return text

    def to_dict(self) -> dict[str, Any]:
        """The domain as plain data for JSON: edges as floats (or their
        expressions as text, ``None`` when unbounded), ``outside`` and the text.

        Examples
        --------
        >>> Domain(lower=0.6).to_dict()
        {'lower': 0.6, 'upper': None, 'outside': 'zero', 'text': 'nu >= 0.6 (zero outside)'}
        """

        def conv(v):
            if v is None:
                return None
            f = as_value(v)
            return f if f is not None else str(v)

        return {"lower": conv(self.lower), "upper": conv(self.upper), "outside": self.outside, "text": self.text()}


def _edge_value(v: Any, side: str) -> sp.Expr:
    """A domain edge given as a number: exact for an ``int`` or ``Fraction``."""
    if isinstance(v, (int, float, Fraction)) and not isinstance(v, bool):
        if not math.isfinite(v):
            raise ParameterError(f"domain {side} edge = {v!r}: expected a finite volume fraction")
        return exact_number(v)
    raise ParameterError(
        f"domain {side} edge = {clip(repr(v))}: expected a number or a sympy expression in the "
        f"parameters, got {type(v).__name__}"
    )


def _short(x: sp.Expr) -> str:
    f = as_value(x)
    return _fmt(f) if f is not None else str(x)
