"""CSV rows from columns of numbers and texts, vectorised with numpy.

The text is byte for byte what the plain Python writer of a sweep's rows
gives (one ``"%.17g" % x`` per number, ``True``/``False`` per flag, a text
quoted as the :mod:`csv` module quotes it, cells joined by ``,``, each row
ended by ``\\n``), at a fraction of its cost: about 0.45 us per number there,
no Python per value here on the common path.

How a number is written without Python
--------------------------------------
``"%.17g" % x`` is the correctly rounded 17-digit significand ``D``
(``10**16 <= D < 10**17``) and decimal exponent ``e`` of ``|x|``, laid out
positionally for ``-4 <= e < 17`` and as ``d.ddd...e±XX`` otherwise, trailing
zeros (and a point left last) stripped.  :func:`decimal_digits` finds ``e``
exactly (the binary exponent gives it to within one; one comparison with the
smallest double not below ``10**e`` decides), then ``|x| * 10**(16 - e)`` as an
unevaluated sum of two doubles: the 53-bit significand times ``10**(16 - e)``
kept to 106 bits, by Dekker's exact product, so that the scaled value is known
to about 3e-14 of a unit (exactly where ``10**(16 - e)`` is itself a double).
Its rounding to an integer is then certain unless its fraction lies within
:data:`TIE_MARGIN` of one half; those few values are left *undecided* and
written by Python's own ``"%.17g"``: a digit is never guessed.

Each cell is laid out in whole 8-byte words, its unused bytes 0: a float's
lead (sign, the ``0.`` and zeros of a small number) where its block needs
one, its digits with the point in three words (digits, and the same moved one
byte on, masked by a table of layouts), its exponent where its block needs
one; a text from a table of the column's distinct texts, each quoted once;
each cell ends with its separator (``,``, or ``\\n`` after the last).  A
block of rows is the cells side by side, and becomes text by dropping every 0
byte (``bytes.translate``, in C), so that the cells' varying widths cost
nothing per value.  A float column's runs of equal values (a grid's outer
axis) are made once per run.

May import: :mod:`granosc.errors` only.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import cache

import numpy as np

from ..errors import ParameterError

__all__ = [
    "BLOCK_ROWS",
    "TIE_MARGIN",
    "RUN_SHARE",
    "TEXT_SCANS",
    "TEXT_WORDS",
    "PRECISION",
    "Digits",
    "decimal_digits",
    "format_g17",
    "csv_text",
    "csv_rows",
    "write_rows",
]

#: Rows formatted at once by :func:`write_rows`: about 3 MB of words for a
#: sweep's rows (12 columns), small enough that numpy's temporaries stay in
#: the cache (65536 rows were 1.8 times slower where measured).
BLOCK_ROWS = 8192

#: How close to one half (in units of the 17th significant digit) the fraction
#: of a scaled value may come before its rounding is left to Python: the
#: scaled value is known to about 3e-14 (the 106-bit power of ten, three
#: roundings of the low word, a scale of at most 2**5), so 2**-30 (9.3e-10)
#: leaves a factor of 3e4; about two values in a billion, and the exact ties
#: of numbers below 1e-6, are written by Python.
TIE_MARGIN = 2.0**-30

#: Significant digits of ``"%.17g"``.
PRECISION = 17

# The decimal exponents of positive doubles (5e-324 to 1.8e308), and the powers
# of ten that scale them to 17 digits: 10**(16 - e).
_E_MIN, _E_MAX = -324, 308
_K_MIN, _K_MAX = PRECISION - 1 - _E_MAX, PRECISION - 1 - _E_MIN
# frexp's binary exponents of positive doubles: 2**-1074 = 0.5 * 2**-1073; the largest is below 2**1024.
_X_MIN, _X_MAX = -1073, 1024
# Veltkamp's splitting constant (2**27 + 1): a double as two halves of 26 bits, whose products are exact.
_SPLIT = 134217729.0
_TOP = 10**PRECISION
_LOW = 10 ** (PRECISION - 1)
# Words of 8 bytes, bytes in file order: a float cell is 3 to 5 of them (lead, a body of 3, exponent).
_U64 = np.dtype("<u8")
_BODY = 3
_POSITIONAL = range(-4, PRECISION)  # the exponents %g writes positionally
_EXP_ROW = len(_POSITIONAL)  # the layout row of every exponential cell
_ROWS = (*_POSITIONAL, None)
_SPECIALS = ("nan", "inf", "-inf", "0", "-0")
#: A float column's block with at most this share of runs (rows unlike the row before: a swept
#: quantity of the outer axis of a grid, a constant) is made run by run.
RUN_SHARE = 0.5
#: Distinct texts of an object column found by comparing the whole column to
#: each (a sweep's kinds and regimes are fewer), before the rest is hashed value by value.
TEXT_SCANS = 8
#: The longest text cell (in words of 8 bytes) laid out in every row of its
#: column: a block costs about 5 ns a word a row, so that beyond 4 kB one text
#: would make the block slower than the Python path (4.5 us a row), taken then.
TEXT_WORDS = 512
# Integers written from a table of their cells (one word each: "-1000," is 6 bytes).
_INT_MIN, _INT_END = -1000, 10000
_SEPARATORS = (b",", b"\n")


@dataclass(frozen=True)
class Digits:
    """The 17 significant digits of doubles, as ``"%.17g"`` rounds them.

    Parameters
    ----------
    significand : ndarray of int64
        ``D``, ``10**16 <= D < 10**17``: ``|x|`` is ``D * 10**(exponent - 16)``
        correctly rounded (ties to even); 0 where not decided.
    exponent : ndarray of int64
        ``e``, the decimal exponent after rounding (``1e16 <= |x| * 10**(16 - e)``).
    decided : ndarray of bool
        False where the digits are not vouched for (within :data:`TIE_MARGIN`
        of a tie, or ``x`` zero, infinite or NaN): format those another way.
    """

    significand: np.ndarray
    exponent: np.ndarray
    decided: np.ndarray


@dataclass(frozen=True)
class _Numbers:
    """The constants of :func:`decimal_digits` and of a body's digits, built once (about 20 ms)."""

    threshold: np.ndarray  # by frexp's exponent x, from _X_MIN: the smallest double >= 10**(E + 1), E =
    # floor(log10(2**(x - 1))): a number of the binade is at exponent E or E + 1
    exponent: np.ndarray  # by 2 (x - _X_MIN) + (a >= threshold): the decimal exponent e
    scaling: np.ndarray  # (5, same): 10**(16 - e) = (hi + lo) * 2**shift, hi in [1, 2] split in a top
    # of 26 bits and the rest (Veltkamp); rows hi, top, hi - top, lo, and the
    # scale 2**(x - 53 + shift) of a frexp mantissa times 2**53
    quad: np.ndarray  # the four digits of 0..9999 as characters in bytes 0-3 of a word
    quad_high: np.ndarray  # ... in bytes 4-7
    digit: np.ndarray  # one digit's character in byte 0
    kept: np.ndarray  # by group i (0..3) of four digits and its value: 4 i + its digits to its
    # last non-zero one


@dataclass(frozen=True)
class _Cells:
    """The words of cells ending in one separator, built once per separator."""

    layout: np.ndarray  # 9 words by layout row * 18 + digits kept: the body's 3 masks of digits, 3 of
    # digits moved one byte for the point, 3 words with the point and separator
    lead: np.ndarray  # by sign * 22 + layout row: the sign and the 0.000 of small numbers
    exponent: np.ndarray  # e+XX and the separator, by e from _E_MIN
    special: np.ndarray  # the cells of _SPECIALS, a word each
    flag: np.ndarray  # False, True
    integer: np.ndarray  # the cells of _INT_MIN .. _INT_END - 1


def _words(data: bytes, count: int, at: int = 0) -> np.ndarray:
    """``count`` words holding ``data`` from byte ``at``, the rest 0."""
    buf = np.zeros(8 * count, np.uint8)
    buf[at : at + len(data)] = np.frombuffer(data, np.uint8)
    return buf.view(_U64)


def _word(data: bytes, at: int = 0) -> np.uint64:
    return _words(data, 1, at)[0]


def _byte_mask(lo: int, hi: int) -> np.ndarray:
    """The 3 words of a body with its bytes lo..hi-1 all ones."""
    buf = np.zeros(8 * _BODY, np.uint8)
    buf[lo:hi] = 0xFF
    return buf.view(_U64)


def _floor_log10_pow2(n: int) -> int:
    """floor(log10(2**n)), exactly."""
    return len(str(2**n)) - 1 if n >= 0 else -len(str(2**-n))


def _least_double_at_least(value: Fraction) -> float:
    """The smallest double >= ``value`` (so that ``x >= 10**e`` is one comparison of doubles)."""
    f = float(value)  # correctly rounded: int / int
    return f if Fraction(f) >= value else float(np.nextafter(f, np.inf))


@cache
def _numbers() -> _Numbers:
    power = {}
    for k in range(_K_MIN, _K_MAX + 1):
        exact = Fraction(10) ** k
        shift = exact.numerator.bit_length() - exact.denominator.bit_length()
        if exact < Fraction(2) ** shift:
            shift -= 1
        scaled = exact / Fraction(2) ** shift  # in [1, 2)
        hi = float(scaled)
        top = _SPLIT * hi - (_SPLIT * hi - hi)
        power[k] = (hi, top, hi - top, float(scaled - Fraction(hi)), shift)
    binades = range(_X_MIN, _X_MAX + 1)
    low_exponent = [_floor_log10_pow2(x - 1) for x in binades]
    threshold = np.array(
        [_least_double_at_least(Fraction(10) ** (e + 1)) if e < _E_MAX else np.inf for e in low_exponent]
    )
    exponent = np.array([e + up for e in low_exponent for up in (0, 1)], np.int64)
    scaling = np.zeros((5, len(exponent)))
    for i, (x, e) in enumerate(zip(np.repeat(binades, 2).tolist(), exponent.tolist(), strict=True)):
        hi, top, rest, lo, shift = power[PRECISION - 1 - min(max(e, _E_MIN), _E_MAX)]
        scaling[:, i] = hi, top, rest, lo, math.ldexp(1.0, min(max(x - 53 + shift, -1022), 1023))
    texts = np.frombuffer("".join(f"{v:04d}" for v in range(10000)).encode(), np.uint8).reshape(10000, 4)
    quad = np.zeros((10000, 8), np.uint8)
    quad[:, :4] = texts
    quad_high = np.zeros((10000, 8), np.uint8)
    quad_high[:, 4:] = texts
    digit = np.zeros((10, 8), np.uint8)
    digit[:, 0] = np.frombuffer(b"0123456789", np.uint8)
    length4 = np.array([len(f"{v:04d}".rstrip("0")) for v in range(10000)], np.int64)
    return _Numbers(
        threshold=threshold,
        exponent=exponent,
        scaling=scaling,
        quad=quad.view(_U64).ravel(),
        quad_high=quad_high.view(_U64).ravel(),
        digit=digit.view(_U64).ravel(),
        kept=np.stack([4 * i + length4 for i in range(4)]),
    )


def _body_layout(e: int | None, kept: int, separator: bytes) -> np.ndarray:
    """The 9 layout words of a body of ``kept`` significant digits at exponent
    ``e`` (None: exponential, whose exponent word holds the separator): the masks
    of the digits in place, of the digits moved one byte on, and the point and
    separator."""
    if e is None:  # d.ddde+XX
        point, width = (1, kept + 1) if kept > 1 else (None, kept)
    elif e >= 0:  # ddd.ddd: the integer part always
        digits = max(kept, e + 1)
        point, width = (e + 1, digits + 1) if kept > e + 1 else (None, digits)
    else:  # 0.000ddd: the 0.000 is the lead's
        point, width = None, kept
    words = np.zeros(3 * _BODY, _U64)
    fixed = np.zeros(8 * _BODY, np.uint8)
    if point is None:
        words[0:3] = _byte_mask(0, width)
    else:
        words[0:3] = _byte_mask(0, point)
        words[3:6] = _byte_mask(point + 1, width)
        fixed[point] = ord(".")
    if e is not None:
        fixed[width] = separator[0]
    words[6:9] = fixed.view(_U64)
    return words


@cache
def _cells(separator: bytes) -> _Cells:
    layout = np.stack(
        [_body_layout(e, k, separator) if k else np.zeros(3 * _BODY, _U64) for e in _ROWS for k in range(PRECISION + 1)]
    ).T.copy()
    lead = np.array(
        [
            _word((sign + ("0." + "0" * (-e - 1) if e is not None and e < 0 else "")).encode())
            for sign in ("", "-")
            for e in _ROWS
        ]
    )
    exponent = np.array([_word(f"e{e:+03d}".encode() + separator) for e in range(_E_MIN, _E_MAX + 2)])
    special = np.array([_word(text.encode() + separator) for text in _SPECIALS])
    integer = np.array([_word(b"%d" % v + separator) for v in range(_INT_MIN, _INT_END)])
    return _Cells(
        layout=layout,
        lead=lead,
        exponent=exponent,
        special=special,
        flag=np.array([_word(b"False" + separator), _word(b"True" + separator)]),
        integer=integer,
    )


def decimal_digits(values) -> Digits:
    """The 17 significant digits and the decimal exponent of each double, as
    ``"%.17g"`` rounds them, or *undecided* where that cannot be vouched for.

    Parameters
    ----------
    values : array_like of float
        Any doubles; zeros, infinities and NaNs come back undecided.

    Examples
    --------
    >>> d = decimal_digits([0.1, 2.0 ** -25, 0.0])
    >>> d.significand[0], d.exponent[0], d.decided.tolist()  # 2**-25 is an exact tie: left to Python
    (np.int64(10000000000000001), np.int64(-1), [True, False, False])
    """
    digits = _digits(np.asarray(values, dtype=np.float64).ravel())
    digits.significand[~digits.decided] = 0
    return digits


def _digits(x: np.ndarray) -> Digits:
    """:func:`decimal_digits` of the doubles ``x``, but 10**16 where not decided."""
    t = _numbers()
    a = np.abs(x)
    usual = np.isfinite(a) & (a != 0)
    if not usual.all():
        a = np.where(usual, a, 1.0)
    mantissa, binary = np.frexp(a)
    binade = binary - _X_MIN
    at = 2 * binade + (a >= t.threshold[binade])
    e = t.exponent[at]  # floor(log10(a)), exactly
    h, top, h_low, low, scale = t.scaling[:, at]
    m = mantissa * 2.0**53  # an integer in [2**52, 2**53): a = m * 2**(binary - 53)
    # m * (h + low): the product m * h exactly as p + err (Dekker), m * low to 53 bits
    p = m * h
    c = _SPLIT * m
    m_top = c - (c - m)
    m_low = m - m_top
    err = ((m_top * top - p) + m_top * h_low + m_low * top) + m_low * h_low
    err += m * low
    p *= scale  # >= 1e16 > 2**53: an integer
    err *= scale
    nearest = np.rint(err)
    significand = p.astype(np.int64) + nearest.astype(np.int64)
    near = np.abs(err - nearest) > 0.5 - TIE_MARGIN
    decided = usual
    if near.any():
        # 10**k for 0 <= k <= 22 is a double (low = 0): then p + err is the scaled value exactly, and a
        # tie goes to the even neighbour; elsewhere a fraction near one half is left to Python
        exact = np.flatnonzero(near & (low == 0))
        below = p[exact].astype(np.int64) + np.floor(err[exact]).astype(np.int64)
        f = err[exact] - np.floor(err[exact])
        significand[exact] = below + ((f > 0.5) | ((f == 0.5) & (below % 2 == 1)))
        decided = usual & ~near
        decided[exact] = usual[exact]
    lowest, highest = significand.min(), significand.max()
    if lowest < _LOW or highest > _TOP:  # never seen (the zeros and NaNs are scaled 1.0)
        decided = decided & (significand >= _LOW) & (significand <= _TOP)
    if highest >= _TOP:  # 9.99...95 rounded up to the next power of ten: %e's exponent moves with it
        carried = significand == _TOP
        significand[carried] = _LOW
        e = e + carried
    if not decided.all():
        significand[~decided] = _LOW
    return Digits(significand=significand, exponent=e, decided=decided)


def _float_cells(values: np.ndarray, separator: bytes) -> np.ndarray:
    """Each double's ``"%.17g"`` and ``separator`` as a row of 3 to 5 words (rows x
    words): the sign and ``0.000`` of small numbers, where a row needs them; the
    digits with the point in three; the exponent, where a row is exponential."""
    x = np.asarray(values, dtype=np.float64)
    n = len(x)
    bits = x.view(np.int64)  # equal bits, not equal values: -0.0 == 0.0
    change = np.ones(n, bool)
    np.not_equal(bits[1:], bits[:-1], out=change[1:])
    if np.count_nonzero(change) <= RUN_SHARE * n:  # a grid's outer axis, a constant: each run's value made once
        return _float_cells(x[change], separator)[np.cumsum(change) - 1]
    t = _numbers()
    cells = _cells(separator)
    digits = _digits(x)
    s, e, decided = digits.significand, digits.exponent, digits.decided
    q = s // 10  # the first 16 digits
    last = s - 10 * q  # the 17th
    first8 = q // 10**8
    next8 = q - first8 * 10**8
    groups = []
    for eight in (first8, next8):
        high = eight // 10**4
        groups += [high, eight - high * 10**4]
    kept = t.kept[0][groups[0]]  # significant digits, to the last non-zero one
    for i in (1, 2, 3):
        kept = np.where(groups[i] != 0, t.kept[i][groups[i]], kept)
    kept = np.where(last != 0, PRECISION, kept)
    row = np.where((e >= _POSITIONAL.start) & (e < _POSITIONAL.stop), e - _POSITIONAL.start, _EXP_ROW)
    lead = cells.lead[np.signbit(x) * len(_ROWS) + row]
    undecided = np.flatnonzero(~decided)
    first = int(bool(len(undecided)) or lead.any())  # a lead word: some rows have one, or are written otherwise
    exponential = row == _EXP_ROW
    out = np.empty((n, first + _BODY + int(exponential.any())), _U64)
    if first:
        out[:, 0] = lead
    at = row * (PRECISION + 1) + kept
    lay = [word[at] for word in cells.layout]
    x0 = t.quad[groups[0]] | t.quad_high[groups[1]]
    x1 = t.quad[groups[2]] | t.quad_high[groups[3]]
    x2 = t.digit[last]
    eight, back = np.uint64(8), np.uint64(56)
    # each body word: its digits before the point, the point, and the digits after it moved one byte on
    for j, (word, moved) in enumerate(
        ((x0, x0 << eight), (x1, (x1 << eight) | (x0 >> back)), (x2, (x2 << eight) | (x1 >> back)))
    ):
        word &= lay[j]
        moved &= lay[_BODY + j]
        word |= moved
        word |= lay[2 * _BODY + j]
        out[:, first + j] = word
    if out.shape[1] > first + _BODY:
        out[:, -1] = np.where(exponential, cells.exponent[np.clip(e, _E_MIN, _E_MAX + 1) - _E_MIN], np.uint64(0))
    if len(undecided):
        v = x[undecided]
        code = np.where(np.isnan(v), 0, np.where(np.isinf(v), np.where(v > 0, 1, 2), np.where(np.signbit(v), 4, 3)))
        usual = np.isfinite(v) & (v != 0)
        out[undecided] = 0
        out[undecided[~usual], 0] = cells.special[code[~usual]]
        for i in undecided[usual].tolist():  # within TIE_MARGIN of a tie: Python rounds it (26 bytes at most)
            # printf's %.17g, the format the CSV promises, written as it is specified
            out[i] = _words(("%.17g" % float(x[i])).encode("ascii") + separator, out.shape[1])  # noqa: UP031
    return out


def _compact(words: np.ndarray) -> str:
    """The text of a block of cell words: every 0 byte dropped."""
    # C, ~0.6 ns a byte: 1.6 times numpy's mask; a lone surrogate of a text comes back as it was
    return words.tobytes().translate(None, b"\0").decode("utf-8", "surrogatepass")


def format_g17(values) -> list[str]:
    """``"%.17g" % x`` of each double, through the vectorised path.

    Examples
    --------
    >>> format_g17([0.1, 1e16, 1e17, -0.0, float("nan"), 2.0 ** -1074])
    ['0.10000000000000001', '10000000000000000', '1e+17', '-0', 'nan', '4.9406564584124654e-324']
    """
    x = np.asarray(values, dtype=np.float64).ravel()
    if not len(x):
        return []
    return _compact(_float_cells(x, b"\n"))[:-1].split("\n")


def csv_text(value: str) -> str:
    """A text cell as the csv module writes it (quoted where it holds a comma, quote or line break).

    Examples
    --------
    >>> csv_text('a "b", c'), csv_text("plain")
    ('"a ""b"", c"', 'plain')
    """
    if any(c in value for c in ',"\r\n'):
        return '"' + value.replace('"', '""') + '"'
    return value


def _distinct(column: np.ndarray) -> tuple[list, np.ndarray]:
    """The distinct values of an object column (the first of each, in order) and
    each row's index among them.  Up to :data:`TEXT_SCANS` texts are found by
    comparing the column to each (numpy's ``==``, in C, 9 ns a value), while each
    is at least half of what is left; the rest through a dict (45 ns a value):
    the same grouping, for texts equal where their hashes are."""
    index = np.empty(len(column), np.intp)
    found: list = []
    rest, rows = column, np.arange(len(column))
    while len(rest) and len(found) < TEXT_SCANS and type(rest[0]) is str:
        try:
            same = rest == rest[0]
        except (TypeError, ValueError):  # an element that does not compare to a text: the dict decides
            break
        if not isinstance(same, np.ndarray) or same.dtype != bool or same.shape != rest.shape:
            break
        index[rows[same]] = len(found)
        found.append(rest[0])
        many = 2 * np.count_nonzero(same) < len(rest)  # a text of less than half the rest: hash the rest
        rest, rows = rest[~same], rows[~same]
        if many:
            break
    if len(rest):
        texts = rest.tolist()
        lookup = {t: i for i, t in enumerate(dict.fromkeys(texts), start=len(found))}
        index[rows] = np.fromiter(map(lookup.__getitem__, texts), np.intp, len(texts))
        found += list(lookup)
    return found, index


def _text_cells(column: np.ndarray, separator: bytes) -> tuple[np.ndarray, np.ndarray] | None:
    """The distinct values of an object column as cells (rows of words: ``str``
    quoted, then the separator), and each row's index among them; None where a
    text holds a NUL (the 0 bytes are dropped) or is longer than :data:`TEXT_WORDS` words."""
    found, index = _distinct(column)
    encoded = [csv_text(str(t)).encode("utf-8", "surrogatepass") + separator for t in found]  # each quoted once
    width = -(-max(map(len, encoded)) // 8)
    if width > TEXT_WORDS or any(b"\0" in b for b in encoded):
        return None
    return np.stack([_words(b, width) for b in encoded]), index


def _rows_python(columns: Sequence[np.ndarray]) -> str:
    """The rows, one Python call per value: for a column the vectorised path
    does not take (a dtype other than float, int, bool or object; a text with a
    NUL or of more than :data:`TEXT_WORDS` words)."""
    cells = []
    for col in columns:
        if col.dtype == object:
            texts = col.tolist()
            quoted = {t: csv_text(str(t)) for t in set(texts)}
            cells.append(list(map(quoted.__getitem__, texts)))
        elif col.dtype == bool:
            cells.append(["True" if v else "False" for v in col.tolist()])
        else:
            cells.append(list(map("%.17g".__mod__, col.tolist())))
    return "".join(line + "\n" for line in map(",".join, zip(*cells, strict=True)))


def _length(columns: Sequence[np.ndarray]) -> int:
    """The columns' common length."""
    lengths = {len(c) for c in columns}
    if len(lengths) > 1:
        raise ParameterError(
            f"CSV columns of lengths {', '.join(map(str, sorted(lengths)))}: expected columns of one length"
        )
    return lengths.pop() if lengths else 0


@dataclass(frozen=True)
class _Column:
    """How one column's cells are made: ``how`` (text, flag, integer, float), its
    values (for a text column: each row's index into ``table``)."""

    how: str
    values: np.ndarray
    separator: bytes
    table: np.ndarray | None = None


def _plan(columns: list[np.ndarray]) -> list[_Column] | None:
    """Each column's way to its cells, over the whole column (a text column's
    distinct values found once); None where one takes the Python path."""
    plan = []
    for i, col in enumerate(columns):
        separator = _SEPARATORS[i == len(columns) - 1]
        kind = col.dtype.kind
        if kind == "O":
            found = _text_cells(col, separator)
            if found is None:
                return None
            plan.append(_Column("text", found[1], separator, found[0]))
        elif kind == "b":
            plan.append(_Column("flag", col, separator))
        elif kind in "iu" and col.min() >= _INT_MIN and col.max() < _INT_END:
            plan.append(_Column("integer", col, separator))
        elif kind in "fiu" and col.dtype.itemsize <= 8:
            plan.append(_Column("float", col, separator))
        else:
            return None
    return plan


def _block(plan: list[_Column], lo: int, hi: int) -> str:
    """The text of rows lo..hi-1."""
    parts = []
    for c in plan:
        values = c.values[lo:hi]
        if c.how == "text":
            assert c.table is not None  # _plan gives every text column its table
            parts.append(c.table[values])
        elif c.how == "flag":
            parts.append(_cells(c.separator).flag[values.astype(np.intp)][:, None])
        elif c.how == "integer":
            parts.append(_cells(c.separator).integer[values.astype(np.intp) - _INT_MIN][:, None])
        else:
            parts.append(_float_cells(values, c.separator))
    return _compact(np.concatenate(parts, axis=1))


def csv_rows(columns: Sequence) -> str:
    """The CSV rows of ``columns`` side by side, each row ended by ``\\n``: a
    float or int column as ``"%.17g" % x``, a bool one as ``True``/``False``, an
    object one as ``str`` of each value quoted as the csv module would (:func:`csv_text`).

    Parameters
    ----------
    columns : sequence of 1-d arrays
        The columns, all of one length (their text all at once: see
        :func:`write_rows` for many rows).

    Raises
    ------
    ParameterError
        Columns of different lengths.

    Examples
    --------
    >>> import numpy as np
    >>> csv_rows([np.array([0.5, np.nan]), np.array(["a,b", ""], dtype=object), np.array([True, False]),
    ...           np.array([3, -1])])
    '0.5,"a,b",True,3\\nnan,,False,-1\\n'
    """
    fh = io.StringIO()
    write_rows(fh, columns, block_rows=max(1, _length([np.asarray(c) for c in columns])))
    return fh.getvalue()


def write_rows(fh, columns: Sequence, block_rows: int = BLOCK_ROWS) -> None:
    """Write :func:`csv_rows` of ``columns`` to the text file ``fh``, ``block_rows``
    rows at a time (one block's words in memory: 8 bytes a word, 3 to 5 words a number).

    Parameters
    ----------
    fh : text file
        Open for writing (``newline=""``: the rows end in ``\\n`` as given).
    columns : sequence of 1-d arrays
        The columns, all of one length.
    block_rows : int
        Rows formatted at once (:data:`BLOCK_ROWS`).

    Raises
    ------
    ParameterError
        Columns of different lengths, or ``block_rows`` below 1.

    Examples
    --------
    >>> import io, numpy as np
    >>> fh = io.StringIO()
    >>> write_rows(fh, [np.arange(3.0), np.array([True, False, True])], block_rows=2)
    >>> fh.getvalue()
    '0,True\\n1,False\\n2,True\\n'
    """
    if block_rows < 1:
        raise ParameterError(f"block_rows = {block_rows!r}: expected at least 1")
    columns = [np.asarray(c) for c in columns]
    n = _length(columns)
    if not n:
        return
    plan = _plan(columns)
    if plan is None:  # a column the vectorised path does not take: all of it as before, at once
        fh.write(_rows_python(columns))
        return
    for lo in range(0, n, block_rows):
        fh.write(_block(plan, lo, min(n, lo + block_rows)))
