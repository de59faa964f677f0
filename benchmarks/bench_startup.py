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
text's cached listing does not hold.  ``granosc sweep`` of 1,000 points
(fig. 6 over K, the array engine) runs with a cold cache (registration
computes the cubic's calibrated slopes and checks every law) and a warm one
(both read back from the cache), and with no cache at all.  The best of
REPEATS runs is taken (the machine's noise only ever adds time); the median
is printed beside it.  Issue 10 asks for ``granosc --help`` and ``granosc
laws`` under 0.3 s, and a 1,000-point sweep under 1 s.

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
#: Issue 10, item 5: the most a 1,000-point sweep may take as a whole process, s.
SWEEP_TARGET_SECONDS = 1.0

SWEEP = [
    sys.executable,
    "-m",
    "granosc",
    "sweep",
    "--scenario",
    "fig6",
    "--param",
    "K",
    "--range",
    "1e4 mg/d:1e7 mg/d:1000",
    "--log",
    "--csv",
    "{out}.csv",
]

COMMANDS = {
    "granosc --help": ([sys.executable, "-m", "granosc", "--help"], "warm"),
    "granosc laws (cold cache)": ([sys.executable, "-m", "granosc", "laws"], "cold"),
    "granosc laws (warm cache)": ([sys.executable, "-m", "granosc", "laws"], "warm"),
    "granosc laws --json (cold cache)": ([sys.executable, "-m", "granosc", "laws", "--json"], "cold"),
    "granosc laws --json (warm cache)": ([sys.executable, "-m", "granosc", "laws", "--json"], "warm"),
    "granosc run (fig. 6)": ([sys.executable, "-m", "granosc", "run", "--out", "{out}"], "warm"),
    "granosc sweep, 1000 points (no cache)": (SWEEP, "off"),
    "granosc sweep, 1000 points (cold cache)": (SWEEP, "cold"),
    "granosc sweep, 1000 points (warm cache)": (SWEEP, "warm"),
}
REFERENCES = {
    "python (nothing imported)": [sys.executable, "-c", "pass"],
    "python + numpy": [sys.executable, "-c", "import numpy"],
    "python + numpy, scipy, sympy, matplotlib": [
        sys.executable,
        "-c",
        "import numpy, scipy.integrate, scipy.optimize, sympy, matplotlib; "
        "matplotlib.use('Agg'); import matplotlib.pyplot",
    ],
}


def timings(argv: list[str], cache: str | None = None, warm_dir: str | None = None) -> list[float]:
    """The wall times of ``argv`` in REPEATS fresh processes, s, sorted;
    ``cache="cold"`` gives each run an empty cache directory, ``"warm"`` the
    directory ``warm_dir`` (primed by one run first), ``"off"`` sets
    ``GRANOSC_NO_CACHE=1``."""
    times = []
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop("GRANOSC_NO_CACHE", None)
    if cache == "off":
        env["GRANOSC_NO_CACHE"] = "1"
    for i in range(REPEATS + (cache == "warm")):
        with tempfile.TemporaryDirectory() as out:
            if cache in ("cold", "warm"):
                env["GRANOSC_CACHE_DIR"] = os.path.join(out, "cache") if cache == "cold" else warm_dir
            cmd = [a.replace("{out}", os.path.join(out, "granosc-output")) for a in argv]
            t = time.perf_counter()
            done = subprocess.run(cmd, capture_output=True, text=True, env=env)
            if cache != "warm" or i > 0:  # the first warm run writes the cache
                times.append(time.perf_counter() - t)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(argv)} failed: {done.stderr.strip()}")
    return sorted(times)


def best(argv: list[str], cache: str | None = None, warm_dir: str | None = None) -> float:
    """The shortest wall time of ``argv`` over REPEATS fresh processes, s (see :func:`timings`)."""
    return timings(argv, cache, warm_dir)[0]


def main() -> None:
    refs = {name: best(argv) for name, argv in REFERENCES.items()}
    floor, libraries = refs["python + numpy"], refs["python + numpy, scipy, sympy, matplotlib"]
    for name, t in refs.items():
        print(f"{name:<44} {t:7.3f} s")
    print(f"load (1 min): {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory() as warm:
        for name, (argv, cache) in COMMANDS.items():
            times = timings(argv, cache, warm)
            t, median = times[0], times[len(times) // 2]
            limit = SWEEP_TARGET_SECONDS if "sweep" in name else TARGET_SECONDS
            target = (
                f"   (target {limit} s: {'met' if t < limit else 'MISSED'})"
                if "--help" in name or "warm cache" in name
                else ""
            )
            print(
                f"{name:<44} {t:7.3f} s (median {median:.3f})   ratio to python + numpy: {t / floor:5.2f}, "
                f"to the libraries' import: {t / libraries:5.2f}{target}"
            )
    print(f"load (1 min): {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
