"""The robot-arm reaching envs (robosuite): spaces, seeding, reward, success, control, rendering."""

from __future__ import annotations

import ctypes.util
import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import morphtransfer_envs
from morphtransfer_envs import manipulation

DIMS = {"Jaco": (50, 8), "Kinova3": (50, 8), "UR5e": (47, 7), "Panda": (42, 8)}  # Table II (obs), the published code (actions)


@pytest.fixture(scope="module")
def envs():
    made = {arm: gym.make(f"MorphTransfer/Reach{arm}-v0") for arm in DIMS}
    yield made
    for env in made.values():
        env.close()


def test_registration_does_not_import_robosuite():
    code = "import sys, gymnasium as gym, morphtransfer_envs; assert 'MorphTransfer/ReachPanda-v0' in gym.registry; print('robosuite' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_making_an_arm_is_quiet():
    code = "import gymnasium as gym, morphtransfer_envs; gym.make('MorphTransfer/ReachJaco-v0').reset(seed=0)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == "" and out.stderr == ""


@pytest.mark.parametrize("arm", list(DIMS))
def test_spaces_match_table_ii_and_pass_both_checkers(envs, arm):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = envs[arm]
    obs_dim, act_dim = DIMS[arm]
    assert env.observation_space.shape == (obs_dim,) and env.action_space.shape == (act_dim,)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=True)
    assert env.spec.max_episode_steps == manipulation.HORIZON


def test_seeded_reset_is_reproducible_across_instances():
    first, second = gym.make("MorphTransfer/ReachUR5e-v0"), gym.make("MorphTransfer/ReachUR5e-v0")
    a, _ = first.reset(seed=7)
    b, _ = second.reset(seed=7)
    c, _ = second.reset(seed=8)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)  # the cube's placement and the arm's start noise come from the seed
    second.reset(seed=7)
    action = np.linspace(-1, 1, first.action_space.shape[0]).astype(np.float32)
    np.testing.assert_array_equal(first.step(action)[0], second.step(action)[0])
    first.close()
    second.close()


def test_seeded_reset_is_reproducible_across_processes():
    code = ("import gymnasium as gym, morphtransfer_envs; e = gym.make('MorphTransfer/ReachPanda-v0'); "
            "print(repr(e.reset(seed=3)[0].tolist()))")
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout for _ in range(2)]
    assert runs[0] == runs[1] and len(eval(runs[0])) == DIMS["Panda"][0]


def test_far_placement_pays_shaped_reward(envs):
    env = envs["Kinova3"]
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, np.float32))
    layout = env.unwrapped.layout
    d = float(np.linalg.norm(obs[layout["eef_pos"]] - obs[layout["cube_pos"]]))
    assert d > manipulation.SUCCESS_DISTANCE and not terminated and not info["is_success"]
    assert reward == pytest.approx((1 - np.tanh(10 * d)) / 2.25, abs=1e-5)
    assert info["distance"] == pytest.approx(d, abs=1e-5)
    np.testing.assert_allclose(obs[layout["gripper_to_cube_pos"]], obs[layout["eef_pos"]] - obs[layout["cube_pos"]], atol=1e-5)
    np.testing.assert_allclose(info["eef_pos"], obs[layout["eef_pos"]], atol=1e-5)


@pytest.mark.parametrize("arm", ["Jaco", "UR5e"])
def test_gripper_at_the_cube_succeeds_and_terminates(envs, arm):
    env = envs[arm]
    env.reset(seed=1)
    sim_env = env.unwrapped.sim_env
    eef = np.array(sim_env.sim.data.site_xpos[sim_env.robots[0].eef_site_id["right"]])
    # put the cube 3 cm below the gripper's grip site (its free joint: position + unit quaternion);
    # inside the fingers the contact would throw it out
    sim_env.sim.data.set_joint_qpos(sim_env.cube.joints[0], np.concatenate([eef - [0, 0, 0.03], [1.0, 0, 0, 0]]))
    sim_env.sim.forward()
    obs, reward, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert info["is_success"] and info["distance"] < manipulation.SUCCESS_DISTANCE
    assert terminated and not truncated
    assert reward == pytest.approx(100 / 2.25)


@pytest.mark.parametrize("arm", list(DIMS))
def test_the_scripted_expert_reaches_the_cube(envs, arm):
    env = envs[arm]
    obs, _ = env.reset(seed=2)
    start = float(np.linalg.norm(obs[env.unwrapped.layout["gripper_to_cube_pos"]]))
    terminated = truncated = False
    step = 0
    while not (terminated or truncated):
        action = env.unwrapped.expert_action()
        assert env.action_space.contains(action) and action[-1] == 0.0  # the gripper is left alone
        obs, reward, terminated, truncated, info = env.step(action)
        step += 1
    assert terminated and info["is_success"], (arm, step, info["distance"], start)
    assert start > 2 * manipulation.SUCCESS_DISTANCE and step > 10  # a reach, not a start at the cube


@pytest.mark.parametrize("arm", list(DIMS))
def test_joint_velocity_command_is_tracked(envs, arm):
    """Full speed on one joint (0.5 rad/s after scaling), the others held, for 20 steps: that joint speeds up
    in the commanded direction (steadily over the first 10 steps), peaks within 40-140% of the command (kp 0.03
    is robosuite 1.4's slow gain; a joint that meets its limit stops there), and moves faster than any other."""
    env = envs[arm]
    robot = env.unwrapped.sim_env.robots[0]
    joints = env.action_space.shape[0] - 1
    for j in range(joints):
        for direction in (1.0, -1.0):
            env.reset(seed=0)
            action = np.zeros(joints + 1, np.float32)
            action[j] = direction
            speeds = []
            for _ in range(20):
                env.step(action)
                speeds.append(np.array(env.unwrapped.sim_env.sim.data.qvel[robot._ref_joint_vel_indexes]))
            speeds = np.array(speeds) * direction
            peak = int(np.argmax(speeds[:, j]))
            assert 0.2 < speeds[peak, j] < 0.7, (arm, j, direction, speeds[:, j])
            assert np.all(np.diff(speeds[:10, j]) > 0), (arm, j, direction, speeds[:10, j])
            assert np.abs(np.delete(speeds[peak], j)).max() < speeds[peak, j], (arm, j, direction, speeds[peak])


def test_the_lean_controller_update_changes_no_trajectory(monkeypatch):
    """Our controller reads only joint states at each substep; robosuite's full update gives the same steps."""
    from robosuite.controllers.parts.controller import Controller

    actions = np.random.default_rng(0).uniform(-1, 1, (30, 8)).astype(np.float32)

    def rollout() -> np.ndarray:
        env = gym.make("MorphTransfer/ReachJaco-v0")
        env.reset(seed=4)
        return np.array([env.step(a)[0] for a in actions])

    lean = rollout()
    monkeypatch.setattr(manipulation._robosuite()["controller"], "update", Controller.update)
    np.testing.assert_array_equal(rollout(), lean)


def test_unknown_arm_and_bad_action_are_refused(envs):
    with pytest.raises(ValueError, match="unknown arm 'Sawyer'"):
        manipulation.ReachEnv("Sawyer")
    env = envs["Panda"]
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must have shape"):
        env.step(np.zeros(7, np.float32))


def test_arm_pairs_align_end_effectors(envs):
    for name in ("jaco-kinova3", "ur5e-panda"):
        pair = morphtransfer_envs.get_pair(name)
        for env_id, coords in ((pair.source_id, pair.source_coords), (pair.target_id, pair.target_coords)):
            arm = env_id.split("Reach")[1].removesuffix("-v0")
            assert envs[arm].unwrapped.layout["eef_pos"] == coords, (name, env_id)


@pytest.mark.skipif(ctypes.util.find_library("OSMesa") is None, reason="headless rendering needs OSMesa (apt-get install libosmesa6)")
def test_rgb_array_renders_headless():
    code = ("import gymnasium as gym, numpy as np, morphtransfer_envs; "
            "e = gym.make('MorphTransfer/ReachJaco-v0', render_mode='rgb_array', width=64, height=48); e.reset(seed=0); "
            "f = e.render(); print(f.shape, f.dtype, int(f.std() > 5))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"})
    assert out.stdout.strip() == "(48, 64, 3) uint8 1"


def test_the_arm_pairings_derived_from_the_models_are_the_hand_written_tables(envs):
    """Jaco -> Kinova3: joint k copies joint k, the elbow mirrored. UR5e -> Panda: pitch with pitch, the tool roll with the
    flange roll, and the joints between them that the other arm lacks held still (the chain alignment)."""
    from morphtransfer.config import load_transfer_config
    from morphtransfer.pairing import derive_action_prior, motor_model

    model, joints, qpos = motor_model(envs["Jaco"])
    assert joints[-1] is None and len(joints) == 8 and qpos.shape == (model.nq,)  # the gripper is a command, not a joint
    for source, target, pair in (("Jaco", "Kinova3", "jaco-kinova3"), ("UR5e", "Panda", "ur5e-panda")):
        d, hand = derive_action_prior(envs[source], envs[target]), load_transfer_config(pair).action_prior
        assert d.prior == hand, pair
        assert not d.open_motors, pair  # every joint paired in chain order or held still: the models decide them all
        assert "command" in d.target_matches[-1].why and d.target_matches[-1].copies is d.source_matches[-1].motor  # gripper to gripper
    assert d.prior.source_to_target_signs == [1, 1, 0, -1, 0, -1, 1, 1]  # Panda's arm and forearm rolls held still
    assert [m.motor.name for m in d.target_matches if m.sign == 0] == ["robot0_joint3", "robot0_joint5"]
    assert [m.motor.name for m in d.source_matches if m.sign == 0] == ["robot0_wrist_2_joint"]
    assert all("held still" in m.why for m in d.target_matches + d.source_matches if m.sign == 0)
