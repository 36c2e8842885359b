"""Discovery on swimmer-4link, pruned to the one joint the models leave open.

    python benchmarks/discover_swimmer_motor3.py --seed 0 --out results/pairing/swimmer-4link-discovery-seed0.json
    python benchmarks/discover_swimmer_motor3.py --seed 0 --preset dcc-table-minutes --set shared_state.derive=root

Motors 1 and 2 copy their own (every table agrees); the new motor 3, which the models leave
open, copies source motor 1 or 2, with either sign, or is held still: 5 candidates
(``morphtransfer.pairing.open_candidates``, the candidates of ``action_prior.open_motors:
discover``; the runs before 2026-12-22 had the first 4, holding was not one), fitted side
by side with the preset's method (default public-code: ecc-prior) and one seed, scored by
the closed-loop effect error (``morphtransfer.pairing``). Each
candidate's held-out selection score, its state-realism score (3 episodes of each policy,
seeds 30000-30002, the coordinates left out, as ``benchmarks/selection_study.py``; no
reward read) and, as an oracle read only here, its target return (10 episodes) are
recorded too.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import torch

import morphtransfer_envs  # noqa: F401
from morphtransfer import CrossDomainTransferWrapper, load_transfer_config
from morphtransfer.data import machine
from morphtransfer.evaluation import evaluate_in_env, state_realism, visited_states
from morphtransfer.pairing import derive_action_prior, discover_action_prior, open_candidates
from morphtransfer.zoo import load_policy

SOURCE_ID, TARGET_ID = "MorphTransfer/Swimmer-v0", "MorphTransfer/Swimmer4Link-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path)
    parser.add_argument("--preset", default="public-code", help="config overlay (configs/presets/NAME.yaml)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override (a smoke run: small data)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    candidates = open_candidates(derive_action_prior(gym.make(SOURCE_ID), gym.make(TARGET_ID)))
    config = load_transfer_config("swimmer-4link", overlays=[args.preset], overrides=args.set)
    policy = load_policy(SOURCE_ID)
    start = time.time()
    found, members = discover_action_prior(SOURCE_ID, TARGET_ID, policy, config=config, seed=args.seed, candidates=candidates,
                                           progress=False, method=config.method)
    seconds = time.time() - start
    source_states = visited_states(gym.make(SOURCE_ID), policy, episodes=3, seed=30000)
    realism = [state_realism(visited_states(CrossDomainTransferWrapper(gym.make(TARGET_ID), maps), policy, episodes=3, seed=30000),
                             source_states, drop=[0, 1]) for maps, _ in members]
    returns = [evaluate_in_env(CrossDomainTransferWrapper(gym.make(TARGET_ID), maps), policy, 10, 1000)["return_mean"]
               for maps, _ in members]
    out = {"command": " ".join(["python benchmarks/discover_swimmer_motor3.py", f"--seed {args.seed}", f"--preset {args.preset}",
                                *(f"--set {o}" for o in args.set)]),
           "machine": {**machine(), "torch_threads": 1},
           "date": time.strftime("%Y-%m-%d"),
           "candidates": [c.__dict__ for c in candidates], "closed_loop_effect_error": found.scores, "chosen": found.chosen,
           "method": config.method, "selection_criterion": config.selection.criterion,
           "held_out_score": [r.selection.get("best_score") for _, r in members], "realism": realism,
           "target_return_oracle": returns,
           "seconds": round(seconds, 1)}
    print(json.dumps(out, indent=1))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
