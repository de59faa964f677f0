"""SI units and the reduced units of the granular-flow field.

granosc computes in SI.  Input values may carry a unit, as a string such as
``"0.4 mm"``, ``"40 d"``, ``"17.5 deg"``, ``"2e5 mg/d"`` or ``"0.5 s"``; this
module turns them into SI numbers after checking that the unit measures what
the quantity is.  The field's reduced units are built on the grain diameter
``d``, gravity ``g`` and the particle mass ``m``:

=============  ============  =====================
quantity       SI unit       reduced unit
=============  ============  =====================
length         m             ``d``
time           s             ``sqrt(d/g)``
frequency      1/s (Hz)      ``sqrt(g/d)``
stiffness      N/m           ``mg/d``
force          N             ``mg``
pressure       Pa            ``mg/d^2``
temperature    m^2/s^2       ``gd``
=============  ============  =====================

Nothing here evaluates text as code: a value string is a number and one unit
name looked up in a fixed table.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from fractions import Fraction

from .errors import ParameterError, clip

__all__ = ["ReducedUnits", "parse_quantity", "parse_number", "is_quantity", "QUANTITY_NAMES", "SI_DIMENSIONS",
           "format_si"]

#: What each SI unit string measures, for messages.
QUANTITY_NAMES: dict[str, str] = {
    "1": "a dimensionless number",
    "m": "a length",
    "s": "a time",
    "1/s": "a frequency",
    "rad": "an angle",
    "N/m": "a stiffness",
    "N": "a force",
    "Pa": "a pressure",
    "kg": "a mass",
    "kg/m^3": "a density",
    "m/s^2": "an acceleration",
    "m^2/s^2": "a granular temperature",
}
"""The SI unit strings granosc knows (the allowed :attr:`granosc.Parameter.unit`
values), each with what it measures, for messages.

Examples
--------
>>> QUANTITY_NAMES["N/m"], "Pa" in QUANTITY_NAMES, "psi" in QUANTITY_NAMES
('a stiffness', True, False)
"""

#: The dimension of each SI unit string as exponents of (mass kg, length m,
#: time s).  An angle is dimensionless, as in SI.
SI_DIMENSIONS: dict[str, tuple[int, int, int]] = {
    "1": (0, 0, 0),
    "m": (0, 1, 0),
    "s": (0, 0, 1),
    "1/s": (0, 0, -1),
    "rad": (0, 0, 0),
    "N/m": (1, 0, -2),
    "N": (1, 1, -2),
    "Pa": (1, -1, -2),
    "kg": (1, 0, 0),
    "kg/m^3": (1, -3, 0),
    "m/s^2": (0, 1, -2),
    "m^2/s^2": (0, 2, -2),
}
"""Each SI unit string as exponents of (kg, m, s); an angle is dimensionless.

Examples
--------
>>> SI_DIMENSIONS["Pa"], SI_DIMENSIONS["rad"]
((1, -1, -2), (0, 0, 0))
"""
assert set(SI_DIMENSIONS) == set(QUANTITY_NAMES)

# unit name -> (SI unit, factor).  A factor of None means a reduced unit whose
# size depends on the grains (see ReducedUnits.factor).
_FIXED: dict[str, tuple[str, float]] = {
    "": ("1", 1.0),
    "1": ("1", 1.0),  # the SI unit of a pure number, as --unit 1 names it
    "%": ("1", 0.01),
    "m": ("m", 1.0),
    "cm": ("m", 1e-2),
    "mm": ("m", 1e-3),
    "um": ("m", 1e-6),
    "µm": ("m", 1e-6),
    "s": ("s", 1.0),
    "ms": ("s", 1e-3),
    "Hz": ("1/s", 1.0),
    "1/s": ("1/s", 1.0),
    "kHz": ("1/s", 1e3),
    "rad": ("rad", 1.0),
    "deg": ("rad", math.pi / 180.0),
    "°": ("rad", math.pi / 180.0),
    "N/m": ("N/m", 1.0),
    "kN/m": ("N/m", 1e3),
    "MN/m": ("N/m", 1e6),
    "N": ("N", 1.0),
    "Pa": ("Pa", 1.0),
    "kPa": ("Pa", 1e3),
    "MPa": ("Pa", 1e6),
    "GPa": ("Pa", 1e9),
    "kg": ("kg", 1.0),
    "kg/m^3": ("kg/m^3", 1.0),
    "kg/m3": ("kg/m^3", 1.0),
    "g/cm^3": ("kg/m^3", 1e3),
    "g/cm3": ("kg/m^3", 1e3),
    "m/s^2": ("m/s^2", 1.0),
    "m/s2": ("m/s^2", 1.0),
    "m^2/s^2": ("m^2/s^2", 1.0),
    "m2/s2": ("m^2/s^2", 1.0),
}

_REDUCED: dict[str, str] = {
    "d": "m",
    "sqrt(d/g)": "s",
    "sqrt(g/d)": "1/s",
    "mg/d": "N/m",
    "mg": "N",
    "mg/d^2": "Pa",
    "mg/d2": "Pa",
    "gd": "m^2/s^2",
    "g d": "m^2/s^2",
}

_NUMBER = re.compile(r"^\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")
# An exact number: an integer or a ratio of integers ("6/5"), then an optional
# unit after white space ("6/5 Pa"); the unit "/" of "mg/d" never follows digits
# directly, so "2e5 mg/d" is not read as a ratio.
_RATIO = re.compile(r"^\s*([+-]?\d+)(?:\s*/\s*(\d+))?(?:\s+(.*?))?\s*$")
#: Digits at most in an exact integer or ratio given as text or number; longer
#: ones are refused rather than carried through symbolic work at any cost.
MAX_EXACT_DIGITS = 100


@dataclass(frozen=True)
class ReducedUnits:
    """The reduced unit system of one kind of grain.

    Parameters
    ----------
    d : float
        grain diameter, m
    g : float
        gravitational acceleration, m/s^2
    m : float
        particle mass, kg

    Examples
    --------
    >>> import math
    >>> grains = ReducedUnits(d=4e-4, g=9.81, m=2500 * math.pi * 4e-4**3 / 6)
    >>> round(2e5 * grains.stiffness, 3)  # 2e5 mg/d in N/m
    410.92
    """

    d: float
    g: float
    m: float

    def factor(self, unit: str) -> float:
        """SI size of one reduced ``unit`` (``"d"``, ``"mg/d"``, ...).

        Parameters
        ----------
        unit : str
            ``"d"``, ``"sqrt(d/g)"``, ``"sqrt(g/d)"``, ``"mg/d"``, ``"mg"``,
            ``"mg/d^2"`` or ``"gd"``.

        Raises
        ------
        ParameterError
            The unit is not finite for these grains (``d = 0``).

        Examples
        --------
        >>> ReducedUnits(d=4e-4, g=9.81, m=8.4e-8).factor("d")  # m
        0.0004
        """
        d, g, m = self.d, self.g, self.m
        sizes = {  # only the one asked for is computed (others may overflow)
            "d": lambda: d,
            "sqrt(d/g)": lambda: math.sqrt(d / g),
            "sqrt(g/d)": lambda: math.sqrt(g / d),
            "mg/d": lambda: m * g / d,
            "mg": lambda: m * g,
            "mg/d^2": lambda: m * g / d**2,
            "mg/d2": lambda: m * g / d**2,
            "gd": lambda: g * d,
            "g d": lambda: g * d,
        }
        try:
            return sizes[unit]()
        except (ZeroDivisionError, OverflowError):
            raise ParameterError(f"the reduced unit {unit!r} is not finite for d = {d:g} m, g = {g:g} m/s^2") from None

    @property
    def time(self) -> float:
        """The reduced time ``sqrt(d/g)``, s.

        Examples
        --------
        >>> round(ReducedUnits(d=4e-4, g=9.81, m=8.4e-8).time, 6)
        0.006386
        """
        return math.sqrt(self.d / self.g)

    @property
    def stiffness(self) -> float:
        """The reduced stiffness ``m g/d``, N/m.

        Examples
        --------
        >>> ReducedUnits(d=1e-3, g=10.0, m=1e-6).stiffness
        0.009999999999999998
        """
        return self.m * self.g / self.d


def units_for(si_unit: str) -> list[str]:
    """The unit names accepted for a quantity measured in ``si_unit``."""
    names = [u for u, (si, _) in _FIXED.items() if si == si_unit and u]
    names += [u for u, si in _REDUCED.items() if si == si_unit]
    return names


def parse_quantity(
    value: object,
    si_unit: str,
    *,
    name: str,
    reduced: ReducedUnits | None = None,
) -> float:
    """Turn ``value`` (a number in SI, or a string with a unit) into SI.

    Parameters
    ----------
    value : int, float, Fraction or str
        ``2.5e5`` (taken as SI), ``"2e5 mg/d"`` or ``"6/5"``.
    si_unit : str
        The SI unit of the quantity (a key of :data:`QUANTITY_NAMES`).
    name : str
        The quantity's name, for messages.
    reduced : ReducedUnits, optional
        Needed for reduced units (``d``, ``mg/d``, ...).

    Raises
    ------
    ParameterError
        When the value is not a number, the unit is unknown, or the unit
        measures something else.

    Examples
    --------
    >>> parse_quantity("17.5 deg", "rad", name="phi")
    0.30543261909900765
    >>> parse_quantity("0.4 mm", "Pa", name="p0")
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: p0 = '0.4 mm': 'mm' measures a length, but p0 is a pressure (Pa); units accepted: ...
    """
    return float(parse_number(value, si_unit, name=name, reduced=reduced))


def parse_number(
    value: object,
    si_unit: str,
    *,
    name: str,
    reduced: ReducedUnits | None = None,
) -> int | Fraction | float:
    """Like :func:`parse_quantity`, but exact where the input is.

    An ``int`` or a ``Fraction`` stays what it is; a string that is an
    integer or a ratio of integers (``"6/5"``, ``"3 Pa"``) in the SI unit
    itself becomes an ``int`` or a ``Fraction``; everything else (a float,
    a decimal string, a unit with a scale factor) is a ``float``.  This is
    how a model file keeps ``b = "6/5"`` exact for symbolic work.

    Parameters
    ----------
    value : int, float, Fraction or str
        ``2.5e5`` (taken as SI), ``"2e5 mg/d"`` or ``"6/5"``.
    si_unit : str
        The SI unit of the quantity (a key of :data:`QUANTITY_NAMES`).
    name : str
        The quantity's name, for messages.
    reduced : ReducedUnits, optional
        Needed for reduced units (``d``, ``mg/d``, ...).

    Raises
    ------
    ParameterError
        As :func:`parse_quantity`; also an exact number of more than
        :data:`MAX_EXACT_DIGITS` digits, or a ratio in another unit.

    Examples
    --------
    >>> parse_number("6/5", "1", name="b"), parse_number("3 Pa", "Pa", name="c"), parse_number("0.4 mm", "m", name="d")
    (Fraction(6, 5), 3, 0.0004)
    """
    if isinstance(value, bool):
        raise ParameterError(f"{name} = {clip(repr(value))}: expected a number or a string with a unit, not a boolean")
    if isinstance(value, (int, Fraction)):
        # from the bit length: str() of a huge int is itself refused by Python
        digits = math.ceil(max(abs(value.numerator).bit_length(), value.denominator.bit_length()) * math.log10(2))
        if digits > MAX_EXACT_DIGITS:
            raise ParameterError(f"{name}: an exact number of about {digits} digits; expected at most "
                                 f"{MAX_EXACT_DIGITS} digits (give a float such as 1.5e300 for a huge value)")
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ParameterError(f"{name} = {clip(repr(value))}: expected a finite number")
        return value
    if not isinstance(value, str):
        raise ParameterError(
            f"{name} = {clip(repr(value))}: expected a number or a string with a unit, got {type(value).__name__}"
        )
    ratio = _RATIO.match(value)
    if ratio and ratio.group(2) is not None and _FIXED.get(ratio.group(3) or "") != (si_unit, 1.0):
        exact = f"{ratio.group(1)}/{ratio.group(2)}" + ("" if si_unit == "1" else f" {si_unit}")
        raise ParameterError(f"{name} = {clip(repr(value))}: a ratio is read in the SI unit of {name} only, "
                             f"as {exact!r}; for another unit give a decimal number with it")
    if ratio and _FIXED.get(ratio.group(3) or "") == (si_unit, 1.0):
        num, den = ratio.group(1), ratio.group(2)
        if den is not None and int(den) == 0:
            raise ParameterError(f"{name} = {clip(repr(value))}: a ratio with denominator zero")
        exact = Fraction(int(num), int(den)) if den is not None else int(num)
        return parse_number(exact, si_unit, name=name)
    match = _NUMBER.match(value)
    if not match:
        hint = "a number followed by a unit, e.g. '0.4 mm', or a ratio such as '6/5'"
        raise ParameterError(f"{name} = {clip(repr(value))}: expected {hint}")
    number = float(match.group(1))
    unit = match.group(2)
    what = QUANTITY_NAMES.get(si_unit, si_unit)
    allowed = ", ".join(units_for(si_unit)) or "none (a plain number)"
    if unit in _FIXED:
        unit_si, factor = _FIXED[unit]
    elif unit in _REDUCED:
        unit_si = _REDUCED[unit]
        if reduced is None:
            raise ParameterError(
                f"{name} = {clip(repr(value))}: the reduced unit {unit!r} needs the grains (d, rho_s, g) to be known"
            )
        factor = reduced.factor(unit)
    else:
        raise ParameterError(
            f"{name} = {clip(repr(value))}: unknown unit {clip(repr(unit))}; {name} is {what} ({si_unit}), "
            f"units accepted: {allowed}"
        )
    if unit_si != si_unit:
        raise ParameterError(
            f"{name} = {clip(repr(value))}: {clip(repr(unit))} measures {QUANTITY_NAMES.get(unit_si, unit_si)}, "
            f"but {name} is {what} ({si_unit}); units accepted: {allowed}"
        )
    result = number * factor
    if not math.isfinite(result):
        raise ParameterError(f"{name} = {clip(repr(value))}: not a finite number")
    return result


def is_quantity(text: str) -> bool:
    """Whether ``text`` reads as a number followed by a unit (``"2e5 mg/d"``, ``"0.5"``).

    Only the form is checked, not the unit: a model file uses this to tell a
    value (``"2e5 mg/d"``) from the name of a model quantity
    (``"linear_contact.K"``) where either may stand.

    Parameters
    ----------
    text : str
        What a model file says.

    Examples
    --------
    >>> is_quantity("2e5 mg/d"), is_quantity("0.5"), is_quantity("linear_contact.K")
    (True, True, False)
    """
    return bool(_NUMBER.match(text))


def format_si(value: float, unit: str) -> str:
    """``value`` with its SI unit, compactly (``1.923e-05 m^2/s^2``).

    Parameters
    ----------
    value : float
        In ``unit``.
    unit : str
        An SI unit string; ``"1"`` (dimensionless) is not written.

    Examples
    --------
    >>> format_si(1.923080769397083e-05, "m^2/s^2"), format_si(0.6, "1")
    ('1.92308e-05 m^2/s^2', '0.6')
    """
    text = f"{value:.6g}"
    return text if unit == "1" else f"{text} {unit}"
