"""Start-up cost of the command: whole processes, against bare Python with the same libraries.

Each command runs as a fresh process (import, plugins, work, exit), as a user
runs it.  The references are written by hand in this script: a Python that
imports nothing, and a Python that imports what granosc's run needs (numpy,
scipy, sympy, matplotlib), so the ratio says how much granosc adds to the
libraries it stands on.  The best of REPEATS runs is taken (the machine's
noise only ever adds time).  Issue 10 asks for ``granosc --help`` and
``granosc laws`` under 0.3 s.

    python benchmarks/bench_startup.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

REPEATS = 5

COMMANDS = {
    "granosc --help": [sys.executable, "-m", "granosc", "--help"],
    "granosc laws": [sys.executable, "-m", "granosc", "laws"],
    "granosc run (fig. 6)": [sys.executable, "-m", "granosc", "run", "--out", "{out}"],
}
REFERENCES = {
    "python (nothing imported)": [sys.executable, "-c", "pass"],
    "python + numpy, scipy, sympy, matplotlib": [
        sys.executable, "-c", "import numpy, scipy.integrate, scipy.optimize, sympy, matplotlib; "
        "matplotlib.use('Agg'); import matplotlib.pyplot"],
}


def best(argv: list[str]) -> float:
    """The shortest wall time of ``argv`` over REPEATS fresh processes, s."""
    times = []
    env = {**os.environ, "MPLBACKEND": "Agg"}
    for _ in range(REPEATS):
        with tempfile.TemporaryDirectory() as out:
            cmd = [a.replace("{out}", os.path.join(out, "granosc-output")) for a in argv]
            t = time.perf_counter()
            done = subprocess.run(cmd, capture_output=True, text=True, env=env)
            times.append(time.perf_counter() - t)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(argv)} failed: {done.stderr.strip()}")
    return min(times)


def main() -> None:
    refs = {name: best(argv) for name, argv in REFERENCES.items()}
    libraries = refs["python + numpy, scipy, sympy, matplotlib"]
    for name, t in refs.items():
        print(f"{name:<44} {t:7.3f} s")
    for name, argv in COMMANDS.items():
        t = best(argv)
        print(f"{name:<44} {t:7.3f} s   ratio to the libraries' import: {t / libraries:5.2f}")


if __name__ == "__main__":
    main()
