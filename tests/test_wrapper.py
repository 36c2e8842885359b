"""CrossDomainTransferWrapper: Gymnasium/SB3 compliance, save/load, bad input."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.vec_env import DummyVecEnv

from morphtransfer import CheckpointError, CrossDomainTransferWrapper, TrainingDivergedError, fit
from morphtransfer.data import DatasetError
from tests.helpers import SOURCE_ID, TARGET_ID, tiny_config


def test_spaces_are_the_source_spaces(fitted):
    source = gym.make(SOURCE_ID)
    assert fitted.observation_space == source.observation_space
    assert fitted.action_space == source.action_space
    obs, info = fitted.reset(seed=3)
    assert obs.shape == source.observation_space.shape
    assert info["target_obs"].shape == gym.make(TARGET_ID).observation_space.shape
    np.testing.assert_array_equal(info["translated_obs"], obs)
    obs, _, _, _, info = fitted.step(fitted.action_space.sample())
    assert fitted.env.action_space.contains(info["target_action"])


def test_checkers_pass_on_wrapped_env(fitted):
    gym_check_env(fitted, skip_render_check=True)
    sb3_check_env(fitted, warn=True)


@pytest.mark.parametrize("algo", [TD3, SAC, PPO])
def test_sb3_policy_runs_full_episode(fitted, algo):
    policy = algo("MlpPolicy", gym.make(SOURCE_ID), seed=0)
    obs, _ = fitted.reset(seed=0)
    steps, done = 0, False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, _ = fitted.step(action)
        assert np.isfinite(reward)
        steps += 1
        done = terminated or truncated
    assert steps == gym.make(TARGET_ID).spec.max_episode_steps


def test_vectorised_predict(synthetic_data):
    source, target = synthetic_data
    cfg = tiny_config()
    envs = DummyVecEnv([
        lambda: CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, config=cfg, seed=0).fit(source, target, progress=False)
        for _ in range(2)
    ])
    policy = PPO("MlpPolicy", gym.make(SOURCE_ID), seed=0)
    obs = envs.reset()
    assert obs.shape == (2, 4)
    for _ in range(5):
        actions, _ = policy.predict(obs, deterministic=True)
        obs, rewards, dones, infos = envs.step(actions)
    assert rewards.shape == (2,) and "target_obs" in infos[0]


def test_save_load_gives_identical_actions(fitted, tmp_path):
    path = fitted.save(tmp_path / "ecc.pt")
    loaded = CrossDomainTransferWrapper.load(path, gym.make(TARGET_ID))
    obs_a, _ = fitted.reset(seed=11)
    obs_b, _ = loaded.reset(seed=11)
    np.testing.assert_array_equal(obs_a, obs_b)
    rng = np.random.default_rng(0)
    for _ in range(20):
        a = rng.uniform(-1, 1, size=2).astype(np.float32)
        obs_a, _, _, _, info_a = fitted.step(a)
        obs_b, _, _, _, info_b = loaded.step(a)
        np.testing.assert_array_equal(info_a["target_action"], info_b["target_action"])
        np.testing.assert_array_equal(obs_a, obs_b)
    assert loaded.config == fitted.config


def test_load_rejects_other_envs_and_corrupt_files(fitted, tmp_path):
    path = fitted.save(tmp_path / "ecc.pt")
    with pytest.raises(CheckpointError, match="obs/action dims"):
        CrossDomainTransferWrapper.load(path, gym.make("MorphTransfer/Swimmer4Link-v0"))
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(path.read_bytes()[:200])
    with pytest.raises(CheckpointError, match="not a readable"):
        CrossDomainTransferWrapper.load(corrupt, gym.make(TARGET_ID))
    # Bytes that are not a pickle at all: the unpickler's reason, not torch's advice to load unsafely.
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(bytes(range(160, 256)) * 4)
    with pytest.raises(CheckpointError, match="corrupt, truncated or not written by morphtransfer") as raised:
        CrossDomainTransferWrapper.load(garbage, gym.make(TARGET_ID))
    assert "weights_only" not in str(raised.value)
    with pytest.raises(CheckpointError, match="not found"):
        CrossDomainTransferWrapper.load(tmp_path / "missing.pt", gym.make(TARGET_ID))


def test_unfitted_wrapper_says_so():
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, config=tiny_config())
    with pytest.raises(RuntimeError, match="fit"):
        wrapper.reset(seed=0)


def test_unknown_method_lists_known_methods():
    with pytest.raises(ValueError, match="ecc-nosym"):
        CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, method="telepathy", config=tiny_config())


def test_mismatched_data_dims(synthetic_data):
    source, target = synthetic_data
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, config=tiny_config())
    with pytest.raises(DatasetError, match="obs/action dims"):
        wrapper.fit(target, source, progress=False)  # swapped domains


def test_nan_in_data_is_rejected(synthetic_data):
    source, target = synthetic_data
    obs = source.obs.copy()
    obs[5, 1] = np.nan
    bad = dataclasses.replace(source, obs=obs)
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, config=tiny_config())
    with pytest.raises(DatasetError, match="NaN"):
        wrapper.fit(bad, target, progress=False)


def test_diverging_training_stops_and_keeps_saved_checkpoint(fitted, synthetic_data, tmp_path):
    path = fitted.save(tmp_path / "good.pt")
    before = path.read_bytes()
    source, target = synthetic_data
    loaded = CrossDomainTransferWrapper.load(path, gym.make(TARGET_ID))
    state = {k: v.clone() for k, v in loaded.maps.model.state_dict().items()}
    with pytest.raises(TrainingDivergedError, match="non-finite") as err:
        fit(source, target, config=tiny_config("train.lr_maps=1e30", "train.lr_discriminators=1e30"), init=loaded.maps, progress=False)
    assert path.read_bytes() == before
    # the maps it started from are untouched, and the diverged ones were restored to their last finite parameters
    assert all(torch.equal(v, loaded.maps.model.state_dict()[k]) for k, v in state.items())
    restored = CrossDomainTransferWrapper(gym.make(TARGET_ID), err.value.maps)
    obs, _ = restored.reset(seed=0)
    assert np.all(np.isfinite(obs))
    _, _, _, _, info = restored.step(np.zeros(2, dtype=np.float32))
    assert np.all(np.isfinite(info["target_action"]))


def test_committed_checkpoints_of_the_earlier_format_still_load():
    import json
    from pathlib import Path

    run = Path(__file__).resolve().parent.parent / "results" / "swimmer-4link-ecc-prior-l1-seed0"
    assert torch.load(run / "model.pt", weights_only=True)["format"] == "morphtransfer.CrossDomainTransferWrapper"
    env = CrossDomainTransferWrapper.load(run / "model.pt", gym.make("MorphTransfer/Swimmer4Link-v0"))
    assert env.config.method == "ecc-prior" and env.selection["criterion"] == "unpaired"
    assert env.config.eval.num_envs == 1  # its results were evaluated one episode at a time
    from morphtransfer.zoo import load_policy

    policy = load_policy("MorphTransfer/Swimmer-v0")
    obs, _ = env.reset(seed=1000)  # the first evaluation episode of the committed results, its first 50 steps
    for _ in range(50):
        obs, *_ = env.step(policy.predict(obs, deterministic=True)[0])
    assert np.all(np.isfinite(obs)) and json.loads((run / "results.json").read_text())["transfer"]["episodes"] == 10
