"""Known-answer tests on the synthetic pair (morphtransfer_envs.synthetic)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from morphtransfer import CrossDomainTransferWrapper, evaluate_transfer
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer_envs.synthetic import PointMassController
from morphtransfer_envs.synthetic import find_linear_env
from tests.conftest import SOURCE_ID, TARGET_ID, tiny_config, true_state_maps


def test_inverse_dynamics_recovers_the_true_actions(fitted, synthetic_data):
    _, target = synthetic_data
    y, u, y_next = (torch.as_tensor(a) for a in target.as_tensors().values())
    with torch.no_grad():
        mean, _ = fitted.model.inv_Y(y, y_next)
    err = (mean - u).abs().mean(dim=0).numpy()
    half_range = gym.make(TARGET_ID).action_space.high
    assert np.all(err < 0.25 * half_range), err  # predicting 0 errs 0.5 * half_range on average
    assert not any(p.requires_grad for p in fitted.model.inv_Y.parameters())  # frozen


@pytest.fixture(scope="module")
def with_true_state_maps(synthetic_data):
    """ECC's effect phase alone, with F and G fixed to the known correspondence."""
    source, target = synthetic_data
    target_env = gym.make(TARGET_ID)
    config = tiny_config(
        "train.phase1_steps=0", "train.phase2_steps=1500", "train.phase2_state_lr_scale=0",
        "train.lr_maps=0.003", "inverse_dynamics.steps=1500", "selection.criterion=last",
    )
    wrapper = CrossDomainTransferWrapper(target_env, SOURCE_ID, config=config, seed=0)
    wrapper.model.F, wrapper.model.G = true_state_maps(find_linear_env(target_env), source.normalizer, target.normalizer)
    return wrapper.fit(source, target, progress=False)


def test_effect_loss_recovers_the_action_map(with_true_state_maps, synthetic_data):
    source, _ = synthetic_data
    lin = find_linear_env(with_true_state_maps.env)
    rng = np.random.default_rng(0)
    x = source.obs[rng.choice(len(source), 500)]
    a = rng.uniform(-1, 1, size=(500, 2)).astype(np.float32)
    err = np.abs(with_true_state_maps.translate_action(x, a) - lin.true_target_action(a)).mean(axis=0)
    print(f"H error per action {err.round(3)} for half-ranges {np.abs(lin.scale)}")  # quoted in the README (pytest -s)
    assert np.all(err < 0.15 * np.abs(lin.scale)), err  # box +-|scale|; a random map errs ~0.5|scale|


def test_policy_keeps_its_return_through_the_wrapper(with_true_state_maps):
    policy = PointMassController()
    oracle = evaluate_in_env(gym.make(SOURCE_ID), policy, episodes=5, seed=100)["return_mean"]
    random_policy = evaluate_in_env(gym.make(SOURCE_ID), None, episodes=5, seed=100)["return_mean"]
    transferred = evaluate_transfer(with_true_state_maps, policy, episodes=5, seed=100, progress=False)
    kept = (transferred["return_mean"] - random_policy) / (oracle - random_policy)
    print(f"return kept through the wrapper: {kept:.0%}")  # quoted in the README (pytest -s)
    assert kept > 0.8, (oracle, random_policy, transferred["return_mean"])
    assert transferred["alignment_l2_mean"] < 1e-3  # G is exact here


def test_random_maps_lose_the_return_and_the_alignment(with_true_state_maps, synthetic_data):
    source, target = synthetic_data
    random_maps = CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, config=tiny_config(), seed=1)
    random_maps.source_normalizer, random_maps.target_normalizer = source.normalizer, target.normalizer
    policy = PointMassController()
    good = evaluate_transfer(with_true_state_maps, policy, episodes=5, seed=100, progress=False)
    bad = evaluate_transfer(random_maps, policy, episodes=5, seed=100, progress=False)
    assert bad["alignment_l2_mean"] > 100 * max(good["alignment_l2_mean"], 1e-4)
    assert bad["return_mean"] < good["return_mean"] - 20
    assert len(good["alignment_l1_per_step"]) == gym.make(TARGET_ID).spec.max_episode_steps


def test_unpaired_selection_picks_the_lowest_held_out_loss(fitted):
    selection = fitted.report.selection
    assert selection["criterion"] == "unpaired" and selection["uses_target_reward"] is False
    scores = [(h["step"], h["selection_score"]) for h in fitted.report.history if "selection_score" in h]
    assert scores, "phase 2 must be scored"
    best_step, best_score = min(scores, key=lambda s: s[1])
    assert selection["chosen"]["step"] == best_step and selection["best_score"] == pytest.approx(best_score)


def test_target_return_selection_is_labelled_and_needs_a_policy(synthetic_data):
    source, target = synthetic_data
    config = tiny_config("selection.criterion=target-return", "selection.target_return_episodes=1")
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, config=config, seed=0)
    with pytest.raises(ValueError, match="policy"):
        wrapper.fit(source, target, progress=False)
    wrapper.fit(source, target, policy=PointMassController(), progress=False)
    assert wrapper.report.selection["uses_target_reward"] is True
    returns = [(h["step"], -h["selection_score"]) for h in wrapper.report.history if "selection_score" in h]
    assert wrapper.report.selection["chosen"]["step"] == max(returns, key=lambda r: r[1])[0]


def test_throughput_is_reported(fitted):
    phases = fitted.report.throughput
    assert len(phases) == 2 and all(p["grad_steps_per_s"] > 0 and p["transitions_per_s"] > 0 for p in phases)
