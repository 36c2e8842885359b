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
``meta``         0-d str                    JSON: format version, env id (or a
                                            description of the env), both spaces
                                            (shape, low, high, dtype), seed, episodes,
                                            library versions
===============  =========================  ==========================================

:func:`collect` takes an env in any of the forms Gymnasium users have: a registered
ID, an env instance (stepped in this process), or a factory (a callable returning a
new env, as SB3's ``SubprocVecEnv`` takes), which worker processes call.
"""

from __future__ import annotations

import functools
import json
import math
import os
import platform
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union

import cloudpickle
import gymnasium as gym
import numpy as np
import torch
from tqdm.auto import tqdm

FORMAT_VERSION = 1

#: An env in one of the forms :func:`collect` accepts.
EnvLike = Union[str, gym.Env, Callable[[], gym.Env]]


class DatasetError(ValueError):
    """A dataset file is missing, corrupt, or does not fit the envs at hand."""


@dataclass
class Normalizer:
    """Per-dimension affine normalisation ``(x - mean) / std``."""

    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def fit(cls, x: np.ndarray, std_floor: float = 1e-3) -> Normalizer:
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

    @property
    def added_episodes(self) -> np.ndarray:
        """Mask of the transitions added to random-action data (policy rollouts, ``morphtransfer.rounds.merged``)."""
        return np.isin(self.episode, np.asarray(self.meta.get("added_episodes", []), dtype=self.episode.dtype))

    def split(self, holdout_fraction: float, seed: int = 0, *, consume: bool = False) -> tuple[Transitions, Transitions]:
        """Split by whole episodes into (train, held-out); both keep this normaliser.

        With ``consume``, each of this dataset's arrays is let go as soon as its two parts are copied, and this
        object is left with no transitions: a dataset nothing else holds is then in memory about once during the
        split, not twice (at 20,000 cheetah episodes a robot, gigabytes).
        """
        episodes = np.unique(self.episode)
        rng = np.random.default_rng(seed)
        n_hold = int(round(holdout_fraction * len(episodes)))
        n_hold = min(max(n_hold, 1 if holdout_fraction > 0 and len(episodes) > 1 else 0), len(episodes) - 1)
        held = rng.choice(episodes, size=n_hold, replace=False)
        mask = np.isin(self.episode, held)
        parts: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for name in ("obs", "actions", "next_obs", "episode", "terminated"):
            array = getattr(self, name)
            parts[name] = (array[~mask], array[mask])
            if consume:  # a new empty array: a view such as array[:0] would keep the whole buffer alive
                setattr(self, name, np.empty((0, *array.shape[1:]), dtype=array.dtype))
            del array
        train, held_out = ({name: pair[i] for name, pair in parts.items()} for i in (0, 1))
        return (Transitions(**train, meta=dict(self.meta), normalizer=self.normalizer),
                Transitions(**held_out, meta=dict(self.meta), normalizer=self.normalizer))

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
    def load(cls, path: str | Path) -> Transitions:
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

    @property
    def source_name(self) -> str:
        """Where the data came from (env ID, env description or dataset), for messages."""
        return str(self.meta.get("env_id") or self.meta.get("env") or self.meta.get("minari_dataset") or "?")

    @property
    def observation_space(self) -> gym.spaces.Box:
        """The observation box recorded with the data (unbounded where none was)."""
        saved = self.meta.get("observation_space", {})
        if "low" in saved and "high" in saved:
            return box_from_dict(saved)
        return gym.spaces.Box(-np.inf, np.inf, shape=(self.obs_dim,), dtype=np.float32)

    @property
    def action_space(self) -> gym.spaces.Box:
        """The action box recorded with the data; the data's own range, with a warning, where none was."""
        saved = self.meta.get("action_space", {})
        if "low" in saved and "high" in saved:
            return box_from_dict(saved)
        warnings.warn(f"dataset from {self.source_name} records no action bounds; using the range of its actions",
                      stacklevel=2)
        return gym.spaces.Box(self.actions.min(axis=0), self.actions.max(axis=0), dtype=np.float32)

    def check_spaces(self, observation_space: gym.Space, action_space: gym.Space, role: str = "env") -> None:
        """Raise :class:`DatasetError` unless the data's dims fit these spaces."""
        check_dims((self.obs_dim, self.act_dim), (observation_space, action_space), f"{role} data", f"the {role} env",
                   self.source_name)

    def check_env(self, env: gym.Env, role: str = "env") -> None:
        """Raise :class:`DatasetError` unless the data's dims fit ``env``'s spaces."""
        self.check_spaces(env.observation_space, env.action_space, role)

    def as_tensors(self, device: str | torch.device = "cpu") -> dict[str, torch.Tensor]:
        """Normalised float32 tensors ``x``, ``a``, ``x_next`` for the training loop."""
        assert self.normalizer is not None
        mean, std = self.normalizer.mean, self.normalizer.std
        as_t = lambda a: torch.as_tensor(np.ascontiguousarray(a, dtype=np.float32), device=device)  # noqa: E731
        return {"x": as_t((self.obs - mean) / std), "a": as_t(self.actions), "x_next": as_t((self.next_obs - mean) / std)}


def check_dims(have: tuple[int, int], want: tuple[gym.Space, gym.Space], what: str, against: str, source: str | None = None) -> None:
    """Raise :class:`DatasetError` unless ``have`` (obs, action dims) are the dims of the spaces ``want``."""
    obs_dim, act_dim = want[0].shape[0], want[1].shape[0]
    if tuple(have) != (obs_dim, act_dim):
        origin = f" (from {source})" if source else ""
        raise DatasetError(f"{what} has obs/action dims {have[0]}/{have[1]}{origin}, but {against} has {obs_dim}/{act_dim}")


def box_dict(space: gym.spaces.Box) -> dict[str, Any]:
    """JSON-able form of a Box (infinite bounds are written as JSON's Infinity)."""
    return {"shape": list(space.shape), "low": space.low.tolist(), "high": space.high.tolist(), "dtype": str(space.dtype)}


def box_from_dict(d: dict[str, Any]) -> gym.spaces.Box:
    dtype = np.dtype(d.get("dtype", "float32"))
    return gym.spaces.Box(np.array(d["low"], dtype=dtype), np.array(d["high"], dtype=dtype), dtype=dtype)


def check_box_spaces(observation_space: gym.Space, action_space: gym.Space, what: str) -> tuple[gym.spaces.Box, gym.spaces.Box]:
    """Both spaces as 1-D Boxes, or a ``TypeError`` that says what to wrap the env in."""
    if not isinstance(observation_space, gym.spaces.Box) or len(observation_space.shape) != 1:
        hint = ("wrap the env in gymnasium.wrappers.FlattenObservation" if isinstance(observation_space, (gym.spaces.Dict, gym.spaces.Tuple))
                else "an image observation needs a feature extractor first; morphtransfer maps 1-D state vectors"
                if isinstance(observation_space, gym.spaces.Box) else "a 1-D Box observation space is needed")
        raise TypeError(f"{what}: observation space {observation_space} is not a 1-D Box; {hint}")
    if not isinstance(action_space, gym.spaces.Box) or len(action_space.shape) != 1:
        raise TypeError(f"{what}: action space {action_space} is not a 1-D Box; morphtransfer maps continuous actions "
                        "(a Box action space is needed)")
    if not (np.all(np.isfinite(action_space.low)) and np.all(np.isfinite(action_space.high))):
        raise TypeError(f"{what}: action space {action_space} is unbounded; the action maps need finite bounds")
    return observation_space, action_space


def describe_env(env: EnvLike) -> str:
    """A short name of an env given in any form, for metadata and messages."""
    if isinstance(env, str):
        return env
    if isinstance(env, gym.Env):
        inner = env.unwrapped.spec.id if env.unwrapped.spec is not None else type(env.unwrapped).__name__
        return f"{type(env).__name__} instance (around {inner})"
    return f"env factory {getattr(env, '__qualname__', None) or type(env).__name__}"


def _make_registered(env_id: str, env_kwargs: dict[str, Any]) -> gym.Env:
    import morphtransfer_envs  # noqa: F401  (registers the IDs, also inside worker processes)

    return gym.make(env_id, **env_kwargs)


def _env_maker(env: EnvLike, env_kwargs: dict[str, Any]) -> Callable[[], gym.Env] | None:
    """A callable making a new env (``None`` for an instance, which is never re-made)."""
    if isinstance(env, str):
        if env not in gym.registry:
            import morphtransfer_envs  # noqa: F401

            if env not in gym.registry:
                raise gym.error.UnregisteredEnv(f"unknown env id {env!r}")
        return functools.partial(_make_registered, env, env_kwargs)
    if env_kwargs:
        raise ValueError("env_kwargs apply to a registered env ID only; pass them to your env or factory instead")
    if isinstance(env, gym.Env):
        return None
    if callable(env):
        return env
    raise TypeError(f"expected an env ID, a gymnasium.Env or a callable returning one, got {type(env).__name__}")


def _made(maker: Callable[[], gym.Env], expected: tuple[gym.Space, gym.Space] | None, what: str) -> gym.Env:
    """``maker()``, checked to be an env with the ``expected`` spaces."""
    env = maker()
    if not isinstance(env, gym.Env):
        raise TypeError(f"{what} returned {type(env).__name__}, not a gymnasium.Env")
    if expected is not None and (env.observation_space != expected[0] or env.action_space != expected[1]):
        raise DatasetError(f"{what} returned envs with different spaces on different calls: first observation "
                           f"{expected[0]}, action {expected[1]}; later observation {env.observation_space}, action "
                           f"{env.action_space}. Every env of one domain must have the same spaces")
    return env


def _rollouts(env: gym.Env, seeds: list[int], first_seed: int, max_steps: int | None, what: str) -> dict[str, np.ndarray]:
    """Uniformly random actions for each seed (one episode per seed: reset and action sampling), the episodes
    concatenated in float32 as the dataset keeps them, with each one's ``length``.

    One array a chunk, not one per episode: a large collection then holds about one copy of its data (per-episode
    float64 arrays held several, as freed small blocks stay in the heap).
    """
    episodes = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        rows: dict[str, list] = {"obs": [], "actions": [], "next_obs": [], "terminated": []}
        steps = 0
        _check_finite(obs, what, seed - first_seed, steps)
        while True:
            action = env.action_space.sample()
            next_obs, _, terminated, truncated, _ = env.step(action)
            steps += 1
            _check_finite(next_obs, what, seed - first_seed, steps)
            rows["obs"].append(obs)
            rows["actions"].append(action)
            rows["next_obs"].append(next_obs)
            rows["terminated"].append(terminated)
            obs = next_obs
            if terminated or truncated or (max_steps is not None and steps >= max_steps):
                break
        episodes.append(rows)
    chunk = {k: np.concatenate([np.asarray(e[k], dtype=bool if k == "terminated" else np.float32) for e in episodes])
             for k in ("obs", "actions", "next_obs", "terminated")}
    return {**chunk, "length": np.array([len(e["obs"]) for e in episodes], dtype=np.int64)}


def _check_finite(obs: Any, what: str, episode: int, step: int) -> None:
    if not np.all(np.isfinite(obs)):
        raise DatasetError(f"{what}: NaN or infinite observation in episode {episode}, step {step} "
                           f"({'reset' if step == 0 else 'after that many actions'}): {np.asarray(obs).tolist()}")


_WORKER_ENV: gym.Env | Exception | None = None  # a worker process's env, made once by _start_worker (or why not)


def _start_worker(maker_bytes: bytes, expected: tuple[gym.Space, gym.Space], what: str) -> None:
    """Worker process initialiser: make its one env with the maker (checked against the probe's spaces)."""
    global _WORKER_ENV
    try:
        _WORKER_ENV = _made(cloudpickle.loads(maker_bytes), expected, what)
    except Exception as exc:  # raised by the first task instead: an initialiser's error would only break the pool
        _WORKER_ENV = exc


def _worker(seeds: list[int], first_seed: int, max_steps: int | None, what: str) -> dict[str, np.ndarray]:
    """Worker process: roll out ``seeds`` in its env (every episode is reset with its own seed)."""
    if isinstance(_WORKER_ENV, Exception):
        raise _WORKER_ENV
    assert _WORKER_ENV is not None
    return _rollouts(_WORKER_ENV, seeds, first_seed, max_steps, what)


def library_versions() -> dict[str, str]:
    import mujoco

    return {"gymnasium": gym.__version__, "mujoco": mujoco.__version__, "numpy": np.__version__, "torch": torch.__version__}


def cpu_model() -> str:
    """The CPU's model name (Linux's ``/proc/cpuinfo``; else what ``platform`` says)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict[str, Any]:
    """Where a result was made: host, platform, CPU model and count, the CPU kernels torch uses, Python and library versions.

    The kernels matter: builds of the same op for different vector widths (AVX2,
    AVX-512) may add in different orders and so differ in the last bits, and a chaotic
    robot (a running cheetah) can turn that into different returns from the same policy
    and seeds.
    """
    return {"host": platform.node(), "platform": platform.platform(), "cpu": cpu_model(), "cpus": os.cpu_count(),
            "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(), "python": platform.python_version(), **library_versions()}


def collect(
    env: EnvLike,
    episodes: int,
    seed: int = 0,
    workers: int = 1,
    max_episode_steps: int | None = None,
    std_floor: float = 1e-3,
    env_kwargs: dict[str, Any] | None = None,
    progress: bool = True,
) -> Transitions:
    """Collect ``episodes`` uniformly-random-action episodes of ``env``.

    Args:
        env: a registered Gymnasium ID, an env instance (stepped in this process, never
            re-made from its spec) or a factory returning a new env (called once per
            worker process; it must give envs with the same spaces every call).
        episodes: number of episodes.
        seed: episode ``i`` is seeded ``seed + i`` (reset and action sampling), so the
            dataset depends only on ``(env, episodes, seed)``, never on ``workers``.
        workers: worker processes. An instance cannot be sent to them: with
            ``workers > 1`` it is collected in this process, with a warning that asks
            for a factory or an ID.
        max_episode_steps: cap on an episode's length (``None``: the env's own).
        std_floor: per-dimension std below this is left unscaled by the normaliser.
        env_kwargs: keyword arguments of ``gym.make`` (registered IDs only).
        progress: show a progress bar.
    """
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    env_kwargs = dict(env_kwargs or {})
    what = describe_env(env)
    maker = _env_maker(env, env_kwargs)
    probe = env if maker is None else _made(maker, None, what)
    assert isinstance(probe, gym.Env)
    obs_space, act_space = check_box_spaces(probe.observation_space, probe.action_space, what)
    if maker is None and workers > 1:
        warnings.warn(f"collecting from {what} in this process, not {workers} workers: an env instance cannot be "
                      "sent to worker processes; pass a factory (a callable returning a new env) or a registered "
                      "ID to use them", stacklevel=2)
        workers = 1
    seeds = [seed + i for i in range(episodes)]
    chunk = max(1, min(50, episodes // max(1, workers * 4) or 1))
    chunks = [seeds[i : i + chunk] for i in range(0, episodes, chunk)]
    bar = tqdm(total=episodes, desc=f"collect {what}", unit="ep", disable=not progress, dynamic_ncols=True)
    results: list[dict[str, np.ndarray]] = []
    if workers > 1 and len(chunks) > 1:
        assert maker is not None
        payload = cloudpickle.dumps(maker)  # factories may be lambdas or closures, as SB3's SubprocVecEnv takes
        spaces = (probe.observation_space, probe.action_space)
        with ProcessPoolExecutor(max_workers=workers, initializer=_start_worker, initargs=(payload, spaces, what)) as pool:
            jobs = [pool.submit(_worker, c, seed, max_episode_steps, what) for c in chunks]
            for job in jobs:
                results.append(job.result())
                bar.update(len(results[-1]["length"]))
    else:
        # A factory is called a second time here, so that one whose envs differ is caught with one worker too.
        rollout_env = probe if maker is None else _made(maker, (probe.observation_space, probe.action_space), what)
        for c in chunks:
            results.append(_rollouts(rollout_env, c, seed, max_episode_steps, what))
            bar.update(len(c))
        if rollout_env is not probe:
            rollout_env.close()
    bar.close()
    if maker is not None:
        probe.close()
    lengths = np.concatenate([part["length"] for part in results])
    episode = np.repeat(np.arange(len(lengths), dtype=np.int32), lengths)
    meta = {
        "env_id": env if isinstance(env, str) else None,
        "env": what,
        "env_kwargs": env_kwargs,
        "episodes": episodes,
        "seed": seed,
        "max_episode_steps": max_episode_steps,
        "std_floor": std_floor,
        "observation_space": box_dict(obs_space),
        "action_space": box_dict(act_space),
        "versions": library_versions(),
    }
    return Transitions(
        obs=_concatenated(results, "obs"),
        actions=_concatenated(results, "actions"),
        next_obs=_concatenated(results, "next_obs"),
        episode=episode,
        terminated=_concatenated(results, "terminated"),
        meta=meta,  # its std_floor is what __post_init__ fits the normaliser with
    )


def _concatenated(chunks: list[dict[str, np.ndarray]], key: str) -> np.ndarray:
    """One array of every chunk's ``key``, each chunk's copy freed as it is read (the peak is one copy, not two)."""
    out = np.empty((sum(len(c[key]) for c in chunks), *chunks[0][key].shape[1:]), dtype=chunks[0][key].dtype)
    row = 0
    for c in chunks:
        part = c.pop(key)
        out[row:row + len(part)] = part
        row += len(part)
    return out


def strict_json(value: Any) -> Any:
    """``value`` with every NaN and infinity replaced by ``None``: JSON as every reader takes it (JSON has neither; Python
    writes them as bare ``NaN`` and ``Infinity``, which browsers, ``jq`` and most libraries refuse)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: strict_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(v) for v in value]
    return value
