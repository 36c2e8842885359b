"""The MorphTransfer/* envs: registration, dims, checkers, generated bodies."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import morphtransfer_envs
from morphtransfer_envs.generate import REPO_XML_DIR, render, stale_files, write_all
from morphtransfer_envs.morphologies import GENERATORS, STOCK_ASSETS

ALL_IDS = list(morphtransfer_envs.LOCOMOTION_ENVS)

#: Documented (observation, action) dims; see README "Environments".
DIMS = {
    "MorphTransfer/HalfCheetah-v0": (19, 6),
    "MorphTransfer/HalfCheetah3Leg-v0": (25, 9),
    "MorphTransfer/Swimmer-v0": (10, 2),
    "MorphTransfer/Swimmer4Link-v0": (12, 3),
    "MorphTransfer/Ant-v0": (107, 8),
    "MorphTransfer/Ant5Leg-v0": (129, 10),
}

#: Generated file -> (stock file, joints the target must add).
NEW_JOINTS = {
    "half_cheetah_3leg.xml": ("half_cheetah.xml", ["bthigh2", "bshin2", "bfoot2"]),
    "swimmer_4link.xml": ("swimmer.xml", ["motor3_rot"]),
    "ant_5leg.xml": ("ant.xml", ["hip_5", "ankle_5"]),
}


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_checkers_pass(env_id):
    env = gym.make(env_id)
    gym_check_env(env, skip_render_check=True)
    sb3_check_env(env, warn=True)
    env.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_dims_and_1000_step_rollout(env_id):
    env = gym.make(env_id)
    obs_dim, act_dim = DIMS[env_id]
    assert env.observation_space.shape == (obs_dim,)
    assert env.action_space.shape == (act_dim,)
    assert env.spec.max_episode_steps == 1000
    env.action_space.seed(0)
    obs, _ = env.reset(seed=0)
    steps_in_episode = 0
    for _ in range(1000):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        steps_in_episode += 1
        assert obs.shape == (obs_dim,) and np.all(np.isfinite(obs)) and np.isfinite(reward)
        if terminated or truncated:
            obs, _ = env.reset()
            steps_in_episode = 0
    env.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_obs_starts_with_agent_coordinates(env_id):
    env = gym.make(env_id)
    axes = list(morphtransfer_envs.LOCOMOTION_ENVS[env_id]["coordinate_axes"])
    obs, _ = env.reset(seed=1)
    for _ in range(20):
        obs, *_ = env.step(env.action_space.sample())
    torso = env.unwrapped.data.body("torso").xpos
    np.testing.assert_allclose(obs[0:2], torso[axes])
    plain = gym.make(env_id, coordinates=False)
    assert plain.observation_space.shape[0] == env.observation_space.shape[0] - 2
    obs_plain, _ = plain.reset(seed=1)
    obs_full, _ = env.reset(seed=1)
    np.testing.assert_allclose(obs_full[2:], obs_plain)


def test_halfcheetah_episode_is_1000_steps():
    env = gym.make("MorphTransfer/HalfCheetah3Leg-v0")
    env.reset(seed=0)
    steps, terminated, truncated = 0, False, False
    while not (terminated or truncated) and steps < 1001:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        steps += 1
    assert steps == 1000 and truncated and not terminated


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_target_adds_joints_and_actuators(name):
    stock_file, new_joints = NEW_JOINTS[name]
    stock = mujoco.MjModel.from_xml_path(str(STOCK_ASSETS / stock_file))
    target = mujoco.MjModel.from_xml_path(str(REPO_XML_DIR / name))
    assert target.njnt == stock.njnt + len(new_joints)
    assert target.nu == stock.nu + len(new_joints)
    actuated = {target.joint(int(target.actuator_trnid[i, 0])).name for i in range(target.nu)}
    for joint in new_joints:
        assert joint in actuated


def test_cheetah_keeps_total_mass_and_action_order():
    target = mujoco.MjModel.from_xml_path(str(REPO_XML_DIR / "half_cheetah_3leg.xml"))
    assert target.body_mass.sum() == pytest.approx(14.0)
    order = [target.actuator(i).name for i in range(target.nu)]
    assert order == ["bthigh", "bshin", "bfoot", "bthigh2", "bshin2", "bfoot2", "fthigh", "fshin", "ffoot"]
    gears = {target.actuator(i).name: target.actuator_gear[i, 0] for i in range(target.nu)}
    assert (gears["bthigh2"], gears["bshin2"], gears["bfoot2"]) == (120, 90, 60)


@pytest.mark.parametrize(
    "env_id,new_joints",
    [
        ("MorphTransfer/HalfCheetah3Leg-v0", ["bthigh2", "bshin2", "bfoot2"]),
        ("MorphTransfer/Swimmer4Link-v0", ["motor3_rot"]),
        ("MorphTransfer/Ant5Leg-v0", ["hip_5", "ankle_5"]),
    ],
)
def test_new_limb_moves_under_random_actions(env_id, new_joints):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    data = env.unwrapped.data
    trajectory = {j: [data.joint(j).qpos[0]] for j in new_joints}
    for _ in range(30):
        _, _, terminated, _, _ = env.step(env.action_space.sample())
        for joint in new_joints:
            trajectory[joint].append(data.joint(joint).qpos[0])
        if terminated:
            break
    for joint in new_joints:
        assert np.ptp(trajectory[joint]) > 0.01, joint  # it swings, not just jitters


def test_regenerating_xml_is_byte_identical(tmp_path):
    write_all(tmp_path)
    for name in GENERATORS:
        assert (tmp_path / name).read_bytes() == (REPO_XML_DIR / name).read_bytes(), name
    assert stale_files() == []


def test_stale_xml_is_detected(tmp_path):
    write_all(tmp_path)
    path = tmp_path / "swimmer_4link.xml"
    path.write_text(path.read_text().replace("150", "151"))
    assert stale_files(tmp_path) == ["swimmer_4link.xml"]


def test_render_rejects_unknown_model():
    with pytest.raises(KeyError, match="known"):
        render("octopus.xml")
