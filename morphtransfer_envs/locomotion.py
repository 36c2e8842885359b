"""Gymnasium v5 MuJoCo locomotion envs with the agent's 2D coordinates in the obs.

The paper appends the agent's planar position to the observation (Table II's "+2")
so that the alignment error of a learned state map can be measured. The stock v5 envs
drop that position, so :class:`AgentCoordinates` puts it back, as ``obs[0:2]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.mujoco.ant_v5 import AntEnv
from gymnasium.envs.mujoco.half_cheetah_v5 import HalfCheetahEnv
from gymnasium.envs.mujoco.swimmer_v5 import SwimmerEnv

from morphtransfer_envs.generate import xml_path

#: Stock v5 env class of each locomotion task.
BASE_ENVS: dict[str, type[gym.Env]] = {
    "HalfCheetah": HalfCheetahEnv,
    "Swimmer": SwimmerEnv,
    "Ant": AntEnv,
}


class AgentCoordinates(gym.ObservationWrapper):
    """Prepend two world coordinates of a body to the observation.

    Args:
        env: a MuJoCo env (its ``unwrapped`` has ``data``).
        body: name of the body whose position is read (``"torso"``).
        axes: which two world axes to read, e.g. ``(0, 1)`` for (x, y) or ``(0, 2)``
            for the planar HalfCheetah's (x, z).
    """

    def __init__(self, env: gym.Env, body: str = "torso", axes: Sequence[int] = (0, 1)):
        super().__init__(env)
        if len(axes) != 2:
            raise ValueError(f"axes must name two world axes, got {axes!r}")
        self._body = body
        self._axes = list(axes)
        inner = env.observation_space
        assert isinstance(inner, gym.spaces.Box) and len(inner.shape) == 1
        self.observation_space = gym.spaces.Box(
            low=np.concatenate([np.full(2, -np.inf), inner.low]),
            high=np.concatenate([np.full(2, np.inf), inner.high]),
            dtype=inner.dtype,
        )

    def coordinates(self) -> np.ndarray:
        """The current 2D coordinates of the tracked body."""
        return self.env.unwrapped.data.body(self._body).xpos[self._axes].copy()

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return np.concatenate([self.coordinates(), observation]).astype(self.observation_space.dtype)


def make_locomotion_env(
    base: str,
    xml: str | None = None,
    coordinates: bool = True,
    coordinate_body: str = "torso",
    coordinate_axes: Sequence[int] = (0, 1),
    **kwargs: Any,
) -> gym.Env:
    """Build a v5 locomotion env, optionally on a generated target body.

    Args:
        base: ``"HalfCheetah"``, ``"Swimmer"`` or ``"Ant"``.
        xml: file name of a generated model under ``xml/`` (``None``: the stock body).
        coordinates: prepend the agent's 2D coordinates (``obs[0:2]``).
        coordinate_body, coordinate_axes: where the coordinates are read.
        **kwargs: passed on to the v5 env (``render_mode``, reward weights, ...).
    """
    if base not in BASE_ENVS:
        raise ValueError(f"unknown locomotion base {base!r}; known: {sorted(BASE_ENVS)}")
    if xml is not None:
        kwargs["xml_file"] = str(xml_path(xml))
    env = BASE_ENVS[base](**kwargs)
    if coordinates:
        env = AgentCoordinates(env, body=coordinate_body, axes=coordinate_axes)
    return env
