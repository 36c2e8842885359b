"""Unpaired datasets: reproducible collection, the on-disk format, normalisation."""

from __future__ import annotations

import numpy as np
import pytest

from morphtransfer.data import DatasetError, Normalizer, Transitions, collect


def test_same_seed_same_dataset_whatever_the_workers():
    a = collect("MorphTransfer/Swimmer4Link-v0", 4, seed=7, workers=1, max_episode_steps=30, progress=False)
    b = collect("MorphTransfer/Swimmer4Link-v0", 4, seed=7, workers=2, max_episode_steps=30, progress=False)
    c = collect("MorphTransfer/Swimmer4Link-v0", 4, seed=8, workers=1, max_episode_steps=30, progress=False)
    for name in ("obs", "actions", "next_obs", "episode", "terminated"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.obs, c.obs)
    assert len(a) == 120 and a.n_episodes == 4
    # consecutive transitions chain within an episode
    same_episode = a.episode[1:] == a.episode[:-1]
    np.testing.assert_array_equal(a.next_obs[:-1][same_episode], a.obs[1:][same_episode])


def test_save_load_round_trip_with_metadata(tmp_path):
    data = collect("MorphTransfer/Swimmer-v0", 3, seed=1, max_episode_steps=20, progress=False)
    path = data.save(tmp_path / "swimmer")
    assert path.suffix == ".npz"
    loaded = Transitions.load(path)
    for name in ("obs", "actions", "next_obs", "episode", "terminated"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(data, name))
    np.testing.assert_array_equal(loaded.normalizer.mean, data.normalizer.mean)
    assert loaded.meta["env_id"] == "MorphTransfer/Swimmer-v0"
    assert loaded.meta["seed"] == 1 and loaded.meta["episodes"] == 3
    assert {"gymnasium", "mujoco", "torch"} <= set(loaded.meta["versions"])
    assert loaded.meta["action_space"]["shape"] == [2]


def test_corrupt_and_missing_files(tmp_path):
    with pytest.raises(DatasetError, match="not found"):
        Transitions.load(tmp_path / "nope.npz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file at all")
    with pytest.raises(DatasetError, match="not a readable"):
        Transitions.load(bad)
    partial = tmp_path / "partial.npz"
    np.savez(partial, obs=np.zeros((2, 3)))
    with pytest.raises(DatasetError, match="missing"):
        Transitions.load(partial)


def test_normalizer_leaves_constant_dims_unscaled():
    x = np.stack([np.arange(10.0), np.full(10, 3.0)], axis=1)
    norm = Normalizer.fit(x, std_floor=1e-3)
    assert norm.std[1] == 1.0 and norm.mean[1] == 3.0
    assert norm.std[0] == pytest.approx(np.arange(10.0).std())


def test_split_keeps_whole_episodes():
    data = collect("MorphTransfer/Swimmer-v0", 10, seed=0, max_episode_steps=10, progress=False)
    train, held = data.split(0.2, seed=0)
    assert held.n_episodes == 2 and train.n_episodes == 8
    assert not set(np.unique(train.episode)) & set(np.unique(held.episode))
    assert train.normalizer is data.normalizer


def test_consuming_split_gives_the_same_parts_and_lets_the_data_go():
    data = collect("MorphTransfer/Swimmer-v0", 10, seed=0, max_episode_steps=10, progress=False)
    kept = data.split(0.2, seed=3)
    copy = Transitions(*(getattr(data, k).copy() for k in ("obs", "actions", "next_obs", "episode", "terminated")),
                       meta=dict(data.meta), normalizer=data.normalizer)
    consumed = copy.split(0.2, seed=3, consume=True)
    for a, b in zip(kept, consumed):
        for name in ("obs", "actions", "next_obs", "episode", "terminated"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        assert b.normalizer is data.normalizer
    assert len(copy) == 0 and copy.obs.shape == (0, data.obs_dim) and len(copy.terminated) == 0
    # no view of the old arrays stays behind: a view would keep the whole buffer in memory
    assert all(getattr(copy, k).base is None for k in ("obs", "actions", "next_obs", "episode", "terminated"))
    assert len(data) == 100  # a plain split leaves the dataset as it was


def test_unknown_env_id():
    import gymnasium as gym

    with pytest.raises(gym.error.Error, match="Octopus"):
        collect("MorphTransfer/Octopus-v0", 1, progress=False)


def test_runs_with_other_seeds_get_other_data():
    from morphtransfer.config import dataset_seeds
    from tests.helpers import tiny_config

    seeds = {dataset_seeds(tiny_config(f"seed={s}")) for s in range(3)}
    assert len(seeds) == 3 and all(src != tgt for src, tgt in seeds)
    assert dataset_seeds(tiny_config("seed=1")) == dataset_seeds(tiny_config("seed=1"))
