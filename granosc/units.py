"""SI units and the reduced units of the granular-flow field, read by pint.

granosc computes in SI.  Input values may carry a unit, as a string such as
``"0.4 mm"``, ``"44 GPa"``, ``"2.5 g/cm^3"``, ``"3e4 N/m"``, ``"17.5 deg"``,
``"2e5 mg/d"`` or ``"0.5 s"``; this module turns them into SI numbers after
checking that the unit measures what the quantity is.  Unit names, prefixes,
plurals and the dimensions are pint's (https://pint.readthedocs.io), so any
unit pint knows is accepted where it measures the right thing
(``"0.4 millimeter"``, ``"1 inch"``, ``"3 kN/m"``).

The field's reduced units are built on the grain diameter ``d``, gravity
``g`` and the particle mass ``m``, whose SI sizes depend on the grains of
the model (:class:`ReducedUnits`):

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

A unit that names ``d`` (or ``mg``, ``gd``) is read in the grains' units:
there ``d``, ``m`` and ``g`` are the grain diameter, the particle mass and
gravity, so ``"m g/d"``, ``"mg/d"`` and ``"mg/mm"`` are stiffnesses.  Any
other unit is pint's, where ``g`` is the gram and ``m`` the metre
(``"2.5 g/cm^3"``).  (pint's own ``d``, the day, and ``mg``, the milligram,
are not reachable by those short names: write ``day`` or ``milligram``.)
pint tracks the three grain symbols as dimensions of their own
(``[granosc_grain_diameter]``, ...), so a reading does not depend on the
grains and each model only supplies their SI sizes.

Angles: an angle is dimensionless in SI (and in pint), but a value for an
angle must be given in an angle unit (``rad``, ``deg``, ``°``, ``arcmin``)
and an angle unit is refused for a pure number or a frequency: ``"1 rad/s"``
for a frequency in Hz would be off by 2 pi.

Nothing here evaluates text as code.  The unit is first read by this
module's own small grammar (:func:`unit_reading`): names, ``*``, ``/``,
juxtaposition, parentheses, ``sqrt(...)``, and exponents that are a signed
number or ratio of at most :data:`MAX_EXPONENT_CHARS` characters
(``^2``, ``**-2``, ``^(1/2)``, ``m2``); the only other number allowed is
the ``1`` of ``1/s``.  What it accepts is written out again in pint's
syntax and handed to ``pint.UnitRegistry.parse_expression``, which has no
``eval``: it tokenizes the text and folds the tokens with ``operator``
functions, looking names up in its registry.  The grammar keeps out what
pint would otherwise compute: sums (``1 m + 1 cm``), numbers raised to
powers (``10**10**10`` would hold the process for ever), ``%`` as modulo
and pint's ``inf``/``nan`` names.

Cost: pint is imported, and its registry built (about 0.17 s and 0.16 s of
CPU time on the development machine, as much as the rest of a 1,000-point
sweep), only when a unit that was never read before is parsed; each reading
(a scale and exponents, plain data) is kept in granosc's on-disk cache
(:mod:`granosc.cache`, namespace ``units``), so a model file whose units
were read once before needs no pint at all.
"""

from __future__ import annotations

import math
import re
import threading
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from .errors import ParameterError, clip

__all__ = [
    "ReducedUnits",
    "UnitReading",
    "parse_quantity",
    "parse_number",
    "is_quantity",
    "unit_reading",
    "describe_dimension",
    "QUANTITY_NAMES",
    "SI_DIMENSIONS",
    "GRAIN_SYMBOLS",
    "MAX_UNIT_CHARS",
    "MAX_EXPONENT_CHARS",
    "MAX_EXACT_DIGITS",
    "format_si",
]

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

#: A short list of units for each SI unit string, for messages (any unit pint
#: knows that measures the same thing is accepted too).
_EXAMPLES: dict[str, str] = {
    "1": "a bare number, 1, %",
    "m": "m, mm, um, d",
    "s": "s, ms, sqrt(d/g)",
    "1/s": "Hz, kHz, 1/s, sqrt(g/d)",
    "rad": "rad, deg, °",
    "N/m": "N/m, kN/m, mg/d",
    "N": "N, kN, mg",
    "Pa": "Pa, kPa, GPa, mg/d^2",
    "kg": "kg, g",
    "kg/m^3": "kg/m^3, g/cm^3",
    "m/s^2": "m/s^2",
    "m^2/s^2": "m^2/s^2, g d",
}
assert set(_EXAMPLES) == set(QUANTITY_NAMES)

GRAIN_SYMBOLS = ("m", "g", "d")
"""The grain's symbols of the reduced units, in the order of
:attr:`UnitReading.grain`: the particle mass (kg), gravity (m/s^2) and the
grain diameter (m).

Examples
--------
>>> GRAIN_SYMBOLS
('m', 'g', 'd')
"""

#: Each grain symbol's name and dimension in the pint registry, and its SI
#: dimension as exponents of (kg, m, s).
_GRAIN_UNITS = {"m": "granosc_particle_mass", "g": "granosc_gravity", "d": "granosc_grain_diameter"}
_GRAIN_SI = {"m": (1, 0, 0), "g": (0, 1, -2), "d": (0, 1, 0)}
#: The field's compound symbols, as products of the grain's.
_GRAIN_PRODUCTS = {"mg": ("m", "g"), "gd": ("g", "d")}
#: Names that put a unit into the grains' units (then m and g are the grain's too).
_REDUCED_MARKS = frozenset({"d", "mg", "gd"})

MAX_UNIT_CHARS = 100
"""The longest unit text read (characters): a unit is a few names, and a
longer text is refused before pint sees it.

Examples
--------
>>> MAX_UNIT_CHARS
100
"""

MAX_EXPONENT_CHARS = 5
"""The most characters of one number in an exponent (``-2``, ``0.5``,
``(1/2)`` counts 1 and 2): exponents are small numbers, never computed
powers.

Examples
--------
>>> MAX_EXPONENT_CHARS
5
"""

#: Parentheses nested at most in a unit.
_MAX_DEPTH = 8
#: Largest denominator when a float exponent from pint (0.5) is read as a ratio.
_EXPONENT_DENOMINATOR = 1000
#: Readings kept in the on-disk cache at most, the newest (the cache holds one table of them).
_MAX_CACHED_READINGS = 512
#: Bump when the reading of a text could change (the grammar or the mapping above).
_READING_FORMAT = 1

_TOKEN = re.compile(
    r"(?P<space>\s+)|(?P<name>[A-Za-z_µμÅΩ]+|°|%)(?P<power>\d+)?|(?P<number>\d+(?:\.\d+)?)"
    r"|(?P<op>\*\*|[*/^()\-])"
)

_NUMBER = re.compile(r"^\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")
# An exact number: an integer or a ratio of integers ("6/5"), then an optional
# unit after white space ("6/5 Pa"); the unit "/" of "mg/d" never follows digits
# directly, so "2e5 mg/d" is not read as a ratio.
_RATIO = re.compile(r"^\s*([+-]?\d+)(?:\s*/\s*(\d+))?(?:\s+(.*?))?\s*$")
MAX_EXACT_DIGITS = 100
"""Digits at most in an exact integer or ratio given as text or number; longer
ones are refused rather than carried through symbolic work at any cost.

Examples
--------
>>> MAX_EXACT_DIGITS
100
"""


def describe_dimension(mass: Fraction, length: Fraction, time: Fraction, angle: Fraction = Fraction(0)) -> str:
    """What a dimension measures: ``"a pressure (Pa)"`` where an SI unit of
    granosc has it, else ``"kg m^1/2"`` style.

    Parameters
    ----------
    mass, length, time : Fraction
        The exponents of kg, m and s.
    angle : Fraction
        The exponent of the radian (an angle is dimensionless, but an angle
        unit is told apart from a pure number; see the module's notes).

    Examples
    --------
    >>> describe_dimension(Fraction(1), Fraction(-1), Fraction(-2)), describe_dimension(0, 0, 0, Fraction(1))
    ('a pressure (Pa)', 'an angle (rad)')
    >>> describe_dimension(Fraction(1), Fraction(1, 2), Fraction(0))
    'kg m^1/2'
    """
    exponents = (mass, length, time)
    if angle == 1 and not any(exponents):
        return f"{QUANTITY_NAMES['rad']} (rad)"
    text = ""
    for unit, dims in SI_DIMENSIONS.items():  # "1" comes before "rad": a pure number is not called an angle
        if dims == exponents:
            text = f"{QUANTITY_NAMES[unit]} ({unit})"
            break
    else:
        named = zip(("kg", "m", "s"), exponents, strict=True)
        text = " ".join(name if e == 1 else f"{name}^{e}" for name, e in named if e)
    if angle:
        text += " times rad" if angle == 1 else f" times rad^{angle}"
    return text


@dataclass(frozen=True)
class UnitReading:
    """What one unit text means: SI scale and dimension, and the grain symbols it uses.

    One of the unit is ``scale * m**a * g**b * d**c`` in SI, where
    ``(a, b, c) = grain`` are the exponents of the grain's symbols
    (:data:`GRAIN_SYMBOLS`); its SI dimension is ``si`` plus that of the
    grain symbols (:attr:`dimension`).

    Parameters
    ----------
    text : str
        The unit as given (``"mg/d"``).
    scale : float
        The SI size of one of it, the grain symbols aside.
    si : tuple of Fraction
        Exponents of (kg, m, s) apart from the grain symbols.
    angle : Fraction
        Exponent of the radian.
    grain : tuple of Fraction
        Exponents of (m, g, d), the grain's symbols.

    Examples
    --------
    >>> r = unit_reading("mg/d")
    >>> r.scale, r.grain, r.reduced, r.dimension
    (1.0, (Fraction(1, 1), Fraction(1, 1), Fraction(-1, 1)), True, (Fraction(1, 1), Fraction(0, 1), Fraction(-2, 1)))
    """

    text: str
    scale: float
    si: tuple[Fraction, Fraction, Fraction]
    angle: Fraction
    grain: tuple[Fraction, Fraction, Fraction]

    @property
    def reduced(self) -> bool:
        """Whether the unit names a grain symbol (its size needs the grains).

        Examples
        --------
        >>> unit_reading("mg/d").reduced, unit_reading("N/m").reduced
        (True, False)
        """
        return any(self.grain)

    @property
    def dimension(self) -> tuple[Fraction, Fraction, Fraction]:
        """Exponents of (kg, m, s), the grain symbols' included.

        Examples
        --------
        >>> unit_reading("sqrt(d/g)").dimension == SI_DIMENSIONS["s"]
        True
        """
        total = list(self.si)
        for symbol, e in zip(GRAIN_SYMBOLS, self.grain, strict=True):
            for i, k in enumerate(_GRAIN_SI[symbol]):
                total[i] += e * k
        return (total[0], total[1], total[2])

    def measures(self, si_unit: str) -> bool:
        """Whether the unit measures what the SI unit string ``si_unit`` does.

        Parameters
        ----------
        si_unit : str
            A key of :data:`QUANTITY_NAMES`; ``"rad"`` asks for an angle unit.

        Examples
        --------
        >>> unit_reading("deg").measures("rad"), unit_reading("deg").measures("1"), unit_reading("kN/m").measures("N/m")
        (True, False, True)
        """
        return self.dimension == SI_DIMENSIONS[si_unit] and self.angle == (1 if si_unit == "rad" else 0)

    def text_of_dimension(self) -> str:
        """What the unit measures, for messages.

        Examples
        --------
        >>> unit_reading("mm").text_of_dimension(), unit_reading("mm/s").text_of_dimension()
        ('a length (m)', 'm s^-1')
        """
        return describe_dimension(*self.dimension, self.angle)

    def to_json(self) -> list[Any]:
        """Plain data for the on-disk cache (exponents as ratio strings).

        Examples
        --------
        >>> unit_reading("sqrt(d/g)").to_json()
        [1.0, ['0', '0', '0'], '0', ['0', '-1/2', '1/2']]
        """
        return [self.scale, [str(e) for e in self.si], str(self.angle), [str(e) for e in self.grain]]

    @classmethod
    def from_json(cls, text: str, data: Any) -> UnitReading:
        """The reading :meth:`to_json` wrote.

        Parameters
        ----------
        text : str
            The unit text it is the reading of.
        data : list
            What :meth:`to_json` gave.

        Raises
        ------
        ValueError, TypeError
            ``data`` is not a reading (a corrupt cache entry).

        Examples
        --------
        >>> UnitReading.from_json("kPa", unit_reading("kPa").to_json()) == unit_reading("kPa")
        True
        """
        scale, si, angle, grain = data
        if not isinstance(scale, float) or len(si) != 3 or len(grain) != 3:
            raise ValueError("not a unit reading")
        (m, kg, s), (d, mg, gd) = (Fraction(e) for e in si), (Fraction(e) for e in grain)
        return cls(text, scale, (m, kg, s), Fraction(angle), (d, mg, gd))


class UnitSyntaxError(ParameterError):
    """A unit text this module's grammar does not read, or pint does not know.

    The callers add the quantity's name and value; ``unknown`` is the name
    pint does not know, when that is what is wrong, and ``measures`` what a
    unit of no granosc quantity measures (``"temperature (K)"``).
    """

    def __init__(self, message: str, unknown: str | None = None, measures: str | None = None) -> None:
        super().__init__(message)
        self.unknown = unknown
        self.measures = measures


class _Grammar:
    """The unit grammar of the module's notes: reads the tokens of one unit
    text and writes it out again in pint's syntax (explicit ``*`` and ``**``,
    the grain's symbols under their registry names)."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens: list[tuple[str, str, str | None]] = []  # (kind, text, attached power)
        pos = 0
        while pos < len(text):
            match = _TOKEN.match(text, pos)
            if match is None:
                raise UnitSyntaxError(f"{text[pos]!r} is not part of a unit")
            pos = match.end()
            kind = match.lastgroup if match.lastgroup != "power" else "name"
            if kind == "space":
                continue
            if kind == "name":
                self.tokens.append(("name", match.group("name"), match.group("power")))
            else:
                self.tokens.append((kind or "", match.group(kind or 0), None))
        names = {t for kind, t, _ in self.tokens if kind == "name"}
        self.reduced = bool(names & _REDUCED_MARKS)
        self.pos = 0
        self.depth = 0

    def peek(self, *texts: str) -> bool:
        return self.pos < len(self.tokens) and self.tokens[self.pos][0] != "name" and self.tokens[self.pos][1] in texts

    def take(self, what: str) -> tuple[str, str, str | None]:
        if self.pos >= len(self.tokens):
            raise UnitSyntaxError(f"it ends where {what} was expected")
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def expect(self, text: str) -> None:
        kind, got, _ = self.take(repr(text))
        if kind == "name" or got != text:
            raise UnitSyntaxError(f"expected {text!r}, found {got!r}")

    def read(self) -> str:
        if not self.tokens:
            raise UnitSyntaxError("no unit")
        out = self.product()
        if self.pos < len(self.tokens):
            raise UnitSyntaxError(f"unexpected {self.tokens[self.pos][1]!r}")
        return out

    def product(self) -> str:
        out = self.power()
        while self.pos < len(self.tokens) and not self.peek(")"):
            if self.peek("*", "/"):
                op = self.take("an operator")[1]
                out += op + self.power()
            elif self.tokens[self.pos][0] == "name" or self.peek("("):  # juxtaposition: "g d", "N m"
                out += "*" + self.power()
            else:
                raise UnitSyntaxError(f"unexpected {self.tokens[self.pos][1]!r}")
        return out

    def power(self) -> str:
        base, attached = self.base()
        if self.peek("^", "**"):
            if attached:
                raise UnitSyntaxError("a unit with a power written after it (m2) takes no second one")
            self.take("an exponent")
            return f"({base})**{self.exponent()}"
        return base

    def base(self) -> tuple[str, bool]:
        kind, text, attached = self.take("a unit")
        if kind == "name":
            if text == "sqrt" and self.peek("("):
                self.take("(")
                inner = self.group()
                return f"(({inner})**0.5)", False
            name = self.name(text)
            if attached is not None:
                if len(attached) > 2:
                    raise UnitSyntaxError(f"the power {attached!r} after {text!r} is not a small number")
                return f"({name})**{attached}", True
            return name, False
        if kind == "number":
            if text != "1":
                raise UnitSyntaxError(
                    f"a number inside a unit ({text!r}) stands only as an exponent or as the 1 of 1/s"
                )
            return "1", False
        if text == "(":
            return f"({self.group()})", False
        raise UnitSyntaxError(f"unexpected {text!r}")

    def group(self) -> str:
        """A parenthesised product, the ``(`` taken."""
        self.depth += 1
        if self.depth > _MAX_DEPTH:
            raise UnitSyntaxError(f"parentheses nested more than {_MAX_DEPTH} deep")
        inner = self.product()
        self.expect(")")
        self.depth -= 1
        return inner

    def name(self, text: str) -> str:
        if text.lower() in ("inf", "infinity", "nan") or text.startswith("granosc_"):
            raise UnitSyntaxError(f"unknown unit {text!r}", unknown=text)
        if self.reduced:
            if text in _GRAIN_UNITS:
                return _GRAIN_UNITS[text]
            if text in _GRAIN_PRODUCTS:
                return "(" + "*".join(_GRAIN_UNITS[s] for s in _GRAIN_PRODUCTS[text]) + ")"
        return text

    def exponent(self) -> str:
        """A signed number, or a parenthesised signed number or ratio."""
        sign = "-" if self.peek("-") and self.take("-") else ""
        if self.peek("("):
            self.take("(")
            if self.peek("-"):
                self.take("-")
                sign = "" if sign else "-"
            top = self.number()
            if self.peek("/"):
                self.take("/")
                bottom = self.number()
                if float(bottom) == 0:
                    raise UnitSyntaxError("an exponent with denominator zero")
                self.expect(")")
                return f"({sign}{top}/{bottom})"
            self.expect(")")
            return f"({sign}{top})"
        return f"({sign}{self.number()})"

    def number(self) -> str:
        kind, text, _ = self.take("an exponent")
        if kind != "number":
            raise UnitSyntaxError(f"expected a number as the exponent, found {text!r}")
        if len(text) > MAX_EXPONENT_CHARS:
            raise UnitSyntaxError(f"the exponent {text!r} is longer than {MAX_EXPONENT_CHARS} characters")
        return text


_lock = threading.Lock()
_registry: Any = None
#: Readings of this process, by unit text.
_readings: dict[str, UnitReading] = {}
#: Whether the on-disk table of readings was read into _readings yet.
_disk_read = False
_CACHE_MATERIAL = {"what": "pint readings of unit texts", "format": _READING_FORMAT}


def _pint_files() -> list[tuple[str, bool]]:
    """The files a reading depends on: pint's unit definitions and this module."""
    import importlib.util
    import os

    spec = importlib.util.find_spec("pint")  # finds, does not import
    files = [(__file__, True)]
    if spec is not None and spec.submodule_search_locations:
        files.append((os.path.join(next(iter(spec.submodule_search_locations)), "default_en.txt"), False))
    return files


def _unit_registry() -> Any:
    """pint's registry, built once per process, with the grain's three symbols
    as dimensions of their own."""
    global _registry
    with _lock:
        if _registry is None:
            import pint

            # exact factors (fractions), rounded once to a double: in floats pint's own products
            # made g/cm^3 999.9999999999999 kg/m^3, 1 ulp from the 1000 the unit is
            registry: Any = pint.UnitRegistry(non_int_type=Fraction)
            for name in _GRAIN_UNITS.values():
                registry.define(f"{name} = [{name}]")
            _registry = registry
        return _registry


def _from_disk() -> None:
    """The readings of earlier processes, from granosc's cache, once per process."""
    global _disk_read
    if _disk_read:
        return
    _disk_read = True
    from . import cache

    stored = cache.read("units", _CACHE_MATERIAL)
    if not isinstance(stored, dict):
        return
    for text, data in stored.items():
        try:
            _readings.setdefault(text, UnitReading.from_json(text, data))
        except (ValueError, TypeError, ZeroDivisionError):  # a corrupt entry: read again by pint
            continue


def _to_disk() -> None:
    """The readings of this process (and those read from the cache) into the
    cache, the newest :data:`_MAX_CACHED_READINGS` of them."""
    from . import cache

    newest = list(_readings.items())[-_MAX_CACHED_READINGS:]
    cache.write("units", _CACHE_MATERIAL, {t: r.to_json() for t, r in newest}, files=_pint_files())


def _unit_text(units: Any) -> str:
    """pint's units by their symbols, ``kg * m ** -3`` (its own formatter cannot format
    the exact exponents of a registry of fractions)."""
    symbol = units._REGISTRY.get_symbol
    return " * ".join(symbol(u) if e == 1 else f"{symbol(u)} ** {e}" for u, e in dict(units._units).items()) or "1"


def _exponent(value: float) -> Fraction:
    return Fraction(value).limit_denominator(_EXPONENT_DENOMINATOR)


def _read_with_pint(text: str) -> UnitReading:
    grammar = _Grammar(text)
    pint_text = grammar.read()
    registry = _unit_registry()
    import pint

    try:
        quantity = registry.parse_expression(pint_text)
        base = quantity.to_base_units()
        scale = float(base.magnitude)
        dims = dict(base.dimensionality)
        root = dict(registry.get_root_units(quantity.units)[1]._units)  # pint's root units keep the radian
    except pint.UndefinedUnitError as exc:
        unknown = exc.unit_names[0] if getattr(exc, "unit_names", None) else str(exc)
        raise UnitSyntaxError(f"unknown unit {unknown!r}", unknown=unknown) from None
    except Exception as exc:  # the grammar let it through, but pint cannot make sense of it (degC/s, ...)
        raise UnitSyntaxError(f"pint cannot read it ({type(exc).__name__}: {clip(exc)})") from None
    si = [Fraction(0)] * 3
    grain = [Fraction(0)] * 3
    for dim, e in dims.items():
        key = dim.strip("[]")
        if key in ("mass", "length", "time"):
            si[("mass", "length", "time").index(key)] = _exponent(e)
        elif key in _GRAIN_UNITS.values():
            grain[list(_GRAIN_UNITS.values()).index(key)] = _exponent(e)
        else:
            what = f"{key} ({_unit_text(base.units)})"
            raise UnitSyntaxError(f"it measures {what}, which no granosc quantity is", measures=what)
    if not math.isfinite(scale) or scale == 0:
        raise UnitSyntaxError(f"one of it is {scale!r} in SI")
    return UnitReading(
        text, scale, (si[0], si[1], si[2]), _exponent(root.get("radian", 0)), (grain[0], grain[1], grain[2])
    )


def unit_reading(text: str) -> UnitReading:
    """What the unit ``text`` means (SI scale, dimension, grain symbols), read by pint.

    Readings are kept for the process and in granosc's on-disk cache, so
    pint is imported only for a unit never read before.

    Parameters
    ----------
    text : str
        A unit: ``"mm"``, ``"g/cm^3"``, ``"mg/d"``, ``"sqrt(d/g)"``,
        ``""`` (a pure number).

    Raises
    ------
    UnitSyntaxError
        A :class:`granosc.ParameterError`: the text is longer than
        :data:`MAX_UNIT_CHARS`, is not a unit of the module's grammar, names
        a unit pint does not know, or measures something no granosc quantity
        is (a temperature, a current).

    Examples
    --------
    >>> unit_reading("kPa").scale, unit_reading("kPa").dimension == SI_DIMENSIONS["Pa"]
    (1000.0, True)
    >>> unit_reading("10**10**10")
    Traceback (most recent call last):
    ...
    granosc.units.UnitSyntaxError: a number inside a unit ('10') stands only as an exponent or as the 1 of 1/s
    """
    text = text.strip()
    if not text:
        zero = Fraction(0)
        return UnitReading("", 1.0, (zero, zero, zero), zero, (zero, zero, zero))
    if len(text) > MAX_UNIT_CHARS:
        raise UnitSyntaxError(f"a unit of {len(text)} characters; expected at most {MAX_UNIT_CHARS}")
    found = _readings.get(text)
    if found is None:
        _from_disk()
        found = _readings.get(text)
    if found is None:
        found = _read_with_pint(text)
        _readings[text] = found
        _to_disk()
    return found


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

    def size(self, grain: tuple[Fraction, Fraction, Fraction]) -> float:
        """SI size of ``m**a * g**b * d**c`` for ``grain = (a, b, c)``.

        Parameters
        ----------
        grain : tuple of Fraction
            The exponents of the particle mass, gravity and the grain
            diameter (:attr:`UnitReading.grain`).

        Computed as the old table did for the field's named units (``m g / d``
        as ``(m*g)/d``, ``sqrt(d/g)`` as ``math.sqrt(d/g)``), so that their
        values are the same to the last bit.

        Raises
        ------
        ParameterError
            The size is not finite for these grains (``d = 0``).

        Examples
        --------
        >>> from fractions import Fraction as F
        >>> ReducedUnits(d=1e-3, g=10.0, m=1e-6).size((F(1), F(1), F(-1)))  # m g/d, N/m
        0.009999999999999998
        """
        half = all((2 * e).denominator == 1 for e in grain) and any(e.denominator == 2 for e in grain)
        twice = tuple(2 * e if half else e for e in grain)
        try:
            if all(e.denominator == 1 for e in twice):
                top = bottom = 1.0
                first_top = first_bottom = True
                for value, e in zip((self.m, self.g, self.d), twice, strict=True):
                    if e > 0:
                        top = value ** int(e) if first_top else top * value ** int(e)
                        first_top = False
                    elif e < 0:
                        bottom = value ** int(-e) if first_bottom else bottom * value ** int(-e)
                        first_bottom = False
                out = top / bottom if not first_bottom else top
                out = math.sqrt(out) if half else out
            else:
                out = self.m ** float(grain[0]) * self.g ** float(grain[1]) * self.d ** float(grain[2])
        except (ZeroDivisionError, OverflowError, ValueError):
            out = math.inf
        if not math.isfinite(out):
            raise ParameterError(
                f"the reduced unit m^{grain[0]} g^{grain[1]} d^{grain[2]} is not finite for "
                f"d = {self.d:g} m, g = {self.g:g} m/s^2, m = {self.m:g} kg"
            )
        return out

    def factor(self, unit: str) -> float:
        """SI size of one reduced ``unit`` (``"d"``, ``"mg/d"``, ``"sqrt(d/g)"``, ...).

        Parameters
        ----------
        unit : str
            A unit that names the grain's symbols (see the module's notes).

        Raises
        ------
        KeyError
            ``unit`` is not a reduced unit (it names no grain symbol, or is
            no unit at all).
        ParameterError
            The unit is not finite for these grains (``d = 0``).

        Examples
        --------
        >>> ReducedUnits(d=4e-4, g=9.81, m=8.4e-8).factor("d")  # m
        0.0004
        """
        try:
            reading = unit_reading(unit)
        except ParameterError:
            raise KeyError(unit) from None
        if not reading.reduced:
            raise KeyError(unit)
        try:
            return reading.scale * self.size(reading.grain)
        except ParameterError:
            raise ParameterError(
                f"the reduced unit {unit!r} is not finite for d = {self.d:g} m, g = {self.g:g} m/s^2"
            ) from None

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


def _accepted(si_unit: str) -> str:
    return f"any unit of {QUANTITY_NAMES.get(si_unit, si_unit)}, such as {_EXAMPLES.get(si_unit, si_unit)}"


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
        ``2.5e5`` (taken as SI), ``"2e5 mg/d"``, ``"44 GPa"`` or ``"6/5"``.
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
    granosc.errors.ParameterError: p0 = '0.4 mm': 'mm' measures a length (m), but p0 is a pressure (Pa); ...
    """
    return float(parse_number(value, si_unit, name=name, reduced=reduced))


def _si_itself(unit: str, si_unit: str) -> bool:
    """Whether ``unit`` is the SI unit of the quantity with no scale (``"Pa"``
    for a pressure, ``""`` for a pure number), so that an exact number stays exact."""
    try:
        reading = unit_reading(unit)
    except ParameterError:
        return False
    return reading.scale == 1.0 and not reading.reduced and reading.measures(si_unit)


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
            raise ParameterError(
                f"{name}: an exact number of about {digits} digits; expected at most "
                f"{MAX_EXACT_DIGITS} digits (give a float such as 1.5e300 for a huge value)"
            )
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
    exact = ratio is not None and _si_itself(ratio.group(3) or "", si_unit)
    if ratio and ratio.group(2) is not None and not exact:
        as_ratio = f"{ratio.group(1)}/{ratio.group(2)}" + ("" if si_unit == "1" else f" {si_unit}")
        raise ParameterError(
            f"{name} = {clip(repr(value))}: a ratio is read in the SI unit of {name} only, "
            f"as {as_ratio!r}; for another unit give a decimal number with it"
        )
    if ratio and exact:
        num, den = ratio.group(1), ratio.group(2)
        if den is not None and int(den) == 0:
            raise ParameterError(f"{name} = {clip(repr(value))}: a ratio with denominator zero")
        number_ = Fraction(int(num), int(den)) if den is not None else int(num)
        return parse_number(number_, si_unit, name=name)
    match = _NUMBER.match(value)
    if not match:
        hint = "a number followed by a unit, e.g. '0.4 mm', or a ratio such as '6/5'"
        raise ParameterError(f"{name} = {clip(repr(value))}: expected {hint}")
    number = float(match.group(1))
    unit = match.group(2)
    what = QUANTITY_NAMES.get(si_unit, si_unit)
    try:
        reading = unit_reading(unit)
    except UnitSyntaxError as exc:
        if exc.unknown is not None:
            said = f"unknown unit {clip(repr(exc.unknown))}"
            if exc.unknown != unit:
                said += f" in {clip(repr(unit))}"
        elif exc.measures is not None:
            said = f"{clip(repr(unit))} measures {exc.measures}, but {name} is {what} ({si_unit})"
            raise ParameterError(
                f"{name} = {clip(repr(value))}: {said}; units accepted: {_accepted(si_unit)}"
            ) from None
        else:
            said = f"cannot read its unit: {exc}"  # the value, echoed before, shows the unit
        raise ParameterError(
            f"{name} = {clip(repr(value))}: {said}; {name} is {what} ({si_unit}), units accepted: {_accepted(si_unit)}"
        ) from None
    if reading.reduced and reduced is None:
        raise ParameterError(
            f"{name} = {clip(repr(value))}: the reduced unit {unit!r} needs the grains (d, rho_s, g) to be known"
        )
    if not reading.measures(si_unit):
        raise ParameterError(
            f"{name} = {clip(repr(value))}: {clip(repr(unit))} measures {reading.text_of_dimension()}, "
            f"but {name} is {what} ({si_unit}); units accepted: {_accepted(si_unit)}"
        )
    factor = reading.scale
    if reduced is not None and reading.reduced:
        try:
            factor = reading.scale * reduced.size(reading.grain)
        except ParameterError:
            raise ParameterError(
                f"the reduced unit {unit!r} is not finite for d = {reduced.d:g} m, g = {reduced.g:g} m/s^2"
            ) from None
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
