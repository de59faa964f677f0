"""The CI script runs exactly the README's test command (the brief's gate: `.ci/run` makes its
own environment and runs the README's command, nothing else), and the user guide shows the same."""

from __future__ import annotations

import re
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
    for step in ("lint-imports", "ruff check", "ruff format --check", "mypy", "python -m pytest --cov"):
        assert step in command, step
