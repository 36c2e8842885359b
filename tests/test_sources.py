"""Source-policy training: interruption, resume, evaluation, the zoo."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest
from stable_baselines3 import TD3
from stable_baselines3.common.callbacks import BaseCallback

from morphtransfer import zoo
from morphtransfer.config import load_source_config
from morphtransfer.sources import CHECKPOINT, REPLAY_BUFFER, RESULTS, train_source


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
    assert saved["wall_time_s"] > 0 and saved["machine"]["cpu_count"] >= 1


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
    assert info["env_id"] == env_id and info["steps"] > 0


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
