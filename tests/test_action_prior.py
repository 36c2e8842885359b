"""The ``ecc-prior`` method: a hand-made joint correspondence as a warm start."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
import torch

from morphtransfer import CrossDomainTransferWrapper
from morphtransfer.config import ActionPriorConfig, NetConfig
from morphtransfer.methods import get_method
from tests.helpers import SOURCE_ID, TARGET_ID, tiny_config, untrained_maps


def build(prior: ActionPriorConfig | None):
    a_low, a_high = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    u_low, u_high = np.array([-2.0, 0.0, -1.0]), np.array([2.0, 1.0, 1.0])
    return get_method("ecc-prior").build(4, a_low, a_high, 5, u_low, u_high, NetConfig(), action_prior=prior)


def test_prior_copies_actuators_and_rescales_between_boxes():
    model = build(ActionPriorConfig(source_to_target=[1, 0, 0], target_to_source=[2, 0]))
    a = torch.tensor([[0.5, -1.0]])
    # u0 <- a1 = -1 (bottom of [-2, 2]) ; u1 <- a0 = 0.5 (3/4 up [0, 1]) ; u2 <- a0 in [-1, 1]
    assert model.prior_target_action(a)[0].tolist() == pytest.approx([-2.0, 0.75, 0.5])
    u = torch.tensor([[2.0, 0.0, -0.5]])
    # a0 <- u2 = -0.5 in the same box ; a1 <- u0 = 2 (top of [-2, 2]) = 1
    assert model.prior_source_action(u)[0].tolist() == pytest.approx([-0.5, 1.0])


def test_prior_holds_actuators_without_counterpart_at_the_box_centre():
    model = build(ActionPriorConfig(source_to_target=[1, 0, 0], target_to_source=[2, 0], source_to_target_signs=[1, 0, -1],
                                    target_to_source_signs=[0, 1]))
    a = torch.tensor([[0.5, -1.0], [-0.5, 1.0]])
    # u0 <- a1 in [-2, 2]; u1 held at the centre of [0, 1]; u2 <- a0 mirrored in [-1, 1]
    assert model.prior_target_action(a).tolist() == [pytest.approx([-2.0, 0.5, -0.5]), pytest.approx([2.0, 0.5, 0.5])]
    # a0 held at 0, the centre of [-1, 1]; a1 <- u0 = 2, the top of [-2, 2]
    assert model.prior_source_action(torch.tensor([[2.0, 0.0, -0.5]]))[0].tolist() == pytest.approx([0.0, 1.0])
    with pytest.raises(ValueError, match="1, -1 or 0"):
        ActionPriorConfig(source_to_target=[0], target_to_source=[0], source_to_target_signs=[2])


def test_a_blended_motor_is_its_rows_weighted_sum_in_box_units_and_a_one_hot_row_is_a_copy():
    table = ActionPriorConfig(source_to_target=[1, 0, 0], target_to_source=[2, 0], source_to_target_signs=[1, 0, -1],
                              target_to_source_signs=[0, 1])
    as_weights = ActionPriorConfig(source_to_target_weights=table.weights("source_to_target", 2),
                                   target_to_source_weights=table.weights("target_to_source", 3))
    assert as_weights.weights("source_to_target", 2) == [[0, 1], [0, 0], [-1, 0]]
    a, u = torch.tensor([[0.5, -1.0], [-0.5, 0.3]]), torch.tensor([[2.0, 0.0, -0.5], [-1.0, 0.7, 0.2]])
    copies, blends = build(table), build(as_weights)
    assert blends.blends and not copies.blends
    assert torch.allclose(blends.prior_target_action(a), copies.prior_target_action(a))
    assert torch.allclose(blends.prior_source_action(u), copies.prior_source_action(u))
    # u2 = -0.5 a0 + 0.5 a1 in [-1, 1]; u0 = a0 + a1, clipped to the box, in [-2, 2]: 2 * clip(0.5 - 1.0) = -1;
    # u1 = 0.5 + 0.5 * clip(2 * a0) in [0, 1]: a0 = 0.5 gives the top, 1
    mixed = build(ActionPriorConfig(source_to_target_weights=[[1, 1], [2, 0], [-0.5, 0.5]], target_to_source=[2, 0]))
    assert mixed.prior_target_action(a).tolist() == [pytest.approx([-1.0, 1.0, -0.75]), pytest.approx([-0.4, 0.0, 0.4])]
    # a batched model holds each member's matrix, and a member alone keeps its own
    blend = ActionPriorConfig(source_to_target_weights=[[1, 1], [2, 0], [-0.5, 0.5]], target_to_source=[2, 0])
    two = get_method("ecc-prior").build(4, -np.ones(2), np.ones(2), 5, np.array([-2.0, 0.0, -1.0]), np.array([2.0, 1.0, 1.0]),
                                        NetConfig(), action_prior=[table, blend], seeds=[0, 1])
    both = two.prior_target_action(torch.stack([a, a]))
    assert torch.allclose(both[0], copies.prior_target_action(a)) and torch.allclose(both[1], mixed.prior_target_action(a))
    assert torch.allclose(two.member(1).prior_target_action(a), mixed.prior_target_action(a))


def test_weights_are_checked_against_the_table_and_the_robots():
    with pytest.raises(ValueError, match="both as source_to_target_weights and as the index list"):
        ActionPriorConfig(source_to_target=[0], target_to_source=[0], source_to_target_weights=[[1.0]])
    with pytest.raises(ValueError, match="a matrix of finite numbers"):
        ActionPriorConfig(source_to_target_weights=[[1.0, 0.0], [1.0]], target_to_source=[0])
    with pytest.raises(ValueError, match="a matrix of finite numbers"):
        ActionPriorConfig(source_to_target_weights=[[1.0, float("nan")]], target_to_source=[0])
    with pytest.raises(ValueError, match="needs both"):
        ActionPriorConfig(source_to_target_weights=[[1.0, 0.0]])
    with pytest.raises(ValueError, match=r"is 3 x 3; the target action has 3 dims and the source action 2"):
        build(ActionPriorConfig(source_to_target_weights=[[1, 0, 0]] * 3, target_to_source=[0, 1]))
    with pytest.raises(ValueError, match=r"target_to_source: indices \[5\] are outside the target action's 3 dims"):
        build(ActionPriorConfig(source_to_target_weights=[[1, 0]] * 3, target_to_source=[0, 5]))
    from morphtransfer import load_transfer_config

    config = load_transfer_config("swimmer-4link", overrides=["action_prior.source_to_target=[]", "action_prior.source_to_target_signs=[]",
                                                              "action_prior.source_to_target_weights=[[1, 0], [0, 1], [-0.5, 0.5]]"])
    assert config.action_prior.weights("source_to_target", 2)[2] == [-0.5, 0.5] and config.action_prior.given


def test_prior_is_required_and_checked():
    with pytest.raises(ValueError, match="action_prior"):
        build(None)
    with pytest.raises(ValueError, match="3 dims"):
        build(ActionPriorConfig(source_to_target=[0, 1], target_to_source=[0, 1]))
    with pytest.raises(ValueError, match=r"indices \[2\]"):
        build(ActionPriorConfig(source_to_target=[0, 1, 2], target_to_source=[0, 1]))
    # the paper's ECC ignores a prior in the config
    assert not get_method("ecc").build(4, -np.ones(2), np.ones(2), 5, -np.ones(3), np.ones(3), NetConfig(),
                                       action_prior=ActionPriorConfig([0, 1, 1], [0, 1])).has_action_prior


def test_warm_start_runs_once_and_pulls_inverse_effects_to_the_prior(synthetic_data, tmp_path):
    torch.set_num_threads(1)
    source, target = synthetic_data
    config = tiny_config("train.iterations=2")  # the pair config holds the prior
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, method="ecc-prior", config=config, seed=0)
    untrained = untrained_maps(dataclasses.replace(config, method="ecc-prior"), source, target).model
    wrapper.fit(source, target, progress=False)
    # P stays at the prior, H learns (the fit starts from the same initialisation as `untrained`)
    assert all(torch.equal(a, b) for a, b in zip(untrained.P.parameters(), wrapper.maps.model.P.parameters()))
    assert not all(torch.equal(a, b) for a, b in zip(untrained.H.parameters(), wrapper.maps.model.H.parameters()))
    phases = [t["phase"] for t in wrapper.report.throughput]
    assert phases == ["iter 1/2 warm start (action prior)", "iter 1/2 joint (lambda1, lambda2 > 0)",
                      "iter 2/2 joint (lambda1, lambda2 > 0)"]
    warm = [h for h in wrapper.report.history if h.get("phase") == "warm start (action prior)"]
    assert warm[-1]["effect_prior_FH"] < warm[0]["effect_prior_FH"]  # F learns to make the prior's effects
    path = tmp_path / "prior.pt"
    wrapper.save(path)
    loaded = CrossDomainTransferWrapper.load(path, gym.make(TARGET_ID))
    assert loaded.config.action_prior.source_to_target == [1, 0] and loaded.maps.model.has_action_prior


@pytest.mark.parametrize("pair_name", ["halfcheetah-3leg", "swimmer-4link", "ant-5leg", "jaco-kinova3", "ur5e-panda"])
def test_shipped_pair_priors_fit_their_robots(pair_name):
    import morphtransfer_envs
    from morphtransfer import load_transfer_config

    pair, config = morphtransfer_envs.get_pair(pair_name), load_transfer_config(pair_name)
    source, target = gym.make(pair.source_id), gym.make(pair.target_id)
    model = get_method("ecc-prior").build(
        source.observation_space.shape[0], source.action_space.low, source.action_space.high,
        target.observation_space.shape[0], target.action_space.low, target.action_space.high, config.nets, config.action_prior)
    a = torch.as_tensor(np.eye(source.action_space.shape[0], dtype=np.float32))
    copied = model.prior_target_action(a)  # each target actuator copies exactly one source actuator, or none (held)
    held = torch.as_tensor(config.action_prior.signs("source_to_target")) == 0
    centre = torch.as_tensor((target.action_space.low + target.action_space.high) / 2)
    assert torch.all(copied[:, held] == centre[held])
    at_top = (copied == 1) | ((copied == -1) & ~held)  # a unit command, copied straight or mirrored
    assert torch.all(at_top[:, ~held].sum(dim=0) == 1)
    # every source actuator drives some target actuator, but one the other way round holds (no counterpart)
    unmatched = torch.as_tensor(config.action_prior.signs("target_to_source")) == 0
    assert torch.all(at_top[~unmatched].sum(dim=1) >= 1) and torch.all(at_top[unmatched].sum(dim=1) == 0)
