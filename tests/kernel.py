"""Run a notebook as a reader's Jupyter would, in a kernel of this test's own Python.

One way for the tests that execute notebooks (tests/test_notebook.py, the example
notebook; tests/test_tutorials.py, the tutorials): a kernelspec written to a
temporary directory, so that neither the user's Jupyter set-up nor the network is
needed; the kernel talks over Unix sockets in that directory, so nothing listens
on the network.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import nbformat
import pytest
from jupyter_client import KernelManager
from nbclient import NotebookClient

#: Not a time limit on the tests (they assert no speed): a guard so that a kernel
#: that hangs fails the run instead of stalling CI; each notebook takes seconds.
CELL_TIMEOUT_S = 600
#: matplotlib's backend in the kernel by default: the inline one, as in Jupyter,
#: so that figures come out as images.
INLINE = "module://matplotlib_inline.backend_inline"


def execute(
    nb: nbformat.NotebookNode, root: Path, cwd: Path, kernel: str, backend: str = INLINE
) -> nbformat.NotebookNode:
    """Run ``nb`` in place in a fresh kernel of this Python, with ``cwd`` as its
    working directory and matplotlib's ``backend``; ``root`` (a new directory)
    holds the kernelspec ``kernel``, the Jupyter and IPython directories and the
    kernel's sockets.  Raises nbclient's ``CellExecutionError`` on any error."""
    spec = root / "data" / "kernels" / kernel
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(
        json.dumps(
            {
                "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
                "display_name": f"{kernel} (this Python)",
                "language": "python",
            }
        )
    )
    (root / "runtime").mkdir()
    env = {
        "JUPYTER_PATH": str(root / "data"),
        "JUPYTER_RUNTIME_DIR": str(root / "runtime"),
        "JUPYTER_CONFIG_DIR": str(root / "config"),
        "IPYTHONDIR": str(root / "ipython"),
        "JUPYTER_PLATFORM_DIRS": "1",
        "MPLBACKEND": backend,
    }
    with pytest.MonkeyPatch.context() as mp:
        for k, v in env.items():
            mp.setenv(k, v)
        km = KernelManager(kernel_name=kernel, transport="ipc", ip=str(root / "runtime" / "k"))
        client = NotebookClient(
            nb,
            km=km,
            kernel_name=kernel,
            timeout=CELL_TIMEOUT_S,
            allow_errors=False,
            resources={"metadata": {"path": str(cwd)}},
        )
        client.execute()
    return nb
