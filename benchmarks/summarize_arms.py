"""Summarise an arm pair's per-seed evaluations (``benchmarks/arm_transfers.sh``) into ``summary.json``.

    python benchmarks/summarize_arms.py results/arms/<name> --pair ur5e-panda --seconds 1234
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("folder", type=Path)
    parser.add_argument("--pair", required=True)
    parser.add_argument("--seconds", type=float, help="wall time of the whole run")
    args = parser.parse_args()
    seeds = sorted(args.folder.glob("seed*/results.json"))
    runs = [json.loads(p.read_text()) for p in seeds]
    first = runs[0]
    per_seed = [{"seed": int(p.parent.name.removeprefix("seed")), "return_mean": r["transfer"]["return_mean"],
                 "success_rate": r["transfer"].get("success_rate"), "returns": r["transfer"]["returns"]} for p, r in zip(seeds, runs)]
    means = np.array([s["return_mean"] for s in per_seed])
    successes = [s["success_rate"] for s in per_seed if s["success_rate"] is not None]
    summary = {
        "pair": args.pair, "recipe": "ecc-prior, preset public-code, one dataset (data seed 0) shared by the seeds",
        "episodes_per_seed": first["transfer"]["episodes"], "eval_seed": first["transfer"]["seed"], "per_seed": per_seed,
        "return_mean_over_seeds": float(means.mean()), "return_std_over_seeds": float(means.std()),
        "success_rate_over_seeds": float(np.mean(successes)) if successes else None,
        "oracle_in_source": {k: first["oracle_in_source"][k] for k in ("return_mean", "return_std", "success_rate") if k in first["oracle_in_source"]},
        "random_policy_in_target": {k: first["random_policy_in_target"][k] for k in ("return_mean", "return_std", "success_rate")
                                    if k in first["random_policy_in_target"]},
        "command": f"bash benchmarks/arm_transfers.sh {args.pair}", "std": "population std over the seeds' means (ddof 0)",
        "wall_seconds": args.seconds, "machine": {"platform": platform.platform(), "cpus": os.cpu_count()},
    }
    (args.folder / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
