"""Start-up cost of the command: whole processes, against bare Python with the same libraries.

Each command runs as a fresh process (import, plugins, work, exit), as a user
runs it.  The references are written by hand in this script: a Python that
imports nothing, a Python that imports numpy (the floor issue 10 sets), and a
Python that imports what granosc's run needs (numpy, scipy, sympy,
matplotlib), so the ratios say how much granosc adds to the libraries it
stands on.  ``granosc laws`` runs twice: with a cold listing cache (an empty
``GRANOSC_CACHE_DIR`` for every run: it imports every plugin, and sympy, and
writes the cache) and a warm one (the cache written by a run before: no
plugin imported); ``--json`` too, whose records (the LaTeX of every law) the
text's cached listing does not hold.  The best of REPEATS runs is taken (the machine's noise
only ever adds time).  Issue 10 asks for ``granosc --help`` and ``granosc
laws`` under 0.3 s.

    python benchmarks/bench_startup.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

REPEATS = 5
#: Issue 10, item 5: the most ``granosc --help`` and ``granosc laws`` may take, s.
TARGET_SECONDS = 0.3

COMMANDS = {
    "granosc --help": ([sys.executable, "-m", "granosc", "--help"], "warm"),
    "granosc laws (cold cache)": ([sys.executable, "-m", "granosc", "laws"], "cold"),
    "granosc laws (warm cache)": ([sys.executable, "-m", "granosc", "laws"], "warm"),
    "granosc laws --json (cold cache)": ([sys.executable, "-m", "granosc", "laws", "--json"], "cold"),
    "granosc laws --json (warm cache)": ([sys.executable, "-m", "granosc", "laws", "--json"], "warm"),
    "granosc run (fig. 6)": ([sys.executable, "-m", "granosc", "run", "--out", "{out}"], "warm"),
}
REFERENCES = {
    "python (nothing imported)": [sys.executable, "-c", "pass"],
    "python + numpy": [sys.executable, "-c", "import numpy"],
    "python + numpy, scipy, sympy, matplotlib": [
        sys.executable, "-c", "import numpy, scipy.integrate, scipy.optimize, sympy, matplotlib; "
        "matplotlib.use('Agg'); import matplotlib.pyplot"],
}


def best(argv: list[str], cache: str | None = None, warm_dir: str | None = None) -> float:
    """The shortest wall time of ``argv`` over REPEATS fresh processes, s;
    ``cache="cold"`` gives each run an empty cache directory, ``"warm"`` the
    directory ``warm_dir`` (primed by one run first)."""
    times = []
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop("GRANOSC_NO_CACHE", None)
    for i in range(REPEATS + (cache == "warm")):
        with tempfile.TemporaryDirectory() as out:
            if cache is not None:
                env["GRANOSC_CACHE_DIR"] = os.path.join(out, "cache") if cache == "cold" else warm_dir
            cmd = [a.replace("{out}", os.path.join(out, "granosc-output")) for a in argv]
            t = time.perf_counter()
            done = subprocess.run(cmd, capture_output=True, text=True, env=env)
            if cache != "warm" or i > 0:  # the first warm run writes the cache
                times.append(time.perf_counter() - t)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(argv)} failed: {done.stderr.strip()}")
    return min(times)


def main() -> None:
    refs = {name: best(argv) for name, argv in REFERENCES.items()}
    floor, libraries = refs["python + numpy"], refs["python + numpy, scipy, sympy, matplotlib"]
    for name, t in refs.items():
        print(f"{name:<44} {t:7.3f} s")
    with tempfile.TemporaryDirectory() as warm:
        for name, (argv, cache) in COMMANDS.items():
            t = best(argv, cache, warm)
            target = f"   (target {TARGET_SECONDS} s: {'met' if t < TARGET_SECONDS else 'MISSED'})" \
                if "--help" in name or "warm cache" in name else ""
            print(f"{name:<44} {t:7.3f} s   ratio to python + numpy: {t / floor:5.2f}, "
                  f"to the libraries' import: {t / libraries:5.2f}{target}")


if __name__ == "__main__":
    main()
