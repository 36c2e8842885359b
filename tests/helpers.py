"""Helpers shared by the tests: small, fast versions of the synthetic pair, known maps."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from torch import nn

import morphtransfer_envs  # noqa: F401
from morphtransfer import TransferMaps, Transitions, load_transfer_config
from morphtransfer.config import TransferConfig

SOURCE_ID = "MorphTransfer/PointMass-v0"
TARGET_ID = "MorphTransfer/PointMassLinear-v0"

#: Overrides that shrink the synthetic pair's config to a few seconds of CPU.
TINY = [
    "data.episodes=40",
    "inverse_dynamics.steps=300",
    "train.iterations=1",
    "train.phase1_steps=100",
    "train.phase2_steps=100",
    "train.log_every=50",
    "train.select_every=50",
]


def tiny_config(*extra: str) -> TransferConfig:
    return load_transfer_config("pointmass-linear", overrides=TINY + list(extra))


def spaces(env_id: str) -> tuple[gym.spaces.Box, gym.spaces.Box]:
    env = gym.make(env_id)
    return env.observation_space, env.action_space


def untrained_maps(config: TransferConfig, source: Transitions, target: Transitions) -> TransferMaps:
    """Maps of the synthetic pair as initialised, with the data's normalisers (a random-maps reference)."""
    return TransferMaps.build(config, spaces(SOURCE_ID), spaces(TARGET_ID), source.normalizer, target.normalizer)


class FixedAffine(nn.Module):
    """out = in @ A.T + b, with no trainable parameters (a known state map)."""

    def __init__(self, A: np.ndarray, b: np.ndarray):
        super().__init__()
        self.register_buffer("A", torch.as_tensor(A, dtype=torch.float32))
        self.register_buffer("b", torch.as_tensor(b, dtype=torch.float32))

    def forward(self, s: torch.Tensor) -> torch.Tensor:
        return s @ self.A.T + self.b


def true_state_maps(lin, source_norm, target_norm) -> tuple[FixedAffine, FixedAffine]:
    """F* and G* of the synthetic pair, in the normalised spaces the maps work in."""
    k = lin.k
    n = lin.W.shape[0]
    # y = M x with M = [I_k 0; W]; in normalised units y_n = (M (x_n sx + mx) - my) / sy
    M = np.vstack([np.eye(k, n), lin.W])
    sx, mx, sy, my = source_norm.std, source_norm.mean, target_norm.std, target_norm.mean
    F = FixedAffine((M * sx[None, :]) / sy[:, None], (M @ mx - my) / sy)
    # x = W^-1 y[k:]
    Winv = np.linalg.inv(lin.W)
    P = np.hstack([np.zeros((n, k)), Winv])
    G = FixedAffine((P * sy[None, :]) / sx[:, None], (P @ my - mx) / sx)
    return F, G
