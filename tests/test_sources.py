"""Source-policy training: interruption, resume, evaluation, the zoo."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import TD3
from stable_baselines3.common.callbacks import BaseCallback

from morphtransfer import zoo
from morphtransfer.config import SourceConfig, load_source_config
from morphtransfer.sources import CHECKPOINT, DEMONSTRATIONS, REPLAY_BUFFER, RESULTS, add_demonstrations, build_model, train_source


class Interrupt(BaseCallback):
    """Simulates a Ctrl-C after ``at`` steps."""

    def __init__(self, at: int):
        super().__init__()
        self.at = at

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.at:
            raise KeyboardInterrupt
        return True


def small_swimmer_config():
    config = load_source_config("MorphTransfer/Swimmer-v0", total_steps=1600, seed=3)
    config.checkpoint_every = 800
    config.eval_episodes = 2
    config.hyperparams.update(learning_starts=200, batch_size=32, buffer_size=5000, policy_kwargs={"net_arch": [32, 32]})
    return config


def test_interrupted_training_resumes_from_checkpoint(tmp_path):
    config = small_swimmer_config()
    with pytest.raises(KeyboardInterrupt):
        train_source(config, tmp_path, progress=False, callbacks=[Interrupt(at=1200)])
    assert (tmp_path / CHECKPOINT).exists() and (tmp_path / REPLAY_BUFFER).exists()
    assert not (tmp_path / RESULTS).exists()
    interrupted = TD3.load(tmp_path / CHECKPOINT)
    assert interrupted.num_timesteps == 800  # the last checkpoint before the interruption

    results = train_source(config, tmp_path, progress=False)
    assert results["steps"] == 1600
    resumed = TD3.load(tmp_path / "policy.zip")
    resumed.load_replay_buffer(tmp_path / REPLAY_BUFFER)
    assert resumed.replay_buffer.size() == 1600  # buffer carried over the interruption
    saved = json.loads((tmp_path / RESULTS).read_text())
    assert saved["eval_episodes"] == 2 and len(saved["returns"]) == 2
    assert saved["seed"] == 3 and saved["eval_seeds"][0] != 3
    assert {"torch", "stable_baselines3", "mujoco"} <= set(saved["versions"])
    assert saved["wall_time_s"] > 0 and saved["machine"]["cpus"] >= 1 and saved["machine"]["cpu"]


class LineReach(gym.Env):
    """A point on a line that must come within 0.1 of 0, with a scripted expert that steps towards it."""

    observation_space = gym.spaces.Box(-5.0, 5.0, shape=(1,), dtype=np.float32)
    action_space = gym.spaces.Box(-0.5, 0.5, shape=(1,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = self.np_random.uniform(1.0, 2.0) * self.np_random.choice([-1.0, 1.0])
        return np.array([self.x], np.float32), {}

    def step(self, action):
        self.x = float(np.clip(self.x + float(action[0]), -5.0, 5.0))
        success = abs(self.x) < 0.1
        return np.array([self.x], np.float32), 10.0 if success else -abs(self.x), success, False, {"is_success": success}

    def expert_action(self):
        return np.array([-np.clip(self.x, -0.5, 0.5)], np.float32)


gym.register("MorphTransferTest/LineReach-v0", entry_point=LineReach, max_episode_steps=12)


def test_demonstrations_hold_the_transitions_the_env_made():
    env = gym.make("MorphTransferTest/LineReach-v0")
    model = build_model(SourceConfig(env_id="MorphTransferTest/LineReach-v0", drop_coordinates=False, hyperparams={"buffer_size": 1000}), env)
    demos = add_demonstrations(model, env, episodes=4, noise_std=0.05, seed=7)
    buffer, n = model.replay_buffer, demos["transitions"]
    assert buffer.size() == n == sum(demos["episode_lengths"]) and all(demos["successes"])
    obs, next_obs = buffer.observations[:n, 0, 0], buffer.next_observations[:n, 0, 0]
    actions = buffer.actions[:n, 0, 0] * 0.5  # the buffer holds actions scaled to [-1, 1]
    assert np.allclose(next_obs, np.clip(obs + actions, -5, 5), atol=1e-6)  # each stored step is the env's
    assert np.abs(actions).max() <= 0.5 and not np.allclose(actions, -np.clip(obs, -0.5, 0.5))  # noisy, clipped
    rewards = np.where(np.abs(next_obs) < 0.1, 10.0, -np.abs(next_obs))
    assert np.allclose(buffer.rewards[:n, 0], rewards, atol=1e-5)
    ends = np.flatnonzero(buffer.dones[:n, 0])
    assert len(ends) == 4 and ends[-1] == n - 1 and np.allclose(np.cumsum(demos["episode_lengths"]) - 1, ends)
    assert np.allclose(np.sum(rewards[: ends[0] + 1]), demos["returns"][0], atol=1e-4)


def test_demonstrations_are_added_once_and_survive_a_resume(tmp_path):
    config = SourceConfig(env_id="MorphTransferTest/LineReach-v0", total_steps=150, checkpoint_every=0, eval_episodes=2, drop_coordinates=False,
                          demonstrations=3, hyperparams={"learning_starts": 50, "batch_size": 16, "buffer_size": 2000,
                                                         "policy_kwargs": {"net_arch": [16]}})
    results = train_source(config, tmp_path, progress=False)
    demos = json.loads((tmp_path / DEMONSTRATIONS).read_text())
    assert results["demonstrations"] == demos and demos["episodes"] == 3
    config.total_steps = 200
    train_source(config, tmp_path, progress=False)  # resumes: the buffer has the demonstrations already
    resumed = TD3.load(tmp_path / "policy.zip")
    resumed.load_replay_buffer(tmp_path / REPLAY_BUFFER)
    assert resumed.replay_buffer.size() == 200 + demos["transitions"]


def test_imitation_alone_learns_the_scripted_expert(tmp_path):
    config = SourceConfig(env_id="MorphTransferTest/LineReach-v0", total_steps=0, eval_episodes=10, drop_coordinates=False,
                          demonstrations=5, imitation_rounds=3, imitation_steps=400,
                          hyperparams={"buffer_size": 2000, "policy_kwargs": {"net_arch": [32, 32]}})
    results = train_source(config, tmp_path, progress=False)
    rounds = results["demonstrations"]["rounds"]
    assert [r["episodes_of"] for r in rounds] == ["expert", "student", "student"]
    assert rounds[-1]["labels"] == sum(r["transitions"] for r in rounds)  # every visited state is labelled, all kept
    assert results["steps"] == 0 and results["success_rate"] == 1.0  # the imitation alone reaches, on other seeds
    assert results["wall_time_s"] > 0  # the imitation's time is the training time
    policy = TD3.load(tmp_path / "policy.zip")
    x = np.linspace(-2, 2, 9, dtype=np.float32)[:, None]
    assert np.abs(policy.predict(x, deterministic=True)[0] - (-np.clip(x, -0.5, 0.5))).max() < 0.1  # it is the expert's map


def test_imitation_labels_are_the_experts_noise_free_actions():
    from morphtransfer.sources import run_episodes

    env = gym.make("MorphTransferTest/LineReach-v0")
    model = build_model(SourceConfig(env_id="MorphTransferTest/LineReach-v0", drop_coordinates=False, hyperparams={"buffer_size": 500}), env)
    summary, states, labels = run_episodes(model, env, episodes=2, seed=3, noise_std=0.2)
    assert len(states) == len(labels) == summary["transitions"] == model.replay_buffer.size()
    assert np.allclose(labels[:, 0], -np.clip(states[:, 0], -0.5, 0.5) / 0.5, atol=1e-6)  # scaled to [-1, 1]


def test_demonstrations_are_refused_where_they_cannot_be_made(tmp_path):
    with pytest.raises(ValueError, match="replay buffer"):
        load_source_config("MorphTransfer/Swimmer-v0", algo="ppo", demonstrations=5)
    with pytest.raises(ValueError, match="demonstrations"):
        load_source_config("MorphTransfer/Swimmer-v0", demonstrations=-1)
    with pytest.raises(ValueError, match="algo"):
        load_source_config("MorphTransfer/Swimmer-v0", algo="dqn")
    with pytest.raises(ValueError, match="imitation_rounds"):
        load_source_config("MorphTransfer/Swimmer-v0", imitation_rounds=2)  # nothing to imitate
    with pytest.raises(ValueError, match="imitation_rounds"):
        load_source_config("MorphTransfer/Swimmer-v0", algo="sac", demonstrations=3, imitation_rounds=2)
    config = load_source_config("MorphTransfer/Swimmer-v0", demonstrations=5, total_steps=100)
    with pytest.raises(ValueError, match="scripted expert"):
        train_source(config, tmp_path, progress=False)
    assert not (tmp_path / CHECKPOINT).exists()  # refused before any training
    with pytest.raises(ValueError, match="drop_coordinates"):  # a 1-D observation has no coordinates to drop
        build_model(SourceConfig(env_id="MorphTransferTest/LineReach-v0"), gym.make("MorphTransferTest/LineReach-v0"))


def test_unknown_source_config_names_the_known_ones():
    with pytest.raises(FileNotFoundError, match="Swimmer-v0"):
        load_source_config("MorphTransfer/Octopus-v0")


def test_zoo_error_names_env_ids_with_policies():
    with pytest.raises(KeyError) as err:
        zoo.load_policy("MorphTransfer/Octopus-v0")
    assert "MorphTransfer/PointMass-v0" in str(err.value)


@pytest.mark.parametrize("env_id", [e for e in zoo.available() if e != "MorphTransfer/PointMass-v0"])
def test_shipped_policies_load_with_plain_td3_and_act(env_id):
    info = zoo.policy_info(env_id)
    model = TD3.load(zoo.ZOO_DIR / f"{env_id.split('/')[-1]}.zip")
    env = gym.make(env_id)
    obs, _ = env.reset(seed=123)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action)
    assert info["env_id"] == env_id
    assert info["steps"] > 0 or info["demonstrations"]["rounds"]  # trained by RL, or by imitation alone


@pytest.mark.parametrize("env_id", [e for e in zoo.available() if e != "MorphTransfer/PointMass-v0"])
def test_shipped_policies_reach_their_claimed_return_on_other_seeds(env_id):
    from morphtransfer.evaluation import evaluate_in_env

    info = zoo.policy_info(env_id)
    policy = zoo.load_policy(env_id)
    fresh = evaluate_in_env(gym.make(env_id), policy, episodes=2, seed=77_777)
    assert 77_777 > info["eval_seeds"][1]  # not the seeds of the results file
    tolerance = 3 * info["return_std"] + 0.05 * abs(info["return_mean"])
    assert abs(fresh["return_mean"] - info["return_mean"]) <= tolerance, (fresh["returns"], info["return_mean"])


SHIPPED = [e for e in zoo.available() if e != "MorphTransfer/PointMass-v0"]


@pytest.mark.parametrize("env_id", [e for e in SHIPPED if "success_rate" in zoo.policy_info(e)])
def test_shipped_arm_policies_reach_their_claimed_success_rate_on_other_seeds(env_id):
    from morphtransfer.evaluation import evaluate_in_env

    info = zoo.policy_info(env_id)
    fresh = evaluate_in_env(gym.make(env_id), zoo.load_policy(env_id), episodes=10, seed=55_555)
    assert 55_555 > info["eval_seeds"][1]
    # 10 episodes: within 0.3 of the claim (two binomial standard deviations at p = 0.5)
    assert fresh["success_rate"] >= info["success_rate"] - 0.3, (fresh["success_rate"], info["success_rate"])
