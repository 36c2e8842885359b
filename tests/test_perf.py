"""benchmarks/perf.py's short mode runs and prints every table."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def test_perf_short_mode_prints_every_table(tmp_path):
    out = tmp_path / "perf.json"
    result = subprocess.run([sys.executable, str(REPO / "benchmarks" / "perf.py"), "--short", "--json", str(out)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    for title in ("mapping loop", "bare loop at batch 32", "torch threads", "collection", "evaluation", "memory"):
        assert f"### {title}" in result.stdout
    tables = json.loads(out.read_text())["tables"]
    loop = next(rows for name, rows in tables.items() if name.startswith("mapping loop"))
    assert {r["seeds"] for r in loop} == {1, 2, 5} and {r["batch"] for r in loop} == {32, 256}
    assert all(r["library_phase1"] > 0 and r["bare_phase1"] > 0 for r in loop)
    collection = tables["collection (transitions/s)"]
    assert len(collection) == 6 and all(r["collect_w1_per_s"] > 0 for r in collection)
    assert {r["adam"] for r in loop} == {"default", "fused"}
    evaluation = tables["evaluation (env steps/s)"]
    assert len(evaluation) == 3 and all(r["library_2_envs_steps_per_s"] > 0 for r in evaluation)
