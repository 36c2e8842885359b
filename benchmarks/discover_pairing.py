"""How often discovery finds the synthetic pair's true signed action pairing, and what it costs.

    python benchmarks/discover_pairing.py --seeds 0-4 --out results/synthetic/discovery.json

The target is ``MorphTransfer/PointMassLinear-v0`` with its first motor reversed
(``action_scale=(-2, 0.5)``): the true pairing is the swap of the two motors with the
target's motor 0 mirrored. Every signed pairing (8) is fitted as a member of one batched
``ecc-prior`` fit with the pair's config and the seed, and scored by the closed-loop effect
error of the source policy's rollouts in the target (``morphtransfer.pairing``); for
comparison each candidate's held-out selection score (today's reward-free criterion) and,
as an oracle read only here, its target return.
"""

from __future__ import annotations

import argparse
import functools
import json
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import morphtransfer_envs  # noqa: F401
from morphtransfer import CrossDomainTransferWrapper, load_transfer_config
from morphtransfer.config import ActionPriorConfig
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer.pairing import discover_action_prior
from morphtransfer_envs.synthetic import PointMassController

SOURCE_ID, TARGET_ID = "MorphTransfer/PointMass-v0", "MorphTransfer/PointMassLinear-v0"
SCALE = (-2.0, 0.5)
TRUE = ActionPriorConfig(source_to_target=[1, 0], target_to_source=[1, 0], source_to_target_signs=[-1, 1],
                         target_to_source_signs=[1, -1])


def seed_list(text: str) -> list[int]:
    if "-" in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", default="0-4")
    parser.add_argument("--set", action="append", default=[], help="config overrides, e.g. train.iterations=1")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    torch.set_num_threads(1)
    make_target = functools.partial(gym.make, TARGET_ID, action_scale=SCALE)
    policy = PointMassController()
    rows = []
    for seed in seed_list(args.seeds):
        config = load_transfer_config("pointmass-linear", overrides=["method=ecc-prior", *args.set])
        start = time.time()
        found, members = discover_action_prior(SOURCE_ID, make_target, policy, config=config, seed=seed, progress=False)
        seconds = time.time() - start
        returns = [evaluate_in_env(CrossDomainTransferWrapper(make_target(), maps), policy, 10, 900)["return_mean"] for maps, _ in members]
        truth = found.candidates.index(TRUE)
        row = {"seed": seed, "chosen_is_true": found.chosen == truth, "chosen": found.chosen, "true": truth,
               "closed_loop_effect_error": found.scores, "held_out_score": [r.selection["best_score"] for _, r in members],
               "target_return_oracle": returns, "seconds": round(seconds, 1), "candidates": len(found.candidates)}
        row["held_out_picks_true"] = int(np.argmin(row["held_out_score"])) == truth
        rows.append(row)
        print(f"seed {seed}: chosen {found.chosen} (true {truth}): {'right' if row['chosen_is_true'] else 'wrong'}; "
              f"held-out score would pick {int(np.argmin(row['held_out_score']))}; {seconds:.0f} s", flush=True)
    right = sum(r["chosen_is_true"] for r in rows)
    summary = {"command": "python benchmarks/discover_pairing.py --seeds " + args.seeds + "".join(f" --set {s}" for s in args.set),
               "machine": f"{platform.machine()}, torch {torch.__version__}", "target_action_scale": SCALE,
               "true_pairing": TRUE.__dict__, "chosen_right": f"{right}/{len(rows)}",
               "held_out_right": f"{sum(r['held_out_picks_true'] for r in rows)}/{len(rows)}", "runs": rows}
    print(f"closed-loop effect error chose the true pairing on {right} of {len(rows)} seeds; "
          f"the held-out score would have on {summary['held_out_right']}")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    main()
