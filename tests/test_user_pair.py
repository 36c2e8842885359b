"""A pair a user makes from a stock env, registered nowhere and with no action table: the default path transfers."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import morphtransfer
from morphtransfer import CrossDomainTransferWrapper, evaluate_transfer
from morphtransfer.evaluation import evaluate_in_env


class MixedPendulum(gym.Wrapper):
    """Pendulum-v1 seen through a fixed linear map of its state, with two motors: torque = u1 - u0 / 2.

    Not a MuJoCo model and not registered: its action pairing can only be discovered.
    """

    M = np.array([[0.0, 0.0, 0.25], [-1.0, 0.0, 0.0], [0.0, 2.0, 0.0]], dtype=np.float32)  # y = M (cos, sin, omega)

    def __init__(self):
        super().__init__(gym.make("Pendulum-v1"))
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float32)
        self.action_space = gym.spaces.Box(-2.0, 2.0, (2,), np.float32)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self.M @ obs, info

    def step(self, action):
        torque = np.clip([action[1] - 0.5 * action[0]], -2.0, 2.0).astype(np.float32)
        obs, reward, terminated, truncated, info = self.env.step(torque)
        return self.M @ obs, reward, terminated, truncated, info


class SwingUp:
    """A source policy for Pendulum-v1 (theta = 0 upright): pump energy, then hold with PD. SB3's ``predict``."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        o = np.atleast_2d(obs)
        cos, sin, omega = o[:, 0], o[:, 1], o[:, 2]
        energy = 0.5 * omega**2 + 15.0 * (cos - 1.0)  # 0 at rest upright (3 g / 2 l = 15)
        pump = np.clip(-0.5 * omega * energy, -2.0, 2.0)
        hold = np.clip(-(12.0 * np.arctan2(sin, cos) + 2.5 * omega), -2.0, 2.0)
        action = np.where(cos > 0.85, hold, pump)
        return action.reshape(np.shape(obs)[:-1] + (1,)).astype(np.float32), state


#: one iteration of 1000 + 1000 steps on 100 episodes per robot, 64-wide nets: ~1 min with the discovery
CONFIG = {
    "method": "ecc-prior",  # no action_prior: the default path finds it
    "data": {"episodes": 100, "workers": 1},
    "nets": {name: [64, 64] for name in ("map_hidden", "action_map_hidden", "discriminator_hidden", "inverse_hidden")},
    "inverse_dynamics": {"steps": 1000},
    "train": {"effect_loss": "l1", "iterations": 1, "phase1_steps": 1000, "phase2_steps": 1000, "batch_size": 256,
              "lr_maps": 0.001, "log_every": 250, "select_every": 250},
}


def test_a_users_unregistered_pair_without_a_table_transfers_through_the_default_path():
    policy = SwingUp()
    oracle = evaluate_in_env(gym.make("Pendulum-v1"), policy, episodes=5, seed=100)["return_mean"]
    random = evaluate_in_env(MixedPendulum(), None, episodes=5, seed=100)["return_mean"]
    assert oracle - random > 800  # the policy swings the pendulum up (~ -130 against ~ -1200)

    maps, report = morphtransfer.fit("Pendulum-v1", MixedPendulum, config=CONFIG, seed=0, policy=policy, progress=False)
    assert report.action_prior["found_by"].startswith("discovered")
    assert report.action_prior["candidates"] == 4  # each target motor copies the source motor, either sign
    transferred = evaluate_transfer(CrossDomainTransferWrapper(MixedPendulum(), maps), policy, episodes=5, seed=100)["return_mean"]
    print(f"oracle {oracle:.1f}, random {random:.1f}, transferred {transferred:.1f}: "
          f"{(transferred - random) / (oracle - random):.0%} of the gap; pairing {report.action_prior}")
    assert transferred > random + 0.5 * (oracle - random)
