"""The layering of the house (pyproject.toml [tool.importlinter], docs/architecture.md)
holds, and a broken layer is caught."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT = shutil.which("lint-imports", path=os.path.dirname(sys.executable)) or shutil.which("lint-imports")

pytestmark = pytest.mark.skipif(LINT is None, reason="import-linter is not installed (pip install -e '.[test]')")


def lint(cwd: Path, pythonpath: Path | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ}
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    return subprocess.run(
        [LINT, str(ROOT / "pyproject.toml"), "--no-cache"], cwd=cwd, env=env, capture_output=True, text=True
    )


def test_the_layers_hold():
    out = lint(ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "BROKEN" not in out.stdout and out.stdout.count("KEPT") == 3


@pytest.mark.parametrize(
    "module, bad_import, broken",
    [
        # the model reaching up into the solvers
        ("model/layer.py", "from ..analysis import sweep", "granosc.model.layer -> granosc.analysis.sweep"),
        # the numeric layer reading model files
        ("numeric/compile.py", "from ..io import modelfile", "granosc.numeric.compile -> granosc.io.modelfile"),
        # the framework importing a shipped plugin (physics in the framework)
        ("analysis/booming.py", "import granosc_plugins.hertz", "granosc.analysis.booming -> granosc_plugins.hertz"),
    ],
)
def test_a_broken_layer_fails(tmp_path, module, bad_import, broken):
    shutil.copytree(ROOT / "granosc", tmp_path / "granosc", ignore=shutil.ignore_patterns("__pycache__"))
    target = tmp_path / "granosc" / module
    # inside a function: the import is real to the linter but never runs
    target.write_text(target.read_text() + f"\n\ndef _layer_breaker():\n    {bad_import}\n", encoding="utf-8")
    out = lint(tmp_path, pythonpath=tmp_path)
    assert out.returncode == 1, out.stdout + out.stderr
    assert "BROKEN" in out.stdout and broken in out.stdout.replace("\n", " "), out.stdout
