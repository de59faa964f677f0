"""The CSV rows of a sweep: the vectorised writer (granosc.io.csvrows) against
the Python writer it replaced, on the same columns, in one process.

Two sets of 1e6 rows (--rows) of a two-quantity sweep's columns: 7 float
columns (K, nu0, frequency_hz, period_s, amplitude, nu_min, nu_max), three
text columns (kind, orbit, error), a bool (near_separatrix) and an int
(equilibria):

- ``fig6``: a real K x nu0 sweep of fig. 6 (1000 x 100 points, from rest at
  nu = 0.6007), its rows repeated to the count;
- ``random``: floats of random digits and exponents (1e-30 to 1e30, a fifth
  NaN and the points failed, with an error text holding a comma and quotes).

Each writer writes the rows to a file (``newline=""``, as ``write_csv``
opens it); the files must be equal, byte for byte.  It prints each writer's
wall time (best of --repeat), the ratio old / new, and the share of numbers the
vectorised path left to Python.

    python benchmarks/bench_csv.py [--rows N] [--repeat R]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import granosc
from granosc.analysis.sweep import RESULT_COLUMNS
from granosc.io.csvrows import decimal_digits, write_rows


def python_write_rows(fh, columns) -> None:
    """The writer before granosc.io.csvrows (granosc.analysis.sweep._write_rows at 9148ecc), over a list of columns."""

    def text(value: str) -> str:
        if any(c in value for c in ',"\r\n'):
            return '"' + value.replace('"', '""') + '"'
        return value

    cells = []
    for col in columns:
        if col.dtype == object:
            texts = col.tolist()
            quoted = {t: text(str(t)) for t in set(texts)}
            cells.append(list(map(quoted.__getitem__, texts)))
        elif col.dtype == bool:
            cells.append(["True" if v else "False" for v in col.tolist()])
        else:
            cells.append(list(map("%.17g".__mod__, col.tolist())))
    if cells and cells[0]:
        fh.write("\n".join(map(",".join, zip(*cells, strict=True))))
        fh.write("\n")


def fig6_columns(rows: int) -> list[np.ndarray]:
    model = granosc.scenario_model("fig6").model
    swept = granosc.sweep(
        model, {"K": np.geomspace(41.0, 41090.0, 1000), "nu0": np.linspace(0.595, 0.605, 100)}, nu=0.6007
    )
    cols = [swept.columns[k] for k in (*swept.names, *RESULT_COLUMNS)]
    reps = -(-rows // len(swept))
    return [np.tile(c, reps)[:rows] for c in cols]


def random_columns(rows: int) -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    failed = rng.random(rows) < 0.2

    def floats():
        x = rng.random(rows) * 10.0 ** rng.integers(-30, 30, rows)
        return np.where(failed, np.nan, x)

    kinds = np.array(["periodic", "failed"], dtype=object)[failed.astype(int)]
    orbits = np.array(["centre orbit", "failed"], dtype=object)[failed.astype(int)]
    errors = np.array(["", 'left the range, at "nu = 0.61"'], dtype=object)[failed.astype(int)]
    return [
        rng.random(rows) * 1e4,
        rng.random(rows),
        kinds,
        orbits,
        floats(),
        floats(),
        floats(),
        floats(),
        floats(),
        rng.random(rows) < 0.1,
        rng.integers(-1, 4, rows),
        errors,
    ]


def timed(write, columns, path: Path, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        with open(path, "w", encoding="utf-8", newline="") as fh:
            write(fh, columns)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(
        f"{args.rows} rows, 12 columns (7 float, 3 text, 1 bool, 1 int); load average {load:.2f} "
        f"on {os.cpu_count()} CPUs"
    )
    print(f"{'columns':8s} {'python (s)':>11s} {'numpy (s)':>10s} {'ratio':>6s} {'MB':>6s} {'to Python':>10s}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, make in (("fig6", fig6_columns), ("random", random_columns)):
            columns = make(args.rows)
            old_path, new_path = Path(tmp) / "old.csv", Path(tmp) / "new.csv"
            old = timed(python_write_rows, columns, old_path, args.repeat)
            new = timed(write_rows, columns, new_path, args.repeat)
            if old_path.read_bytes() != new_path.read_bytes():
                raise SystemExit(f"{name}: the files differ")
            floats = np.concatenate([c for c in columns if c.dtype.kind == "f"])
            usual = np.isfinite(floats) & (floats != 0)
            left = int((usual & ~decimal_digits(floats).decided).sum())
            print(
                f"{name:8s} {old:11.2f} {new:10.2f} {old / new:6.1f} {new_path.stat().st_size / 1e6:6.0f} "
                f"{left:>4d} of {usual.sum():.0e}"
            )


if __name__ == "__main__":
    main()
