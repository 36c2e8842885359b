"""Rollouts of transferred policies: returns and the per-step alignment error.

Alignment error (paper Fig. 4): at each time step of a transferred rollout, the
distance between the agent's 2D coordinates in the real target observation
``y[target_coords]`` and in the translated state ``G(y)[source_coords]``. Both the
1-norm (the paper's text) and the 2-norm (the public code) are reported, as
``alignment_l1`` and ``alignment_l2``.
"""

from __future__ import annotations

from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm


class Policy(Protocol):
    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


def _per_step_mean(series: list[np.ndarray]) -> tuple[list[float], list[int]]:
    """Mean over the episodes still running at each step, and how many were."""
    horizon = max(len(s) for s in series)
    means, counts = [], []
    for t in range(horizon):
        alive = [s[t] for s in series if len(s) > t]
        means.append(float(np.mean(alive)))
        counts.append(len(alive))
    return means, counts


def evaluate_transfer(
    wrapper: gym.Env,
    policy: Policy,
    episodes: int = 10,
    seed: int = 0,
    deterministic: bool = True,
    source_coords: slice = slice(0, 2),
    target_coords: slice = slice(0, 2),
    progress: bool = True,
) -> dict[str, Any]:
    """Run ``policy`` through a fitted :class:`CrossDomainTransferWrapper`.

    Episode ``k`` is reset with seed ``seed + k``. Returns the per-episode returns,
    their mean/std, and the alignment error per time step and overall.
    """
    returns, lengths, l1s, l2s = [], [], [], []
    for k in tqdm(range(episodes), desc="evaluate", disable=not progress, dynamic_ncols=True):
        obs, info = wrapper.reset(seed=seed + k)
        total, done = 0.0, False
        err1, err2 = [], []
        while not done:
            delta = np.asarray(info["target_obs"])[target_coords] - np.asarray(info["translated_obs"])[source_coords]
            err1.append(float(np.abs(delta).sum()))
            err2.append(float(np.sqrt((delta**2).sum())))
            action, _ = policy.predict(obs, deterministic=deterministic)
            obs, reward, terminated, truncated, info = wrapper.step(action)
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
        lengths.append(len(err1))
        l1s.append(np.array(err1))
        l2s.append(np.array(err2))
    l1_t, alive = _per_step_mean(l1s)
    l2_t, _ = _per_step_mean(l2s)
    return {
        "episodes": episodes,
        "seed": seed,
        "returns": returns,
        "return_mean": float(np.mean(returns)),
        "return_std": float(np.std(returns)),
        "episode_lengths": lengths,
        "alignment_l1_mean": float(np.mean(np.concatenate(l1s))),
        "alignment_l2_mean": float(np.mean(np.concatenate(l2s))),
        "alignment_l1_per_step": l1_t,
        "alignment_l2_per_step": l2_t,
        "episodes_alive_per_step": alive,
    }


def evaluate_in_env(env: gym.Env, policy: Policy | None, episodes: int = 10, seed: int = 0, deterministic: bool = True) -> dict[str, Any]:
    """Returns of ``policy`` acting directly in ``env`` (``None``: uniform random actions).

    Through a :class:`~morphtransfer.wrapper.CrossDomainTransferWrapper` (whose ``info``
    carries ``target_action``) it also reports ``target_actions_at_bounds``: the share of
    executed target actions within 1% of the range from a bound (saturation).
    """
    returns, lengths, at_bounds = [], [], []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        env.action_space.seed(seed + k)
        total, steps, done = 0.0, 0, False
        while not done:
            action = env.action_space.sample() if policy is None else policy.predict(obs, deterministic=deterministic)[0]
            obs, reward, terminated, truncated, info = env.step(action)
            if "target_action" in info:
                at_bounds.append(_at_bounds(info["target_action"], env.unwrapped.action_space))
            total += float(reward)
            steps += 1
            done = terminated or truncated
        returns.append(total)
        lengths.append(steps)
    result = {"episodes": episodes, "seed": seed, "returns": returns, "return_mean": float(np.mean(returns)),
              "return_std": float(np.std(returns)), "episode_lengths": lengths}
    if at_bounds:
        result["target_actions_at_bounds"] = float(np.mean(at_bounds))
    return result


def _at_bounds(u: np.ndarray, space: gym.spaces.Box) -> float:
    margin = 0.01 * (space.high - space.low)
    return float(np.mean((u <= space.low + margin) | (u >= space.high - margin)))
