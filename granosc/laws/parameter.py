"""Parameters of laws and relations: name, SI unit, description, default and valid range."""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, TypeAlias

import sympy as sp

from .. import symbols
from ..errors import ParameterError, clip
from ..units import QUANTITY_NAMES, parse_number

__all__ = ["Parameter", "Value", "as_value", "exact_number"]

Value: TypeAlias = float | sp.Expr
"""A parameter's value: a number (SI) or a sympy expression, symbolic or exact.

Examples
--------
>>> import sympy as sp
>>> isinstance(0.6, Value), isinstance(sp.Rational(3, 5), Value)
(True, True)
"""


def _fmt(x: float) -> str:
    return f"{x:.6g}"


@dataclass(frozen=True)
class Parameter:
    """One parameter of a law or relation.

    Parameters
    ----------
    name : str
        Name as in the paper (``nu_a``, ``C1``, ``K``, ``nu_star``); also the
        name of its sympy symbol and its key in a model file.
    unit : str
        SI unit, ``"1"`` for dimensionless (see :data:`granosc.units.QUANTITY_NAMES`).
    description : str
        What it is, in the field's words.
    default : float, optional
        Value used when none is given; ``None`` makes the parameter required.
    lower, upper : float, optional
        Bounds of the valid range; ``None`` for no bound.
    lower_open, upper_open : bool
        Whether the bounds are excluded (default) or included.
    shared : bool
        Whether the parameter is one physical quantity wherever a law
        declares it shared (the chain onset ``nu_star`` of the force-chain
        laws): in a model, the laws that leave it symbolic share one sympy
        symbol, and their units must agree.  A parameter that is not shared
        belongs to its law: two laws with a ``K`` left symbolic get distinct
        symbols (``K_chains``, ``K_wall``).

    Examples
    --------
    >>> K = Parameter("K", "N/m", "chain stiffness", default=2e5 * 1e-3 * 9.81 / 4e-4, lower=0.0)
    >>> K.range_text()
    '0 < K'
    """

    name: str
    unit: str
    description: str
    default: float | None = None
    lower: float | None = None
    upper: float | None = None
    lower_open: bool = True
    upper_open: bool = True
    shared: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ParameterError(f"parameter name {clip(repr(self.name))} is not an identifier")
        for field_ in ("default", "lower", "upper"):
            value = getattr(self, field_)
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float, Fraction))):
                raise ParameterError(
                    f"parameter {self.name}: {field_} = {clip(repr(value))}: expected a number "
                    f"or None, got {type(value).__name__}"
                )
            if value is not None and field_ != "default" and not math.isfinite(value):
                raise ParameterError(
                    f"parameter {self.name}: {field_} = {value!r}: expected a finite bound, or None for no bound"
                )
        if self.unit not in QUANTITY_NAMES:
            raise ParameterError(
                f"parameter {self.name}: unit {self.unit!r} is not one granosc knows; "
                f"use one of {', '.join(QUANTITY_NAMES)}"
            )
        if (
            self.lower is not None
            and self.upper is not None
            and (self.lower > self.upper or (self.lower == self.upper and (self.lower_open or self.upper_open)))
        ):
            raise ParameterError(
                f"parameter {self.name}: lower = {self.lower!r} and upper = {self.upper!r} leave "
                "no value; expected lower < upper (or equal bounds, both included)"
            )
        if self.default is not None and not self.admits(self.default):
            raise ParameterError(
                f"parameter {self.name}: default {self.default!r} is outside its own range {self.range_text()}"
            )

    @property
    def symbol(self) -> sp.Symbol:
        """The sympy symbol of this parameter (positive when its range is).

        Examples
        --------
        >>> K = Parameter("K", "N/m", "chain stiffness", lower=0.0)
        >>> K.symbol, K.symbol.is_positive
        (K, True)
        """
        return self.symbol_named(self.name)

    def symbol_named(self, name: str) -> sp.Symbol:
        """A symbol with this parameter's assumptions under another ``name``
        (``K_chains``: a model gives clashing parameters of two laws their own).

        Parameters
        ----------
        name : str
            The symbol's name.

        Examples
        --------
        >>> K = Parameter("K", "N/m", "chain stiffness", lower=0.0)
        >>> K.symbol_named("K_chains"), K.symbol_named("K_chains").is_positive
        (K_chains, True)
        """
        return symbols.symbol_for(name, self.lower is not None and self.lower >= 0)

    def admits(self, value: float) -> bool:
        """Whether the number ``value`` lies in the valid range.

        Parameters
        ----------
        value : float
            In the parameter's SI unit; not finite is never admitted.

        Examples
        --------
        >>> K = Parameter("K", "N/m", "chain stiffness", lower=0.0)
        >>> K.admits(410.9), K.admits(0.0), K.admits(float("inf"))
        (True, False, False)
        """
        if not math.isfinite(value):
            return False
        if self.lower is not None and (value < self.lower or (self.lower_open and value == self.lower)):
            return False
        if self.upper is not None and (value > self.upper or (self.upper_open and value == self.upper)):
            return False
        return True

    def range_text(self) -> str:
        """The valid range as a readable inequality (``0 < nu_a < 1``).

        Examples
        --------
        >>> Parameter("nu_a", "1", "lowest root", lower=0.0, upper=1.0).range_text()
        '0 < nu_a < 1'
        >>> Parameter("c", "Pa", "offset").range_text()
        'any finite number'
        """
        left = right = ""
        if self.lower is not None:
            left = f"{_fmt(self.lower)} {'<' if self.lower_open else '<='} "
        if self.upper is not None:
            right = f" {'<' if self.upper_open else '<='} {_fmt(self.upper)}"
        if not left and not right:
            return "any finite number"
        return f"{left}{self.name}{right}"

    def unit_text(self) -> str:
        """The SI unit for a table, empty for a dimensionless parameter.

        Examples
        --------
        >>> Parameter("K", "N/m", "chain stiffness").unit_text()
        'N/m'
        >>> Parameter("nu_a", "1", "lowest root").unit_text()
        ''
        """
        return "" if self.unit == "1" else self.unit

    def validate(self, value: Any, owner: str) -> Value:
        """Check ``value`` for this parameter of ``owner`` and return it as sympy.

        Numbers (and strings with a unit that needs no grains, ``"30 GPa"``)
        are range-checked; sympy expressions with free symbols are kept as
        they are, for symbolic analysis.  Exactness is kept: an integer, a
        ``Fraction``, a sympy ``Rational`` or a ratio string ``"6/5"``
        becomes a sympy ``Integer``/``Rational``, a float stays a ``Float``.

        Parameters
        ----------
        value : float, int, Fraction, str or sympy expression
            The value, in the parameter's SI unit unless a string names one.
        owner : str
            The law or relation it belongs to, named in the message.

        Returns
        -------
        sympy expression
            The value, exact when given exactly.

        Raises
        ------
        granosc.ParameterError
            Not a real number or expression, a unit of the wrong dimension,
            or out of range.

        Examples
        --------
        >>> K = Parameter("K", "N/m", "chain stiffness", lower=0.0)
        >>> K.validate(410.92, "linear_contact")
        410.920000000000
        >>> Parameter("nu_star", "1", "chain onset", lower=0.0, upper=1.0).validate("3/5", "linear_contact")
        3/5
        >>> K.validate(-1, "linear_contact")
        Traceback (most recent call last):
        ...
        granosc.errors.ParameterError: linear_contact: K = -1 (N/m) is out of range; expected 0 < K
        """
        where = f"{owner}: {self.name}"
        if isinstance(value, sp.Basic) and not isinstance(value, sp.Expr):
            raise ParameterError(f"{where} = {clip(repr(value))}: expected a number or a sympy expression")
        if isinstance(value, sp.Expr):
            if value.free_symbols:
                return value
            if not value.is_real:
                raise ParameterError(f"{where} = {clip(value)}: expected a real number")
            if isinstance(value, sp.Rational):
                value = Fraction(int(value.p), int(value.q))
            elif value.is_rational is not True or not value.is_number:
                # an exact irrational (pi/4, sqrt(2)) stays exact once range-checked
                self._check_range(float(value), where)
                return value
            else:
                value = float(value)
        number = parse_number(value, self.unit, name=where)
        self._check_range(float(number), where)
        return exact_number(number)

    def _check_range(self, number: float, where: str) -> None:
        if not self.admits(number):
            unit = f" ({self.unit})" if self.unit != "1" else ""
            raise ParameterError(f"{where} = {_fmt(number)}{unit} is out of range; expected {self.range_text()}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description: default (SI), unit, description, range.

        Examples
        --------
        >>> Parameter("K", "N/m", "chain stiffness", lower=0.0).to_dict()  # doctest: +NORMALIZE_WHITESPACE
        {'default': None, 'unit': 'N/m', 'description': 'chain stiffness', 'range': '0 < K', 'lower': 0.0,
         'upper': None, 'lower_inclusive': False, 'upper_inclusive': False, 'shared': False}
        """
        return {
            "default": self.default,
            "unit": self.unit,
            "description": self.description,
            "range": self.range_text(),
            "lower": self.lower,
            "upper": self.upper,
            "lower_inclusive": self.lower is not None and not self.lower_open,
            "upper_inclusive": self.upper is not None and not self.upper_open,
            "shared": self.shared,
        }


def exact_number(x: int | Fraction | float) -> sp.Expr:
    """``x`` as a sympy number of the same exactness: ``Integer``,
    ``Rational`` or ``Float``.

    Parameters
    ----------
    x : int, Fraction or float
        A parameter's value (its unit unchanged).

    Examples
    --------
    >>> from fractions import Fraction
    >>> exact_number(3), exact_number(Fraction(6, 5)), exact_number(0.6)
    (3, 6/5, 0.600000000000000)
    """
    if isinstance(x, int):
        return sp.Integer(x)
    if isinstance(x, Fraction):
        return sp.Rational(x.numerator, x.denominator)
    return sp.Float(x)


def as_value(x: Value) -> float | None:
    """``x`` as a float if it is a number, else ``None``.

    Parameters
    ----------
    x : float or sympy expression
        A value of a parameter (its unit unchanged).

    Examples
    --------
    >>> as_value(sp.Rational(3, 5)), as_value(sp.Symbol("K")), as_value(2)
    (0.6, None, 2.0)
    """
    if isinstance(x, (int, float)):
        return float(x)
    if isinstance(x, sp.Expr) and not x.free_symbols:
        try:
            return float(x)
        except TypeError:
            return None
    return None
