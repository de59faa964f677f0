"""``granosc.dem.lammps_files``: the one reader of LAMMPS's fix ave/time and ave/chunk files.

The splitter (:func:`split`) gives the stitcher (:func:`read_blocks`) and the
numeric readers (:func:`read_ave_time`, :func:`read_ave_chunk`) the same
samples: for a file cut anywhere (a run killed while writing), both keep the
same steps, and the numeric values are those written.  Each of its
refusals is one line naming the line of the file.  The readers' behaviour on
real heads of LAMMPS files is checked in tests/test_dem_analyse.py, the
stitching in tests/test_dem_run.py.
"""

from __future__ import annotations

import doctest
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granosc.dem import analyse as an
from granosc.dem import lammps_files as lf
from granosc.dem import run as rn
from granosc.errors import ConfigError

SERIES_HEADER = "# Time-averaged data for fix series\n# TimeStep v_t v_zcm\n"
SLABS_HEADER = (
    "# Chunk-averaged data for fix slabs and group flow\n# Timestep Number-of-chunks Total-count\n"
    "# Chunk Coord1 Ncount density/number\n"
)


def series_text(steps) -> str:
    return SERIES_HEADER + "".join(f"{s} {s * 0.1!r} {s % 13 * 0.37!r}\n" for s in steps)


def slabs_text(steps) -> str:
    return SLABS_HEADER + "".join(
        f"{s} 2 {s % 5}\n  1 0.5 {s % 3} {s * 0.01!r}\n  2 1.5 0 {s * 1e-3!r}\n" for s in steps
    )


def test_the_old_names_are_the_new_readers():
    assert an.read_ave_time is lf.read_ave_time and an.read_ave_chunk is lf.read_ave_chunk
    assert an.AveTime is lf.AveTime and an.AveChunk is lf.AveChunk
    assert rn.read_blocks is lf.read_blocks and rn.Blocks is lf.Blocks


@settings(max_examples=60, deadline=None)
@given(chunked=st.booleans(), cut=st.floats(0.0, 1.0))
def test_stitcher_and_numeric_reader_keep_the_same_samples(tmp_path_factory, chunked, cut):
    """A file cut anywhere: the samples the stitcher keeps are those the numeric reader reads, with the values
    written."""
    steps = range(0, 200, 10)
    text = (slabs_text if chunked else series_text)(steps)
    head = len(SLABS_HEADER if chunked else SERIES_HEADER)
    text = text[: head + int(cut * (len(text) - head))]
    path = tmp_path_factory.mktemp("f") / "out.dat"
    path.write_text(text)
    blocks = lf.read_blocks(text, chunked=chunked)
    numbers = lf.read_ave_chunk(path) if chunked else lf.read_ave_time(path)
    assert numbers.steps.tolist() == list(blocks.steps)
    assert numbers.partial == (blocks.dropped > 0)
    if not blocks.steps:
        assert numbers.steps.size == 0
    elif chunked:
        assert np.array_equal(numbers.column("density/number")[:, 0], np.array(blocks.steps) * 0.01)
    else:
        assert np.array_equal(numbers.values["v_t"], np.array(blocks.steps) * 0.1)


def test_a_header_written_again_and_a_blank_line():
    """LAMMPS's append writes the header again: the numeric reader reads on, the stitcher keeps one stretch."""
    text = series_text([0, 10]) + "\n" + series_text([20, 30])
    s = lf.split(text, chunked=False)
    assert [x.step for x in s.samples] == [0, 10, 20, 30] and s.problem is None
    blocks = lf.read_blocks(text, chunked=False)
    assert blocks.steps == (0, 10) and blocks.dropped == 5


@pytest.mark.parametrize(
    "text, chunked, problem",
    [
        (series_text([0]) + "1.5 0.1 0.2\n", False, (4, "'1.5': the step is not a whole number")),
        (series_text([0]) + "# TimeStep v_t\n10 1.0\n", False, (4, "columns v_t; before, v_t v_zcm")),
        (
            slabs_text([0]) + "20.0 2 1\n",
            True,
            (7, "'20.0 2 1': the step and the number of chunks are not whole numbers"),
        ),
        (slabs_text([0]) + "20 1 1\n  1 0.5 1\n", True, (8, "3 fields; expected 4")),
    ],
)
def test_split_says_where_the_format_stops(tmp_path, text, chunked, problem):
    s = lf.split(text, chunked=chunked)
    assert s.problem == problem
    path = tmp_path / "out.dat"
    path.write_text(text)
    with pytest.raises(ConfigError, match=f"out.dat: line {problem[0]}: "):
        (lf.read_ave_chunk if chunked else lf.read_ave_time)(path)
    assert lf.read_blocks(text, chunked=chunked).steps == (0,)  # the stitcher keeps what came before


def test_a_chunk_row_that_is_not_numbers(tmp_path):
    path = tmp_path / "slabs.dat"
    path.write_text(slabs_text([0, 10]).replace("  2 1.5 0 0.01", "  2 1.5 0 x"))
    with pytest.raises(ConfigError, match=r"slabs.dat: line 9: '2 1.5 0 x' is not a row of numbers"):
        lf.read_ave_chunk(path)


def test_unreadable_file(tmp_path):
    path = tmp_path / "series.dat"
    path.write_bytes(b"\xff\xfe")
    with pytest.raises(ConfigError, match=re.escape("series.dat: cannot be read")):
        lf.read_ave_time(path)


def test_module_examples_run():
    result = doctest.testmod(lf, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 30 and result.failed == 0
