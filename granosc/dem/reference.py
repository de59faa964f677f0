"""The DEM reference data set: finished LAMMPS runs, thinned, shipped inside granosc (issue 11, item 5).

A DEM run of the paper's chute flow takes about an hour of CPU per angle, so
it does not belong in the test suite; what it measured does.
:func:`write_reference` (``granosc dem reference RUN --out DATASET``) thins a
finished run of a deck :mod:`granosc.dem.deck` wrote into under a megabyte;
:func:`read_data_set` reads a data set back and checks it, and
:func:`unpacked` lays one run out as a deck directory again, which
:func:`granosc.dem.analyse.analyse_run` and :func:`granosc.dem.compare.compare_run`
read as they read the full run (:func:`analyse_reference` does both steps).
:data:`SHIPPED` is the data set granosc ships (``granosc/dem/reference_data``,
package data), against which ``granosc reproduce`` checks the paper's DEM
claims (:mod:`granosc.dem.claims`).

Format (version :data:`FORMAT_VERSION`)
---------------------------------------
A data set is a directory holding :data:`INDEX_FILE` (``dataset.json``:
``{"format": "granosc-dem-reference", "version": 1, "runs": [NAME, ...]}``)
and one directory per run, ``NAME/``, holding:

``in.chute``, ``deck.json``
    The deck as the run used it, byte for byte.
``grains.data.gz``
    Its data file (the base and the initial packing), gzip.
``series.dat.gz``
    ``fix ave/time``'s file (LAMMPS's format, as :func:`granosc.dem.lammps_files.read_ave_time`
    reads it), every sample of the run kept (the preparation too), the
    columns :data:`SERIES_COLUMNS` only (time, centre-of-mass height, mean
    velocity, kinetic energy per grain, coordination; the rotational energy
    is left out); each number written by ``repr`` of the double the run's
    file gave, so that it reads back as the same double.
``slabs.dat.gz``
    ``fix ave/chunk``'s file (LAMMPS's format), every sample, the columns
    :data:`SLAB_COLUMNS` (``Coord1``, the slab's centre in d, ``Ncount``,
    ``density/number``; the slab's velocity is left out) of a few slabs only:
    those whose faces lie in the paper's band 33-35 d
    (:data:`granosc.dem.analyse.PAPER_BAND`), and those holding the heights
    :data:`DEFAULT_SLAB_HEIGHTS` (or those given).  They are numbered 1 to
    ``n`` from the floor, as LAMMPS numbers chunks, their centres kept; a
    block's total count is that of the slabs kept; ``reference.json`` gives
    each kept slab's LAMMPS chunk.
``reference.json``
    ``format``, ``version``, ``name``; the model, angle, ``kn``, ``K``,
    restitution, depth and seed; the LAMMPS that ran it (the banner of its
    ``log.lammps``, and the version the deck targets, the Debian package's);
    the commands (the deck's, regenerating it with this granosc; the run's;
    the one that wrote this entry); the source run (its directory, steps,
    samples, slabs); the thinning; the size and SHA-256 of every file; and
    the check that the thinned run gives the full run's analysis.

The gzip files are written with no name and a zero time in their header
(``mtime=0``), so that the same run gives the same bytes.

The check (:data:`THINNING_SIGMAS`)
-----------------------------------
The writer analyses the full run and the thinned one (:func:`granosc.dem.analyse.analyse_run`)
and refuses to write unless the band's and the centre-of-mass height's
frequencies agree within :data:`THINNING_SIGMAS` of their combined standard
errors and the band's amplitude within its estimated uncertainty
(:func:`granosc.dem.compare.amplitude_uncertainty`), and both say the same
about significance.  The signals' samples are kept whole, so they are
identical (as measured on the two reference runs); the check guards the
writer, not the physics.

Size (:data:`RUN_SIZE_LIMIT`, :data:`DATA_SET_SIZE_LIMIT`)
-----------------------------------------------------------
A run of 1100 ``sqrt(d/g)`` sampled every 0.1 (11,000 samples) with 9 slabs
is about 0.7 MB (the shipped runs: 0.71 and 0.70 MB, 0.28 MB of each the
data file); a run beyond :data:`RUN_SIZE_LIMIT` is refused (keep fewer
slabs), and so is a data set beyond :data:`DATA_SET_SIZE_LIMIT`: it is
committed to the repository.
"""

from __future__ import annotations

import contextlib
import gzip
import hashlib
import io
import json
import math
import os
import re
import secrets
import shutil
import tempfile
import zlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import AnalysisError, ConfigError, ParameterError, clip
from ..io.atomic import TEMP_SUFFIX, write_text
from .analyse import PAPER_BAND, SIGNALS, DemAnalysis, analyse_run
from .deck import DATA_FILE, DECK_FILE, META_FILE, SERIES_FILE, SLABS_FILE
from .lammps_files import read_ave_chunk, read_ave_time

__all__ = [
    "DATA_SET_SIZE_LIMIT",
    "DEFAULT_SLAB_HEIGHTS",
    "FORMAT",
    "FORMAT_VERSION",
    "INDEX_FILE",
    "RUN_FILE",
    "RUN_SIZE_LIMIT",
    "SERIES_COLUMNS",
    "SHIPPED",
    "SLAB_COLUMNS",
    "THINNING_SIGMAS",
    "ReferenceDataSet",
    "ReferenceRun",
    "analyse_reference",
    "read_data_set",
    "reference_name",
    "unpacked",
    "write_reference",
]

#: The ``format`` of ``dataset.json`` and ``reference.json``.
FORMAT = "granosc-dem-reference"
#: Their ``version``; a reader refuses another.
FORMAT_VERSION = 1
#: The data set's index.
INDEX_FILE = "dataset.json"
#: A run's description.
RUN_FILE = "reference.json"
#: The data set granosc ships (package data of granosc.dem).
SHIPPED = Path(__file__).resolve().parent / "reference_data"
#: ``series.dat``'s columns kept (after the step): time, z_com, vx, ke, coordination.
SERIES_COLUMNS = ("v_t",) + tuple(name for name, _unit in SIGNALS.values())
#: ``slabs.dat``'s columns kept (after the chunk number).
SLAB_COLUMNS = ("Coord1", "Ncount", "density/number")
#: Besides the band's slabs, the slabs holding these heights (d) are kept: a profile of the layer.
DEFAULT_SLAB_HEIGHTS = (5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 38.0)
#: The thinned frequencies agree with the full run's within this many combined standard errors.
THINNING_SIGMAS = 1.0
#: A run's files (compressed) may not exceed this, bytes.
RUN_SIZE_LIMIT = 2_000_000
#: Nor the whole data set this, bytes ("a few MB", committed to the repository).
DATA_SET_SIZE_LIMIT = 5_000_000
#: gzip level (the smallest files; writing a run takes under a second at it).
GZIP_LEVEL = 9
#: The files of a run kept as they are, and those kept gzipped (``NAME.gz``).
PLAIN_FILES = (DECK_FILE, META_FILE)
GZIP_FILES = (DATA_FILE, SERIES_FILE, SLABS_FILE)
#: What a run's name may be made of (it is a directory name).
NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")
#: The banner at the head of a LAMMPS log: ``LAMMPS (29 Sep 2021 - Update 2)``.
BANNER = re.compile(r"^LAMMPS \((.+)\)\s*$", re.MULTILINE)


# -- what a data set holds --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ReferenceRun:
    """One run of a data set, from its ``reference.json``.

    Attributes
    ----------
    name : str
        Its directory's name (``fig6_kn2e4_a19.5``).
    path : pathlib.Path
        That directory.
    angle : float
        Target inclination, deg.
    kn : float
        DEM normal stiffness, ``m g/d`` (the model's ``K`` is twice it).
    seed : int
        The deck's seed.
    lammps : dict
        ``banner`` (what ran, from its log) and ``package`` (the version the deck targets).
    commands : dict
        ``deck``, ``run``, ``reference``: the commands that made it.
    meta : dict
        The whole ``reference.json``.

    Examples
    --------
    >>> ReferenceRun("r", Path("r"), 19.5, 2e4, 11, {}, {}, {}).label
    '19.5 deg, kn = 2e4 m g/d'
    """

    name: str
    path: Path
    angle: float
    kn: float
    seed: int
    lammps: dict[str, Any]
    commands: dict[str, Any]
    meta: dict[str, Any] = field(repr=False)

    @property
    def label(self) -> str:
        """``19.5 deg, kn = 2e4 m g/d``.

        Examples
        --------
        >>> ReferenceRun("r", Path("r"), 20.5, 2e5, 11, {}, {}, {}).label
        '20.5 deg, kn = 2e5 m g/d'
        """
        return f"{self.angle:g} deg, kn = {_short(self.kn)} m g/d"

    def to_dict(self) -> dict[str, Any]:
        """``reference.json``, with the run's path.

        Examples
        --------
        >>> ReferenceRun("r", Path("r"), 20.5, 2e5, 11, {}, {}, {"name": "r"}).to_dict()["path"]
        'r'
        """
        return {**self.meta, "path": str(self.path)}


@dataclass(frozen=True)
class ReferenceDataSet:
    """A data set read by :func:`read_data_set`.

    Attributes
    ----------
    path : pathlib.Path
        Its directory.
    runs : tuple of ReferenceRun
        In the index's order.

    Examples
    --------
    >>> ds = ReferenceDataSet(Path("d"), (ReferenceRun("a", Path("d/a"), 19.5, 2e4, 11, {}, {}, {}),))
    >>> ds.run("a").angle, ds.size  # deg, bytes (nothing on disk here)
    (19.5, 0)
    """

    path: Path
    runs: tuple[ReferenceRun, ...]

    def run(self, name: str) -> ReferenceRun:
        """The run of that name.

        Raises
        ------
        UnknownNameError
            No such run.

        Examples
        --------
        >>> ReferenceDataSet(Path("d"), ()).run("x")
        Traceback (most recent call last):
        ...
        granosc.errors.UnknownNameError: unknown DEM reference run 'x'; known: none
        """
        from ..errors import unknown_name

        for r in self.runs:
            if r.name == name:
                return r
        raise unknown_name("DEM reference run", name, [r.name for r in self.runs])

    @property
    def size(self) -> int:
        """Bytes of its runs' files (as ``reference.json`` records them).

        Examples
        --------
        >>> ReferenceDataSet(Path("d"), ()).size
        0
        """
        return sum(int(f["bytes"]) for r in self.runs for f in r.meta.get("files", {}).values())


def _short(x: float) -> str:
    """``2e4`` for 20000, ``19.5`` for 19.5: a number in a name or a label."""
    if x != 0 and math.isfinite(x) and abs(x) >= 1e4:
        mantissa, exponent = f"{x:.6e}".split("e")
        return f"{float(mantissa):g}e{int(exponent)}"
    return f"{x:g}"


def reference_name(model: str, kn: float, angle: float) -> str:
    """The default name of a run: ``MODEL_knKN_aANGLE``.

    Parameters
    ----------
    model : str
        The model's name (``deck.json``'s).
    kn : float
        ``m g/d``.
    angle : float
        deg.

    Examples
    --------
    >>> reference_name("fig6", 20000.0, 19.5)
    'fig6_kn2e4_a19.5'
    """
    base = re.sub(r"[^A-Za-z0-9._-]+", "-", model).strip("-.") or "run"
    return f"{base}_kn{_short(kn)}_a{_short(angle)}"


def _json(path: Path, what: str) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file; expected {what}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot be read: {getattr(exc, 'strerror', None) or exc}") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{path}: not JSON ({exc.msg}, line {exc.lineno}); expected {what}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ConfigError(f"{path}: not {what} (its 'format' is not {FORMAT!r})")
    if data.get("version") != FORMAT_VERSION:
        raise ConfigError(
            f"{path}: version {clip(repr(data.get('version')))} of the {FORMAT} format; this granosc "
            f"reads version {FORMAT_VERSION}"
        )
    return data


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read_run(directory: Path, name: str) -> ReferenceRun:
    meta = _json(directory / RUN_FILE, "a run of a DEM reference data set (granosc dem reference)")
    files = meta.get("files")
    expected = [*PLAIN_FILES, *(f + ".gz" for f in GZIP_FILES)]
    if not isinstance(files, dict) or sorted(files) != sorted(expected):
        raise ConfigError(f"{directory / RUN_FILE}: its 'files' are not {', '.join(expected)}")
    for file, record in files.items():
        path = directory / file
        if not path.is_file():
            raise ConfigError(
                f"{path}: missing; the DEM reference data set is incomplete (regenerate the run: "
                f"{meta.get('commands', {}).get('reference', 'granosc dem reference RUN --out DATASET')})"
            )
        try:
            size, digest = int(record["bytes"]), str(record["sha256"])
        except (KeyError, TypeError, ValueError):
            raise ConfigError(f"{directory / RUN_FILE}: files: {file}: no bytes and sha256") from None
        if path.stat().st_size != size or _sha256(path) != digest:
            raise ConfigError(
                f"{path}: not the file {RUN_FILE} records ({size} bytes, sha256 {digest[:12]}...): the "
                "DEM reference data set is corrupt; regenerate the run with "
                f"{meta.get('commands', {}).get('reference', 'granosc dem reference RUN --out DATASET')}"
            )
    try:
        return ReferenceRun(
            name=name,
            path=directory,
            angle=float(meta["angle_deg"]),
            kn=float(meta["kn"]),
            seed=int(meta["seed"]),
            lammps=dict(meta["lammps"]),
            commands=dict(meta["commands"]),
            meta=meta,
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{directory / RUN_FILE}: no usable {clip(exc)} in it") from None


def read_data_set(path=None) -> ReferenceDataSet:
    """Read a DEM reference data set and check every file against its recorded size and SHA-256.

    Parameters
    ----------
    path : str or path-like, optional
        Its directory (default :data:`SHIPPED`).

    Raises
    ------
    ConfigError
        No data set there (no ``dataset.json``), an index or a ``reference.json``
        not of the format, a run listed but missing, a file changed or missing.

    Examples
    --------
    >>> read_data_set("/nonexistent")
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: /nonexistent: no DEM reference data set (no dataset.json); write one with granosc dem reference RUN --out /nonexistent
    """  # noqa: E501 (doctest output is one line, as printed)
    root = Path(SHIPPED if path is None else path)
    if not (root / INDEX_FILE).is_file():
        raise ConfigError(
            f"{root}: no DEM reference data set (no {INDEX_FILE}); write one with granosc dem reference "
            f"RUN --out {root}"
        )
    index = _json(root / INDEX_FILE, "the index of a DEM reference data set (granosc dem reference)")
    names = index.get("runs")
    if not isinstance(names, list) or not all(isinstance(n, str) and NAME_PATTERN.match(n) for n in names):
        raise ConfigError(f"{root / INDEX_FILE}: its 'runs' are not a list of run names")
    runs = []
    for name in names:
        directory = root / name
        if not directory.is_dir():
            raise ConfigError(
                f"{directory}: listed in {INDEX_FILE} but missing; the DEM reference data set is incomplete"
            )
        runs.append(_read_run(directory, name))
    return ReferenceDataSet(path=root, runs=tuple(runs))


@contextlib.contextmanager
def unpacked(run: ReferenceRun) -> Iterator[Path]:
    """The run laid out as a deck directory (``in.chute``, ``deck.json``,
    ``grains.data``, ``series.dat``, ``slabs.dat``) in a temporary directory,
    removed when the ``with`` block ends.

    Raises
    ------
    ConfigError
        A gzip file that does not decompress.

    Examples
    --------
    >>> unpacked.__name__
    'unpacked'
    """
    with tempfile.TemporaryDirectory(prefix="granosc-dem-reference-") as tmp:
        where = Path(tmp)
        for name in PLAIN_FILES:
            shutil.copyfile(run.path / name, where / name)
        for name in GZIP_FILES:
            source = run.path / (name + ".gz")
            try:
                with gzip.open(source, "rb") as fh, open(where / name, "wb") as out:
                    shutil.copyfileobj(fh, out)
            except (OSError, EOFError, zlib.error) as exc:
                raise ConfigError(
                    f"{source}: not a gzip file that decompresses ({clip(exc)}); the DEM reference data set is corrupt"
                ) from None
        yield where


def analyse_reference(run: ReferenceRun, **options) -> DemAnalysis:
    """:func:`granosc.dem.analyse.analyse_run` of the thinned run (its ``directory`` the run's).

    Parameters
    ----------
    run : ReferenceRun
        From :func:`read_data_set`.
    **options
        ``false_alarm``, ``band``: as :func:`~granosc.dem.analyse.analyse_run`'s.

    Examples
    --------
    >>> analyse_reference.__name__
    'analyse_reference'
    """
    with unpacked(run) as where:
        return replace(analyse_run(where, **options), directory=run.path)


# -- writing a run into a data set --------------------------------------------------------------------------------


def _gzip_bytes(text: str) -> bytes:
    """``text`` (UTF-8) gzipped with no name and a zero time: the same text, the same bytes."""
    buffer = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buffer, compresslevel=GZIP_LEVEL, mtime=0) as fh:
        fh.write(text.encode("utf-8"))
    return buffer.getvalue()


def _series_text(path: Path) -> tuple[str, int]:
    series = read_ave_time(path)
    missing = [n for n in SERIES_COLUMNS if n not in series.names]
    if missing:
        raise ConfigError(
            f"{path}: no column {', '.join(missing)}; it has {', '.join(series.names)} (not a series "
            "granosc dem deck asked for)"
        )
    columns = [series.values[n] for n in SERIES_COLUMNS]
    rows = [" ".join([str(int(step)), *(repr(float(c[i])) for c in columns)]) for i, step in enumerate(series.steps)]
    head = ["# Time-averaged data for fix series", "# TimeStep " + " ".join(SERIES_COLUMNS)]
    return "\n".join(head + rows) + "\n", series.samples


def _kept_slabs(coords: np.ndarray, width: float, heights: Sequence[float], path: Path) -> list[int]:
    """Indices of the slabs kept: the band's (faces inside it) and those holding ``heights``."""
    half = width / 2
    eps = 1e-9 * width
    lo, hi = PAPER_BAND
    keep = set(np.flatnonzero((coords - half >= lo - eps) & (coords + half <= hi + eps)).tolist())
    for z in heights:
        z = float(z)
        inside = np.flatnonzero((coords - half <= z) & (z < coords + half))
        if not math.isfinite(z) or inside.size == 0:
            raise ParameterError(
                f"slab height {z:g} d: no slab of {path} holds it (slabs from {coords[0] - half:g} to "
                f"{coords[-1] + half:g} d); expected a height inside the layer"
            )
        keep.add(int(inside[0]))
    return sorted(keep)


def _slabs_text(path: Path, width: float, heights: Sequence[float]) -> tuple[str, list[dict[str, Any]], int]:
    slabs = read_ave_chunk(path)
    for name in SLAB_COLUMNS:
        slabs.column(name)
    if slabs.steps.size == 0:
        raise ConfigError(f"{path}: no samples")
    coords = slabs.column("Coord1")[0]
    kept = _kept_slabs(coords, width, heights, path)
    columns = [slabs.column(n)[:, kept] for n in SLAB_COLUMNS]
    count = slabs.column("Ncount")[:, kept]
    lines = [
        "# Chunk-averaged data for fix slabs and group flow",
        "# Timestep Number-of-chunks Total-count",
        "# Chunk " + " ".join(SLAB_COLUMNS),
    ]
    for i, step in enumerate(slabs.steps):
        lines.append(f"{int(step)} {len(kept)} {float(count[i].sum())!r}")
        lines += [f"  {k + 1} " + " ".join(repr(float(c[i, k])) for c in columns) for k in range(len(kept))]
    described = [
        {"chunk": int(c) + 1, "z_low": float(coords[c] - width / 2), "z_high": float(coords[c] + width / 2)}
        for c in kept
    ]
    return "\n".join(lines) + "\n", described, slabs.chunks


def _lammps(run_dir: Path, meta: dict[str, Any]) -> dict[str, Any]:
    """What LAMMPS ran it: the banner of its log (and of run.json, when granosc dem run ran it)."""
    out: dict[str, Any] = {
        "package": str(meta.get("lammps", {}).get("version", "")),
        "package_note": "the version the deck targets (Debian's lammps package)",
    }
    log = run_dir / "log.lammps"
    if log.is_file():
        with open(log, encoding="utf-8", errors="replace") as fh:
            head = fh.read(4096)
        match = BANNER.search(head)
        if match:
            out["banner"] = match.group(1)
        tail = log.read_text(encoding="utf-8", errors="replace")[-4096:]
        wall = re.search(r"^Total wall time: (\S+)", tail, re.MULTILINE)
        if wall:
            out["wall_time"] = wall.group(1)
    state = run_dir / "run.json"
    if state.is_file():
        with contextlib.suppress(OSError, ValueError, AttributeError):
            version = json.loads(state.read_text(encoding="utf-8")).get("lammps", {}).get("version")
            if version:
                out["run_json_version"] = str(version)
    return out


def _deck_command(meta: dict[str, Any]) -> str:
    """The ``granosc dem deck`` command that writes this deck's set-up (every setting given)."""
    import shlex

    source = str(meta.get("model", {}).get("source", ""))
    model = ["--scenario", source.split(" ", 1)[1]] if source.startswith("scenario ") else [source]
    r = meta["reduced"]
    args = [
        "granosc",
        "dem",
        "deck",
        *model,
        "--angle",
        f"{r['angle_deg']:g}",
        "--stiffness",
        f"{_short(r['K'])} mg/d",
        "--restitution",
        f"{r['restitution']:g}",
        "--prep-angle",
        f"{r['prep_angle']:g}",
        "--prep-time",
        f"{r['prep_time']:g}",
        "--duration",
        f"{r['run_time']:g}",
        "--length",
        f"{r['length']:g}",
        "--width",
        f"{r['width']:g}",
        "--seed",
        str(meta["seed"]),
        "--out",
        "DIR",
    ]
    return shlex.join(args)


def _line_summary(analysis: DemAnalysis, name: str) -> dict[str, Any]:
    from .compare import amplitude_uncertainty

    s = analysis.signals[name]
    ln = s.line
    return {
        "significant": bool(s.significant),
        "verdict": str(s.verdict),
        "frequency": ln.frequency if ln else None,
        "uncertainty": ln.uncertainty if ln else None,
        "amplitude": ln.amplitude if ln else None,
        "amplitude_uncertainty": amplitude_uncertainty(s),
        "samples": s.samples,
        "flow": str(analysis.flow.state),
    }


def _check(full: DemAnalysis, thin: DemAnalysis) -> dict[str, Any]:
    """The thinned analysis against the full one (module notes); raises when they differ."""
    out: dict[str, Any] = {"sigmas": THINNING_SIGMAS}
    for name in ("nu_band", "z_com"):
        a, b = _line_summary(full, name), _line_summary(thin, name)
        problems = []
        if a["significant"] != b["significant"]:
            problems.append(f"significant {a['significant']} / {b['significant']}")
        if (a["frequency"] is None) != (b["frequency"] is None):
            problems.append("a line in one only")
        elif a["frequency"] is not None:
            sigma = math.hypot(a["uncertainty"], b["uncertainty"])
            if abs(a["frequency"] - b["frequency"]) > THINNING_SIGMAS * sigma:
                problems.append(f"frequency {a['frequency']:.6g} / {b['frequency']:.6g} +- {sigma:.2g}")
            if (
                name == "nu_band"
                and a["amplitude_uncertainty"] is not None
                and abs(a["amplitude"] - b["amplitude"]) > THINNING_SIGMAS * a["amplitude_uncertainty"]
            ):
                problems.append(f"amplitude {a['amplitude']:.6g} / {b['amplitude']:.6g}")
        if problems:
            raise AnalysisError(
                f"{full.directory}: the thinned run's {name} is not the full run's "
                f"({'; '.join(problems)}); nothing written"
            )
        out[name] = {"full": a, "thinned": b}
    out["agree"] = True
    return out


def _new_directory(out: Path, name: str) -> Path:
    """A new hidden directory in ``out`` (made with the umask's permissions, as the data set's others)."""
    while True:
        path = out / f".{name}.{secrets.token_hex(4)}{TEMP_SUFFIX}"
        try:
            path.mkdir()
            return path
        except FileExistsError:
            continue


def _size(directory: Path) -> int:
    return sum(p.stat().st_size for p in directory.iterdir() if p.is_file())


def write_reference(
    run_dir,
    out,
    *,
    name: str | None = None,
    slab_heights: Sequence[float] = DEFAULT_SLAB_HEIGHTS,
    run_command: str | None = None,
    command: str | None = None,
    force: bool = False,
) -> ReferenceRun:
    """Thin the finished run in ``run_dir`` into the data set ``out`` (module notes), and index it.

    Parameters
    ----------
    run_dir : str or path-like
        A deck directory with the run's outputs (only read).
    out : str or path-like
        The data set's directory (made if missing).
    name : str, optional
        The run's name in it (default :func:`reference_name`).
    slab_heights : sequence of float
        Heights (d) whose slabs are kept besides the band's.
    run_command : str, optional
        How LAMMPS was run (default: ``deck.json``'s, ``lmp -in in.chute``).
    command : str, optional
        The command writing this (recorded; default: the ``granosc dem reference`` call it amounts to).
    force : bool
        Replace a run of that name already in the data set.

    Returns
    -------
    ReferenceRun
        As :func:`read_data_set` reads it back.

    Raises
    ------
    ConfigError
        Not a deck's directory, no outputs, a run not finished, a data set there not of the format.
    AnalysisError
        Too few samples, or the thinned analysis differs from the full one.
    ParameterError
        A bad name, a height no slab holds, ``out`` inside the run, the run already there (without
        ``force``), or the run or the data set beyond their size limits.

    Examples
    --------
    >>> write_reference("/nonexistent", "/tmp/x")
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: /nonexistent: no such directory; expected a deck granosc dem deck wrote
    """
    run_dir = Path(run_dir)
    out = Path(out)
    full = analyse_run(run_dir)  # every error of a directory that is not a run's, in analyse's words
    if not full.finished:
        raise ConfigError(
            f"{run_dir}: the run is not finished (step {full.last_step} of {full.units.total}); a "
            "reference is made from a finished run (let it finish: granosc dem run, or wait for "
            "final.restart)"
        )
    with contextlib.suppress(OSError):
        if out.resolve().is_relative_to(run_dir.resolve()):
            raise ParameterError(f"--out {out}: inside the run's directory {run_dir}; granosc never writes into it")
    meta = json.loads((run_dir / META_FILE).read_text(encoding="utf-8"))
    name = name or reference_name(full.units.name, full.units.kn, full.units.angle)
    if not NAME_PATTERN.match(name):
        raise ParameterError(
            f"name = {clip(repr(name))}: expected letters, digits, '.', '_' or '-' (a directory "
            "name, at most 100 characters)"
        )
    index_path = out / INDEX_FILE
    names: list[str] = []
    if index_path.is_file():
        names = [r.name for r in read_data_set(out).runs]
    elif out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ParameterError(
            f"--out {out}: not a DEM reference data set (no {INDEX_FILE}) and not an empty "
            "directory; give a data set's directory or a new one"
        )
    target = out / name
    if (name in names or target.exists()) and not force:
        raise ParameterError(
            f"{target}: the data set has a run {name!r} already; give --force to replace it, or another --name"
        )
    series, samples = _series_text(run_dir / SERIES_FILE)
    slabs, kept, chunks = _slabs_text(run_dir / SLABS_FILE, full.units.slab_width, slab_heights)
    out.mkdir(parents=True, exist_ok=True)
    stage = _new_directory(out, name)
    try:
        for file in PLAIN_FILES:
            shutil.copyfile(run_dir / file, stage / file)
        (stage / (DATA_FILE + ".gz")).write_bytes(_gzip_bytes((run_dir / DATA_FILE).read_text(encoding="utf-8")))
        (stage / (SERIES_FILE + ".gz")).write_bytes(_gzip_bytes(series))
        (stage / (SLABS_FILE + ".gz")).write_bytes(_gzip_bytes(slabs))
        files = {p.name: {"bytes": p.stat().st_size, "sha256": _sha256(p)} for p in sorted(stage.iterdir())}
        size = _size(stage)
        if size > RUN_SIZE_LIMIT:
            raise ParameterError(
                f"{run_dir}: thinned to {size} bytes, more than the {RUN_SIZE_LIMIT} a run of the "
                f"data set may take; keep fewer slabs (now {len(kept)})"
            )
        reduced = meta["reduced"]
        provisional = ReferenceRun(name, stage, full.units.angle, full.units.kn, int(meta["seed"]), {}, {}, {})
        with unpacked(provisional) as where:
            thin = analyse_run(where)
        check = _check(full, thin)
        heights = ", ".join(f"{z:g}" for z in slab_heights)
        record = {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "name": name,
            "model": meta.get("model", {}),
            "angle_deg": full.units.angle,
            "kn": full.units.kn,
            "K": float(reduced["K"]),
            "restitution": float(reduced["restitution"]),
            "depth": float(reduced["depth"]),
            "seed": int(meta["seed"]),
            # the deck's granosc, and the one that thinned and checked the run (the check's numbers are its analysis)
            "granosc": {"deck": meta.get("granosc"), "reference": __version__},
            "lammps": _lammps(run_dir, meta),
            "commands": {
                "deck": _deck_command(meta),
                "deck_note": "regenerates the deck's set-up with this granosc; in.chute here is the one the "
                "run used, as written then",
                "run": run_command or str(meta.get("lammps", {}).get("command", "lmp -in in.chute")),
                "reference": command
                or f"granosc dem reference {run_dir} --out {out} --name {name}"
                + (f" --slabs {heights}" if tuple(slab_heights) != DEFAULT_SLAB_HEIGHTS else ""),
            },
            "source": {
                "directory": str(run_dir),
                "last_step": full.last_step,
                "total_steps": full.units.total,
                "samples": samples,
                "slabs": chunks,
            },
            "thinning": {
                "series_columns": list(SERIES_COLUMNS),
                "slab_columns": list(SLAB_COLUMNS),
                "slabs": kept,
                "slab_heights": list(map(float, slab_heights)),
                "band": list(PAPER_BAND),
                "samples": "all",
            },
            "files": files,
            "check": check,
        }
        write_text(stage / RUN_FILE, json.dumps(record, indent=1, allow_nan=False) + "\n")
        others = sum(_size(out / n) for n in names if n != name and (out / n).is_dir())
        if others + _size(stage) > DATA_SET_SIZE_LIMIT:
            raise ParameterError(
                f"{out}: with {name} the data set would take {others + _size(stage)} bytes, more "
                f"than its limit of {DATA_SET_SIZE_LIMIT}; thin the runs more"
            )
        if target.exists():
            old = _new_directory(out, name + ".old")
            os.replace(target, old / name)
            os.replace(stage, target)
            shutil.rmtree(old)
        else:
            os.replace(stage, target)
    finally:
        if stage.exists():
            shutil.rmtree(stage)
    if name not in names:
        names.append(name)
    write_text(index_path, json.dumps({"format": FORMAT, "version": FORMAT_VERSION, "runs": names}, indent=1) + "\n")
    return read_data_set(out).run(name)
