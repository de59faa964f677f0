"""LAMMPS's output files, read in one place: ``fix ave/time`` and ``fix ave/chunk``.

:func:`split` cuts such a file into its samples, keyed by step, and says
where and why it stopped; everything that reads these formats goes through
it: :func:`read_blocks` (the samples as written, for
:func:`granosc.dem.run.stitch`, which stitches a resumed run's parts byte
for byte) and the numeric readers :func:`read_ave_time` and
:func:`read_ave_chunk` (for :mod:`granosc.dem.analyse` and
:mod:`granosc.dem.reference`), which parse the samples it gives.

The formats
-----------
``fix ave/time`` in scalar mode (``series.dat``)
    Comment lines (``#``), the last of which whose first word is
    ``TimeStep`` names the columns (``# TimeStep v_t v_zcm ...``), then one
    row per sample: the step and one number per name.
``fix ave/chunk`` (``slabs.dat``)
    Three comment lines, the third naming the columns of a chunk's row
    (``# Chunk Coord1 Ncount density/number vx``), then per sample a line
    ``STEP NCHUNKS TOTAL`` and ``NCHUNKS`` rows ``CHUNK value ...``.

Details handled here, once:

* a file a run is still writing (or was writing when it was killed) ends in
  a line without its newline, or in a block with fewer rows than chunks:
  that last sample is left out (``cut``);
* blank and comment lines may come anywhere (LAMMPS's ``append`` writes the
  header again); they end the samples written as one stretch (what
  :func:`read_blocks` keeps);
* a line that is not the format (too few or too many fields, not numbers, a
  step that is not a whole number) ends the samples, and is said (``problem``:
  its line and what is wrong): the stitcher keeps what came before it, the
  numeric readers raise a :class:`ConfigError` naming the file and the line;
* a step written twice (a resumed run writes steps again): the stitcher
  refuses steps that do not rise within a file, the numeric readers keep the
  last rows written for a step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError, clip

__all__ = [
    "AveChunk",
    "AveTime",
    "Blocks",
    "Sample",
    "Split",
    "is_numbers",
    "read_ave_chunk",
    "read_ave_time",
    "read_blocks",
    "read_text",
    "split",
]


def read_text(path: Path) -> str:
    """A file granosc reads (UTF-8), or one :class:`ConfigError` naming it.

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Examples
    --------
    >>> read_text(Path("/nonexistent/series.dat"))
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: /nonexistent/series.dat: no such file
    """
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot be read: {getattr(exc, 'strerror', None) or exc}") from None


def is_numbers(tokens: list[str]) -> bool:
    """Whether every token reads as a float.

    Parameters
    ----------
    tokens : list of str
        A line's fields.

    Examples
    --------
    >>> is_numbers(["314", "0.0999", "-6.8e-18"]), is_numbers(["314", "x"])
    (True, False)
    """
    try:
        for t in tokens:
            float(t)
    except ValueError:
        return False
    return True


@dataclass(frozen=True)
class Sample:
    """One whole sample of a file :func:`split` cut.

    Attributes
    ----------
    step : int
        Its timestep.
    line : int
        The index (from 0) of its first line in the file.
    lines : tuple of str
        Its lines as written, each with its newline (one row; or a chunk file's block line and its rows).

    Examples
    --------
    >>> Sample(314, 2, ("314 0.1 44.2\\n",)).text
    '314 0.1 44.2\\n'
    """

    step: int
    line: int
    lines: tuple[str, ...]

    @property
    def text(self) -> str:
        """Its lines joined, as written.

        Examples
        --------
        >>> Sample(0, 3, ("0 1 2\\n", "  1 0.5 7\\n")).text
        '0 1 2\\n  1 0.5 7\\n'
        """
        return "".join(self.lines)


@dataclass(frozen=True)
class Split:
    """A ``fix ave/time`` or ``fix ave/chunk`` file cut into samples by :func:`split`.

    Attributes
    ----------
    header : str
        Its leading comment lines, as written.
    header_lines : int
        How many they are.
    names : tuple of str or None
        The columns after the step (or after the chunk number), as the last naming comment line gave them
        (``# TimeStep ...``, ``# Chunk ...``); None when none did.
    samples : tuple of Sample
        The whole samples before the first line that is not the format, in the file's order.
    lines : int
        Lines in the file (a last line without its newline counted).
    cut : bool
        The file ends in a sample being written (a last line without its newline, a block short of rows), left out.
    problem : tuple of (int, str) or None
        Where the samples stopped before the end of the file, and why: the line's number (from 1) and what is
        wrong with it.
    unnamed : int or None
        The number (from 1) of the first line of a sample read before any line named the columns.

    Examples
    --------
    >>> s = split("# TimeStep v_a\\n0 1.5\\n20 2.5 9\\n40 3\\n", chunked=False)
    >>> [x.step for x in s.samples], s.problem
    ([0], (3, '3 fields; expected 2'))
    """

    header: str
    header_lines: int
    names: tuple[str, ...] | None
    samples: tuple[Sample, ...] = field(repr=False)
    lines: int
    cut: bool
    problem: tuple[int, str] | None
    unnamed: int | None


def _naming(line: str, chunked: bool) -> list[str] | None:
    """The names a comment line gives (``# TimeStep a b`` -> ``[a, b]``), or None."""
    words = line.lstrip().lstrip("#").split()
    if words and words[0].lower() == ("chunk" if chunked else "timestep"):
        return words[1:]
    return None


def _row_problem(tokens: list[str], count: int | None) -> str | None:
    """What is wrong with a line of ``count`` fields (None: any number of them, at least one)."""
    if count is not None and len(tokens) != count:
        return f"{len(tokens)} fields; expected {count}"
    if not tokens:
        return "no fields"
    return None


def split(text: str, *, chunked: bool) -> Split:
    """Cut a LAMMPS ``fix ave/time`` (``chunked=False``) or ``fix ave/chunk`` file into whole samples.

    The rules are the module's.  A sample's step and, for a chunk file, its
    block line are checked as numbers; a chunk's rows only for their number
    of fields (a slabs file of a long run has millions: the numeric reader
    parses them, the stitcher copies them).

    Parameters
    ----------
    text : str
        The file's text.
    chunked : bool
        A ``fix ave/chunk`` file.

    Examples
    --------
    >>> head = "# Chunk-averaged data\\n# Timestep Number-of-chunks Total-count\\n# Chunk Coord1 Ncount\\n"
    >>> s = split(head + "0 2 3\\n  1 0.5 1\\n  2 1.5 2\\n20 2 3\\n  1 0.5 1\\n", chunked=True)
    >>> s.names, [x.step for x in s.samples], s.cut, s.header_lines
    (('Coord1', 'Ncount'), [0], True, 3)
    """
    pieces = text.split("\n")
    cut = pieces[-1] != ""  # a last line without its newline: being written
    lines = [p + "\n" for p in pieces[:-1]]
    total = len(pieces) if cut else len(pieces) - 1
    names: list[str] | None = None
    i = 0
    while i < len(lines) and lines[i].lstrip().startswith("#"):
        given = _naming(lines[i], chunked)
        names = names if given is None else given
        i += 1
    header_lines = i
    samples: list[Sample] = []
    problem: tuple[int, str] | None = None
    unnamed: int | None = None
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):  # a blank line, a header written again
            given = _naming(line, chunked) if stripped else None
            if given is not None and names is not None and samples and given != names:
                problem = (i + 1, f"columns {' '.join(given)}; before, {' '.join(names)}")
                break
            names = names if given is None else given
            i += 1
            continue
        if names is None and unnamed is None:
            unnamed = i + 1
        tokens = line.split()
        width = None if names is None else len(names) + 1
        if chunked:
            wrong = _row_problem(tokens, 3)
            if wrong is None and not is_numbers(tokens):
                wrong = f"{clip(repr(' '.join(tokens)))} is not a row of numbers"
            if wrong is None and not (tokens[0].isdigit() and tokens[1].isdigit()):
                wrong = f"{clip(repr(' '.join(tokens)))}: the step and the number of chunks are not whole numbers"
            if wrong is not None:
                problem = (i + 1, wrong)
                break
            count = int(tokens[1])
            rows = lines[i + 1 : i + 1 + count]
            if len(rows) < count:  # the run is writing this block
                cut = True
                break
            wrong_row = next(((k, w) for k, row in enumerate(rows) if (w := _row_problem(row.split(), width))), None)
            if wrong_row is not None:
                problem = (i + 2 + wrong_row[0], wrong_row[1])
                break
            block = (line, *rows)
        else:
            wrong = _row_problem(tokens, width)
            if wrong is None and not is_numbers(tokens):
                wrong = f"{clip(repr(' '.join(tokens)))} is not a row of numbers"
            if wrong is None and not tokens[0].isdigit():
                wrong = f"{clip(repr(tokens[0]))}: the step is not a whole number"
            if wrong is not None:
                problem = (i + 1, wrong)
                break
            block = (line,)
        samples.append(Sample(step=int(tokens[0]), line=i, lines=block))
        i += len(block)
    return Split(
        header="".join(lines[:header_lines]),
        header_lines=header_lines,
        names=None if names is None else tuple(names),
        samples=tuple(samples),
        lines=total,
        cut=cut,
        problem=problem,
        unnamed=unnamed,
    )


# -- the samples as written: for stitching --------------------------------------------------------------------


@dataclass(frozen=True)
class Blocks:
    """A ``fix ave/time`` or ``fix ave/chunk`` file cut into samples, as written.

    Attributes
    ----------
    header : str
        Its comment lines (``#``), as written.
    steps : tuple of int
        The step of each whole sample, in the file's order.
    texts : tuple of str
        Each sample's lines, as written (one line; or a chunk file's block header and its rows).
    dropped : int
        Lines at the end that made no whole sample (a write cut short by a kill), left out.

    Examples
    --------
    >>> Blocks("# TimeStep v_a\\n", (0,), ("0 1.5\\n",)).dropped
    0
    """

    header: str
    steps: tuple[int, ...]
    texts: tuple[str, ...]
    dropped: int = 0


def read_blocks(text: str, *, chunked: bool) -> Blocks:
    """Cut an output file into whole samples, keyed by step (:func:`split`).

    ``fix ave/time`` (``chunked=False``): one line per sample, its first number
    the step, as many fields as the header names.  ``fix ave/chunk``
    (``chunked=True``): a line ``STEP NCHUNKS TOTAL`` and ``NCHUNKS`` rows of as
    many fields as the header names.  The samples written after the header
    in one stretch are kept; what follows the last of them (a line without
    its newline, too few fields, a block short of rows, a line that is not a
    sample) is dropped and counted, with everything after it: a file LAMMPS
    was writing when it was killed ends so.

    Parameters
    ----------
    text : str
        The file's text.
    chunked : bool
        A ``fix ave/chunk`` file.

    Raises
    ------
    ConfigError
        Steps that do not rise (not one LAMMPS run's output).

    Examples
    --------
    >>> b = read_blocks("# TimeStep v_a\\n0 1.5\\n20 2.5\\n40 3", chunked=False)
    >>> b.steps, b.dropped
    ((0, 20), 1)
    """
    whole = split(text, chunked=chunked)
    at = whole.header_lines
    steps: list[int] = []
    texts: list[str] = []
    for sample in whole.samples:
        if sample.line != at:  # after a blank or comment line: not in one stretch with the header
            break
        if steps and sample.step <= steps[-1]:
            raise ConfigError(
                f"step {sample.step} after step {steps[-1]}: not one LAMMPS run's output (its steps rise)"
            )
        steps.append(sample.step)
        texts.append(sample.text)
        at += len(sample.lines)
    return Blocks(header=whole.header, steps=tuple(steps), texts=tuple(texts), dropped=whole.lines - at)


# -- the samples as numbers: for the analyses -----------------------------------------------------------------


def _numbers(fields: list[str], path: Path, number: int, count: int) -> list[float]:
    if len(fields) != count:
        raise ConfigError(f"{path}: line {number}: {len(fields)} fields; expected {count}")
    try:
        return [float(x) for x in fields]
    except ValueError:
        raise ConfigError(f"{path}: line {number}: {clip(repr(' '.join(fields)))} is not a row of numbers") from None


def _last_per_step(steps: np.ndarray) -> np.ndarray:
    """Indices that keep, for each step, its last row, in step order (a resumed run writes steps again)."""
    order = np.argsort(steps, kind="stable")
    if order.size == 0:  # a file with its header only (a run that has just started)
        return order
    s = steps[order]
    last = np.append(s[1:] != s[:-1], True)
    return order[last]


@dataclass(frozen=True)
class AveTime:
    """A ``fix ave/time`` file (scalar mode) read by :func:`read_ave_time`.

    Attributes
    ----------
    path : pathlib.Path
        The file.
    names : tuple of str
        Its columns after the step, as its header names them (``v_zcm``, ``c_coord``).
    steps : numpy.ndarray
        The timesteps, increasing (int64).
    values : dict of str to numpy.ndarray
        Each column.
    partial : bool
        Its last line was cut (a run still writing it) and was left out.

    Examples
    --------
    >>> import numpy as np
    >>> AveTime(None, ("v_x",), np.array([0, 10]), {"v_x": np.zeros(2)}, False).samples
    2
    """

    path: Path | None
    names: tuple[str, ...]
    steps: np.ndarray = field(repr=False)
    values: dict[str, np.ndarray] = field(repr=False)
    partial: bool = False

    @property
    def samples(self) -> int:
        """Rows read.

        Examples
        --------
        >>> import numpy as np
        >>> AveTime(None, (), np.array([0, 10, 20]), {}, False).samples
        3
        """
        return int(self.steps.size)


def read_ave_time(path) -> AveTime:
    """Read a LAMMPS ``fix ave/time`` output file (scalar mode, ``file`` keyword).

    Its format: ``# Time-averaged data for fix ID``, ``# TimeStep NAME ...``,
    then one row per output step: the step and one number per name.  A last
    line without its newline is left out (the run is writing it); a step
    written twice keeps its last row.

    Parameters
    ----------
    path : str or path-like
        The file (``series.dat``).

    Raises
    ------
    ConfigError
        No such file, no ``# TimeStep`` header, a row of the wrong length or
        not numbers.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "series.dat"
    >>> _ = p.write_text("# Time-averaged data for fix s\\n# TimeStep v_t v_zcm\\n0 0 44.2\\n314 0.0999 44.21\\n628 0.19")
    >>> s = read_ave_time(p)
    >>> s.names, s.steps.tolist(), s.values["v_zcm"].tolist(), s.partial
    (('v_t', 'v_zcm'), [0, 314], [44.2, 44.21], True)
    """  # noqa: E501 (doctest output is one line, as printed)
    path = Path(path)
    whole = split(read_text(path), chunked=False)
    if whole.unnamed is not None:
        raise ConfigError(
            f"{path}: line {whole.unnamed}: a row before the '# TimeStep ...' header; expected a "
            "LAMMPS fix ave/time file"
        )
    if whole.problem is not None:
        raise ConfigError(f"{path}: line {whole.problem[0]}: {whole.problem[1]}")
    if whole.names is None:
        raise ConfigError(f"{path}: no '# TimeStep ...' header; expected a LAMMPS fix ave/time file")
    names = whole.names
    rows = [[float(x) for x in s.lines[0].split()] for s in whole.samples]
    data = np.array(rows, dtype=float).reshape(len(rows), len(names) + 1)
    keep = _last_per_step(data[:, 0])
    data = data[keep]
    return AveTime(
        path=path,
        names=names,
        steps=data[:, 0].astype(np.int64),
        values={name: data[:, i + 1] for i, name in enumerate(names)},
        partial=whole.cut,
    )


@dataclass(frozen=True)
class AveChunk:
    """A ``fix ave/chunk`` file read by :func:`read_ave_chunk`.

    Attributes
    ----------
    path : pathlib.Path
        The file.
    names : tuple of str
        The columns of a chunk's row after the chunk number (``Coord1``, ``Ncount``, ``density/number``, ``vx``).
    steps : numpy.ndarray
        The timesteps, increasing (int64).
    values : numpy.ndarray
        ``(samples, chunks, len(names))``.
    partial : bool
        Its last block was incomplete (a run still writing it) and was left out.

    Examples
    --------
    >>> import numpy as np
    >>> AveChunk(None, ("Coord1", "vx"), np.array([0]), np.zeros((1, 3, 2)), False).column("vx").shape
    (1, 3)
    """

    path: Path | None
    names: tuple[str, ...]
    steps: np.ndarray = field(repr=False)
    values: np.ndarray = field(repr=False)
    partial: bool = False

    @property
    def chunks(self) -> int:
        """Chunks per sample.

        Examples
        --------
        >>> import numpy as np
        >>> AveChunk(None, ("Coord1",), np.array([0]), np.zeros((1, 62, 1)), False).chunks
        62
        """
        return int(self.values.shape[1])

    def column(self, name: str) -> np.ndarray:
        """One column, ``(samples, chunks)``.

        Parameters
        ----------
        name : str
            As the header names it (``"density/number"``).

        Raises
        ------
        ConfigError
            The file has no such column.

        Examples
        --------
        >>> import numpy as np
        >>> AveChunk(None, ("Coord1",), np.array([0]), np.ones((1, 2, 1)), False).column("Coord1").tolist()
        [[1.0, 1.0]]
        """
        if name not in self.names:
            raise ConfigError(f"{self.path}: no column {name!r}; it has {', '.join(self.names)}")
        return self.values[:, :, self.names.index(name)]


def read_ave_chunk(path) -> AveChunk:
    """Read a LAMMPS ``fix ave/chunk`` output file.

    Its format: three comment lines (``# Chunk-averaged data for fix ID and
    group G``, ``# Timestep Number-of-chunks Total-count``, ``# Chunk NAME
    ...``), then per output step a line ``step chunks count`` followed by
    ``chunks`` rows ``chunk value ...``.  An incomplete last block (fewer
    rows, or a last line without its newline) is left out; a step written
    twice keeps its last block.

    Parameters
    ----------
    path : str or path-like
        The file (``slabs.dat``).

    Raises
    ------
    ConfigError
        No such file, no ``# Chunk ...`` header, a block whose rows are not
        its chunks in order, a number of chunks that changes, a row of the
        wrong length or not numbers.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "slabs.dat"
    >>> head = "# Chunk-averaged data for fix s and group flow\\n# Timestep Number-of-chunks Total-count\\n"
    >>> body = "# Chunk Coord1 Ncount density/number\\n0 2 30\\n  1 0.5 10 0.1\\n  2 1.5 20 0.2\\n314 2 30\\n  1 0.5 11"
    >>> _ = p.write_text(head + body)
    >>> c = read_ave_chunk(p)
    >>> c.steps.tolist(), c.column("density/number").tolist(), c.partial
    ([0], [[0.1, 0.2]], True)
    """
    path = Path(path)
    whole = split(read_text(path), chunked=True)
    if whole.names is None or whole.unnamed is not None:
        raise ConfigError(f"{path}: no '# Chunk ...' header; expected a LAMMPS fix ave/chunk file")
    names = whole.names
    width = len(names) + 1
    steps: list[int] = []
    blocks: list[np.ndarray] = []
    chunks: int | None = None
    for sample in whole.samples:
        count = len(sample.lines) - 1
        if chunks is None:
            chunks = count
        elif count != chunks:
            raise ConfigError(
                f"{path}: line {sample.line + 1}: {count} chunks at step {sample.step}, {chunks} "
                "before; expected the same chunks at every step"
            )
        rows = sample.lines[1:]
        try:
            block = np.array(" ".join(rows).split(), dtype=float)
        except ValueError:
            for k, row in enumerate(rows):  # name the row that is wrong
                _numbers(row.split(), path, sample.line + 2 + k, width)
            raise ConfigError(
                f"{path}: line {sample.line + 2}: the rows of step {sample.step} are not numbers"
            ) from None
        block = block.reshape(count, width)
        if not np.array_equal(block[:, 0], np.arange(1, count + 1)):
            raise ConfigError(
                f"{path}: line {sample.line + 2}: the rows of step {sample.step} are not chunks 1 to "
                f"{count} in order; expected a LAMMPS fix ave/chunk file"
            )
        steps.append(sample.step)
        blocks.append(block[:, 1:])
    if whole.problem is not None:
        raise ConfigError(f"{path}: line {whole.problem[0]}: {whole.problem[1]}")
    values = np.array(blocks, dtype=float).reshape(len(blocks), chunks or 0, len(names))
    step_array = np.array(steps, dtype=np.int64)
    keep = _last_per_step(step_array)
    return AveChunk(path=path, names=names, steps=step_array[keep], values=values[keep], partial=whole.cut)
