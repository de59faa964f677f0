"""The vectorised CSV writer (granosc.io.csvrows) writes exactly what the
Python writer of a sweep's rows wrote: ``"%.17g" % x`` for every double, bools
as True/False, texts quoted as the csv module quotes them, rows in blocks."""

from __future__ import annotations

import doctest
import io
import math
import struct
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import granosc
import granosc.io.csvrows as csvrows
from granosc.analysis.sweep import RESULT_COLUMNS
from granosc.errors import ParameterError
from granosc.io.csvrows import csv_rows, decimal_digits, format_g17, write_rows

# --- the writer as it was (granosc.analysis.sweep._write_rows before the vectorised one), the reference ---


def _reference_text(value: str) -> str:
    if any(c in value for c in ',"\r\n'):
        return '"' + value.replace('"', '""') + '"'
    return value


def reference_write_rows(fh, columns) -> None:
    """The old ``_write_rows`` body, over a list of columns instead of names."""
    cells = []
    for col in columns:
        if col.dtype == object:
            texts = col.tolist()
            quoted = {t: _reference_text(str(t)) for t in set(texts)}
            cells.append(list(map(quoted.__getitem__, texts)))
        elif col.dtype == bool:
            cells.append(["True" if v else "False" for v in col.tolist()])
        else:
            cells.append(list(map("%.17g".__mod__, col.tolist())))
    if cells and cells[0]:
        fh.write("\n".join(map(",".join, zip(*cells, strict=True))))
        fh.write("\n")


def reference(columns) -> str:
    fh = io.StringIO()
    reference_write_rows(fh, [np.asarray(c) for c in columns])
    return fh.getvalue()


def new(columns, block_rows=csvrows.BLOCK_ROWS) -> str:
    fh = io.StringIO()
    write_rows(fh, columns, block_rows=block_rows)
    return fh.getvalue()


def g17(values) -> list[str]:
    return ["%.17g" % v for v in np.asarray(values, dtype=float).tolist()]  # noqa: UP031 (the reference: printf's format)


def bits(pattern: int) -> float:
    return struct.unpack("<d", struct.pack("<Q", pattern))[0]


# --- numbers ---


def _neighbours(values) -> np.ndarray:
    x = np.asarray(values, dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):  # the neighbours of the largest double and of NaN
        return np.concatenate([x, np.nextafter(x, np.inf), np.nextafter(x, -np.inf)])


def test_powers_of_ten_and_their_neighbours():
    powers = np.array([float(f"1e{e}") for e in range(-323, 309)])
    x = _neighbours(powers)
    x = np.concatenate([x, -x])
    assert format_g17(x) == g17(x)


def _exact_ties(x) -> np.ndarray:
    """Where x * 10**(16 - e) lies exactly halfway between two integers."""
    d = [f"{abs(v):.16e}" for v in x]
    return np.array(
        [
            (Fraction(v) * Fraction(10) ** (16 - int(s[19:])) * 2).denominator == 1
            and (Fraction(v) * Fraction(10) ** (16 - int(s[19:])) * 2).numerator % 2 == 1
            for v, s in zip(np.abs(x).tolist(), d, strict=True)
        ]
    )


def test_powers_of_two_and_their_neighbours():
    """Every binade's ends: the decimal exponent guessed from the binary one is decided right in each,
    and only exact ties are left to Python."""
    x = _neighbours([math.ldexp(1.0, n) for n in range(-1074, 1024)])
    x = x[np.isfinite(x) & (x > 0)]
    assert format_g17(x) == g17(x)
    undecided = ~decimal_digits(x).decided
    assert undecided.sum() <= 3
    assert _exact_ties(x[undecided]).all()


#: Values at the switches of %g: the exponent -4 and 17, 1e16 and 1e17 and
#: what rounds up to them, the extremes of the doubles.
SWITCHES = [
    9.9999999999999995e-5,
    1e-4,
    0.0001,
    0.00010000000000000001,
    9.99999999999999999e-5,
    1e-5,
    9.9999999999999991e-6,
    0.00099999999999999999,
    1e16,
    1e17,
    99999999999999984.0,
    99999999999999992.0,
    9999999999999998.0,
    9999999999999999.0,
    1e17 - 16,
    1e16 + 2,
    12345678901234567.0,
    123456789012345678.0,
    0.5,
    1.0,
    9.999999999999999,
    9.9999999999999995,
    99.999999999999986,
    0.0,
    -0.0,
    5e-324,
    1e-323,
    2.2250738585072014e-308,
    2.2250738585072009e-308,
    1.7976931348623157e308,
    -1.7976931348623157e308,
    math.inf,
    -math.inf,
    math.nan,
    -math.nan,
    bits(0x7FF8000000000001),
    bits(0xFFF0000000000001),
    0.1,
    0.2,
    0.3,
    1 / 3,
    2 / 3,
    1e22,
    1e23,
    9007199254740993.0,
    4.35,
    2.675,
    1.005,
]


def test_the_switches_of_g():
    x = _neighbours([v for v in SWITCHES if math.isfinite(v)] + [v for v in SWITCHES if not math.isfinite(v)])
    assert format_g17(x) == g17(x)


def test_exact_ties_go_to_the_even_neighbour_without_python():
    """x * 10**(16 - e) exactly halfway between two integers: where 10**(16 - e) is a double
    (1e-6 <= |x| < 1e17) the vectorised path decides it, to the even neighbour as C does."""
    rng = np.random.default_rng(7)
    m = rng.integers(2**52, 2**53, 5000).astype(float)
    x = m * 2.0 ** -rng.integers(1, 40, len(m))  # few fractional bits: many x * 10**k end in .5 exactly
    x = x[(x >= 1e-6) & (x < 1e17)]
    assert _exact_ties(x).sum() > 100, "the sample holds exact ties"
    assert decimal_digits(x).decided.all()
    assert format_g17(x) == g17(x)


def test_exact_ties_of_small_numbers_are_left_to_python():
    x = np.array([2.0**-25, 3 * 2.0**-26, 2.0**-24 * 5])
    assert format_g17(x) == g17(x) == ["2.9802322387695312e-08", "4.4703483581542969e-08", "2.9802322387695312e-07"]
    assert not decimal_digits(x[:1]).decided.any()


def test_random_doubles_are_decided_and_correct():
    """Doubles from random bit patterns: every one formatted as Python does, and
    all but a handful (within TIE_MARGIN of a tie: 2e-9 of them) without Python."""
    rng = np.random.default_rng(3)
    x = rng.integers(0, 2**64 - 1, 200000, dtype=np.uint64, endpoint=True).view(np.float64)
    assert format_g17(x) == g17(x)
    d = decimal_digits(x)
    usual = np.isfinite(x) & (x != 0)
    assert (~d.decided & usual).sum() <= 2
    expected = [f"{v:.16e}" for v in np.abs(x[d.decided]).tolist()]
    assert d.significand[d.decided].tolist() == [int(s[0] + s[2:18]) for s in expected]
    assert d.exponent[d.decided].tolist() == [int(s[19:]) for s in expected]


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True), min_size=1, max_size=60))
@example([5e-324, -5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 0.0, -0.0])
@example([9.9999999999999995e-5, 1e16, 1e17, 2.0**-25, 186714551458061.875])
def test_any_doubles_as_python_writes_them(values):
    assert format_g17(values) == g17(values)


@settings(max_examples=200, deadline=None)
@given(st.integers(-(2**63), 2**63 - 1), st.integers(-60, 60))
def test_doubles_of_few_digits_as_python_writes_them(mantissa, power):
    """Numbers with short decimal expansions and their neighbours (trailing zeros stripped, the point dropped)."""
    for digits in (mantissa % 10**6, mantissa):
        x = _neighbours([float(f"{digits}e{power}")])
        assert format_g17(x) == g17(x)


def test_runs_of_equal_values_as_python_writes_them():
    """A grid's outer axis or a constant column is made run by run: each run's
    value once, by its bits (0.0 and -0.0 are equal, not alike)."""
    values = np.array([0.0, -0.0, 0.0, np.nan, 2.0**-25, 1e300, -5e-324, 0.6007, 0.6007000000000001, np.inf])
    rng = np.random.default_rng(5)
    x = np.repeat(values, rng.integers(1, 30, len(values)))
    assert format_g17(x) == g17(x)
    grid = np.repeat(np.geomspace(41.0, 4109.0, 50), 100)
    assert format_g17(grid) == g17(grid)
    cols = [grid, np.full(len(grid), 0.6007), np.tile(np.linspace(0.595, 0.605, 100), 50)]
    assert new(cols, block_rows=333) == reference(cols)


# --- rows ---


def mixed_columns(n: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    f = rng.standard_normal(n) * 10.0 ** rng.integers(-30, 30, n)
    f[rng.random(n) < 0.2] = np.nan
    f[rng.random(n) < 0.05] = -0.0
    texts = np.array(
        [
            "periodic",
            "failed",
            'say "no", then\nleave',
            "naïve, ünïcode",
            "",
            "a\rb",
            "tab\tok",
            "\U0001d4b3 \ud800 lone",
        ],
        dtype=object,
    )
    return [
        np.geomspace(41.0, 4109.0, n),
        f,
        texts[rng.integers(0, len(texts), n)],
        rng.random(n) < 0.5,
        rng.integers(-1, 4, n),
        rng.integers(-(2**62), 2**62, n),
        np.array([None, 1.5, "x", 3, 1, True, 1.0, math.nan], dtype=object)[rng.integers(0, 8, n)],
        rng.random(n).astype(np.float32),
        rng.integers(-(10**5), 10**5, n).astype(np.int32),
        texts[rng.integers(0, 2, n)],
    ]


def test_rows_of_mixed_columns_as_the_old_writer():
    cols = mixed_columns(3000)
    assert new(cols) == reference(cols)
    assert new(cols, block_rows=7) == reference(cols)


def test_the_columns_of_a_sweep_as_the_old_writer(tmp_path):
    """SweepResult.write_csv (its rows through granosc.analysis.sweep._write_rows) equals the old writer's text."""
    swept = granosc.sweep(
        granosc.scenario_model("fig6").model, {"K": np.geomspace(41.0, 4109.0, 40), "nu0": [0.595, 0.6]}, nu=0.6007
    )
    path = tmp_path / "sweep.csv"
    swept.write_csv(path)
    cols = [swept.columns[k] for k in (*swept.names, *RESULT_COLUMNS)]
    assert path.read_text() == ",".join((*swept.names, *RESULT_COLUMNS)) + "\n" + reference(cols)
    assert len(path.read_text().splitlines()) == 81


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.integers(0, 40).flatmap(
        lambda n: st.tuples(
            hnp.arrays(np.float64, n, elements=st.floats(allow_nan=True, allow_infinity=True)),
            hnp.arrays(bool, n),
            hnp.arrays(np.int64, n),
            st.lists(
                st.text(st.characters(categories=["Cs", "L", "N", "P", "S", "Zs", "Cc"]), max_size=12),
                min_size=n,
                max_size=n,
            ),
            st.lists(st.sampled_from(["periodic", "centre orbit", "", 'a,"b"']), min_size=n, max_size=n),
        )
    )
)
def test_any_rows_as_the_old_writer(data):
    floats, flags, ints, texts, kinds = data
    cols = [floats, np.array(texts, dtype=object), flags, ints, np.array(kinds, dtype=object), floats[::-1]]
    assert new(cols, block_rows=5) == reference(cols)


def test_texts_many_or_few_as_the_old_writer():
    """Texts found by comparison (a few, each common), or by hashing (many, or not str)."""
    rng = np.random.default_rng(11)
    many = np.array([f"left the range at nu = {v}" for v in rng.random(300)], dtype=object)
    few = np.array(["periodic", "separatrix", "failed", "unbounded"], dtype=object)
    cols = [
        many[rng.integers(0, len(many), 5000)],
        few[(rng.random(5000) ** 4 * 4).astype(int)],
        np.array(["x", 1, "x", True, 1.0, None, "y"] * 100, dtype=object),
        np.full(5000, "", dtype=object)[:700],
    ]
    cols = [c[:700] for c in cols]
    assert new(cols, block_rows=64) == reference(cols)


def test_no_rows_and_no_columns_write_nothing():
    assert new([]) == reference([]) == ""
    empty = [np.zeros(0), np.array([], dtype=object), np.zeros(0, bool)]
    assert new(empty) == reference(empty) == ""
    assert csv_rows(empty) == csv_rows([]) == ""


def test_one_column_and_one_row():
    assert new([np.array([0.1])]) == reference([np.array([0.1])]) == "0.10000000000000001\n"
    assert new([np.array(["x"], dtype=object)]) == "x\n"
    assert new([np.array([True])]) == "True\n"


def test_columns_the_fast_path_does_not_take_are_written_as_before():
    """A text with a NUL (the 0 bytes are dropped), a long double column: one Python call per value, same text."""
    nul = [np.array(["a\0b", "c"], dtype=object), np.array([1.0, 2.5])]
    assert new(nul) == reference(nul) == "a\0b,1\nc,2.5\n"
    long = [np.array([1, 2], dtype=np.longdouble) / 3]
    assert new(long) == reference(long)
    big = [np.array([2**64 - 1, 2**53 + 1, 0], dtype=np.uint64), np.array([10**4, -1001, 9999])]
    assert new(big) == reference(big)
    long = [np.array(["x" * 8 * csvrows.TEXT_WORDS, "y"], dtype=object), np.array([1.0, 2.0])]
    assert new(long) == reference(long)
    odd = [np.array([np.zeros(2), "x"], dtype=object)]  # an element that is no text and cannot be hashed
    with pytest.raises(TypeError):
        reference(odd)
    with pytest.raises(TypeError):
        new(odd)


def test_a_column_that_is_no_number_fails_as_before():
    cols = [np.array([1 + 2j])]
    with pytest.raises(TypeError):
        reference(cols)
    with pytest.raises(TypeError):
        new(cols)


def test_columns_of_different_lengths_are_an_error():
    with pytest.raises(ParameterError, match="lengths 2, 3: expected columns of one length"):
        new([np.zeros(3), np.zeros(2)])


def test_block_rows_below_one_is_an_error():
    with pytest.raises(ParameterError, match="block_rows = 0: expected at least 1"):
        new([np.zeros(3)], block_rows=0)


def test_the_examples_run():
    assert doctest.testmod(csvrows).failed == 0
