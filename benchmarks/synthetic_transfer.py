"""A full fit on the synthetic pair, scored against its known answer.

    python benchmarks/synthetic_transfer.py [--method ecc-prior] [--seed 0] [--set KEY=VALUE ...]

Fits ``pointmass-linear`` (morphtransfer_envs.synthetic: y = [p, W x], u = S a[perm])
with its config and prints: the learned G's mean error per source dimension in
normalised units (~1.1 = unrelated), the learned H's mean error per target action as a
fraction of |S|, the share of the point-mass controller's return kept through the
wrapper ((transferred - random) / (oracle - random), 5 episodes) and the alignment
error. ``ecc-prior`` gets the joint pairing u_i <- a_perm(i) as its prior, without the
sign or scale of S (dimension 0 of S is negative, so the prior's direction is wrong there).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch

import morphtransfer_envs  # noqa: F401
from morphtransfer import CrossDomainTransferWrapper, collect, evaluate_transfer, load_transfer_config
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer_envs.synthetic import PointMassController, find_linear_env

SOURCE, TARGET = "MorphTransfer/PointMass-v0", "MorphTransfer/PointMassLinear-v0"
PRIOR = ["action_prior.source_to_target=[1,0]", "action_prior.target_to_source=[1,0]"]


def fit_synthetic(method: str, seed: int, overrides: list[str]):
    """Collect the pair's data (source seed 0, target seed 99) and fit; returns what scoring needs."""
    torch.set_num_threads(1)
    config = load_transfer_config("pointmass-linear", overrides=[f"seed={seed}", *PRIOR, *overrides])
    source = collect(SOURCE, config.data.episodes, seed=0, progress=False)
    target = collect(TARGET, config.data.episodes, seed=99, progress=False)
    env = gym.make(TARGET)
    wrapper = CrossDomainTransferWrapper(env, SOURCE, method=method, config=config, seed=seed).fit(source, target, progress=False)
    return wrapper, source, target, find_linear_env(env)


def state_map_error(wrapper: CrossDomainTransferWrapper, source, target, lin) -> np.ndarray:
    """Mean |G(y) - G*(y)| per source dimension on 5000 target states, in normalised units."""
    y = target.obs[:5000]
    return np.abs((wrapper.translate_observation(y) - lin.true_source_state(y)) / source.normalizer.std).mean(axis=0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--method", default="ecc-prior")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    start = time.time()
    wrapper, source, target, lin = fit_synthetic(args.method, args.seed, args.set)
    g_error = state_map_error(wrapper, source, target, lin)
    rng = np.random.default_rng(0)
    x = source.obs[rng.choice(len(source), 500)]
    a = rng.uniform(-1, 1, (500, 2)).astype(np.float32)
    h_error = np.abs(wrapper.translate_action(x, a) - lin.true_target_action(a)).mean(axis=0) / np.abs(lin.scale)
    policy = PointMassController()
    oracle = evaluate_in_env(gym.make(SOURCE), policy, episodes=5, seed=100)["return_mean"]
    random = evaluate_in_env(gym.make(SOURCE), None, episodes=5, seed=100)["return_mean"]
    transferred = evaluate_transfer(wrapper, policy, episodes=5, seed=100, progress=False)
    kept = (transferred["return_mean"] - random) / (oracle - random)
    print(f"{args.method} seed {args.seed}: G error (px py vx vy) {np.round(g_error, 2)}; H error / |S| {np.round(h_error, 2)}; "
          f"return kept {kept:.2f}; alignment L2 {transferred['alignment_l2_mean']:.3f}; {time.time() - start:.0f} s")


if __name__ == "__main__":
    main()
