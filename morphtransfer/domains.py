"""One robot's side of a transfer, from whatever the user has.

A *domain* is given as any of:

* a registered Gymnasium ID (``"MorphTransfer/HalfCheetah-v0"``, ``"Pendulum-v1"``);
* an env instance (collected in this process; never re-made from its spec);
* an env factory: a callable returning a new env (worker processes call it), or the
  string ``"package.module:function"`` naming one (for the command line);
* a :class:`~morphtransfer.data.Transitions` dataset, or the path of a ``.npz`` file;
* a Minari dataset: a ``minari.MinariDataset``, the folder of one, or a local
  dataset ID (optional extra ``[minari]``).

:func:`as_domain` resolves it into a :class:`Domain`: its spaces (known before any
data is collected, so that bad input fails early), its data, and an env where one was
given (evaluation needs it).
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Union

import gymnasium as gym

from morphtransfer.data import EnvLike, Transitions, check_box_spaces, collect, describe_env
from morphtransfer.minari_data import from_minari, is_minari_dataset

#: Anything :func:`as_domain` accepts.
DomainLike = Union[str, Path, gym.Env, Any, Transitions]


@dataclass
class Domain:
    """A robot as the learning sees it: spaces, and where its data and env come from.

    Attributes:
        name: for messages and metadata.
        observation_space, action_space: 1-D Boxes.
        env: an env ID, instance or factory (``None`` for data alone).
        data: a dataset given up front (``None``: collect from ``env``).
        data_file: a dataset file (:meth:`Transitions.save`'s format) read each time the data is asked
            for, so that nothing holds its arrays outside a fit (a bench's cached datasets); used
            where ``data`` is ``None``.
    """

    name: str
    observation_space: gym.spaces.Box
    action_space: gym.spaces.Box
    env: EnvLike | None = None
    data: Transitions | None = None
    data_file: Path | None = None

    def transitions(self, episodes: int, seed: int, workers: int = 1, max_episode_steps: int | None = None,
                    std_floor: float = 1e-3, progress: bool = True) -> Transitions:
        """The given dataset (read from ``data_file`` where that is given), or ``episodes`` random-action episodes
        collected from the env."""
        if self.data is not None:
            return self.data
        if self.data_file is not None:
            return Transitions.load(self.data_file)
        assert self.env is not None
        return collect(self.env, episodes, seed=seed, workers=workers, max_episode_steps=max_episode_steps,
                       std_floor=std_floor, progress=progress)

    def env_factory(self) -> Callable[[], gym.Env] | None:
        """A function making fresh envs of this domain; ``None`` for a given instance (never re-made) or data alone."""
        if self.env is None or isinstance(self.env, gym.Env):
            return None
        return lambda: self.make_env("env")

    def make_env(self, role: str) -> gym.Env:
        """An env of this domain (the instance itself where one was given)."""
        if self.env is None:
            raise ValueError(f"the {role} domain is data alone ({self.name}); this needs its env: pass an env ID, "
                             "instance or factory")
        if isinstance(self.env, str):
            import morphtransfer_envs  # noqa: F401

            return gym.make(self.env)
        return self.env if isinstance(self.env, gym.Env) else self.env()


def _factory_from_string(text: str) -> Any:
    module_name, _, attr = text.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ValueError(f"cannot import {module_name!r} for the env factory {text!r}: {exc}") from exc
    try:
        return getattr(module, attr)
    except AttributeError as exc:
        raise ValueError(f"{module_name!r} has no {attr!r} (env factory {text!r})") from exc


def _from_string(text: str, role: str) -> Domain:
    if text not in gym.registry:
        import morphtransfer_envs  # noqa: F401  (registers the MorphTransfer IDs)
    if text in gym.registry:
        env = gym.make(text)
        try:
            return Domain(text, *check_box_spaces(env.observation_space, env.action_space, f"{role} env {text}"), env=text)
        finally:
            env.close()
    path = Path(text)
    if path.suffix == ".npz":
        return _from_data(Transitions.load(path), role)
    if path.is_dir():
        return _from_data(from_minari(path), role)
    if ":" in text and not path.exists():
        return _from_env(_factory_from_string(text), role)
    try:
        return _from_data(from_minari(text), role)
    except Exception as exc:  # noqa: BLE001 - the message below says what was tried
        raise ValueError(
            f"{role}: {text!r} is not a registered env ID, a .npz dataset, a Minari dataset folder or local ID, "
            f"nor a 'module:factory' ({type(exc).__name__}: {exc})"
        ) from None


def _from_env(env: Any, role: str) -> Domain:
    what = describe_env(env)
    if isinstance(env, gym.Env):
        return Domain(what, *check_box_spaces(env.observation_space, env.action_space, f"{role} env {what}"), env=env)
    probe = env()
    if not isinstance(probe, gym.Env):
        raise TypeError(f"the {role} {what} returned {type(probe).__name__}, not a gymnasium.Env")
    try:
        return Domain(what, *check_box_spaces(probe.observation_space, probe.action_space, f"{role} {what}"), env=env)
    finally:
        probe.close()


def _from_data(data: Transitions, role: str) -> Domain:
    obs_space, act_space = check_box_spaces(data.observation_space, data.action_space, f"{role} data from {data.source_name}")
    return Domain(data.source_name, obs_space, act_space, data=data)


def as_domain(obj: DomainLike, role: str) -> Domain:
    """Resolve an env ID, instance, factory, dataset or Minari dataset (see the module's doc)."""
    if isinstance(obj, Domain):
        return obj
    if isinstance(obj, Transitions):
        return _from_data(obj, role)
    if is_minari_dataset(obj):
        return _from_data(from_minari(obj), role)
    if isinstance(obj, (str, Path)):
        return _from_string(str(obj), role)
    if isinstance(obj, gym.Env) or callable(obj):
        return _from_env(obj, role)
    raise TypeError(f"{role}: expected an env ID, env, env factory, Transitions or Minari dataset, got {type(obj).__name__}")


def with_env(domain: Domain, env: gym.Env | None) -> Domain:
    """``domain``, with ``env`` for evaluation where the domain is data alone."""
    if domain.env is None and env is not None:
        return dataclasses.replace(domain, env=env)
    return domain
