"""Learned maps between two robots, and the one function that fits them.

:class:`TransferMaps` holds what a transfer learned: the networks, both domains'
normalisers, the four spaces and the config. It translates target observations into
source ones (``x = G(y)``) and source actions into target ones (``u = H(x, a)``), and
saves to one versioned file. :func:`fit` makes one from two domains::

    maps, report = morphtransfer.fit("MorphTransfer/HalfCheetah-v0", target_env, config="halfcheetah-3leg", policy=policy)
    env = CrossDomainTransferWrapper(target_env, maps)

Anything with the same four spaces and two ``translate_*`` methods (the :class:`Maps`
protocol, e.g. :class:`FunctionMaps` for hand-made maps) works in the wrapper too; so
does an :class:`EnsembleMaps`, several fits' maps acting as one, which :func:`fit`
returns where ``config.ensemble.members > 1`` (:func:`load_maps` reads either kind).
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import hashlib
from collections import Counter
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import gymnasium as gym
import numpy as np
import torch

from morphtransfer.config import (
    REALISM_CRITERIA,
    ROLLOUT_CRITERIA,
    ActionPriorConfig,
    EnsembleConfig,
    TransferConfig,
    dataset_seeds,
    ensemble_member_configs,
    load_transfer_config,
    to_dict,
    transfer_config_from_dict,
)
from morphtransfer.data import DatasetError, Normalizer, Transitions, box_dict, box_from_dict, check_dims
from morphtransfer.domains import Domain, DomainLike, as_domain
from morphtransfer.methods import Method, TransferModel, get_method
from morphtransfer.training import FitReport, TrainingDivergedError, check_members_differ_only_in_seed_and_prior, fit_maps

FILE_FORMAT = "morphtransfer.TransferMaps"
FILE_VERSION = 2
#: Earlier checkpoints (written by the wrapper) hold the same payload.
_READABLE = {("morphtransfer.CrossDomainTransferWrapper", 1), (FILE_FORMAT, FILE_VERSION)}
ENSEMBLE_FORMAT = "morphtransfer.EnsembleMaps"
ENSEMBLE_VERSION = 1


class CheckpointError(ValueError):
    """A saved model is missing, corrupt, or was made for other envs."""


@runtime_checkable
class Maps(Protocol):
    """What :class:`~morphtransfer.wrapper.CrossDomainTransferWrapper` needs of a pair of maps."""

    observation_space: gym.spaces.Box  #: the source's
    action_space: gym.spaces.Box  #: the source's
    target_observation_space: gym.spaces.Box
    target_action_space: gym.spaces.Box

    def translate_observation(self, target_obs: np.ndarray) -> np.ndarray: ...

    def translate_action(self, source_obs: np.ndarray, source_action: np.ndarray,
                         generator: torch.Generator | None = None) -> np.ndarray: ...


class FunctionMaps:
    """Maps given as plain functions ``state_map(y) -> x`` and ``action_map(x, a) -> u``.

    For hand-made correspondences (``benchmarks/handmade_maps.py``) and for mixing
    learned and hand-made halves (``benchmarks/diagnose_maps.py``).
    """

    def __init__(self, source_spaces: tuple[gym.spaces.Box, gym.spaces.Box], target_spaces: tuple[gym.spaces.Box, gym.spaces.Box],
                 state_map: Callable[[np.ndarray], np.ndarray], action_map: Callable[[np.ndarray, np.ndarray], np.ndarray]):
        self.observation_space, self.action_space = source_spaces
        self.target_observation_space, self.target_action_space = target_spaces
        self.state_map, self.action_map = state_map, action_map

    def translate_observation(self, target_obs: np.ndarray) -> np.ndarray:
        return np.asarray(self.state_map(np.asarray(target_obs)), dtype=self.observation_space.dtype)

    def translate_action(self, source_obs: np.ndarray, source_action: np.ndarray, generator: torch.Generator | None = None) -> np.ndarray:
        u = self.action_map(np.asarray(source_obs), np.asarray(source_action))
        return np.clip(u, self.target_action_space.low, self.target_action_space.high).astype(self.target_action_space.dtype)


class TransferMaps:
    """The learned maps of one transfer, with their normalisers, spaces and config.

    Build with :func:`fit` (trained) or :meth:`build` (untrained: a random-maps
    reference); restore with :meth:`load`. ``model`` holds every network (F, G, H, P,
    the discriminators and the frozen inverse models) in the normalised state spaces.

    Attributes:
        observation_space, action_space: the source robot's spaces.
        target_observation_space, target_action_space: the target robot's.
        config: the :class:`TransferConfig` the maps were built and trained with.
        selection: how the final maps were chosen (criterion, uses of target reward, step).
    """

    def __init__(self, model: TransferModel, config: TransferConfig, source_spaces: tuple[gym.spaces.Box, gym.spaces.Box],
                 target_spaces: tuple[gym.spaces.Box, gym.spaces.Box], source_normalizer: Normalizer, target_normalizer: Normalizer,
                 selection: Mapping[str, Any] | None = None, names: tuple[str | None, str | None] = (None, None)):
        self.model, self.config = model, config
        self.observation_space, self.action_space = source_spaces
        self.target_observation_space, self.target_action_space = target_spaces
        self.source_normalizer, self.target_normalizer = source_normalizer, target_normalizer
        self.selection: dict[str, Any] = dict(selection or {})
        self.source_name, self.target_name = names

    @property
    def method(self) -> Method:
        return get_method(self.config.method)

    @property
    def device(self) -> torch.device:
        return next(self.model.parameters()).device

    @classmethod
    def build(cls, config: TransferConfig, source_spaces: tuple[gym.spaces.Box, gym.spaces.Box],
              target_spaces: tuple[gym.spaces.Box, gym.spaces.Box], source_normalizer: Normalizer, target_normalizer: Normalizer,
              names: tuple[str | None, str | None] = (None, None), device: str | torch.device = "cpu") -> TransferMaps:
        """Untrained maps of ``config.method``, initialised from ``config.seed``."""
        model = build_model(config, source_spaces, target_spaces, [config.seed]).to(device)
        model.set_shared_state(config.shared_state, [source_normalizer], [target_normalizer])
        return cls(model, config, source_spaces, target_spaces, source_normalizer, target_normalizer, names=names)

    # ------------------------------------------------------------------ translation
    def translate_observation(self, target_obs: np.ndarray) -> np.ndarray:
        """x = G(y) in raw source units (one observation or a batch)."""
        y = (np.asarray(target_obs, dtype=np.float32) - self.target_normalizer.mean) / self.target_normalizer.std
        with torch.no_grad():
            x = self.model.G(_member_batch(y, self.device)).cpu().numpy().reshape(y.shape[:-1] + (-1,))
        return (x * self.source_normalizer.std + self.source_normalizer.mean).astype(self.observation_space.dtype)

    def translate_action(self, source_obs: np.ndarray, source_action: np.ndarray, generator: torch.Generator | None = None) -> np.ndarray:
        """u = H(x, a) inside the target's action box: H's mean, or a sample drawn with ``generator``; for a method whose
        action maps are the joint table (``Method.table_actions``), the table's copy H0(a)."""
        x = (np.asarray(source_obs, dtype=np.float32) - self.source_normalizer.mean) / self.source_normalizer.std
        a = np.clip(np.asarray(source_action, dtype=np.float32), self.action_space.low, self.action_space.high)
        with torch.no_grad():
            if self.method.table_actions:
                u = self.model.prior_target_action(_member_batch(a, self.device))
            else:
                mean, std = self.model.H(_member_batch(x, self.device), _member_batch(a, self.device))
                u = mean if generator is None else mean + std * torch.randn(mean.shape, generator=generator).to(mean.device)
        u = u.cpu().numpy().reshape(x.shape[:-1] + (-1,))
        return np.clip(u, self.target_action_space.low, self.target_action_space.high).astype(self.target_action_space.dtype)

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | Path) -> Path:
        """Write networks, normalisers, spaces, config and selection to one versioned file (atomically)."""
        return _save_payload(self.payload(), path)

    def payload(self) -> dict[str, Any]:
        """What :meth:`save` writes: plain types and CPU tensors."""
        return {
            "format": FILE_FORMAT,
            "version": FILE_VERSION,
            "method": self.config.method,
            "config": to_dict(self.config),
            "source": {"env_id": self.source_name, "observation_space": box_dict(self.observation_space), "action_space": box_dict(self.action_space)},
            "target": {"env_id": self.target_name, "observation_space": box_dict(self.target_observation_space),
                       "action_space": box_dict(self.target_action_space)},
            "normalizers": {
                "source_mean": torch.as_tensor(self.source_normalizer.mean), "source_std": torch.as_tensor(self.source_normalizer.std),
                "target_mean": torch.as_tensor(self.target_normalizer.mean), "target_std": torch.as_tensor(self.target_normalizer.std),
            },
            "state_dict": {k: v.cpu() for k, v in self.model.state_dict().items()},
            "selection": self.selection,
        }

    @classmethod
    def load(cls, path: str | Path, target_env: gym.Env | None = None, device: str = "cpu") -> TransferMaps:
        """Read maps written by :meth:`save`; with ``target_env``, check that they were made for its spaces.

        An ensemble's file (:meth:`EnsembleMaps.save`) is read by :func:`load_maps`."""
        return cls.from_payload(_read_payload(path), path, target_env, device)

    @classmethod
    def from_payload(cls, payload: dict[str, Any], path: str | Path, target_env: gym.Env | None = None,
                     device: str = "cpu") -> TransferMaps:
        """Maps from what :meth:`payload` gave (``path``: where it was read, for errors)."""
        if payload.get("format") == ENSEMBLE_FORMAT:
            raise CheckpointError(f"{path} holds an ensemble of maps; read it with morphtransfer.load_maps or EnsembleMaps.load")
        if (payload.get("format"), payload.get("version")) not in _READABLE:
            raise CheckpointError(f"{path} is not a morphtransfer TransferMaps checkpoint this version reads "
                                  f"(found {(payload.get('format'), payload.get('version'))})")
        source, target = payload["source"], payload["target"]
        target_spaces = (box_from_dict(target["observation_space"]), box_from_dict(target["action_space"]))
        if target_env is not None:
            check_target_env(target_env, target_spaces, f"{path} was made for target {target['env_id']}", CheckpointError)
        saved = payload["config"]
        if "num_envs" not in saved.get("eval", {}):  # saved before episodes ran side by side: they ran one at a time
            saved = {**saved, "eval": {**saved.get("eval", {}), "num_envs": 1}}
        config = transfer_config_from_dict(saved)
        n = payload["normalizers"]
        maps = cls.build(config, (box_from_dict(source["observation_space"]), box_from_dict(source["action_space"])), target_spaces,
                         Normalizer(n["source_mean"].numpy(), n["source_std"].numpy()),
                         Normalizer(n["target_mean"].numpy(), n["target_std"].numpy()),
                         names=(source["env_id"], target["env_id"]), device=device)
        state = payload["state_dict"]
        if payload["version"] == 1:  # written before the member axis: a layer's weight [out, in] is now [1, out, in]
            current = maps.model.state_dict()
            state = {k: (v.unsqueeze(0) if k in current and v.dim() + 1 == current[k].dim() else v) for k, v in state.items()}
        try:
            maps.model.load_state_dict(state)
        except RuntimeError as exc:
            raise CheckpointError(f"{path}: saved networks do not fit this configuration ({exc})") from exc
        maps.selection = dict(payload.get("selection", {}))
        return maps


class EnsembleMaps:
    """Several fits' maps acting as one: the coordinate-wise median (or mean) of the members' translations.

    ``translate_observation`` is the ``combine`` of the members' G(y) in raw source units;
    ``translate_action`` the ``combine`` of their H(x, a) at the ensemble's x (for a
    method whose action maps are the joint table, every member gives the table's copy).
    Made by :func:`fit` when ``config.ensemble.members > 1``; saved to one file with
    :meth:`save` and read with :meth:`load` or :func:`load_maps`.

    Attributes:
        members: the members' :class:`TransferMaps` (each its own seed, data and normalisers).
        config: the run's config (its seed is the run seed; the members' configs have theirs).
        combine: ``"median"`` or ``"mean"``.
        chosen: ``None`` (the combine acts) or the index of the one member that acts alone,
            as a pick by a reward-free score chose it (:func:`pick_by_realism`); the other
            members are kept, so the file still holds the whole ensemble.
        selection: the run's criterion and each member's selection (and the pick's scores).
    """

    def __init__(self, members: Sequence[TransferMaps], config: TransferConfig, combine: str | None = None,
                 selection: Mapping[str, Any] | None = None, chosen: int | None = None):
        members = list(members)
        if not members:
            raise ValueError("an EnsembleMaps needs at least one member")
        first = members[0]
        for m in members[1:]:
            if m.method.name != first.method.name:
                raise ValueError(f"ensemble members of different methods: {first.method.name!r} and {m.method.name!r}")
            for name in ("observation_space", "action_space", "target_observation_space", "target_action_space"):
                if getattr(m, name) != getattr(first, name):
                    raise ValueError(f"ensemble members with different {name}: {getattr(first, name)} and {getattr(m, name)}")
        self.members, self.config = members, config
        self.combine = EnsembleConfig(len(members), combine or config.ensemble.combine).combine  # checked as the config's
        if chosen is not None and not (isinstance(chosen, int) and 0 <= chosen < len(members)):
            raise ValueError(f"chosen must be None or a member's index 0-{len(members) - 1}, got {chosen!r}")
        self.chosen = chosen
        self.observation_space, self.action_space = first.observation_space, first.action_space
        self.target_observation_space, self.target_action_space = first.target_observation_space, first.target_action_space
        self.selection: dict[str, Any] = dict(selection or {
            "criterion": config.selection.criterion,
            "uses_target_reward": any(m.selection.get("uses_target_reward", False) for m in members),
            "ensemble": {"seeds": [m.config.seed for m in members], "combine": self.combine},
            "members": [m.selection for m in members]})

    @property
    def method(self) -> Method:
        return self.members[0].method

    def _combined(self, values: list[np.ndarray]) -> np.ndarray:
        stacked = np.stack(values)
        return np.median(stacked, axis=0) if self.combine == "median" else stacked.mean(axis=0)

    @property
    def acting(self) -> list[TransferMaps]:
        """The members whose translations are combined: all of them, or the chosen one alone."""
        return self.members if self.chosen is None else [self.members[self.chosen]]

    def translate_observation(self, target_obs: np.ndarray) -> np.ndarray:
        """x: the combine of the acting members' G(y) in raw source units (one observation or a batch)."""
        x = self._combined([m.translate_observation(target_obs) for m in self.acting])
        return x.astype(self.observation_space.dtype)

    def translate_action(self, source_obs: np.ndarray, source_action: np.ndarray, generator: torch.Generator | None = None) -> np.ndarray:
        """u: the combine of the acting members' H(x, a) (each member's mean, or its sample drawn with ``generator``)."""
        u = self._combined([m.translate_action(source_obs, source_action, generator) for m in self.acting])
        return np.clip(u, self.target_action_space.low, self.target_action_space.high).astype(self.target_action_space.dtype)

    def save(self, path: str | Path) -> Path:
        """Write every member, the run's config and the combine rule to one versioned file (atomically)."""
        return _save_payload({"format": ENSEMBLE_FORMAT, "version": ENSEMBLE_VERSION, "config": to_dict(self.config),
                              "combine": self.combine, "chosen": self.chosen, "selection": self.selection,
                              "members": [m.payload() for m in self.members]}, path)

    @classmethod
    def load(cls, path: str | Path, target_env: gym.Env | None = None, device: str = "cpu") -> EnsembleMaps:
        """Read an ensemble written by :meth:`save`; with ``target_env``, check that it was made for its spaces."""
        return cls.from_payload(_read_payload(path), path, target_env, device)

    @classmethod
    def from_payload(cls, payload: dict[str, Any], path: str | Path, target_env: gym.Env | None = None,
                     device: str = "cpu") -> EnsembleMaps:
        """An ensemble from what :meth:`save` wrote (``path``: where it was read, for errors)."""
        if (payload.get("format"), payload.get("version")) != (ENSEMBLE_FORMAT, ENSEMBLE_VERSION):
            raise CheckpointError(f"{path} is not a morphtransfer EnsembleMaps checkpoint this version reads "
                                  f"(found {(payload.get('format'), payload.get('version'))})")
        members = [TransferMaps.from_payload(m, f"{path} (member {k})", target_env, device) for k, m in enumerate(payload["members"])]
        try:
            return cls(members, transfer_config_from_dict(payload["config"]), payload["combine"], payload.get("selection"),
                       payload.get("chosen"))
        except (KeyError, ValueError) as exc:
            raise CheckpointError(f"{path}: not a consistent ensemble ({exc})") from exc


def load_maps(path: str | Path, target_env: gym.Env | None = None, device: str = "cpu") -> TransferMaps | EnsembleMaps:
    """The maps saved at ``path``, a :class:`TransferMaps` or an :class:`EnsembleMaps`, whichever the file holds."""
    payload = _read_payload(path)
    kind = EnsembleMaps if payload.get("format") == ENSEMBLE_FORMAT else TransferMaps
    return kind.from_payload(payload, path, target_env, device)


def _read_payload(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"transfer checkpoint not found: {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:
        raise CheckpointError(f"{path} is not a readable morphtransfer checkpoint: corrupt, truncated or not written by "
                              f"morphtransfer ({type(exc).__name__}: {_load_failure(exc)})") from exc
    if not isinstance(payload, dict):
        raise CheckpointError(f"{path} is not a morphtransfer checkpoint (found {type(payload).__name__})")
    return payload


def _load_failure(exc: Exception) -> str:
    """The reason in a ``torch.load`` error, without torch's advice to retry with ``weights_only=False``.

    That advice would run arbitrary code from a file of unknown origin; the unpickler's own reason
    sits between "WeightsUnpickler error:" and the pointer to the documentation.
    """
    text = str(exc)
    if "WeightsUnpickler error:" in text:
        text = text.split("WeightsUnpickler error:", 1)[1].split("Check the documentation", 1)[0]
    return " ".join(text.split())


def _save_payload(payload: dict[str, Any], path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    torch.save(payload, tmp)
    tmp.replace(path)  # an interrupted save never clobbers an older file
    return path


def _member_batch(values: np.ndarray, device: torch.device) -> torch.Tensor:
    """``[..., dim]`` as the ``[1, batch, dim]`` a one-member model maps."""
    return torch.as_tensor(values.reshape(1, -1, values.shape[-1]), device=device)


def build_model(config: TransferConfig, source_spaces: tuple[gym.spaces.Box, gym.spaces.Box],
                target_spaces: tuple[gym.spaces.Box, gym.spaces.Box], seeds: Sequence[int],
                action_priors: Sequence[ActionPriorConfig] | None = None) -> TransferModel:
    """The networks of ``config.method`` for these spaces, one member per seed (with its own action prior, if given).

    The shared state entries (``config.shared_state``) are checked against the spaces here; their copies are set
    with the normalisers (:meth:`TransferModel.set_shared_state`), which the data give.
    """
    (obs, act), (tobs, tact) = source_spaces, target_spaces
    config.shared_state.check_dims(obs.shape[0], tobs.shape[0])
    return get_method(config.method).build(obs.shape[0], act.low, act.high, tobs.shape[0], tact.low, tact.high, config.nets,
                                           action_prior=list(action_priors) if action_priors else config.action_prior,
                                           seeds=list(seeds))


def check_target_env(env: gym.Env, target_spaces: tuple[gym.spaces.Box, gym.spaces.Box], made_for: str,
                     error: type[Exception] = ValueError) -> None:
    """Raise ``error`` unless ``env`` has the target's obs/action dims."""
    obs_dim, act_dim = target_spaces[0].shape[0], target_spaces[1].shape[0]
    if not isinstance(env.observation_space, gym.spaces.Box) or not isinstance(env.action_space, gym.spaces.Box):
        raise error(f"{made_for} (Box spaces), but the given env has {env.observation_space} / {env.action_space}")
    got = (env.observation_space.shape[0], env.action_space.shape[0])
    if got != (obs_dim, act_dim):
        env_id = env.spec.id if env.spec else type(env.unwrapped).__name__
        raise error(f"{made_for} with obs/action dims {obs_dim}/{act_dim}, but the given target env {env_id} has {got[0]}/{got[1]}")


def resolve_config(config: TransferConfig | str | Path | Mapping[str, Any] | None, method: str | None = None,
                   seed: int | None = None) -> TransferConfig:
    """The run's config: ``config`` (an object, a pair name or YAML path, a dict over the
    defaults, or ``None`` for the defaults) with ``method`` and ``seed`` where given.

    Arguments left as ``None`` take the config's value; given ones are checked as the
    config's own fields are.
    """
    if config is None:
        config = TransferConfig()
    elif isinstance(config, (str, Path)):
        config = load_transfer_config(str(config))
    elif isinstance(config, Mapping):
        config = transfer_config_from_dict(dict(config))
    elif not isinstance(config, TransferConfig):
        raise TypeError(f"config must be a TransferConfig, a pair name, a YAML path, a dict or None; got {type(config).__name__}")
    changes = {k: v for k, v in (("method", method), ("seed", seed)) if v is not None}
    return dataclasses.replace(config, **changes) if changes else config


def fit(
    source: DomainLike,
    target: DomainLike,
    method: str | None = None,
    config: TransferConfig | str | Path | Mapping[str, Any] | None = None,
    seed: int | None = None,
    *,
    policy: Any = None,
    init: TransferMaps | None = None,
    progress: bool = True,
    device: str = "cpu",
) -> tuple[TransferMaps | EnsembleMaps, FitReport]:
    """Learn the maps between two robots from unpaired data.

    Args:
        source, target: each an env ID, env instance, env factory, ``Transitions``,
            ``.npz`` path or Minari dataset (:func:`morphtransfer.domains.as_domain`).
            Data is collected from envs as ``config.data`` says.
        method: a key of :data:`morphtransfer.methods.METHODS` (``None``: the config's).
        config: a :class:`TransferConfig`, a pair name or YAML path, a dict of values
            over the defaults (e.g. ``{"method": "ecc-prior", "action_prior": {...}}``),
            or ``None`` for the defaults, which size every network from the spaces.
        seed: run seed of data, initialisation and sampling (``None``: the config's).
        policy: a source policy with ``predict``; the selection criteria ``"realism"``
            (reward-free; needs both envs) and ``"target-return"`` (the oracle; needs the
            target env) run it, and ``ecc-prior`` without an
            ``action_prior`` on robots that are not MuJoCo models uses it to discover one.
        init: start from (a copy of) these maps and their normalisers instead of a
            fresh initialisation; ``init`` itself is never changed.
        progress: progress bars and throughput lines.
        device: torch device of the networks.

    Every check that can be made before collecting data is made first: the config's
    values, the method and its action prior against the robots' dims, the spaces.
    :func:`fit_seeds` trains several seeds at once. With ``config.ensemble.members`` K > 1
    the maps are an :class:`EnsembleMaps` of K members fitted together, and the report
    holds each member's in ``report.members``.
    """
    config = resolve_config(config, method, seed)
    return fit_seeds(source, target, [config.seed], config=config, policy=policy, init=init, progress=progress, device=device)[0]


def fit_seeds(
    source: DomainLike | Sequence[DomainLike],
    target: DomainLike | Sequence[DomainLike],
    seeds: Sequence[int],
    method: str | None = None,
    config: TransferConfig | str | Path | Mapping[str, Any] | None = None,
    *,
    policy: Any = None,
    init: TransferMaps | None = None,
    progress: bool = True,
    device: str = "cpu",
) -> list[tuple[TransferMaps | EnsembleMaps, FitReport]]:
    """:func:`fit` for several seeds at once, as one batched set of networks.

    Each seed is a member with what a fit with that seed alone has: its own data
    (collected with its own seeds from envs; shared where one dataset is given; a
    sequence of domains gives each seed its own), its own
    initialisation, sampling and noise streams, and its own selection. The losses are
    summed over members, so gradients stay separate: a member's maps do not depend on
    which other seeds ran with it (up to the rounding of batched kernels). Returns one
    ``(TransferMaps, FitReport)`` per seed, in order; each saves and loads as a
    single-seed model. With ``config.ensemble.members`` K > 1, each seed is an
    :class:`EnsembleMaps` of K members (``config.ensemble.member_seeds``), all the
    seeds' members in one batched fit; a sequence of domains then gives one a seed
    (shared by its members) or one a member (K a seed, seed by seed).
    """
    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds must be distinct and at least one, got {seeds}")
    base = resolve_config(config, method)
    k = base.ensemble.members
    if k == 1:
        return fit_members(source, target, [dataclasses.replace(base, seed=s) for s in seeds], policy=policy, init=init,
                           progress=progress, device=device)
    if init is not None:
        raise ValueError(f"init maps start one fit; ensemble.members={k} makes {k}")
    pick_envs = None
    if base.ensemble.pick != "none":  # checked before any data is collected
        if policy is None:
            raise ValueError(f"ensemble.pick={base.ensemble.pick!r} runs the source policy through the candidates; give fit(policy=...)")
        first = {role: as_domain(d[0] if isinstance(d, (list, tuple)) else d, role) for d, role in ((source, "source"), (target, "target"))}
        pick_envs = (first["source"].make_env("source"), first["target"].make_env("target"))  # made now: data alone fails here
    # every member of every ensemble in one batched fit; a member is a single fit of its own seed (distinct for distinct run seeds)
    member_configs = [c for s in seeds for c in ensemble_member_configs(dataclasses.replace(base, seed=s))]
    # a table's held motors are blended after the pick, as after the checkpoint selection: both choose under the held table
    blend = pick_envs is not None and _blends_held_motors(base)
    fitted = fit_members(_repeat_each(source, "source", len(seeds), k), _repeat_each(target, "target", len(seeds), k),
                         member_configs, policy=policy, progress=progress, device=device, blend_held_motors=not blend)
    # the run seeds' configs differ in their seed alone, so one scorer (and one rollout of the source policy) serves all
    score = realism_scorer(base, policy, *pick_envs) if pick_envs is not None else None
    out = []
    for i, s in enumerate(seeds):
        group = fitted[i * k:(i + 1) * k]
        reports = [r for _, r in group]
        report = FitReport(throughput=reports[0].throughput, members=reports)
        ensemble = EnsembleMaps([m for m, _ in group], dataclasses.replace(base, seed=s))
        if score is not None:
            ensemble = _pick_member(ensemble, score)
        if blend:
            from morphtransfer.pairing import blend_held

            members = []
            for m, r in group:
                blended, r.action_prior["blend"] = blend_held(m, policy, pick_envs, progress)
                members.append(blended)
            ensemble = EnsembleMaps(members, ensemble.config, ensemble.combine, ensemble.selection, ensemble.chosen)
        out.append((ensemble, report))
    return out


def _blends_held_motors(config: TransferConfig) -> bool:
    """Whether a fit with ``config`` drives its table's held motors by a blend after the fit (``action_prior.held_blend``,
    or ``held_motors: blend``'s search; only where the action maps are the table)."""
    prior = config.action_prior
    return bool(prior.held_blend or prior.held_motors == "blend") and get_method(config.method).table_actions


def _repeat_each(domain: DomainLike | Sequence[DomainLike], role: str, seeds: int, times: int) -> DomainLike | Sequence[DomainLike]:
    """Domains for every member of ``seeds`` ensembles of ``times``: a sequence of one a seed gives it to each of the
    seed's members; a sequence of one a member (seed by seed) is kept."""
    if isinstance(domain, (list, tuple)):
        if len(domain) == seeds * times:
            return list(domain)
        if len(domain) != seeds:
            raise ValueError(f"{len(domain)} {role} domains given for {seeds} seeds of {times} members: "
                             f"give one a seed or one a member")
        return [d for d in domain for _ in range(times)]
    return domain


def fit_members(
    source: DomainLike | Sequence[DomainLike],
    target: DomainLike | Sequence[DomainLike],
    configs: Sequence[TransferConfig],
    *,
    policy: Any = None,
    init: TransferMaps | None = None,
    progress: bool = True,
    device: str = "cpu",
    blend_held_motors: bool = True,
) -> list[tuple[TransferMaps, FitReport]]:
    """Members of one batched fit that differ in their seed and their action prior, and in nothing else.

    :func:`fit_seeds` is this with one config per seed; candidate joint pairings side by
    side are this with one ``action_prior`` per member (the same seed: the same data,
    initialisation and sampling, so that the pairing is all that differs). A member
    without an ``action_prior`` whose method needs one gets the pairing derived from
    the robots' MuJoCo models. Returns one ``(TransferMaps, FitReport)`` per config.
    ``blend_held_motors=False`` leaves the held motors of a table that asks for a blend held
    (checked all the same), for a caller that blends them after choices of its own.
    """
    configs = list(configs)
    if not configs:
        raise ValueError("fit_members needs at least one config")
    check_members_differ_only_in_seed_and_prior(configs)  # before any data is collected
    seeds = [c.seed for c in configs]
    sources, targets = _per_member(source, "source", len(configs)), _per_member(target, "target", len(configs))
    src, tgt = sources[0], targets[0]
    configs, shared_found = _with_shared_state(configs, src, tgt)
    priors = _with_action_priors(configs, sources, targets, policy, progress, device)
    configs = [c for c, _, _ in priors]
    if init is None and all(fitted is not None for _, _, fitted in priors):
        # discovery already fitted each config (same seed, data and prior) as one of its candidates
        for _, found, (_, report) in priors:
            report.action_prior, report.shared_state = dict(found), dict(shared_found)
        return [fitted for _, _, fitted in priors]
    base = configs[0]
    if base.rounds.rounds and policy is None:
        raise ValueError(f"rounds.rounds={base.rounds.rounds}: policy-data rounds run the source policy; give fit(policy=...)")
    scoring_env = source_env = None
    rollout_criteria = [c for c in base.selection.computed if c in ROLLOUT_CRITERIA]
    if rollout_criteria:
        if policy is None:
            raise ValueError(f"selection criterion {rollout_criteria[0]!r} needs fit(policy=...)")
        scoring_env = tgt.make_env("target")  # made now: a target of data alone fails before any collection
        source_env = src.make_env("source") if set(REALISM_CRITERIA) & set(rollout_criteria) else None
    # a table's held motors blended after the fit (action_prior.held_blend, or held_motors: blend's search)
    prior0 = base.action_prior
    blending = _blends_held_motors(base)
    blend_envs = None
    if blending:
        from morphtransfer.pairing import check_held_blend

        if prior0.held_motors == "blend" and policy is None:
            raise ValueError("action_prior.held_motors='blend' runs the source policy through each blend; give fit(policy=...)")
        for c in configs:  # a table with nothing to blend, rows that do not fit it, or too many blends fail before any data
            check_held_blend(c.action_prior, src.action_space.shape[0])
        if prior0.held_motors == "blend" and blend_held_motors:
            blend_envs = (src.make_env("source"), tgt.make_env("target"))  # made now: data alone fails before any collection
    spaces = ((src.observation_space, src.action_space), (tgt.observation_space, tgt.action_space))
    if init is not None:
        if len(seeds) != 1:
            raise ValueError("init maps start one fit; give one seed")
        _check_init(init, spaces)
    # Built before any data is collected: an unknown method or a prior that does not fit the dims fails here.
    # init's modules are copied themselves: they may be fixed, hand-made ones.
    priors_of_members = [c.action_prior for c in configs]
    model = copy.deepcopy(init.model) if init is not None else build_model(base, *spaces, seeds, priors_of_members).to(device)
    if init is not None:
        method = get_method(base.method)
        method.check_model(model, init.config.method)
        if method.needs_action_prior:  # the pairing is config, not learned state: this fit's config gives it
            method.check_action_priors(priors_of_members)
            model.set_action_prior(priors_of_members[0])

    d = base.data
    kw = dict(workers=d.workers, max_episode_steps=d.max_episode_steps, std_floor=d.std_floor, progress=progress)
    # Each dataset is split into train and held-out episodes as it comes, and let go once no later member shares it
    # (members with the same domain and seed share one), array by array as its last split copies it: a large fit
    # holds its data about once, not twice. The policy-data rounds refine on the whole datasets, so they keep them.
    keep_whole = bool(base.rounds.rounds)
    wanted = [tuple(zip((src_k, tgt_k), dataset_seeds(c))) for c, src_k, tgt_k in zip(configs, sources, targets)]
    uses = Counter((id(domain), seed) for member in wanted for domain, seed in member)
    collected: dict[tuple[int, int], Transitions] = {}

    def transitions(domain: Domain, seed: int) -> tuple[Transitions, bool]:
        """A dataset, and whether this is its last use (then nothing else holds it: a dataset the caller gave is
        theirs)."""
        key = (id(domain), seed)
        if key not in collected:
            collected[key] = domain.transitions(d.episodes, seed, **kw)
        uses[key] -= 1
        done = not uses[key] and not keep_whole
        return (collected.pop(key) if done else collected[key]), done and domain.data is None

    splits: list[tuple[tuple[Transitions, Transitions], ...]] = []  # member k's ((source train, held-out), (target ...))
    normalizers: list[tuple[Normalizer, ...]] = []
    whole: list[tuple[Transitions | None, ...]] = []  # for the rounds alone
    init_normalizers = (None, None) if init is None else (init.source_normalizer, init.target_normalizer)
    for c, member in zip(configs, wanted):
        split_k, norm_k, whole_k = [], [], []
        for (domain, seed), role, space, split_seed, init_norm in zip(member, ("source", "target"), spaces, (c.seed, c.seed + 1),
                                                                       init_normalizers):
            data_k, last_use = transitions(domain, seed)
            data_k.check_spaces(*space, role)
            if init_norm is not None:  # the init's networks work in the init's normalised units
                data_k = dataclasses.replace(data_k, normalizer=init_norm)
            split_k.append(data_k.split(d.holdout_fraction, seed=split_seed, consume=last_use))
            norm_k.append(data_k.normalizer)
            whole_k.append(data_k if keep_whole else None)
            del data_k  # before the next dataset is read
        splits.append(tuple(split_k))
        normalizers.append(tuple(norm_k))
        whole.append(tuple(whole_k))

    model.set_shared_state(base.shared_state, [s for s, _ in normalizers], [t for _, t in normalizers])

    def maps_of(k: int, member: TransferModel) -> TransferMaps:
        return TransferMaps(member, configs[k], *spaces, *normalizers[k], names=(src.name, tgt.name))

    def members() -> list[TransferMaps]:
        return [maps_of(k, model if len(seeds) == 1 else model.member(k)) for k in range(len(seeds))]

    scorers = _rollout_scorers(rollout_criteria, base, policy, scoring_env, source_env, tgt, maps_of)
    try:
        reports = fit_maps(model, get_method(base.method), configs, [s[0][0] for s in splits], [s[1][0] for s in splits],
                           [s[0][1] for s in splits], [s[1][1] for s in splits], scorers=scorers, progress=progress)
    except TrainingDivergedError as exc:
        restored = members()  # restored to their last finite state
        exc.maps = restored[0] if len(restored) == 1 else restored
        raise
    out = []
    for k, (maps, report, (_, found, _)) in enumerate(zip(members(), reports, priors)):
        maps.selection = dict(report.selection)
        report.action_prior, report.shared_state = dict(found), dict(shared_found)
        if base.rounds.rounds:
            from morphtransfer.rounds import refine

            maps, report.rounds = refine(maps, sources[k], targets[k], *whole[k], policy, configs[k], progress)
            maps.selection = dict(report.rounds[-1]["selection"])
        if blending and blend_held_motors:
            from morphtransfer.pairing import blend_held

            maps, report.action_prior["blend"] = blend_held(maps, policy, blend_envs, progress)
        out.append((maps, report))
    return out


def recorded_choice(maps: TransferMaps, report: FitReport, criterion: str) -> TransferMaps:
    """The maps that ``criterion``, one of the fit's ``selection.record``, would have chosen.

    A fit scores every checkpoint by each recorded criterion too and keeps the best
    checkpoint of each (:attr:`FitReport.recorded_states`), so one fit answers for several
    criteria: the checkpoint chosen here is the one a fit with ``selection.criterion:
    <criterion>`` would choose whenever scoring draws nothing from the training streams (no
    criterion changes what is trained; :meth:`morphtransfer.methods.Method.selection_draws_noise`).
    ``maps`` and ``report`` are one member's pair from :func:`fit`, :func:`fit_seeds` or
    :func:`fit_members`; they are not changed.
    """
    if report.rounds:
        raise ValueError("the recorded criteria chose among the fit's checkpoints, before its policy-data rounds refined the maps")
    if criterion not in report.recorded_states:
        recorded = sorted(report.recorded_states) or "none"
        raise ValueError(f"criterion {criterion!r} was not recorded by this fit (recorded: {recorded}); "
                         "set selection.record to score it at every checkpoint")
    model = copy.deepcopy(maps.model)
    model.load_state_dict(report.recorded_states[criterion])
    sel = maps.config.selection
    others = [c for c in sel.scored if c != criterion]
    config = dataclasses.replace(maps.config, selection=dataclasses.replace(sel, criterion=criterion, record=others))
    return TransferMaps(model, config, (maps.observation_space, maps.action_space), (maps.target_observation_space, maps.target_action_space),
                        maps.source_normalizer, maps.target_normalizer, selection=report.selection["recorded_best"][criterion],
                        names=(maps.source_name, maps.target_name))


def _rollout_scorers(criteria: Sequence[str], config: TransferConfig, policy: Any, target_env: Any, source_env: Any,
                     target: Domain, maps_of: Callable[[int, TransferModel], TransferMaps]
                     ) -> dict[str, Callable[[int, TransferModel], float]]:
    """The selection scores that run the transferred ``policy`` in the target, lower is better.

    ``"target-return"``: the negated mean return (an oracle: reads target rewards);
    ``"realism"`` / ``"realism-nearest"``: :func:`realism_scorer`'s distance of the translated states
    from the source policy's own (no reward read); ``"effect-realism"``: on the same rollout,
    :func:`~morphtransfer.pairing.effect_realism` (no reward read); ``"closed-loop"``: the closed-loop
    effect error on the same episodes (no reward read). All use episodes the evaluation never does.
    """
    from morphtransfer.evaluation import evaluate_transfer
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    sel, rollout_seed = config.selection, rollout_seed_of(config)
    scorers: dict[str, Callable[[int, TransferModel], float]] = {}
    if "target-return" in criteria:
        make_env = target.env_factory()
        num_envs = config.eval.num_envs if make_env else 1

        def negated_return(k: int, member: TransferModel) -> float:
            scored = CrossDomainTransferWrapper(target_env, maps_of(k, member))  # the maps being trained, seen by the policy
            return -evaluate_transfer(scored, policy, episodes=sel.target_return_episodes, seed=rollout_seed, progress=False,
                                      num_envs=num_envs, make_env=make_env)["return_mean"]

        scorers["target-return"] = negated_return
    realism_names = [name for name in REALISM_CRITERIA if name in criteria]
    if realism_names:
        realism_of = _realism_scores(config, policy, source_env, target_env, realism_names)
        last: dict[str, Any] = {}  # the scores of the last maps scored: the realism criteria share one rollout per checkpoint

        def realism(name: str) -> Callable[[int, TransferModel], float]:
            def score(k: int, member: TransferModel) -> float:
                key = (k, _parameters_digest(member))
                if last.get("key") != key:
                    last.update(key=key, scores=realism_of(maps_of(k, member)))
                return last["scores"][name]
            return score

        scorers.update({name: realism(name) for name in realism_names})
    if "closed-loop" in criteria:
        from morphtransfer.pairing import closed_loop_effect_error

        def closed_loop(k: int, member: TransferModel) -> float:  # no reward is read
            return closed_loop_effect_error(maps_of(k, member), target_env, policy, sel.realism_episodes, rollout_seed)

        scorers["closed-loop"] = closed_loop
    return scorers


def rollout_seed_of(config: TransferConfig) -> int:
    """The first episode seed of the rollout scores: apart from the evaluation's, the same for every seed and member."""
    return config.eval.seed + 7919


def realism_scorer(config: TransferConfig, policy: Any, source_env: gym.Env, target_env: gym.Env,
                   criterion: str = "realism") -> Callable[[Any], float]:
    """``maps -> score``: the state realism of ``maps``' translated states (lower is better; no reward is read).

    The source policy runs once in ``source_env`` for its own states, then through each
    scored maps in ``target_env`` (:class:`~morphtransfer.wrapper.CrossDomainTransferWrapper`),
    ``config.selection.realism_episodes`` episodes from the same seeds, so that scores of
    different maps compare; ``selection.realism_drop`` is left out. ``criterion`` names the
    distance (:data:`~morphtransfer.evaluation.REALISM_MEASURES`): ``"realism"``, per-dim
    moments (:func:`~morphtransfer.evaluation.state_realism`), or ``"realism-nearest"``,
    state by state (:func:`~morphtransfer.evaluation.nearest_state_realism`); ``"effect-realism"``
    reads the same rollouts' transitions against the source policy's own
    (:func:`~morphtransfer.pairing.effect_realism`).
    """
    scores_of = _realism_scores(config, policy, source_env, target_env, [criterion])
    return lambda maps: scores_of(maps)[criterion]


def _realism_scores(config: TransferConfig, policy: Any, source_env: gym.Env, target_env: gym.Env,
                    criteria: Sequence[str]) -> Callable[[Any], dict[str, float]]:
    """``maps -> {criterion: score}``: :func:`realism_scorer` for several of :data:`REALISM_CRITERIA`, from one rollout
    of each maps."""
    from morphtransfer.evaluation import REALISM_MEASURES, source_reference_episodes, visited_episodes
    from morphtransfer.pairing import effect_realism
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    for criterion in criteria:
        if criterion not in REALISM_CRITERIA:
            raise ValueError(f"realism criterion {criterion!r} is not one of {list(REALISM_CRITERIA)}")
    sel, seed = config.selection, rollout_seed_of(config)
    # once: what translations should look like
    home = source_reference_episodes(source_env, policy, sel.realism_episodes, seed, sel.realism_reference)
    source_states = np.concatenate(home)

    def scores(maps: Any) -> dict[str, float]:
        episodes = [e.states for e in visited_episodes(CrossDomainTransferWrapper(target_env, maps), policy, sel.realism_episodes, seed)]
        translated = np.concatenate(episodes)
        out = {c: REALISM_MEASURES[c](translated, source_states, drop=sel.realism_drop or None) for c in criteria if c in REALISM_MEASURES}
        if "effect-realism" in criteria:
            out["effect-realism"] = effect_realism(maps, policy, episodes, home)
        return out

    return scores


def _parameters_digest(module: torch.nn.Module) -> bytes:
    """A digest of every tensor of ``module``'s state: equal digests, equal maps (rollouts of them are deterministic)."""
    digest = hashlib.blake2b(digest_size=16)
    for name, tensor in module.state_dict().items():
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().reshape(-1).contiguous().view(torch.uint8).numpy().tobytes())
    return digest.digest()


def pick_by_realism(ensemble: EnsembleMaps, policy: Any, source_env: gym.Env, target_env: gym.Env) -> EnsembleMaps:
    """The ensemble with the one member that state realism ranks first acting alone.

    Each member is scored by :func:`realism_scorer` with the ensemble's config (the same
    episodes for each; no reward is read), and the lowest acts. The combine is scored too
    and recorded, but is not a candidate: the median of several translations scores as
    realistic as the best member's even where it does worse (results/ensembles/), so the
    score compares members with members. Returns a new :class:`EnsembleMaps` of the same
    members with :attr:`~EnsembleMaps.chosen` set and the scores under
    ``selection["ensemble"]["pick"]``; ``ensemble`` is not changed.
    """
    return _pick_member(ensemble, realism_scorer(ensemble.config, policy, source_env, target_env))


def _pick_member(ensemble: EnsembleMaps, score: Callable[[Any], float]) -> EnsembleMaps:
    """:func:`pick_by_realism` with its scorer given (one scorer serves every ensemble of a fit: the source policy's
    own states are rolled out once)."""
    alone = [score(m) for m in ensemble.members]
    if not np.isfinite(alone).any():
        raise ValueError(f"ensemble.pick: no member's realism score is finite ({alone}); their translations are not numbers")
    chosen = int(np.argmin(np.where(np.isfinite(alone), alone, np.inf)))  # a member whose rollouts went non-finite is never picked
    selection = copy.deepcopy(ensemble.selection)
    selection.setdefault("ensemble", {})["pick"] = {
        "by": "realism", "member_scores": alone, "chosen": f"member {ensemble.members[chosen].config.seed}",
        "combine_score": score(EnsembleMaps(ensemble.members, ensemble.config, ensemble.combine))}
    return EnsembleMaps(ensemble.members, ensemble.config, ensemble.combine, selection, chosen)


Fitted = tuple["TransferMaps", FitReport]


def _with_shared_state(configs: list[TransferConfig], source: Domain, target: Domain) -> tuple[list[TransferConfig], dict[str, Any]]:
    """The configs with the shared state entries read off the envs where ``shared_state.derive`` asks, and how they were found.

    The members of one fit share their config's ``shared_state``, so the entries are read once.
    """
    shared = configs[0].shared_state
    if shared.derive == "none":
        return configs, ({"found_by": "given in the config", "source": shared.source, "target": shared.target}
                         if shared.source else {})
    from morphtransfer.shared_state import derive_shared_state

    def data_alone(role: str, domain: Domain) -> str:
        return (f"shared_state.derive: {shared.derive!r} reads the shared entries off the robots' envs, and the {role} domain "
                f"is data alone ({domain.name}): give shared_state.source and shared_state.target")

    with _robot_envs(source, target, data_alone) as robots:
        derived = derive_shared_state(*robots, bodies=shared.derive == "root+bodies")
    return [dataclasses.replace(c, shared_state=derived.prior) for c in configs], derived.as_dict()


def _with_action_priors(configs: list[TransferConfig], sources: list[Domain], targets: list[Domain], policy: Any = None,
                        progress: bool = True, device: str = "cpu") -> list[tuple[TransferConfig, dict[str, Any], Fitted | None]]:
    """Each config with the action prior its method needs, how it was found, and the config's fit if finding it made one.

    Given in the config; else derived once from the robots' MuJoCo models (the motors the
    models leave open then discovered per config, as ``action_prior.open_motors`` says);
    else, with a source ``policy``, discovered per config
    (:func:`morphtransfer.pairing.discover_action_prior`). Discovery fits every candidate
    pairing with the config's seed and domains: the chosen one's fit is that of the config
    itself.
    """
    if not get_method(configs[0].method).needs_action_prior:
        return [(c, {}, None) for c in configs]
    from morphtransfer.pairing import discover_action_prior, open_candidates

    derived: Any = False  # the models' pairing, read once: the same for every seed (None: the robots have no models)
    out = []
    for c, source, target in zip(configs, sources, targets):
        if c.action_prior.given:
            out.append((c, {"found_by": "given in the config"}, None))
            continue
        if derived is False:
            derived = _model_pairing(c, source, target, policy)
        candidates = None
        if derived is not None:
            kept = _why_open_motors_copy_the_nearest(c.action_prior.open_motors, derived, policy) if derived.open_motors else ""
            if kept is not None:
                how = {**derived.as_dict(), **({"open_motors": kept} if kept else {})}
                out.append((dataclasses.replace(c, action_prior=derived.prior), how, None))
                continue
            candidates = open_candidates(derived)
        found, members = discover_action_prior(source, target, policy, config=c, candidates=candidates, progress=progress,
                                               device=device)
        how = found.as_dict()
        if derived is not None:
            how = {**how, "found_by": f"derived from the MuJoCo models, open motors {derived.open_motors} discovered: "
                                      + how["found_by"], "report": derived.as_dict()["report"]}
        config = dataclasses.replace(c, action_prior=found.prior)
        fitted = members[found.chosen]
        out.append((config, how, fitted if fitted[0].config == config else None))  # reused where it is the same run
    return out


def _why_open_motors_copy_the_nearest(mode: str, derived: Any, policy: Any) -> str | None:
    """Why the motors a derived pairing leaves open copy the nearest motor (``None``: they are to be discovered)."""
    from morphtransfer.pairing import AUTO_DISCOVER_LIMIT, open_candidate_count

    if mode == "discover" and policy is None:
        raise ValueError("action_prior.open_motors='discover' fits a candidate for each copy of the open target motors "
                         f"{derived.open_motors} and picks one by rollouts of the source policy: give fit(policy=...)")
    count = open_candidate_count(derived)
    if mode == "nearest":
        why = "action_prior.open_motors: nearest"
    elif mode == "auto" and policy is None:
        why = "no source policy to discover them with"
    elif mode == "auto" and count > AUTO_DISCOVER_LIMIT:
        why = f"{count} candidates, over auto's {AUTO_DISCOVER_LIMIT} (action_prior.open_motors: discover fits them)"
    else:
        return None
    return f"{derived.open_motors} copy the nearest motor: {why}"


def _model_pairing(config: TransferConfig, source: Domain, target: Domain, policy: Any = None) -> Any:
    """The pairing derived from the robots' MuJoCo models; ``None`` where they have none and a ``policy`` can discover it."""
    from morphtransfer.pairing import derive_action_prior, mujoco_model

    def data_alone(role: str, domain: Domain) -> str:
        return (f"method {config.method!r} needs an action prior: none is given, and the {role} domain is data alone "
                f"({domain.name}), so it cannot be derived from the robot's model; give action_prior in the config or the {role} env")

    with _robot_envs(source, target, data_alone) as robots:
        try:
            if policy is not None and not all(mujoco_model(r) is not None for r in robots):
                return None
            return derive_action_prior(*robots)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"method {config.method!r} needs an action prior: none is given, and it cannot be derived ({exc}); "
                             "give action_prior in the config, or a source policy (fit(policy=...)) to discover it") from exc


@contextlib.contextmanager
def _robot_envs(source: Domain, target: Domain, data_alone: Callable[[str, Domain], str]) -> Iterator[list[gym.Env]]:
    """Both domains' envs, to read the robots off; those made here are closed after. A data-only domain raises
    ``ValueError(data_alone(role, domain))`` before any env is made."""
    for role, domain in (("source", source), ("target", target)):
        if domain.env is None:
            raise ValueError(data_alone(role, domain))
    robots = [source.make_env("source"), target.make_env("target")]
    try:
        yield robots
    finally:
        for robot, domain in zip(robots, (source, target)):
            if robot is not domain.env:  # made here, not the caller's instance
                robot.close()


def _per_member(domain: DomainLike | Sequence[DomainLike], role: str, members: int) -> list[Domain]:
    """One domain for every member: a sequence gives each its own (e.g. datasets collected per seed)."""
    if isinstance(domain, (list, tuple)):
        if len(domain) != members:
            raise ValueError(f"{len(domain)} {role} domains given for {members} seeds")
        out = [as_domain(d, role) for d in domain]
        dims = {(d.observation_space.shape, d.action_space.shape) for d in out}
        if len(dims) > 1:
            raise DatasetError(f"the {role} domains of the seeds differ in their spaces: {sorted(dims)}")
        return out
    return [as_domain(domain, role)] * members


def _check_init(init: TransferMaps, spaces: tuple[tuple[gym.spaces.Box, gym.spaces.Box], ...]) -> None:
    have = ((init.observation_space, init.action_space), (init.target_observation_space, init.target_action_space))
    for role, mine, given in zip(("source", "target"), have, spaces):
        check_dims((mine[0].shape[0], mine[1].shape[0]), given, f"the init maps' {role}", f"the {role}")


__all__ = ["CheckpointError", "Domain", "EnsembleMaps", "FunctionMaps", "Maps", "TransferMaps", "Transitions", "fit", "fit_members",
           "fit_seeds", "load_maps", "pick_by_realism", "realism_scorer", "resolve_config"]
