"""A robot of the user's own: unregistered env instances and factories, data, bad input."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import TD3

import morphtransfer
from morphtransfer import CrossDomainTransferWrapper, DatasetError, collect, fit
from morphtransfer.cli import main

#: A few seconds of CPU on Pendulum (10 episodes of 200 steps per robot).
SMALL = {
    "data": {"episodes": 10, "workers": 1},
    "nets": {"map_hidden": [32, 32], "action_map_hidden": [32, 32], "discriminator_hidden": [32, 32], "inverse_hidden": [32, 32]},
    "inverse_dynamics": {"steps": 200},
    "train": {"iterations": 1, "phase1_steps": 100, "phase2_steps": 100, "log_every": 50, "select_every": 50},
    "action_prior": {"source_to_target": [0, 0], "target_to_source": [0]},  # both motors copy the one (the default method reads it)
}


class TwoMotorPendulum(gym.Wrapper):
    """Pendulum-v1 with a 4-d observation (cos, sin, velocity, velocity squared) and two motors that add up."""

    def __init__(self, env: gym.Env | None = None):
        super().__init__(env or gym.make("Pendulum-v1"))
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (4,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    def _obs(self, o):
        return np.array([o[0], o[1], o[2], o[2] ** 2], dtype=np.float32)

    def reset(self, **kwargs):
        o, info = self.env.reset(**kwargs)
        return self._obs(o), info

    def step(self, action):
        o, r, terminated, truncated, info = self.env.step(np.array([np.sum(action)], dtype=np.float32))
        return self._obs(o), r, terminated, truncated, info


@pytest.fixture
def no_gym_make(monkeypatch):
    """Fail the test if gym.make is called (fit must never re-make an env from its spec)."""
    calls = []
    real = gym.make

    def spy(env_id, *args, **kwargs):
        calls.append(env_id.id if hasattr(env_id, "id") else env_id)
        return real(env_id, *args, **kwargs)

    monkeypatch.setattr(gym, "make", spy)
    return calls


def test_fit_from_unregistered_instances_never_remakes_them(no_gym_make):
    torch.set_num_threads(1)
    target, source = TwoMotorPendulum(), gym.wrappers.TimeLimit(gym.make("Pendulum-v1").unwrapped, 200)
    no_gym_make.clear()
    maps, report = fit(source, target, config=SMALL, progress=False)
    assert no_gym_make == [], no_gym_make  # collected from the instances given
    assert maps.target_observation_space.shape == (4,) and maps.target_action_space.shape == (2,)
    assert report.selection["criterion"] == "unpaired"
    env = CrossDomainTransferWrapper(TwoMotorPendulum(), maps)
    assert env.observation_space == source.observation_space and env.action_space == source.action_space
    policy = TD3("MlpPolicy", source, seed=0)
    obs, _ = env.reset(seed=0)
    steps, done = 0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.predict(obs, deterministic=True)[0])
        assert obs.shape == (3,) and info["target_action"].shape == (2,) and np.isfinite(reward)
        steps, done = steps + 1, terminated or truncated
    assert steps == 200


def test_fit_from_a_factory_and_workers_give_the_same_data():
    one = collect(TwoMotorPendulum, 4, seed=3, workers=1, max_episode_steps=25, progress=False)
    two = collect(lambda: TwoMotorPendulum(), 4, seed=3, workers=2, max_episode_steps=25, progress=False)
    for name in ("obs", "actions", "next_obs", "episode", "terminated"):
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name))
    assert one.obs.shape == (100, 4) and one.meta["env_id"] is None and "TwoMotorPendulum" in one.meta["env"]
    maps, _ = fit("Pendulum-v1", TwoMotorPendulum, config=SMALL, progress=False)
    assert maps.observation_space.shape == (3,) and maps.target_action_space.shape == (2,)


def test_the_one_call_wrapper_collects_from_its_instance_and_warns_about_workers():
    config = {**SMALL, "data": {"episodes": 4, "workers": 2}}
    with pytest.warns(UserWarning, match="factory"):
        env = CrossDomainTransferWrapper(TwoMotorPendulum(), "Pendulum-v1", config=config).fit(progress=False)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3,) and env.config.data.workers == 2


def test_arguments_left_out_take_the_config_values():
    config = morphtransfer.load_transfer_config("pointmass-linear", overrides=["method=ecc-nosym", "seed=4"])
    env = CrossDomainTransferWrapper(gym.make("MorphTransfer/PointMassLinear-v0"), "MorphTransfer/PointMass-v0", config=config)
    assert env.config.method == "ecc-nosym" and env.config.seed == 4
    env = CrossDomainTransferWrapper(gym.make("MorphTransfer/PointMassLinear-v0"), "MorphTransfer/PointMass-v0", config=config, seed=7)
    assert env.config.method == "ecc-nosym" and env.config.seed == 7


def test_the_default_recipe_is_the_public_codes_and_ecc_the_papers():
    env = CrossDomainTransferWrapper(gym.make("MorphTransfer/PointMassLinear-v0"), "MorphTransfer/PointMass-v0")
    assert env.config.method == "ecc-prior" and env.config.resolved_effect_loss() == "l1"
    paper = morphtransfer.maps.resolve_config(None, method="ecc")
    assert paper.train.effect_loss == "auto" and paper.resolved_effect_loss() == "kl"
    assert morphtransfer.maps.resolve_config({"train": {"effect_loss": "kl"}}).resolved_effect_loss() == "kl"  # a given value wins


@pytest.fixture
def collections(monkeypatch):
    """Count the collections that start."""
    import morphtransfer.domains

    count = []
    real = morphtransfer.domains.collect
    monkeypatch.setattr(morphtransfer.domains, "collect", lambda *a, **k: count.append(1) or real(*a, **k))
    return count


@pytest.mark.parametrize("config, message", [
    ({"train": {"effect_loss": "L1"}}, "train.effect_loss: 'L1' is not one of 'auto', 'kl', 'l1'"),
    ({"train": {"adversarial_loss": "wgan"}}, "train.adversarial_loss"),
    ({"train": {"loss_reduction": "max"}}, "train.loss_reduction"),
    ({"selection": {"criterion": "best"}}, "selection.criterion"),
    ({"method": "ecc-priors"}, "method: 'ecc-priors'"),
    ({"data": {"holdout_fraction": 1.5}}, "data.holdout_fraction"),
    ({"train": {"batch_size": 0}}, "train.batch_size"),
    ({"train": {"iterations": "three"}}, "expected an integer"),
    ({"trian": {"iterations": 1}}, "unknown key"),
    ({"method": "ecc-prior", "action_prior": {"source_to_target": [0, 0, 0], "target_to_source": [0]}}, "3 entries"),
    # the default method with no pairing, robots that are not MuJoCo models, no policy to discover one with
    ({"action_prior": {"source_to_target": [], "target_to_source": []}}, r"needs an action prior.*fit\(policy=\.\.\.\)"),
])
def test_bad_config_fails_before_any_data_is_collected(collections, config, message):
    with pytest.raises((ValueError, TypeError), match=message):
        fit("Pendulum-v1", TwoMotorPendulum(), config={**SMALL, **config}, progress=False)
    assert collections == []


def test_cli_typo_fails_before_collection(collections, tmp_path, capsys):
    assert main(["transfer", "pointmass-linear", "--set", "train.effect_loss=L1", "--out", str(tmp_path)]) == 2
    assert "train.effect_loss: 'L1' is not one of" in capsys.readouterr().err and collections == []


def test_action_prior_given_in_python():
    config = {**SMALL, "method": "ecc-prior", "action_prior": {"source_to_target": [0, 0], "target_to_source": [0]}}
    maps, _ = fit("Pendulum-v1", TwoMotorPendulum(), config=config, progress=False)
    assert maps.model.has_action_prior and maps.config.action_prior.source_to_target == [0, 0]


class DictObs(gym.Env):
    observation_space = gym.spaces.Dict({"q": gym.spaces.Box(-1, 1, (2,))})
    action_space = gym.spaces.Box(-1, 1, (1,))


class DiscreteActions(gym.Env):
    observation_space = gym.spaces.Box(-1, 1, (2,))
    action_space = gym.spaces.Discrete(3)


class Image(gym.Env):
    observation_space = gym.spaces.Box(0, 255, (8, 8, 3), np.uint8)
    action_space = gym.spaces.Box(-1, 1, (1,))


@pytest.mark.parametrize("env, message", [(DictObs, "FlattenObservation"), (DiscreteActions, "Box action space"),
                                          (Image, "image observation")])
def test_unsupported_spaces_say_what_is_needed(env, message):
    with pytest.raises(TypeError, match=message):
        fit("Pendulum-v1", env(), config=SMALL, progress=False)


def test_factory_whose_envs_change_spaces():
    made = []

    def factory():
        made.append(1)
        return TwoMotorPendulum() if len(made) == 1 else gym.make("Pendulum-v1")

    with pytest.raises(DatasetError, match="different spaces"):
        collect(factory, 2, progress=False)
    made.clear()
    with pytest.raises(DatasetError, match="different spaces"):  # caught in the worker processes too
        collect(factory, 4, workers=2, max_episode_steps=5, progress=False)


class NaNAfter(gym.Wrapper):
    def __init__(self, env, step: int):
        super().__init__(env)
        self.nan_at, self.t = step, 0

    def reset(self, **kwargs):
        self.t = 0
        return self.env.reset(**kwargs)

    def step(self, action):
        o, r, terminated, truncated, info = self.env.step(action)
        self.t += 1
        return (o * np.nan if self.t == self.nan_at else o), r, terminated, truncated, info


def test_nan_observation_while_collecting_names_episode_and_step():
    env = NaNAfter(gym.make("Pendulum-v1"), step=7)
    with pytest.raises(DatasetError, match=r"episode 0, step 7"):
        collect(env, 2, progress=False)
