"""Minari, the Farama offline-data format, as a source and a sink of :class:`Transitions`.

Optional: ``pip install "morphtransfer[minari]"`` (Minari with its HDF5 storage). A
Minari dataset with 1-D Box observation and action spaces can be the source or the
target data of a fit, so logs of a real robot need no env; evaluating the transferred
policy still needs the target env.

Episode ``k`` of a dataset becomes the transitions ``(o_t, a_t, o_t+1)`` of its
``observations[:-1]``, ``actions``, ``observations[1:]`` and ``terminations``; the
morphtransfer metadata (seed, episodes, std floor, versions) travels in the dataset's
``description`` as JSON.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from morphtransfer.data import DatasetError, Transitions, box_dict, check_box_spaces

META_PREFIX = "morphtransfer-meta: "


def _minari():
    try:
        import minari
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError('Minari datasets need the optional extra: pip install "morphtransfer[minari]"') from exc
    return minari


def is_minari_dataset(obj: Any) -> bool:
    """Whether ``obj`` is a ``minari.MinariDataset`` (without importing Minari)."""
    return type(obj).__name__ == "MinariDataset" and type(obj).__module__.startswith("minari")


@contextmanager
def _datasets_root(root: str | Path | None) -> Iterator[None]:
    """Minari keeps datasets under ``$MINARI_DATASETS_PATH``; point it at ``root`` for a while."""
    if root is None:
        yield
        return
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(Path(root).resolve())
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def dataset_path(dataset_id: str, root: str | Path | None = None) -> Path:
    """The folder Minari uses for ``dataset_id`` (under ``root`` if given)."""
    with _datasets_root(root):
        from minari.storage.datasets_root_dir import get_dataset_path

        return Path(get_dataset_path(dataset_id))


def to_minari(data: Transitions, dataset_id: str, root: str | Path | None = None, env: Any = None):
    """Write ``data`` as the Minari dataset ``dataset_id`` (under ``root``, or Minari's own root).

    ``env``: an env ID or instance to record as the dataset's env (``None``: spaces only).
    Returns the ``minari.MinariDataset``. Rewards are not collected by morphtransfer and
    are stored as zeros.
    """
    minari = _minari()
    from minari.data_collector.episode_buffer import EpisodeBuffer

    seed = data.meta.get("seed")
    buffers = []
    for k, episode in enumerate(np.unique(data.episode)):
        rows = np.flatnonzero(data.episode == episode)
        obs = np.concatenate([data.obs[rows], data.next_obs[rows[-1:]]])
        terminated = data.terminated[rows]
        truncated = np.zeros_like(terminated)
        truncated[-1] = not terminated[-1]
        buffers.append(EpisodeBuffer(
            id=k, seed=None if seed is None else int(seed) + k, observations=obs, actions=data.actions[rows],
            rewards=np.zeros(len(rows)).tolist(), terminations=terminated.tolist(), truncations=truncated.tolist(), infos={},
        ))
    meta = {key: value for key, value in data.meta.items() if key != "format_version"}
    with _datasets_root(root):
        return minari.create_dataset_from_buffers(
            dataset_id, buffers, env=env, eval_env=env, observation_space=data.observation_space, action_space=data.action_space,
            algorithm_name="uniform random actions", author="morphtransfer", author_email="-", code_permalink="-",
            description=META_PREFIX + json.dumps(meta), data_format="hdf5",
        )


def load_minari(dataset: Any, root: str | Path | None = None):
    """A ``minari.MinariDataset`` from itself, a local dataset ID, or a dataset folder."""
    if is_minari_dataset(dataset):
        return dataset
    minari = _minari()
    path = Path(str(dataset))
    if path.is_dir():
        data_dir = path / "data" if (path / "data").is_dir() else path
        if not (data_dir / "metadata.json").exists():
            raise DatasetError(f"{path} is not a Minari dataset folder (no metadata.json)")
        return minari.MinariDataset(data_dir)
    with _datasets_root(root):
        try:
            return minari.load_dataset(str(dataset))
        except FileNotFoundError as exc:
            raise DatasetError(f"no local Minari dataset {dataset!r}: {exc}") from exc


def from_minari(dataset: Any, root: str | Path | None = None, std_floor: float | None = None) -> Transitions:
    """:class:`Transitions` of a Minari dataset (a ``MinariDataset``, a local ID or a folder)."""
    ds = load_minari(dataset, root)
    name = ds.spec.dataset_id
    check_box_spaces(ds.observation_space, ds.action_space, f"Minari dataset {name!r}")
    obs, actions, next_obs, episode, terminated = [], [], [], [], []
    for k, ep in enumerate(ds.iterate_episodes()):
        o = np.asarray(ep.observations, dtype=np.float32)
        if not np.all(np.isfinite(o)):
            bad = int(np.argwhere(~np.isfinite(o))[0, 0])
            raise DatasetError(f"Minari dataset {name!r}: NaN or infinite observation in episode {ep.id}, step {bad}")
        obs.append(o[:-1])
        next_obs.append(o[1:])
        actions.append(np.asarray(ep.actions, dtype=np.float32))
        terminated.append(np.asarray(ep.terminations, dtype=bool))
        episode.append(np.full(len(ep.actions), k, dtype=np.int32))
    if not obs:
        raise DatasetError(f"Minari dataset {name!r} has no episodes")
    description = ds.storage.metadata.get("description") or ""
    meta: dict[str, Any] = json.loads(description[len(META_PREFIX):]) if description.startswith(META_PREFIX) else {}
    meta.update(minari_dataset=name, observation_space=box_dict(ds.observation_space), action_space=box_dict(ds.action_space))
    if std_floor is not None:
        meta["std_floor"] = std_floor
    return Transitions(np.concatenate(obs), np.concatenate(actions), np.concatenate(next_obs), np.concatenate(episode),
                       np.concatenate(terminated), meta)
