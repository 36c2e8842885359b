"""A full fit on the synthetic pair, scored against its known answer.

    python benchmarks/synthetic_transfer.py [--method ecc-prior] [--seed 0] [--preset fixed-state-maps]
        [--set KEY=VALUE ...] [--env KEY=VALUE ...] [--action-scale S0 S1] [--json results/synthetic/runs.jsonl]

Fits ``pointmass-linear`` (morphtransfer_envs.synthetic: y = [p, W x], u = S a[perm])
with its config and prints: the learned G's mean error per source dimension in
normalised units (~1.1 = unrelated, ~1.6 = sign flipped), the learned H's mean error
per target action as a fraction of |S| (~0.5 = unrelated), the share of the point-mass
controller's return kept through the wrapper ((transferred - random) / (oracle -
random), 5 episodes) and the alignment error. ``ecc-prior`` gets the pair config's
joint pairing u_i <- a_perm(i) as its prior (copying: same direction, scales from the
action boxes). ``--action-scale -2 0.5`` makes target motor 0 push the other way, so
that the prior's direction is wrong there; ``--env spring=0`` removes the spring
(both domains), which makes the dynamics blind to the position. ``--json`` appends
the numbers, the command line and the machine to a JSON-lines file.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
import yaml

import morphtransfer_envs  # noqa: F401
from morphtransfer import CrossDomainTransferWrapper, collect, evaluate_transfer, fit, load_transfer_config
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer_envs.synthetic import PointMassController, find_linear_env

SOURCE, TARGET = "MorphTransfer/PointMass-v0", "MorphTransfer/PointMassLinear-v0"


def fit_synthetic(method: str, seed: int, overrides: list[str], presets: list[str] | None = None,
                  env_kwargs: dict | None = None, target_kwargs: dict | None = None):
    """Collect the pair's data (source seed 0, target seed 99) and fit; returns what scoring needs."""
    torch.set_num_threads(1)
    config = load_transfer_config("pointmass-linear", overlays=presets or [], overrides=[f"seed={seed}", *overrides])
    env_kwargs = dict(env_kwargs or {})
    target_kwargs = {**env_kwargs, **(target_kwargs or {})}
    source = collect(SOURCE, config.data.episodes, seed=0, progress=False, env_kwargs=env_kwargs)
    target = collect(TARGET, config.data.episodes, seed=99, progress=False, env_kwargs=target_kwargs)
    env = gym.make(TARGET, **target_kwargs)
    maps, _ = fit(source, target, method=method, config=config, progress=False)
    return CrossDomainTransferWrapper(env, maps), source, target, find_linear_env(env)


def state_map_error(wrapper: CrossDomainTransferWrapper, source, target, lin) -> np.ndarray:
    """Mean |G(y) - G*(y)| per source dimension on 5000 target states, in normalised units."""
    return lin.state_map_error(wrapper.maps.translate_observation, target.obs[:5000], source.normalizer.std)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--method", default="ecc-prior")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--preset", action="append", default=[], help="config preset (morphtransfer/configs/presets)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    parser.add_argument("--env", action="append", default=[], metavar="KEY=VALUE", help="PointMassEnv argument (both domains)")
    parser.add_argument("--action-scale", type=float, nargs=2, default=None, help="the target's S (default 2 0.5)")
    parser.add_argument("--json", type=Path, default=None, help="append the result to this JSON-lines file")
    args = parser.parse_args()
    env_kwargs = {k: yaml.safe_load(v) for k, v in (item.split("=", 1) for item in args.env)}
    target_kwargs = {"action_scale": args.action_scale} if args.action_scale else {}
    start = time.time()
    wrapper, source, target, lin = fit_synthetic(args.method, args.seed, args.set, args.preset, env_kwargs, target_kwargs)
    g_error = state_map_error(wrapper, source, target, lin)
    rng = np.random.default_rng(0)
    x = source.obs[rng.choice(len(source), 500)]
    a = rng.uniform(-1, 1, (500, 2)).astype(np.float32)
    h_error = lin.action_map_error(wrapper.maps.translate_action, x, a)
    source_env = gym.make(SOURCE, **env_kwargs)
    policy = PointMassController(source_env.unwrapped)
    oracle = evaluate_in_env(source_env, policy, episodes=5, seed=100)["return_mean"]
    random = evaluate_in_env(source_env, None, episodes=5, seed=100)["return_mean"]
    transferred = evaluate_transfer(wrapper, policy, episodes=5, seed=100, progress=False)
    kept = (transferred["return_mean"] - random) / (oracle - random)
    seconds = time.time() - start
    print(f"{args.method} seed {args.seed}: G error (px py vx vy) {np.round(g_error, 2)}; H error / |S| {np.round(h_error, 2)}; "
          f"return kept {kept:.2f}; alignment L2 {transferred['alignment_l2_mean']:.3f}; {seconds:.0f} s")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        record = {
            "command": "python benchmarks/synthetic_transfer.py " + " ".join(sys.argv[1:]),
            "method": args.method, "seed": args.seed, "presets": args.preset, "overrides": args.set,
            "env_kwargs": env_kwargs, "target_kwargs": target_kwargs,
            "g_error_px_py_vx_vy": np.round(g_error, 4).tolist(), "h_error_over_scale": np.round(h_error, 4).tolist(),
            "return_kept": round(float(kept), 4), "return_transferred": transferred["return_mean"], "return_oracle": oracle,
            "return_random": random, "alignment_l2_mean": transferred["alignment_l2_mean"], "seconds": round(seconds, 1),
            "machine": f"{platform.machine()}, {os.cpu_count()} CPU cores, torch {torch.__version__}",
        }
        with args.json.open("a") as f:
            f.write(json.dumps(record) + "\n")


if __name__ == "__main__":
    main()
