"""``CrossDomainTransferWrapper``: the target robot behind the source robot's spaces.

Algorithm 1 of the paper: observe y_t, translate x_t = G(y_t), let the source policy
pick a_t = pi(x_t), translate u_t = H(x_t, a_t) and execute u_t in the target env.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
import torch

from morphtransfer.config import TransferConfig, dataset_seeds, load_transfer_config, to_dict, transfer_config_from_dict
from morphtransfer.data import Normalizer, Transitions, collect
from morphtransfer.methods import Method, TransferModel, get_method
from morphtransfer.training import FitReport, fit_maps

FILE_FORMAT = "morphtransfer.CrossDomainTransferWrapper"
FILE_VERSION = 1


class CheckpointError(ValueError):
    """A saved wrapper is missing, corrupt, or was made for other envs."""


def _box_dict(space: gym.spaces.Box) -> dict[str, Any]:
    return {"shape": list(space.shape), "low": space.low.tolist(), "high": space.high.tolist(), "dtype": str(space.dtype)}


def _box(d: dict[str, Any]) -> gym.spaces.Box:
    return gym.spaces.Box(np.array(d["low"], dtype=d["dtype"]), np.array(d["high"], dtype=d["dtype"]), dtype=np.dtype(d["dtype"]))


def _check_box(space: gym.Space, role: str) -> gym.spaces.Box:
    if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
        raise TypeError(f"the {role} space must be a 1-D gymnasium.spaces.Box, got {space}")
    return space


class CrossDomainTransferWrapper(gym.Wrapper):
    """A target env seen through the source env's observation and action spaces.

    After :meth:`fit` (or :meth:`load`), any policy of the source robot acts in the
    target robot: ``policy.predict(obs)`` gets ``G(y)`` and its action ``a`` is
    executed as ``H(G(y), a)``.

    Args:
        target_env: the env of the target robot (wrapped).
        source_env: the env of the source robot, or its Gymnasium ID: only its
            spaces (and ID, for data collection) are used.
        method: ``"ecc"``, ``"ecc-nosym"``, ``"ecc-prior"`` (see :data:`morphtransfer.methods.METHODS`).
        config: a :class:`TransferConfig`, a pair name / YAML path to load one from,
            or ``None`` for the defaults.
        seed: seed of data collection, network initialisation and sampling.
        deterministic_actions: execute the mean of H (default) instead of a sample.
        device: torch device of the maps.

    ``info`` of ``reset``/``step`` also has ``target_obs`` (the raw y),
    ``translated_obs`` (G(y), the observation returned) and, after a step,
    ``target_action`` (the executed u).
    """

    def __init__(
        self,
        target_env: gym.Env,
        source_env: gym.Env | str,
        method: str = "ecc",
        config: TransferConfig | str | None = None,
        seed: int = 0,
        deterministic_actions: bool = True,
        device: str = "cpu",
    ):
        super().__init__(target_env)
        if isinstance(source_env, str):
            import morphtransfer_envs  # noqa: F401

            source_env = gym.make(source_env)
        self.source_env_id = source_env.spec.id if source_env.spec is not None else None
        self.target_env_id = target_env.spec.id if target_env.spec is not None else None
        self.observation_space = _check_box(source_env.observation_space, "source observation")
        self.action_space = _check_box(source_env.action_space, "source action")
        self._target_obs_space = _check_box(target_env.observation_space, "target observation")
        self._target_act_space = _check_box(target_env.action_space, "target action")
        if config is None:
            config = TransferConfig()
        elif isinstance(config, str):
            config = load_transfer_config(config)
        self.config = dataclasses.replace(config, method=method, seed=seed)
        self.method: Method = get_method(method)
        self.deterministic_actions = deterministic_actions
        self.device = torch.device(device)
        torch.manual_seed(seed)
        self.model: TransferModel = self.method.build(
            self.observation_space.shape[0], self.action_space.low, self.action_space.high,
            self._target_obs_space.shape[0], self._target_act_space.low, self._target_act_space.high, self.config.nets,
            action_prior=self.config.action_prior,
        ).to(self.device)
        self.source_normalizer: Normalizer | None = None
        self.target_normalizer: Normalizer | None = None
        self.report: FitReport | None = None
        self._loaded_selection: dict[str, Any] = {}
        self._x: np.ndarray | None = None
        self._rng = torch.Generator(device="cpu").manual_seed(seed)

    @property
    def spec(self) -> None:  # type: ignore[override]
        """``None``: no registry spec can recreate the learned maps (like SB3's VecNormalize)."""
        return None

    # ------------------------------------------------------------------ learning
    @property
    def selection(self) -> dict[str, Any]:
        """How the maps were chosen (criterion, whether target rewards were used, step)."""
        return dict(self.report.selection) if self.report else dict(self._loaded_selection)

    @property
    def is_fitted(self) -> bool:
        return self.source_normalizer is not None and self.target_normalizer is not None

    def collect_data(self, progress: bool = True) -> tuple[Transitions, Transitions]:
        """Collect the unpaired random-action datasets of both domains, as configured."""
        if self.source_env_id is None or self.target_env_id is None:
            raise ValueError("collecting data needs registered envs (env.spec.id); pass source_data/target_data instead")
        d = self.config.data
        kw = dict(workers=d.workers, max_episode_steps=d.max_episode_steps, std_floor=d.std_floor, progress=progress)
        source_seed, target_seed = dataset_seeds(self.config)
        source = collect(self.source_env_id, d.episodes, seed=source_seed, **kw)
        target = collect(self.target_env_id, d.episodes, seed=target_seed, **kw)
        return source, target

    def fit(
        self,
        source_data: Transitions | None = None,
        target_data: Transitions | None = None,
        policy: Any = None,
        progress: bool = True,
    ) -> "CrossDomainTransferWrapper":
        """Learn the maps from unpaired data (collected here when not given); returns self.

        ``policy`` (a source policy with ``predict``) is only needed for the oracle
        selection criterion ``"target-return"``.
        """
        if source_data is None or target_data is None:
            collected = self.collect_data(progress)
            source_data = source_data if source_data is not None else collected[0]
            target_data = target_data if target_data is not None else collected[1]
        source_data.check_env(_SpaceHolder(self.observation_space, self.action_space), "source")
        target_data.check_env(_SpaceHolder(self._target_obs_space, self._target_act_space), "target")
        frac = self.config.data.holdout_fraction
        source_train, source_hold = source_data.split(frac, seed=self.config.seed)
        target_train, target_hold = target_data.split(frac, seed=self.config.seed + 1)
        self.source_normalizer, self.target_normalizer = source_data.normalizer, target_data.normalizer
        target_return = None
        if self.config.selection.criterion == "target-return":
            if policy is None:
                raise ValueError("selection criterion 'target-return' needs fit(policy=...)")
            from morphtransfer.evaluation import evaluate_transfer

            episodes = self.config.selection.target_return_episodes

            def target_return(_: TransferModel) -> float:
                return evaluate_transfer(self, policy, episodes=episodes, seed=self.config.eval.seed + 7919, progress=False)["return_mean"]

        self.report = fit_maps(self.model, self.method, self.config, source_train, target_train, source_hold, target_hold,
                               target_return=target_return, progress=progress)
        return self

    # ------------------------------------------------------------------ translation
    def _require_fitted(self) -> None:
        if not self.is_fitted:
            raise RuntimeError("CrossDomainTransferWrapper has no maps yet: call .fit() or CrossDomainTransferWrapper.load()")

    def translate_observation(self, target_obs: np.ndarray) -> np.ndarray:
        """x = G(y) in raw source units (works on one observation or a batch)."""
        self._require_fitted()
        assert self.source_normalizer is not None and self.target_normalizer is not None
        y = torch.as_tensor((np.asarray(target_obs, dtype=np.float32) - self.target_normalizer.mean) / self.target_normalizer.std, device=self.device)
        with torch.no_grad():
            x = self.model.G(y).cpu().numpy()
        return x * self.source_normalizer.std + self.source_normalizer.mean

    def translate_action(self, source_obs: np.ndarray, source_action: np.ndarray) -> np.ndarray:
        """u = H(x, a): the mean (or a sample) of H, inside the target's action box."""
        self._require_fitted()
        assert self.source_normalizer is not None
        x = torch.as_tensor((np.asarray(source_obs, dtype=np.float32) - self.source_normalizer.mean) / self.source_normalizer.std, device=self.device)
        a = torch.as_tensor(np.clip(np.asarray(source_action, dtype=np.float32), self.action_space.low, self.action_space.high), device=self.device)
        with torch.no_grad():
            mean, std = self.model.H(x, a)
            u = mean if self.deterministic_actions else mean + std * torch.randn(mean.shape, generator=self._rng).to(self.device)
        return np.clip(u.cpu().numpy(), self._target_act_space.low, self._target_act_space.high).astype(self._target_act_space.dtype)

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        self._require_fitted()
        if seed is not None:
            self._rng.manual_seed(seed)
        y, info = self.env.reset(seed=seed, options=options)
        x = self.translate_observation(y).astype(self.observation_space.dtype)
        self._x = x
        return x, {**info, "target_obs": y, "translated_obs": x}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        if self._x is None:
            raise RuntimeError("call reset() before step()")
        u = self.translate_action(self._x, action)
        y, reward, terminated, truncated, info = self.env.step(u)
        x = self.translate_observation(y).astype(self.observation_space.dtype)
        self._x = x
        return x, reward, terminated, truncated, {**info, "target_obs": y, "translated_obs": x, "target_action": u}

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | Path) -> Path:
        """Write maps, normalisers, config and env signatures to one versioned file."""
        self._require_fitted()
        assert self.source_normalizer is not None and self.target_normalizer is not None
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        payload = {
            "format": FILE_FORMAT,
            "version": FILE_VERSION,
            "method": self.method.name,
            "config": to_dict(self.config),
            "source": {"env_id": self.source_env_id, "observation_space": _box_dict(self.observation_space), "action_space": _box_dict(self.action_space)},
            "target": {"env_id": self.target_env_id, "observation_space": _box_dict(self._target_obs_space), "action_space": _box_dict(self._target_act_space)},
            "normalizers": {
                "source_mean": torch.as_tensor(self.source_normalizer.mean), "source_std": torch.as_tensor(self.source_normalizer.std),
                "target_mean": torch.as_tensor(self.target_normalizer.mean), "target_std": torch.as_tensor(self.target_normalizer.std),
            },
            "state_dict": {k: v.cpu() for k, v in self.model.state_dict().items()},
            "selection": self.selection,
        }
        tmp = path.with_name(path.name + ".tmp")
        torch.save(payload, tmp)
        tmp.replace(path)  # atomic: an interrupted save never clobbers an older file
        return path

    @classmethod
    def load(cls, path: str | Path, target_env: gym.Env, device: str = "cpu") -> "CrossDomainTransferWrapper":
        """Rebuild a saved wrapper around ``target_env`` (which must match the saved target)."""
        path = Path(path)
        if not path.exists():
            raise CheckpointError(f"transfer checkpoint not found: {path}")
        try:
            payload = torch.load(path, map_location="cpu", weights_only=True)
        except Exception as exc:
            raise CheckpointError(f"{path} is not a readable morphtransfer checkpoint ({type(exc).__name__}: {exc})") from exc
        if not isinstance(payload, dict) or payload.get("format") != FILE_FORMAT:
            raise CheckpointError(f"{path} is not a CrossDomainTransferWrapper checkpoint")
        if payload.get("version") != FILE_VERSION:
            raise CheckpointError(f"{path} has checkpoint version {payload.get('version')}; this morphtransfer reads {FILE_VERSION}")
        saved = payload["target"]
        obs_dim, act_dim = target_env.observation_space.shape[0], target_env.action_space.shape[0]
        saved_obs, saved_act = saved["observation_space"]["shape"][0], saved["action_space"]["shape"][0]
        if (obs_dim, act_dim) != (saved_obs, saved_act):
            env_id = target_env.spec.id if target_env.spec else type(target_env.unwrapped).__name__
            raise CheckpointError(
                f"{path} was made for target {saved['env_id']} with obs/action dims {saved_obs}/{saved_act}, "
                f"but the given target env {env_id} has {obs_dim}/{act_dim}"
            )
        source_stub = _SpaceHolder(_box(payload["source"]["observation_space"]), _box(payload["source"]["action_space"]), payload["source"]["env_id"])
        config = transfer_config_from_dict(payload["config"])
        wrapper = cls(target_env, source_stub, method=payload["method"], config=config, seed=config.seed, device=device)  # type: ignore[arg-type]
        try:
            wrapper.model.load_state_dict(payload["state_dict"])
        except RuntimeError as exc:
            raise CheckpointError(f"{path}: saved networks do not fit this configuration ({exc})") from exc
        n = payload["normalizers"]
        wrapper.source_normalizer = Normalizer(n["source_mean"].numpy(), n["source_std"].numpy())
        wrapper.target_normalizer = Normalizer(n["target_mean"].numpy(), n["target_std"].numpy())
        wrapper._loaded_selection = dict(payload.get("selection", {}))
        return wrapper


class _SpaceHolder:
    """The two spaces (and ID) of an env, where only those are needed."""

    def __init__(self, observation_space: gym.spaces.Box, action_space: gym.spaces.Box, env_id: str | None = None):
        self.observation_space, self.action_space = observation_space, action_space
        self.spec = gym.envs.registration.EnvSpec(env_id) if env_id else None
