"""Summarise committed transfer runs into a Markdown table (results/README.md).

    python benchmarks/summarize.py            # reads results/*/results.json

Each run folder is what ``morphtransfer transfer PAIR --seed S --out results/NAME``
wrote, minus the large data and model files (see results/README.md for commands).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent / "results"


def rows() -> list[str]:
    out = ["| run | pair | method | seed | transferred return | oracle (source) | random (target) | alignment L1 / L2 | selection | fit time |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for path in sorted(ROOT.glob("*/results.json")):
        r = json.loads(path.read_text())
        t, o, rnd = r["transfer"], r.get("oracle_in_source", {}), r.get("random_policy_in_target", {})
        fmt = lambda d: f"{d['return_mean']:.1f} ± {d['return_std']:.1f}" if d else "-"  # noqa: E731
        sel = r.get("selection", {}).get("criterion", "?")
        out.append(f"| {path.parent.name} | {r['pair']} | {r['method']} | {r['seed']} | {fmt(t)} | {fmt(o)} | {fmt(rnd)} | "
                   f"{t['alignment_l1_mean']:.3f} / {t['alignment_l2_mean']:.3f} | {sel} | {r.get('fit_seconds', '-')} s |")
    return out


if __name__ == "__main__":
    print("\n".join(rows()))
    sys.exit(0)
