"""Summarise committed transfer runs into a Markdown table (results/README.md).

    python benchmarks/summarize.py            # reads results/*/results.json

Each run folder is what ``morphtransfer transfer PAIR --seed S --out results/NAME``
wrote, minus the large data and model files (see results/README.md for commands).
"""

from __future__ import annotations

import json
import re
import statistics
import sys
from collections import defaultdict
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


def across_seeds() -> list[str]:
    """One row per recipe run on several seeds: the mean and std of the per-seed mean returns."""
    groups: dict[str, dict[int, float]] = defaultdict(dict)
    for path in sorted(ROOT.glob("*-seed*/results.json")):
        r = json.loads(path.read_text())
        groups[re.sub(r"-seed\d+$", "", path.parent.name)][r["seed"]] = r["transfer"]["return_mean"]
    out = ["| recipe | seeds | per-seed mean returns | mean ± std over seeds |", "|---|---|---|---|"]
    for name, by_seed in sorted(groups.items()):
        if len(by_seed) < 2:
            continue
        values = [by_seed[s] for s in sorted(by_seed)]
        out.append(f"| {name} | {', '.join(map(str, sorted(by_seed)))} | {' / '.join(f'{v:.1f}' for v in values)} | "
                   f"{statistics.mean(values):.1f} ± {statistics.pstdev(values):.1f} |")
    return out


if __name__ == "__main__":
    print("\n".join(rows()))
    print()
    print("\n".join(across_seeds()))
    sys.exit(0)
