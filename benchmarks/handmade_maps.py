"""How far can a *hand-made* correspondence take the shipped source policy?

    python benchmarks/handmade_maps.py [--episodes 10] [--seed 1000]

A reference for the learned maps, not a method (it needs a person who knows both
robots): G0 keeps the target observation entries that the source robot also has
(dropping the added limb's joint angles, velocities and contact forces), H0 copies each
source motor's command to the target motors the pair config's ``action_prior`` names
(the added limb copies its neighbour, or is held still where the table's sign is 0).
Writes ``results/handmade-maps.json``, and prints the returns next to the source
policy's own (oracle) and uniform random actions in the target.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

import morphtransfer_envs
from morphtransfer import CrossDomainTransferWrapper, FunctionMaps, load_transfer_config
from morphtransfer.bench import handmade_maps as bench_handmade_maps
from morphtransfer.data import library_versions
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer.zoo import load_policy

OUT = Path(__file__).resolve().parent.parent / "results" / "handmade-maps.json"

#: target observation indices that G0 keeps, in source order: each pair's ``handmade_state_index``
#: (morphtransfer_envs/__init__.py says which entries they are).
STATE_INDEX = {name: list(pair.handmade_state_index) for name in morphtransfer_envs.list_pairs()
               if (pair := morphtransfer_envs.get_pair(name)).handmade_state_index is not None}


def index_maps(state_index: list[int], action_index: list[int], signs: list[int] | None = None):
    """G0(y) = y[state_index] and H0(x, a) = signs * a[action_index] (a sign 0 holds that motor at 0, the box's
    centre: every pair here has [-1, 1] boxes)."""
    s, a = np.asarray(state_index), np.asarray(action_index)
    sign = np.ones(len(a), dtype=np.float32) if not signs else np.asarray(signs, dtype=np.float32)
    return (lambda y: y[..., s]), (lambda x, act: act[..., a] * sign)


def mapped_env(target: gym.Env, source: gym.Env, state_map: Callable, action_map: Callable) -> CrossDomainTransferWrapper:
    """The target env seen through plain-function maps, in the source's spaces."""
    maps = FunctionMaps((source.observation_space, source.action_space), (target.observation_space, target.action_space),
                        state_map, action_map)
    return CrossDomainTransferWrapper(target, maps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1000)
    args = parser.parse_args()
    results = {"episodes": args.episodes, "seeds": [args.seed, args.seed + args.episodes - 1], "versions": library_versions(), "pairs": {}}
    for name, state_index in STATE_INDEX.items():
        pair = morphtransfer_envs.get_pair(name)
        policy = load_policy(pair.source_id)
        source, target = gym.make(pair.source_id), gym.make(pair.target_id)
        config = load_transfer_config(name)
        prior = config.action_prior
        handmade = evaluate_in_env(CrossDomainTransferWrapper(target, bench_handmade_maps(name, config)), policy, args.episodes, args.seed)
        oracle = evaluate_in_env(source, policy, args.episodes, args.seed)
        random = evaluate_in_env(gym.make(pair.target_id), None, args.episodes, args.seed)
        row = {k: {"return_mean": d["return_mean"], "return_std": d["return_std"]}
               for k, d in (("handmade_maps", handmade), ("oracle_in_source", oracle), ("random_policy_in_target", random))}
        row.update(state_index=state_index, action_weights=prior.weights("source_to_target", source.action_space.shape[0]))
        results["pairs"][name] = row
        print(f"{name}: hand-made maps {handmade['return_mean']:.1f} +- {handmade['return_std']:.1f}; "
              f"oracle {oracle['return_mean']:.1f}; random {random['return_mean']:.1f}", flush=True)
    OUT.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
