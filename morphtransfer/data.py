"""Unpaired random-action datasets: collection, normalisation and the on-disk format.

On-disk format (version 1): one compressed NumPy ``.npz`` file with arrays

===============  =========================  ==========================================
``obs``          float32 ``[N, obs_dim]``   x_t
``actions``      float32 ``[N, act_dim]``   a_t (random, uniform in the action box)
``next_obs``     float32 ``[N, obs_dim]``   x_{t+1}
``episode``      int32 ``[N]``              index of the episode of each transition
``terminated``   bool ``[N]``               x_{t+1} is terminal
``obs_mean``     float32 ``[obs_dim]``      normalisation statistics of ``obs``
``obs_std``      float32 ``[obs_dim]``      (std below the floor replaced by 1)
``meta``         0-d str                    JSON: format version, env id, spaces,
                                            seed, episodes, library versions
===============  =========================  ==========================================
"""

from __future__ import annotations

import json
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from tqdm.auto import tqdm

FORMAT_VERSION = 1


class DatasetError(ValueError):
    """A dataset file is missing, corrupt, or does not fit the envs at hand."""


@dataclass
class Normalizer:
    """Per-dimension affine normalisation ``(x - mean) / std``."""

    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def fit(cls, x: np.ndarray, std_floor: float = 1e-3) -> "Normalizer":
        std = x.std(axis=0)
        # A (near-)constant dimension carries no information: leave it unscaled.
        std = np.where(std < std_floor, 1.0, std)
        return cls(x.mean(axis=0).astype(np.float32), std.astype(np.float32))

    def tensors(self, device: str | torch.device = "cpu") -> tuple[torch.Tensor, torch.Tensor]:
        return torch.as_tensor(self.mean, device=device), torch.as_tensor(self.std, device=device)


@dataclass
class Transitions:
    """Transitions (x_t, a_t, x_{t+1}) of one domain, with episode boundaries."""

    obs: np.ndarray
    actions: np.ndarray
    next_obs: np.ndarray
    episode: np.ndarray
    terminated: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)
    normalizer: Normalizer | None = None

    def __post_init__(self) -> None:
        n = len(self.obs)
        for name in ("actions", "next_obs", "episode", "terminated"):
            if len(getattr(self, name)) != n:
                raise DatasetError(f"dataset arrays differ in length: obs has {n}, {name} has {len(getattr(self, name))}")
        if self.obs.shape != self.next_obs.shape:
            raise DatasetError(f"obs {self.obs.shape} and next_obs {self.next_obs.shape} differ in shape")
        if self.normalizer is None and n:
            self.normalizer = Normalizer.fit(self.obs, self.meta.get("std_floor", 1e-3))

    def __len__(self) -> int:
        return len(self.obs)

    @property
    def obs_dim(self) -> int:
        return int(self.obs.shape[1])

    @property
    def act_dim(self) -> int:
        return int(self.actions.shape[1])

    @property
    def n_episodes(self) -> int:
        return int(len(np.unique(self.episode)))

    def split(self, holdout_fraction: float, seed: int = 0) -> tuple["Transitions", "Transitions"]:
        """Split by whole episodes into (train, held-out); both keep this normaliser."""
        episodes = np.unique(self.episode)
        rng = np.random.default_rng(seed)
        n_hold = int(round(holdout_fraction * len(episodes)))
        n_hold = min(max(n_hold, 1 if holdout_fraction > 0 and len(episodes) > 1 else 0), len(episodes) - 1)
        held = rng.choice(episodes, size=n_hold, replace=False)
        mask = np.isin(self.episode, held)
        return self._subset(~mask), self._subset(mask)

    def _subset(self, mask: np.ndarray) -> "Transitions":
        return Transitions(
            self.obs[mask], self.actions[mask], self.next_obs[mask], self.episode[mask],
            self.terminated[mask], dict(self.meta), self.normalizer,
        )

    def save(self, path: str | Path) -> Path:
        """Write the documented ``.npz`` format (atomically)."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp.npz")
        assert self.normalizer is not None
        np.savez_compressed(
            tmp, obs=self.obs, actions=self.actions, next_obs=self.next_obs, episode=self.episode,
            terminated=self.terminated, obs_mean=self.normalizer.mean, obs_std=self.normalizer.std,
            meta=np.array(json.dumps({**self.meta, "format_version": FORMAT_VERSION})),
        )
        os.replace(tmp, path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Transitions":
        """Read a dataset written by :meth:`save`; a clear :class:`DatasetError` otherwise."""
        path = Path(path)
        if not path.exists():
            raise DatasetError(f"dataset file not found: {path}")
        try:
            with np.load(path, allow_pickle=False) as f:
                arrays = {k: f[k] for k in f.files}
        except Exception as exc:
            raise DatasetError(f"{path} is not a readable morphtransfer dataset ({type(exc).__name__}: {exc})") from exc
        missing = {"obs", "actions", "next_obs", "episode", "terminated", "obs_mean", "obs_std", "meta"} - set(arrays)
        if missing:
            raise DatasetError(f"{path} is missing dataset arrays {sorted(missing)}")
        meta = json.loads(str(arrays["meta"]))
        if meta.get("format_version") != FORMAT_VERSION:
            raise DatasetError(f"{path}: dataset format {meta.get('format_version')} (this version reads {FORMAT_VERSION})")
        return cls(
            arrays["obs"], arrays["actions"], arrays["next_obs"], arrays["episode"], arrays["terminated"],
            meta, Normalizer(arrays["obs_mean"], arrays["obs_std"]),
        )

    def check_env(self, env: gym.Env, role: str = "env") -> None:
        """Raise :class:`DatasetError` unless the data's dims fit ``env``'s spaces."""
        obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
        if (self.obs_dim, self.act_dim) != (obs_dim, act_dim):
            raise DatasetError(
                f"{role} data has obs/action dims {self.obs_dim}/{self.act_dim} "
                f"(env {self.meta.get('env_id', '?')}), but the {role} env has {obs_dim}/{act_dim}"
            )

    def as_tensors(self, device: str | torch.device = "cpu") -> dict[str, torch.Tensor]:
        """Normalised float32 tensors ``x``, ``a``, ``x_next`` for the training loop."""
        assert self.normalizer is not None
        mean, std = self.normalizer.mean, self.normalizer.std
        as_t = lambda a: torch.as_tensor(np.ascontiguousarray(a, dtype=np.float32), device=device)  # noqa: E731
        return {"x": as_t((self.obs - mean) / std), "a": as_t(self.actions), "x_next": as_t((self.next_obs - mean) / std)}


def _collect_episodes(env_id: str, env_kwargs: dict[str, Any], seeds: list[int], max_steps: int | None) -> list[dict[str, np.ndarray]]:
    """Worker: roll out uniformly random actions for each seed (one episode per seed)."""
    import morphtransfer_envs  # noqa: F401  (registers the IDs inside worker processes)

    env = gym.make(env_id, **env_kwargs)
    episodes = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        rows: dict[str, list] = {"obs": [], "actions": [], "next_obs": [], "terminated": []}
        steps = 0
        while True:
            action = env.action_space.sample()
            next_obs, _, terminated, truncated, _ = env.step(action)
            rows["obs"].append(obs)
            rows["actions"].append(action)
            rows["next_obs"].append(next_obs)
            rows["terminated"].append(terminated)
            obs, steps = next_obs, steps + 1
            if terminated or truncated or (max_steps is not None and steps >= max_steps):
                break
        episodes.append({k: np.asarray(v) for k, v in rows.items()})
    env.close()
    return episodes


def library_versions() -> dict[str, str]:
    import mujoco

    return {"gymnasium": gym.__version__, "mujoco": mujoco.__version__, "numpy": np.__version__, "torch": torch.__version__}


def collect(
    env_id: str,
    episodes: int,
    seed: int = 0,
    workers: int = 1,
    max_episode_steps: int | None = None,
    std_floor: float = 1e-3,
    env_kwargs: dict[str, Any] | None = None,
    progress: bool = True,
) -> Transitions:
    """Collect ``episodes`` uniformly-random-action episodes of ``env_id``.

    Episode ``i`` is seeded ``seed + i`` (reset and action sampling), so the dataset
    depends only on ``(env_id, episodes, seed)``, never on ``workers``.
    """
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if env_id not in gym.registry:
        import morphtransfer_envs  # noqa: F401

        if env_id not in gym.registry:
            raise gym.error.UnregisteredEnv(f"unknown env id {env_id!r}")
    env_kwargs = dict(env_kwargs or {})
    seeds = [seed + i for i in range(episodes)]
    chunk = max(1, min(50, episodes // max(1, workers * 4) or 1))
    chunks = [seeds[i : i + chunk] for i in range(0, episodes, chunk)]
    bar = tqdm(total=episodes, desc=f"collect {env_id}", unit="ep", disable=not progress, dynamic_ncols=True)
    results: list[list[dict[str, np.ndarray]]] = []
    if workers > 1 and len(chunks) > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for part in pool.map(_collect_episodes, [env_id] * len(chunks), [env_kwargs] * len(chunks), chunks, [max_episode_steps] * len(chunks)):
                results.append(part)
                bar.update(len(part))
    else:
        for c in chunks:
            results.append(_collect_episodes(env_id, env_kwargs, c, max_episode_steps))
            bar.update(len(c))
    bar.close()
    flat = [ep for part in results for ep in part]
    probe = gym.make(env_id, **env_kwargs)
    meta = {
        "env_id": env_id,
        "env_kwargs": env_kwargs,
        "episodes": episodes,
        "seed": seed,
        "max_episode_steps": max_episode_steps,
        "std_floor": std_floor,
        "observation_space": {"shape": list(probe.observation_space.shape)},
        "action_space": {
            "shape": list(probe.action_space.shape),
            "low": probe.action_space.low.tolist(),
            "high": probe.action_space.high.tolist(),
        },
        "versions": library_versions(),
    }
    probe.close()
    data = Transitions(
        obs=np.concatenate([e["obs"] for e in flat]).astype(np.float32),
        actions=np.concatenate([e["actions"] for e in flat]).astype(np.float32),
        next_obs=np.concatenate([e["next_obs"] for e in flat]).astype(np.float32),
        episode=np.concatenate([np.full(len(e["obs"]), i, dtype=np.int32) for i, e in enumerate(flat)]),
        terminated=np.concatenate([e["terminated"] for e in flat]).astype(bool),
        meta=meta,  # its std_floor is what __post_init__ fits the normaliser with
    )
    return data
