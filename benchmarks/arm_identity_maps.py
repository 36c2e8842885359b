"""Jaco -> Kinova3 through hand-made maps: how far does the Jaco policy get in the Kinova3 when the maps are "obvious"?

    python benchmarks/arm_identity_maps.py > results/arms/jaco-kinova3-identity-maps.txt

Both arms are 7-joint Kinova chains with the same observation layout (50 dims, 6 + 6
gripper dims on both), so a person would map them one to one: G(y) = y with the elbow's
sine and velocity negated (its axis points the other way: ``kinematics.txt``), and H(x, a)
= a with the elbow's command negated, the ``action_prior`` of ``jaco-kinova3.yaml``. The
links' lengths differ, so the same joint angles put the hands in different places: this
row says how much of the task such a copy keeps, as the hand-made maps row does for the
locomotion pairs. 10 episodes, seeds 1000-1009 (the transfers' evaluation episodes).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import morphtransfer_envs
from morphtransfer import load_transfer_config, zoo
from morphtransfer.evaluation import evaluate_transfer
from morphtransfer.maps import FunctionMaps
from morphtransfer.wrapper import CrossDomainTransferWrapper

ELBOW = 3


def main() -> None:
    pair = morphtransfer_envs.get_pair("jaco-kinova3")
    config = load_transfer_config("jaco-kinova3")
    source, target = gym.make(pair.source_id), gym.make(pair.target_id)
    layout = target.unwrapped.layout
    flip = np.ones(target.observation_space.shape[0], dtype=np.float32)
    flip[layout["joint_pos_sin"].start + ELBOW] = flip[layout["joint_vel"].start + ELBOW] = -1.0
    signs = np.asarray(config.action_prior.signs("source_to_target"), dtype=np.float32)
    assert signs[ELBOW] == -1 and (np.delete(signs, ELBOW) == 1).all(), signs
    maps = FunctionMaps((source.observation_space, source.action_space), (target.observation_space, target.action_space),
                        lambda y: y * flip, lambda x, a: a * signs)
    policy = zoo.load_policy(pair.source_id)
    result = evaluate_transfer(CrossDomainTransferWrapper(target, maps), policy, episodes=10, seed=config.eval.seed,
                               source_coords=pair.source_coords, target_coords=pair.target_coords, progress=False)
    print(f"jaco-kinova3, hand-made one-to-one maps (elbow mirrored), Jaco policy {pair.source_id}, "
          f"10 episodes from seed {config.eval.seed}")
    print(f"return {result['return_mean']:.1f} +- {result['return_std']:.1f}; success {result.get('success_rate', float('nan')):.0%}; "
          f"per episode {', '.join(f'{r:.1f}' for r in result['returns'])}")


if __name__ == "__main__":
    main()
