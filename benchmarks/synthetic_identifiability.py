"""How well does phase 1 (adversarial + state cycle) recover a known state map?

    python benchmarks/synthetic_identifiability.py [--steps 2000] [--seed 0]

Fits only phase 1 of ECC on the synthetic pair ``pointmass-linear`` (whose true
G*(y) = W^-1 y[2:] is known) and prints, per source state dimension, the mean absolute
error of the learned G in normalised units (0 = exact; ~1.1 = unrelated; ~1.6 = the
dimension's sign flipped). The numbers quoted in the README come from this script.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
import torch

import morphtransfer_envs  # noqa: F401
from morphtransfer import CrossDomainTransferWrapper, collect, load_transfer_config

SOURCE, TARGET = "MorphTransfer/PointMass-v0", "MorphTransfer/PointMassLinear-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = load_transfer_config("pointmass-linear", overrides=[
        f"seed={args.seed}", "train.iterations=1", f"train.phase1_steps={args.steps}", "train.phase2_steps=0",
        "inverse_dynamics.steps=1", "selection.criterion=last"])
    source = collect(SOURCE, config.data.episodes, seed=0, progress=False)
    target = collect(TARGET, config.data.episodes, seed=99, progress=False)
    target_env = gym.make(TARGET)
    wrapper = CrossDomainTransferWrapper(target_env, SOURCE, config=config, seed=args.seed).fit(source, target, progress=False)
    lin = target_env
    while not hasattr(lin, "true_source_state"):
        lin = lin.env
    y = target.obs[:5000]
    norm = source.normalizer
    error = np.abs((wrapper.translate_observation(y) - lin.true_source_state(y)) / norm.std).mean(axis=0)
    for name, value in zip(["px", "py", "vx", "vy"], error):
        print(f"{name}: {value:.3f}")


if __name__ == "__main__":
    main()
