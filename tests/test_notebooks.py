"""Every notebook runs, cell by cell, on the committed results (a cell error fails the test)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb"))


def run_notebook(path: Path) -> dict:
    """Execute the code cells of ``path`` in order, in one namespace, from its folder, with a non-interactive backend."""
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = path.resolve()
    namespace: dict = {"__name__": "__main__"}
    cwd = os.getcwd()
    os.chdir(path.parent)
    try:
        for i, cell in enumerate(json.loads(path.read_text())["cells"]):
            if cell["cell_type"] == "code":
                source = "".join(cell["source"])
                exec(compile(source, f"{path.name}[cell {i}]", "exec"), namespace)  # noqa: S102
    finally:
        os.chdir(cwd)
        plt.close("all")
    return namespace


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_every_notebook_runs_on_the_committed_results(path):
    namespace = run_notebook(path)
    if path.name == "bench.ipynb":
        assert namespace["benches"], "no committed bench under results/bench"
        assert namespace["strips"], "no committed filmstrip under results/bench"
