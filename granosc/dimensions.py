"""Dimensional analysis of sympy expressions.

Every parameter of a law and every layer quantity has an SI unit
(:data:`granosc.units.QUANTITY_NAMES`), so the dimension of a law's pressure
follows from its expression: a sum must add like dimensions, a product
multiplies them, a power scales them by a number, and a function such as
``exp`` or ``log`` takes and gives a pure number.  The plugin registry checks
with :func:`dimension_of` that each law's pressure is a pressure, so that a
law written ``T0*nu`` (a granular temperature) is refused at registration
instead of giving a frequency off by ``sqrt(rho_s)``.

A dimension is a :class:`Dimension`: exponents of mass, length and time.
Numbers are dimensionless; a number added to a dimensioned term (``p - 5``)
is an error, since it hides a unit (write ``p - p_ref`` with a parameter).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction

import sympy as sp

from .errors import ParameterError
from .units import SI_DIMENSIONS, describe_dimension

__all__ = ["Dimension", "DimensionError", "DIMENSIONLESS", "dimension_of", "unit_dimension"]

#: Largest denominator accepted when a float exponent (``1.5``) is read as a ratio.
EXPONENT_DENOMINATOR = 1000


class DimensionError(ParameterError):
    """An expression whose dimension is inconsistent or not the one expected.

    A :class:`granosc.ParameterError`; the registry turns it into a
    :class:`granosc.PluginError` naming the plugin.

    Parameters
    ----------
    message : str
        Names the expression and the two unlike dimensions.

    Examples
    --------
    >>> from granosc.symbols import nu, rho_s
    >>> dimension_of(rho_s + nu, {nu: "1", rho_s: "kg/m^3"}, "law 'x': pressure")
    Traceback (most recent call last):
    ...
    granosc.dimensions.DimensionError: law 'x': pressure: adds ... and ...
    """


@dataclass(frozen=True)
class Dimension:
    """Exponents of mass (kg), length (m) and time (s).

    Multiply two with ``*``, raise one to a rational power with ``**``.

    Parameters
    ----------
    mass, length, time : Fraction
        The exponents of kg, m and s.

    Examples
    --------
    >>> from fractions import Fraction
    >>> (unit_dimension("N/m") * unit_dimension("m") ** Fraction(-1)).text()  # a stiffness per length
    'a pressure (Pa)'
    """

    mass: Fraction = Fraction(0)
    length: Fraction = Fraction(0)
    time: Fraction = Fraction(0)

    def __mul__(self, other: Dimension) -> Dimension:
        return Dimension(self.mass + other.mass, self.length + other.length, self.time + other.time)

    def __pow__(self, k: Fraction) -> Dimension:
        return Dimension(self.mass * k, self.length * k, self.time * k)

    @property
    def is_dimensionless(self) -> bool:
        """Whether every exponent is zero (a pure number; an angle too).

        Examples
        --------
        >>> unit_dimension("rad").is_dimensionless, unit_dimension("Pa").is_dimensionless
        (True, False)
        """
        return self == DIMENSIONLESS

    def text(self) -> str:
        """``"Pa"`` where an SI unit of granosc has this dimension, else
        ``"kg m^-1 s^-2"`` style; with what it measures (``"a pressure (Pa)"``).

        Examples
        --------
        >>> from fractions import Fraction
        >>> unit_dimension("Pa").text(), Dimension(Fraction(1), Fraction(1, 2)).text()
        ('a pressure (Pa)', 'kg m^1/2')
        """
        return describe_dimension(self.mass, self.length, self.time)


DIMENSIONLESS = Dimension()
"""The dimension of a pure number (and of a volume fraction, an angle).

Examples
--------
>>> DIMENSIONLESS == unit_dimension("1"), DIMENSIONLESS.text()
(True, 'a dimensionless number (1)')
"""


def unit_dimension(unit: str) -> Dimension:
    """The dimension of an SI unit string of :data:`~granosc.units.QUANTITY_NAMES`.

    Parameters
    ----------
    unit : str
        ``"Pa"``, ``"N/m"``, ``"m^2/s^2"``, ...

    Examples
    --------
    >>> unit_dimension("N/m")
    Dimension(mass=Fraction(1, 1), length=Fraction(0, 1), time=Fraction(-2, 1))
    """
    m, l_, t = SI_DIMENSIONS[unit]
    return Dimension(Fraction(m), Fraction(l_), Fraction(t))


def _exponent(e: sp.Expr, what: str) -> Fraction:
    if isinstance(e, sp.Rational):
        return Fraction(int(e.p), int(e.q))
    if isinstance(e, sp.Float):
        return Fraction(float(e)).limit_denominator(EXPONENT_DENOMINATOR)
    raise DimensionError(f"{what}: the exponent {e} is not a number")


def dimension_of(expr: sp.Expr, units: Mapping[sp.Symbol, str], what: str = "expression") -> Dimension:
    """The dimension of ``expr``, whose symbols have the SI ``units`` given.

    Parameters
    ----------
    expr : sympy expression
        A law's pressure, domain edge or derived quantity.
    units : mapping of Symbol to str
        SI unit string of every free symbol (``{nu: "1", T0: "m^2/s^2", ...}``).
    what : str
        Names the expression in errors (``"law 'x': pressure"``).

    Raises
    ------
    DimensionError
        For a sum of unlike dimensions (naming both), a dimensioned argument
        of ``exp``/``log``/..., a dimensioned base under a symbolic exponent,
        or a symbol with no unit.

    Examples
    --------
    >>> from granosc.symbols import nu, rho_s, T0
    >>> dimension_of(rho_s * T0 * nu, {nu: "1", rho_s: "kg/m^3", T0: "m^2/s^2"}).text()
    'a pressure (Pa)'
    """
    dims = {sym: unit_dimension(u) for sym, u in units.items()}

    def of(e: sp.Basic) -> Dimension:
        if isinstance(e, (sp.Number, sp.NumberSymbol)) or e is sp.I:
            return DIMENSIONLESS
        if isinstance(e, sp.Symbol):
            if e not in dims:
                raise DimensionError(f"{what}: the symbol {e} has no unit")
            return dims[e]
        if isinstance(e, sp.Add):
            return _alike([a for a in e.args if not (a.is_number and a.is_zero)], "adds")
        if isinstance(e, sp.Mul):
            out = DIMENSIONLESS
            for a in e.args:
                out = out * of(a)
            return out
        if isinstance(e, sp.Pow):
            base, exp = e.args
            if not of(exp).is_dimensionless:
                raise DimensionError(f"{what}: the exponent {exp} has the dimension of {of(exp).text()}")
            b = of(base)
            if b.is_dimensionless:
                return DIMENSIONLESS
            return b ** _exponent(exp, what)
        if isinstance(e, sp.Piecewise):
            for _, cond in e.args:
                _condition(cond)
            return _alike([piece for piece, _ in e.args if not (piece.is_number and piece.is_zero)], "joins")
        if isinstance(e, (sp.Abs, sp.re, sp.im, sp.conjugate)):
            return of(e.args[0])
        if isinstance(e, (sp.Min, sp.Max)):
            return _alike(list(e.args), "compares")
        if isinstance(e, (sp.sign, sp.Heaviside)):
            of(e.args[0])
            return DIMENSIONLESS
        if isinstance(e, sp.Function):
            for a in e.args:
                d = of(a)
                if not d.is_dimensionless:
                    raise DimensionError(
                        f"{what}: {type(e).__name__}({a}) takes a pure number, but {a} has the dimension of {d.text()}"
                    )
            return DIMENSIONLESS
        raise DimensionError(f"{what}: cannot tell the dimension of {e} ({type(e).__name__})")

    def _alike(terms: list, verb: str) -> Dimension:
        if not terms:
            return DIMENSIONLESS
        first = of(terms[0])
        for t in terms[1:]:
            d = of(t)
            if d != first:
                raise DimensionError(f"{what}: {verb} {terms[0]} ({first.text()}) and {t} ({d.text()})")
        return first

    def _condition(cond: sp.Basic) -> None:
        if isinstance(cond, sp.core.relational.Relational):
            _alike([a for a in cond.args if not (a.is_number and a.is_zero)], "compares")
        elif isinstance(cond, sp.logic.boolalg.BooleanFunction):
            for a in cond.args:
                _condition(a)

    return of(sp.sympify(expr))
