"""``CrossDomainTransferWrapper``: the target robot behind the source robot's spaces.

Algorithm 1 of the paper: observe y_t, translate x_t = G(y_t), let the source policy
pick a_t = pi(x_t), translate u_t = H(x_t, a_t) and execute u_t in the target env.
The maps are a separate object (:class:`~morphtransfer.maps.TransferMaps`, or any
:class:`~morphtransfer.maps.Maps`), as SB3 keeps ``VecNormalize``'s statistics apart.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
import torch

from morphtransfer.config import TransferConfig
from morphtransfer.data import check_dims
from morphtransfer.domains import Domain, DomainLike, as_domain, with_env
from morphtransfer.maps import CheckpointError, EnsembleMaps, Maps, TransferMaps, check_target_env, fit, load_maps, resolve_config
from morphtransfer.training import FitReport


class CrossDomainTransferWrapper(gym.Wrapper):
    """A target env seen through the source env's observation and action spaces.

    Two ways to make one::

        env = CrossDomainTransferWrapper(target_env, maps)            # maps from morphtransfer.fit or TransferMaps.load
        env = CrossDomainTransferWrapper(target_env, source_env, config="halfcheetah-3leg").fit(policy=policy)  # in one call

    Args:
        env: the target robot's env.
        maps: a :class:`~morphtransfer.maps.Maps` (learned or hand-made), or the source
            domain (an env ID, instance, factory or dataset: anything
            :func:`morphtransfer.fit` takes), to be fitted by :meth:`fit`.
        method, config, seed: for :meth:`fit` only, as :func:`morphtransfer.fit` takes
            them (``None``: the config's value).
        deterministic_actions: execute the mean of H (default) instead of a sample.
        device: torch device of maps fitted here.

    ``info`` of ``reset``/``step`` also has ``target_obs`` (the raw y),
    ``translated_obs`` (G(y), the observation returned) and, after a step,
    ``target_action`` (the executed u).
    """

    def __init__(
        self,
        env: gym.Env,
        maps: Maps | DomainLike,
        *,
        method: str | None = None,
        config: TransferConfig | str | Mapping[str, Any] | None = None,
        seed: int | None = None,
        deterministic_actions: bool = True,
        device: str = "cpu",
    ):
        super().__init__(env)
        self.deterministic_actions = deterministic_actions
        self.report: FitReport | None = None
        self._x: np.ndarray | None = None
        self._rng = torch.Generator(device="cpu")
        self.maps: Maps | None = None
        if isinstance(maps, Maps):
            if method is not None or config is not None or seed is not None:
                raise ValueError("method, config and seed are for fitting; these maps are already made")
            self._set_maps(maps)
        else:
            self._source = as_domain(maps, "source")
            self._fit_settings = dict(config=resolve_config(config, method, seed), device=device)
            self.observation_space, self.action_space = self._source.observation_space, self._source.action_space

    def _set_maps(self, maps: Maps) -> None:
        check_target_env(self.env, (maps.target_observation_space, maps.target_action_space), "the maps were made for a target")
        self.maps = maps
        self.observation_space, self.action_space = maps.observation_space, maps.action_space

    @property
    def spec(self) -> None:  # type: ignore[override]
        """``None``: no registry spec can recreate the learned maps (like SB3's VecNormalize)."""
        return None

    @property
    def config(self) -> TransferConfig:
        """The config of the maps (or, before :meth:`fit`, the one it will use)."""
        if isinstance(self.maps, (TransferMaps, EnsembleMaps)):
            return self.maps.config
        if self.maps is None:
            return self._fit_settings["config"]
        raise AttributeError("these maps have no config (they were not learned)")

    @property
    def selection(self) -> dict[str, Any]:
        """How the maps were chosen (criterion, whether target rewards were used, step)."""
        return dict(getattr(self.maps, "selection", {}))

    def fit(self, source: DomainLike | None = None, target: DomainLike | None = None, policy: Any = None,
            progress: bool = True) -> CrossDomainTransferWrapper:
        """Fit the maps (see :func:`morphtransfer.fit`); returns self.

        ``source``/``target`` replace the domains the data comes from (e.g. datasets
        collected earlier); by default the source given at construction and this
        wrapper's target env (collected in this process).
        """
        if self.maps is not None and not hasattr(self, "_source"):
            raise RuntimeError("this wrapper was made around given maps; fit new ones with morphtransfer.fit(..., init=maps)")
        source_domain = as_domain(source, "source") if source is not None else self._source
        target_domain = with_env(as_domain(target if target is not None else self.env, "target"), self.env)
        # Given data must fit this wrapper's spaces (its own would otherwise define the maps' spaces).
        _check_dims(source_domain, (self.observation_space, self.action_space), "source")
        _check_dims(target_domain, (self.env.observation_space, self.env.action_space), "target")
        maps, self.report = fit(source_domain, target_domain, policy=policy,
                                progress=progress, config=self._fit_settings["config"], device=self._fit_settings["device"])
        self._set_maps(maps)
        return self

    # ------------------------------------------------------------------ gymnasium API
    def _require_maps(self) -> Maps:
        if self.maps is None:
            raise RuntimeError("CrossDomainTransferWrapper has no maps yet: call .fit() or CrossDomainTransferWrapper.load()")
        return self.maps

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        maps = self._require_maps()
        if seed is not None:
            self._rng.manual_seed(seed)
        y, info = self.env.reset(seed=seed, options=options)
        self._x = maps.translate_observation(y).astype(self.observation_space.dtype)
        return self._x, {**info, "target_obs": y, "translated_obs": self._x}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        maps = self._require_maps()
        if self._x is None:
            raise RuntimeError("call reset() before step()")
        u = maps.translate_action(self._x, action, generator=None if self.deterministic_actions else self._rng)
        y, reward, terminated, truncated, info = self.env.step(u)
        self._x = maps.translate_observation(y).astype(self.observation_space.dtype)
        return self._x, reward, terminated, truncated, {**info, "target_obs": y, "translated_obs": self._x, "target_action": u}

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | Path) -> Path:
        """Save the maps (:meth:`TransferMaps.save` or :meth:`EnsembleMaps.save`)."""
        maps = self._require_maps()
        if not isinstance(maps, (TransferMaps, EnsembleMaps)):
            raise TypeError(f"only learned maps (TransferMaps, EnsembleMaps) can be saved, not {type(maps).__name__}")
        return maps.save(path)

    @classmethod
    def load(cls, path: str | Path, env: gym.Env, device: str = "cpu", deterministic_actions: bool = True) -> CrossDomainTransferWrapper:
        """Saved maps around ``env``, after checking that they were made for its spaces."""
        return cls(env, load_maps(path, env, device=device), deterministic_actions=deterministic_actions)


def _check_dims(domain: Domain, spaces: tuple[gym.Space, gym.Space], role: str) -> None:
    check_dims((domain.observation_space.shape[0], domain.action_space.shape[0]), spaces, f"{role} data", f"the {role} env", domain.name)


__all__ = ["CheckpointError", "CrossDomainTransferWrapper"]
