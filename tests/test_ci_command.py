"""The CI script runs exactly the README's test command (the brief's gate: `.ci/run` makes its
own environment and runs the README's command, nothing else), and the user guide shows the same;
the command runs the suite on every core (pytest-xdist) with its coverage measured whole."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def readme_test_command() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    found = re.findall(r"^    (pip install -e \"\.\[test\]\" .*)$", text, flags=re.M)
    assert len(found) == 1, found
    return found[0]


def test_ci_runs_exactly_the_readme_s_test_command():
    script = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert script[-1] == readme_test_command()
    assert "python3 -m venv .venv" in script and ". .venv/bin/activate" in script


def test_the_user_guide_shows_the_same_command():
    guide = (ROOT / "docs" / "user-guide.md").read_text(encoding="utf-8")
    assert f"$ {readme_test_command()}" in guide


def test_the_command_checks_lint_format_types_layers_and_coverage():
    command = readme_test_command()
    for step in ("lint-imports", "ruff check", "ruff format --check", "mypy", "python -m pytest -n auto --cov"):
        assert step in command, step


def test_the_suite_runs_on_every_core_with_its_coverage_whole():
    # -n auto needs pytest-xdist in the extra the command installs; the workers' coverage is
    # combined by pytest-cov (which enforces fail_under on the whole), and pyproject's addopts
    # keep a module's costly module-scoped fixtures on one worker (--dist loadgroup, tests/conftest.py)
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    test_extra = pyproject["project"]["optional-dependencies"]["test"]
    assert any(re.match(r"pytest-xdist\b", r) for r in test_extra) and any(
        r.startswith("pytest-cov") for r in test_extra
    )
    assert "--dist loadgroup" in pyproject["tool"]["pytest"]["ini_options"]["addopts"]
    assert "-n" not in pyproject["tool"]["pytest"]["ini_options"]["addopts"].split()  # one file runs in process
    assert pyproject["tool"]["coverage"]["report"]["fail_under"] > 0
