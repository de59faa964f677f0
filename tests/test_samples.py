"""The README's and the guides' sample outputs are what the commands print.

A *sample* is a fenced ```` ```console ```` block of README.md or of a guide
in docs/ (``DOCUMENTS``) that holds at least one command line ``$ granosc
...``, or a ```` ```python ```` block followed directly by a ```` ```text ````
block (the script's output). In a sample:

- a line starting ``$ `` is a command, the lines after it, up to the next
  command or the end of the block, are what it prints (stdout, then stderr);
  a command with no lines after it prints nothing;
- a line that is only ``...`` stands for any number of lines (none included),
  ``...`` inside a line for any text on that line: the convention for what
  varies between runs (load times, digits that depend on the hash seed) and
  for output left out; a number cut short before ``...`` is a prefix;
- a number is compared to the digits it is written with: the command's number
  must be within half a unit of the sample's last digit, and written with at
  least as many digits (``26.09`` matches a printed ``26.0894``; ``0.6000``
  does not match ``0.6``); ``nan`` and ``inf`` are text;
- a run of spaces inside a line matches any run of spaces (table columns
  widen with their numbers); the indentation and all other text are exact;
  blank lines at the end of the output are not shown;
- ``/tmp/`` in commands and output is a temporary directory, one per
  document, in which the document's console samples run in order, as a
  reader's commands would in one shell;
- ``$ cat FILE`` of a FILE not yet there writes FILE with the lines shown
  (a sample shows the file it runs on, then runs on it); ``$ echo $?``
  prints the previous command's exit status.

Markers, each an HTML comment on the line right above a fence (invisible
when the page is rendered):

- ``<!-- file: NAME -->`` above any block: its text is the file NAME that
  later samples run on (``granosc booming glass.toml``);
- ``<!-- run -->`` above a Python block: it runs before the next sample (it
  writes that sample's input);
- ``<!-- installed: PATH -->`` above a sample: it runs with the distribution
  at PATH (under the root: the example plugin) installed into a temporary
  folder on ``PYTHONPATH`` (never into this environment), each command in a
  fresh process;
- ``<!-- not checked: REASON -->`` above a sample that cannot run in a test
  (LAMMPS for hours, a Dask cluster, an installation into the environment):
  a command list, not run; every such mark says why.

Inputs that a guide describes in a comment instead of showing (``granosc run
bad.toml  # C1 = -1``) are written by ``TOML_INPUTS`` and ``_spoiled_csv``,
by the command line as the guide writes it. A console block with no ``$
granosc`` line (an installation, say) is a command to type, not a sample, and
is left alone.

``granosc`` commands run in this process through ``granosc.cli.main`` (a
pipe's right-hand side then reads their output in ``bash``); a command with
an environment assignment in front, and every other command, runs in
``bash`` with this environment's ``granosc`` first on the PATH. The Python
samples run in one process of their own, each in a fresh namespace, while
the console samples run.

Beside the samples: every command of the README's and of the user guide's
command tables exists in the parser with the options shown, each taking an
argument exactly when the table shows one and required only where the table
shows it so (``test_command_table_matches_the_parser``); every ``granosc``
command the four documents write anywhere, in prose or blocks, checked or
not, names a command and options the parser has
(``test_every_command_written_exists_with_its_options``).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from decimal import Decimal
from pathlib import Path

import pytest

from granosc import cli

from .conftest import FIG6_TOML

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = ("README.md", "docs/user-guide.md", "docs/plugin-guide.md", "docs/physics-notes.md")
TMP = "/tmp/"  # stands for the document's temporary directory in samples
SKIP = re.compile(r"^<!--\s*not checked:\s*(?P<why>.*?)\s*-->\s*$")
FILE = re.compile(r"^<!--\s*file:\s*(?P<name>[\w.-]+)\s*-->$")
RUN = "<!-- run -->"
INSTALLED = re.compile(r"^<!--\s*installed:\s*(?P<path>\S+)\s*-->$")
GAP = "..."  # any lines (alone on a line), any text (inside a line)
# A number as the CLI writes one; not a piece of a name (fig6, nu1), a version (0.1.0) or 1140i.
NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
NUMBER_TOKEN = re.compile(rf"(?<![\w.]){NUMBER}(?![\w.])")
# A command shown again later in the same document is not run again (reproduce
# takes 10-20 s): its output is reused.
_OUTPUT_CACHE: dict[tuple[str, str], tuple[int, str]] = {}


@dataclass
class Command:
    line: str  # as written after "$ "
    expected: list[str] = field(default_factory=list)


@dataclass
class Sample:
    document: str
    lineno: int  # of the fence, 1-based
    commands: list[Command]
    unchecked: str | None  # the reason given, or None for a sample that is checked
    python: str | None = None  # a Python sample's script (its output is commands[0].expected)
    files: dict[str, str] = field(default_factory=dict)  # written before it runs (<!-- file: NAME -->)
    scripts: list[str] = field(default_factory=list)  # Python run before it (<!-- run -->)
    installed: str | None = None  # a distribution installed for it (<!-- installed: PATH -->)

    @property
    def id(self) -> str:
        return f"{self.document}:{self.lineno}"


def _is_granosc(line: str) -> bool:
    words = line.split()
    while words and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*=\S*", words[0]):
        words.pop(0)  # VAR=value in front
    return bool(words) and words[0] == "granosc"


def samples_of(document: str, text: str | None = None) -> list[Sample]:
    """The samples of ``document`` (a path under the root), by the convention above."""
    lines = (ROOT / document).read_text(encoding="utf-8").splitlines() if text is None else text.splitlines()
    found: list[Sample] = []
    files: dict[str, str] = {}
    scripts: list[str] = []
    last = None  # the previous fenced block: (language, lines, index of its fence, the marker above it)
    i = 0
    while i < len(lines):
        fence = re.fullmatch(r"\s*```(\w*)\s*", lines[i])
        if not fence:
            i += 1
            continue
        start, body, indent = i, [], len(lines[i]) - len(lines[i].lstrip())
        i += 1
        while i < len(lines) and lines[i].strip() != "```":
            body.append(lines[i][indent:])
            i += 1
        i += 1
        marker = lines[start - 1].strip() if start else ""
        previous, last = last, (fence.group(1), body, start, marker)
        if (
            fence.group(1) == "text"
            and previous
            and previous[0] == "python"
            and not any(x.strip() for x in lines[previous[2] + len(previous[1]) + 2 : start])
        ):
            skip = SKIP.match(previous[3])
            found.append(
                Sample(
                    document,
                    previous[2] + 1,
                    [Command("python", [x.rstrip() for x in body])],
                    skip.group("why") if skip else None,
                    python="\n".join(previous[1]) + "\n",
                )
            )
            continue
        named = FILE.match(marker)
        if named:
            files[named.group("name")] = "".join(f"{x}\n" for x in body)
        if marker == RUN:
            scripts.append("\n".join(body) + "\n")
        if fence.group(1) != "console":
            continue
        commands: list[Command] = []
        for line in body:
            if line.startswith("$ "):
                commands.append(Command(line[2:]))
            elif commands:
                commands[-1].expected.append(line.rstrip())
        if not any(_is_granosc(c.line) for c in commands):
            continue  # a command to type, not a sample
        skip, installed = SKIP.match(marker), INSTALLED.match(marker)
        found.append(
            Sample(
                document,
                start + 1,
                commands,
                skip.group("why") if skip else None,
                files=files,
                scripts=scripts,
                installed=installed.group("path") if installed else None,
            )
        )
        files, scripts = {}, []
    return found


def all_samples() -> list[Sample]:
    return [s for d in DOCUMENTS for s in samples_of(d)]


# ---------------------------------------------------------------- inputs described, not shown

# Samples of error messages name their input file and say in a comment how it
# differs from the fig. 6 file (FIG6_TOML of conftest); these are those files,
# by the command line as the sample writes it. The spectrum's bad files are
# chute.csv (written by the guide's script) spoiled as the message says.
_EXTENDS_FIG6 = '[model]\nextends = "fig6"\n'
_RUNNABLE = FIG6_TOML + "\n[initial]\nnu = 0.6007\n\n[solve]\nperiods = 3\n"
_BOOMING = '\n[booming]\nG = "44 GPa"\npsi = 0.08\ncontacts = 4\nband = ["110 Hz", "70 Hz"]\n'
TOML_INPUTS = {
    'granosc run bad.toml        # H0 = "40 mm/s"': FIG6_TOML.replace('H0 = "40 d"', 'H0 = "40 mm/s"'),
    "granosc run bad.toml        # nu_c = 0.590": FIG6_TOML.replace("nu_c = 0.667", "nu_c = 0.590"),
    'granosc run bad.toml        # law = "cubik"': FIG6_TOML.replace('law = "cubic"', 'law = "cubik"'),
    "granosc run bad.toml        # C1 = -1": FIG6_TOML.replace("C1 = 1.16326e7", "C1 = -1"),
    "granosc run bad.toml        # K = 3 added to the cubic": FIG6_TOML.replace(
        "C1 = 1.16326e7", "C1 = 1.16326e7\nK = 3"
    ),
    'granosc run bad.toml        # phi = "95 deg"': FIG6_TOML.replace('"17.5 deg"', '"95 deg"'),
    "granosc run bad.toml        # a truncated line": FIG6_TOML.rstrip() + "\nnu_star =",
    'granosc solve bad.toml      # [solve] method = "Euler"': _RUNNABLE + 'method = "Euler"\n',
    'granosc solve bad.toml      # [initial] rate = "1 m/s"': _RUNNABLE.replace(
        "nu = 0.6007", 'nu = 0.6007\nrate = "1 m/s"'
    ),
    'granosc solve bad.toml      # extends fig6, [experiment] vary = "chains.K"': _EXTENDS_FIG6
    + '\n[experiment]\nfigure = "x"\nvary = "chains.K"\nvalues = [1, 2]\n',
    'granosc solve bad.toml      # extends fig6, [experiment] vary = "linear_contact.G"': _EXTENDS_FIG6
    + '\n[experiment]\nfigure = "x"\nvary = "linear_contact.G"\nvalues = [1, 2]\n',
    'granosc analyze bad.toml    # extends fig6, [[laws]] law = "hertz_chain", remove = true': _EXTENDS_FIG6
    + '\n[[laws]]\nlaw = "hertz_chain"\nremove = true\n',
    (
        'granosc analyze bad.toml    # extends fig6, [contraction] rule = "contraction_power_rule", '
        'K = "linear_contact.K", beta = 0.3'
    ): _EXTENDS_FIG6 + '\n[contraction]\nrule = "contraction_power_rule"\nK = "linear_contact.K"\nbeta = 0.3\n',
    (
        'granosc analyze bad.toml    # extends fig6, [contraction] scale = 0.5 and rule = "contraction_power_rule"'
    ): _EXTENDS_FIG6 + '\n[contraction]\nscale = 0.5\nrule = "contraction_power_rule"\n',
    'granosc booming bad.toml    # extends fig6, [booming] band = ["110 Hz", "70 Hz"]': _EXTENDS_FIG6 + _BOOMING,
    'granosc run bad.toml        # [model] extends = "fig7"': '[model]\nextends = "fig7"\n',
    "granosc analyze chains_only.toml     # linear_contact alone, nu_star = 0.7": FIG6_TOML.split("[[laws]]")[0]
    + '[[laws]]\nlaw = "linear_contact"\nK = 400.0\nnu_star = 0.7\n',
    "granosc solve long.toml            # [solve] periods = 1e9": _EXTENDS_FIG6 + "\n[solve]\nperiods = 1e9\n",
    "granosc sweep fig6.toml --param K --range 1:2:1000000000": _EXTENDS_FIG6,
}


def _spoiled_csv(cwd: Path, name: str) -> None:
    """bad.csv, gap.csv, short.csv: the guide's chute.csv with a cell, a sample or most rows spoiled."""
    rows = (cwd / "chute.csv").read_text(encoding="utf-8").splitlines()
    if name == "bad.csv":  # line 7 (the 6th sample), column height
        cells = rows[6].split(",")
        rows[6] = ",".join([cells[0], "abc" + cells[1], *cells[2:]])
    elif name == "gap.csv":  # sample 99 (t = 9.9) missing
        del rows[100]
    else:  # short.csv: 100 samples
        rows = rows[:101]
    (cwd / name).write_text("\n".join(rows) + "\n", encoding="utf-8")


def write_inputs(command: Command, cwd: Path) -> None:
    """Write the input a sample's command describes in a comment (``TOML_INPUTS``, the spoiled CSVs)."""
    if command.line in TOML_INPUTS:
        name = shlex.split(command.line, comments=True)[2]
        (cwd / name).write_text(TOML_INPUTS[command.line], encoding="utf-8")
    words = shlex.split(command.line, comments=True)
    if words[:2] == ["granosc", "spectrum"] and words[2] in ("bad.csv", "gap.csv", "short.csv"):
        _spoiled_csv(cwd, words[2])


# ---------------------------------------------------------------- comparison


def _line_pattern(expected: str) -> tuple[re.Pattern, list[str]]:
    """A regular expression for one expected line (numbers captured, gaps and space runs free),
    and the numbers it shows, in order."""
    indent = len(expected) - len(expected.lstrip(" "))
    parts, shown, pos = [re.escape(expected[:indent])], [], indent
    token = re.compile(rf"(?P<gap>\.\.\.)|(?P<num>{NUMBER_TOKEN.pattern})|(?P<space> +)")
    for m in token.finditer(expected, indent):
        parts.append(re.escape(expected[pos : m.start()]))
        if m.group("gap"):
            parts.append(".*?")
        elif m.group("num"):
            parts.append(f"({NUMBER})")
            shown.append(m.group())
        else:
            parts.append(" +")
        pos = m.end()
    parts.append(re.escape(expected[pos:]))
    return re.compile("".join(parts)), shown


def _digits_agree(shown: str, printed: str) -> bool:
    """The printed number within half a unit of the shown one's last digit, written with as many digits."""
    a, b = Decimal(shown), Decimal(printed)
    unit = Decimal(1).scaleb(a.as_tuple().exponent)
    return abs(b - a) <= unit / 2 and b.as_tuple().exponent <= a.as_tuple().exponent


def line_matches(expected: str, actual: str) -> bool:
    """Whether ``actual`` is the ``expected`` line of a sample, by the convention above."""
    if expected == actual:
        return True
    pattern, shown = _line_pattern(expected)
    m = pattern.fullmatch(actual)
    if not m:
        return False
    return len(shown) == len(m.groups()) and all(_digits_agree(s, p) for s, p in zip(shown, m.groups(), strict=True))


def output_matches(expected: list[str], actual: list[str]) -> bool:
    """Whether the lines ``actual`` are the ``expected`` ones, ``...`` lines standing for any lines."""
    if not expected:
        return not actual
    if expected[0].strip() == GAP:
        rest = expected[1:]
        return any(output_matches(rest, actual[k:]) for k in range(len(actual) + 1))
    return bool(actual) and line_matches(expected[0], actual[0]) and output_matches(expected[1:], actual[1:])


def first_difference(expected: list[str], actual: list[str]) -> str:
    """Where the output first leaves the sample, for the failure message."""
    i = j = 0
    while i < len(expected):
        if expected[i].strip() == GAP:
            i += 1
            if i == len(expected):
                return "(no difference found line by line)"
            later = [k for k in range(j, len(actual)) if line_matches(expected[i], actual[k])]
            if not later:
                return f"sample line {i + 1}, {expected[i]!r}, is not printed (after line {j + 1})"
            j = later[0]
        elif j >= len(actual) or not line_matches(expected[i], actual[j]):
            printed = actual[j] if j < len(actual) else "<end>"
            return f"sample line {i + 1}: {expected[i]!r}\nprinted line {j + 1}: {printed!r}"
        i += 1
        j += 1
    return f"printed line {j + 1} and after are not in the sample" if j < len(actual) else "(no difference found)"


# ---------------------------------------------------------------- running


def _split_pipe(line: str) -> tuple[str, str | None]:
    """``line`` cut at its first '|' outside quotes: (the command, the rest or None)."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "|":
            return line[:i].rstrip(), line[i + 1 :].strip()
    return line, None


def _bash(line: str, cwd: Path, stdin: str = "", pythonpath: str | None = None) -> tuple[int, str]:
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    if pythonpath:
        env["PYTHONPATH"] = pythonpath + os.pathsep + env.get("PYTHONPATH", "")
    done = subprocess.run(
        ["bash", "-c", line], cwd=cwd, env=env, input=stdin, capture_output=True, text=True, timeout=300
    )
    return done.returncode, done.stdout + done.stderr


def _in_process(argv: list[str], cwd: Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                status = cli.main(argv)
            except SystemExit as stop:  # argparse ends a bad command line so
                status = stop.code if isinstance(stop.code, int) else 2
    finally:
        os.chdir(old)
    return status, out.getvalue(), err.getvalue()


def run_command(command: Command, cwd: Path, last_status: int, pythonpath: str | None = None) -> tuple[int, str]:
    """Run one command of a sample in ``cwd``; (status, what it printed), ``/tmp/`` standing for ``cwd``.
    With ``pythonpath`` (a sample's installed distribution) every command runs in a fresh process."""
    line = command.line.replace(TMP, f"{cwd}/")
    words = shlex.split(line, comments=True)
    if words == ["echo", "$?"]:
        return 0, f"{last_status}\n"
    if len(words) == 2 and words[0] == "cat" and not (cwd / words[1]).exists():
        (cwd / words[1]).write_text("".join(f"{x}\n" for x in command.expected), encoding="utf-8")
    assert "pip" not in words, f"$ {command.line}: a sample must not install into the test's environment"
    if not words or words[0] != "granosc" or pythonpath:
        return _bash(line, cwd, pythonpath=pythonpath)
    write_inputs(command, cwd)
    key = (str(cwd), command.line)  # the same command again in one directory: its files are there
    if key not in _OUTPUT_CACHE:
        head, rest = _split_pipe(line)
        status, out, err = _in_process(shlex.split(head, comments=True)[1:], cwd)
        if rest is not None:
            _, out = _bash(rest, cwd, stdin=out)
        _OUTPUT_CACHE[key] = (status, out + err)
    return _OUTPUT_CACHE[key]


def prepare(sample: Sample, cwd: Path) -> None:
    """Write the files and run the scripts the document gives before ``sample``."""
    for name, text in sample.files.items():
        (cwd / name).write_text(text.replace(TMP, f"{cwd}/"), encoding="utf-8")
    for script in sample.scripts:
        done = subprocess.run(
            [sys.executable, "-c", script.replace(TMP, f"{cwd}/")], cwd=cwd, capture_output=True, text=True, timeout=300
        )
        assert done.returncode == 0, f"{sample.id}: the script before it failed:\n{done.stderr}"


# Runs each script in a fresh namespace, in order, in its document's directory, in
# one process (one import of granosc and sympy for all): {index: [printed, error]}.
_DRIVER = r"""
import contextlib, io, json, os, sys, traceback
scripts, target = json.load(open(sys.argv[1])), os.path.abspath(sys.argv[2])
results = {}
for i, (cwd, code) in enumerate(scripts):
    os.chdir(cwd)
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, f"<sample {i}>", "exec"), {"__name__": "__main__"})
        results[i] = [out.getvalue(), ""]
    except BaseException:
        results[i] = [out.getvalue(), traceback.format_exc()]
json.dump(results, open(target, "w"))
"""


@pytest.fixture(scope="module")
def python_run(tmp_path_factory):
    """The process running every checked Python sample, started before the console samples so
    that it runs beside them: (process, its directory, [(sample, its document's directory)])."""
    top = tmp_path_factory.mktemp("python-samples")
    jobs = []
    for document in DOCUMENTS:
        cwd = top / Path(document).stem
        cwd.mkdir()
        for sample in samples_of(document):
            for name, text in sample.files.items():
                (cwd / name).write_text(text.replace(TMP, f"{cwd}/"), encoding="utf-8")
        jobs += [(s, cwd) for s in CHECKED if s.document == document and s.python is not None]
    (top / "scripts.json").write_text(json.dumps([(str(cwd), s.python.replace(TMP, f"{cwd}/")) for s, cwd in jobs]))
    process = subprocess.Popen(
        [sys.executable, "-c", _DRIVER, "scripts.json", "results.json"],
        cwd=top,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    yield process, top, jobs
    if process.poll() is None:
        process.kill()
    process.wait()


@pytest.fixture(scope="module")
def python_outputs(python_run):
    """What each checked Python sample printed, by sample id: (printed, error or "")."""
    process, top, jobs = python_run
    _, err = process.communicate(timeout=900)
    assert process.returncode == 0, err
    got = json.loads((top / "results.json").read_text())
    results = {}
    for k, (sample, cwd) in enumerate(jobs):
        printed, error = got[str(k)]
        results[sample.id] = (printed.replace(f"{cwd}/", TMP), error)
    return results


@pytest.fixture(scope="module")
def installations(tmp_path_factory):
    """Installs a distribution of the repository into a temporary folder, once: path -> the folder."""
    done: dict[str, str] = {}

    def install(path: str) -> str:
        if path not in done:
            target, build = tmp_path_factory.mktemp("site"), tmp_path_factory.mktemp("build") / "pkg"
            # from a copy, so that no build/ or egg-info lands in the source tree; no index, no dependencies
            shutil.copytree(ROOT / path, build, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "--no-index",
                    "--no-deps",
                    "--no-build-isolation",
                    "--target",
                    str(target),
                    str(build),
                ],
                check=True,
                capture_output=True,
                text=True,
            )
            done[path] = str(target)
        return done[path]

    return install


@pytest.fixture(scope="module")
def workdirs(tmp_path_factory, python_run):
    """One temporary directory per document: its samples run in order there (the Python
    samples' processes are started first, to run beside them)."""
    return {d: tmp_path_factory.mktemp(Path(d).stem) for d in DOCUMENTS}


CHECKED = [s for s in all_samples() if s.unchecked is None]


CONSOLE = [s for s in CHECKED if s.python is None]
PYTHON = [s for s in CHECKED if s.python is not None]


@pytest.mark.parametrize("sample", CONSOLE, ids=[s.id for s in CONSOLE])
def test_sample_is_what_the_command_prints(sample, workdirs, installations):
    cwd = workdirs[sample.document]
    prepare(sample, cwd)
    pythonpath = installations(sample.installed) if sample.installed else None
    status = 0
    for command in sample.commands:
        status, printed = run_command(command, cwd, status, pythonpath)
        actual = [x.rstrip() for x in printed.replace(f"{cwd}/", TMP).replace(str(cwd), TMP.rstrip("/")).splitlines()]
        while actual and not actual[-1]:  # a blank line at the end is not shown
            actual.pop()
        assert output_matches(command.expected, actual), (
            f"{sample.id}: $ {command.line}\n{first_difference(command.expected, actual)}\n"
            "--- printed:\n" + "\n".join(actual)
        )


@pytest.mark.parametrize("sample", PYTHON, ids=[s.id for s in PYTHON])
def test_python_sample_prints_what_is_shown(sample, python_outputs):
    printed, error = python_outputs[sample.id]
    assert not error, f"{sample.id}: the script fails:\n{error}"
    actual = [x.rstrip() for x in printed.splitlines()]
    while actual and not actual[-1]:
        actual.pop()
    expected = sample.commands[0].expected
    assert output_matches(expected, actual), (
        f"{sample.id}: {first_difference(expected, actual)}\n--- printed:\n" + "\n".join(actual)
    )


def test_every_document_has_samples_and_unchecked_samples_say_why():
    by_document = {d: samples_of(d) for d in DOCUMENTS}
    assert by_document["README.md"] and by_document["docs/user-guide.md"]
    assert sum(len(s) for s in by_document.values()) >= 20, "the samples are no longer found: is the convention kept?"
    for sample in all_samples():
        assert sample.unchecked is None or len(sample.unchecked) > 10, f"{sample.id}: say why it is not checked"
    written = {c.line for s in all_samples() if s.unchecked is None for c in s.commands}
    assert set(TOML_INPUTS) <= written, f"inputs for commands no sample writes: {set(TOML_INPUTS) - written}"
    readme_run = [s for s in by_document["README.md"] if s.commands[0].line == "granosc run"]
    assert readme_run and readme_run[0].unchecked is None, "the README's granosc run sample is checked"


# ---------------------------------------------------------------- the comparison can fail


@pytest.mark.parametrize(
    ("shown", "printed", "agree"),
    [
        ("26.09", "26.0894", True),
        ("26.09", "26.0850", True),
        ("26.09", "26.0949", True),
        ("26.09", "26.0951", False),
        ("26.09", "26.1", False),  # fewer digits printed than shown
        ("0.0383297206", "0.03832972062", True),
        ("0.03832973183", "0.0383297206", False),  # the README's stale period (issue 12)
        ("-4.97e-10", "-4.86e-10", False),
        ("2e+05", "2.0e+05", True),
        ("82", "83", False),
    ],
)
def test_numbers_are_compared_to_the_digits_shown(shown, printed, agree):
    assert _digits_agree(shown, printed) is agree


def test_line_and_gap_matching():
    assert line_matches("  frequency   26.09 Hz (0.1666 sqrt(g/d))", "  frequency   26.0894 Hz (0.1666 sqrt(g/d))")
    assert not line_matches("  frequency   26.09 Hz", "  frequency   26.19 Hz")
    assert not line_matches("  frequency   26.09 Hz", "frequency 26.09 Hz")  # indentation is exact
    assert line_matches("orbit (DOP853, 82 steps, ... s):", "orbit (DOP853, 82 steps, 0.2 s):")
    assert line_matches("integrated 0.058264565... s, 1e-9", "integrated 0.05826456537 s, 1e-9")  # digits cut short
    assert not line_matches("integrated 0.058264565... s", "integrated 0.05826456637 s")
    assert not line_matches("orbit (DOP853, 82 steps, ... s):", "orbit (DOP853, 83 steps, 0.2 s):")
    assert line_matches("a  1.5   b", "a 1.50 b") and not line_matches("a 1.5 b", "a 1.5 c")
    assert line_matches("model: fig6  (scenario fig6)", "model: fig6  (scenario fig6)")
    assert not line_matches("from plugin cubic (granosc 0.1.0)", "from plugin cubic (granosc 0.2.0)")
    assert output_matches(["a", "...", "d"], ["a", "b", "c", "d"])
    assert output_matches(["a", "...", "b"], ["a", "b"])
    assert not output_matches(["a", "...", "d"], ["a", "b", "c"])
    assert not output_matches(["a", "b"], ["a", "b", "c"])  # an extra line is a difference


def test_sample_convention_is_parsed(tmp_path):
    text = "\n".join(
        [
            "```console",
            "$ granosc laws | head -1",
            "laws:",
            "$ echo $?",
            "0",
            "```",
            "```console",
            "$ pip install .",
            "```",  # no granosc line: a command to type
            "<!-- not checked: hours of LAMMPS on two cores -->",
            "```console",
            "$ granosc dem run d",
            "```",
            "```text",
            "$ granosc run",
            "```",  # not a console block
        ]
    )
    found = samples_of("README.md", text)
    assert [(s.lineno, s.unchecked) for s in found] == [(1, None), (11, "hours of LAMMPS on two cores")]
    assert [c.line for c in found[0].commands] == ["granosc laws | head -1", "echo $?"]
    assert found[0].commands[0].expected == ["laws:"]
    cwd = tmp_path
    status, printed = run_command(found[0].commands[0], cwd, 0)
    assert status == 0 and printed == "laws:\n"
    assert run_command(found[0].commands[1], cwd, 2) == (0, "2\n")


def test_cat_writes_the_file_shown(tmp_path):
    cat = Command("cat m.toml", ["[model]", 'extends = "fig6"'])
    assert run_command(cat, tmp_path, 0) == (0, '[model]\nextends = "fig6"\n')
    assert (tmp_path / "m.toml").read_text() == '[model]\nextends = "fig6"\n'


# ---------------------------------------------------------------- the README's command table


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _table_commands(document: str, heading: str) -> list[str]:
    """Every usage in the first column of the first table under ``heading`` in ``document``,
    with ``granosc`` in front where the table leaves it out."""
    text = (ROOT / document).read_text(encoding="utf-8")
    section = text.split(heading, 1)[1]
    usages = []
    for row in section.splitlines():
        if usages and not row.startswith("|"):
            break  # the table's end
        if row.startswith("| `"):
            first = re.split(r"(?<!\\)\| ", row[2:])[0]  # the first cell (a \| inside it is an alternative)
            usages += [u if u.startswith("granosc") else f"granosc {u}" for u in re.findall(r"`([^`]*)`", first)]
    return usages


def _usage_parts(usage: str) -> tuple[list[str], list[tuple[str, str | None, bool]]]:
    """(the command words, [(option or positional, its argument or None, optional)]) of one usage.

    Brackets make an item optional; items either side of ``|`` are alternatives (one of them is
    given), counted as optional; ``...`` (more of the same) is skipped."""
    words = shlex.split(usage.replace("\\|", "|").replace("[", " [ ").replace("]", " ] ").replace("|", " | "))
    assert words[0] == "granosc"
    command, items, depth, i = [], [], 0, 1
    while i < len(words) and re.fullmatch(r"[a-z][a-z-]*", words[i]):
        command.append(words[i])
        i += 1
    while i < len(words):
        w = words[i]
        alternative = i > 0 and words[i - 1] == "|"
        if w == "[":
            depth += 1
        elif w == "]":
            depth -= 1
        elif w == "|":
            if items:
                items[-1] = (*items[-1][:2], True)
        elif w.startswith("--"):
            arg = None
            if i + 1 < len(words) and words[i + 1] not in ("[", "]", "|", "...") and not words[i + 1].startswith("--"):
                arg = words[i + 1]
                i += 1
            items.append((w, arg, depth > 0 or alternative))
        elif w != "...":
            items.append((w, None, depth > 0 or alternative))
        i += 1
    return command, items


TABLES = [("README.md", "## Commands"), ("docs/user-guide.md", "## 2. The command line")]


@pytest.mark.parametrize(("document", "heading"), TABLES)
def test_command_table_matches_the_parser(document, heading):
    usages = _table_commands(document, heading)
    assert len(usages) >= 10, usages
    parser = cli.build_parser()
    seen = set()
    for usage in usages:
        command, items = _usage_parts(usage)
        p = parser
        for word in command:
            subs = _subparsers(p)
            assert word in subs, f"{usage}: no command {' '.join(command)}"
            p = subs[word]
        seen.add(" ".join(command))
        options = {s: a for a in p._actions for s in a.option_strings}
        positionals = [a for a in p._actions if not a.option_strings and not isinstance(a, argparse._SubParsersAction)]
        for name, arg, optional in items:
            if name.startswith("--"):
                assert name in options, f"{usage}: granosc {' '.join(command)} has no {name}"
                takes = options[name].nargs != 0
                assert takes == (arg is not None), f"{usage}: {name} {'takes' if takes else 'takes no'} argument"
                assert not (options[name].required and optional), f"{usage}: {name} is required"
            else:
                name = name.rstrip(".")  # DIR... (several)
                metavars = {a.metavar or a.dest for a in positionals}
                assert name in metavars, f"{usage}: granosc {' '.join(command)} takes no {name} (takes {metavars})"
                action = next(a for a in positionals if (a.metavar or a.dest) == name)
                assert (action.nargs in ("?", "*")) == optional, (
                    f"{usage}: {name} is {'optional' if action.nargs in ('?', '*') else 'required'}"
                )
    if document == "README.md":  # the README's table lists every command
        every = set(_subparsers(parser)) | {f"dem {a}" for a in _subparsers(_subparsers(parser)["dem"])}
        assert every - seen - {"dem"} == set(), "commands of the parser missing from the README's table"


def _command_lines(document: str) -> list[tuple[int, str]]:
    """Every ``granosc ...`` the document writes, inline (in backticks) or as a ``$`` command: (line, text)."""
    text = (ROOT / document).read_text(encoding="utf-8")
    found = [(m.start(), m.group(1)) for m in re.finditer(r"`(granosc [a-z][^`]*)`", text)]
    found += [
        (m.start(1), m.group(1))
        for m in re.finditer(r"^\s*\$ (?:[A-Z_]+=\S+ |timeout -s \w+ \d+ )*(granosc .*)$", text, re.M)
    ]
    return sorted((text[:at].count("\n") + 1, line) for at, line in found)


def command_problem(parser: argparse.ArgumentParser, line: str) -> str | None:
    """What is wrong with a ``granosc ...`` command line as the docs write it (None: nothing):
    an unknown command, a group without its action, an option the command does not have."""
    words = _split_pipe(line.replace("\\|", "/"))[0].replace("[", " ").replace("]", " ").split()
    p, path = parser, []
    for word in words[1:]:
        subs = _subparsers(p)
        if not subs or word not in subs:
            break
        p, path = subs[word], [*path, word]
    if not path:
        return f"{words[1] if len(words) > 1 else ''!r} is not a granosc command"
    if _subparsers(p):
        return f"granosc {' '.join(path)} needs an action"
    options = {s for a in p._actions for s in a.option_strings}
    for word in words:
        option = re.match(r"--[a-z][a-z-]*", word)
        if option and option.group() not in options:
            return f"granosc {' '.join(path)} has no {option.group()}"
    return None


@pytest.mark.parametrize("document", DOCUMENTS)
def test_every_command_written_exists_with_its_options(document):
    """Every ``granosc`` command the README and the guides write, in prose, tables and blocks
    (checked samples or not), is a command of the parser, and each of its ``--options`` is one of it."""
    parser = cli.build_parser()
    lines = _command_lines(document)
    assert len(lines) >= 4
    problems = [
        f"{document}:{n}: `{line}`: {command_problem(parser, line)}"
        for n, line in lines
        if command_problem(parser, line)
    ]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize(
    ("line", "problem"),
    [
        ("granosc sweep --scenario fig6 --param K --range 1:2:3 --plot", None),
        ("granosc sweep --scenario fig6 --plots f.png", "granosc sweep has no --plots"),
        ("granosc dem analyse DIR [--band LO:HI] [--json]", None),
        ("granosc dem DIR", "granosc dem needs an action"),
        ("granosc simulate x.toml", "'simulate' is not a granosc command"),
        ("granosc run --out /tmp/run | grep --count x", None),  # options after the pipe are not granosc's
    ],
)
def test_command_problems_are_found(line, problem):
    assert command_problem(cli.build_parser(), line) == problem
