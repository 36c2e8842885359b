"""Options of the training loop: the public code's deterministic effect loss, bad values."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from morphtransfer import CrossDomainTransferWrapper
from morphtransfer.config import InverseDynamicsConfig
from morphtransfer.nets import InverseDynamics
from morphtransfer.training import train_inverse_dynamics
from tests.conftest import SOURCE_ID, TARGET_ID, tiny_config


def test_deterministic_inverse_model_never_trains_its_std(synthetic_data):
    source, _ = synthetic_data
    data = source.as_tensors()
    cfg = InverseDynamicsConfig(steps=50, batch_size=64)
    for deterministic in (True, False):
        model = InverseDynamics(4, -np.ones(2), np.ones(2), [32], 0.01, 1.0)
        std_rows = model.net[-1].weight[2:].clone()  # the last layer's outputs 2:4 are the std
        train_inverse_dynamics(model, data, cfg, seed=0, name="x", progress=False, deterministic=deterministic)
        assert torch.equal(model.net[-1].weight[2:], std_rows) == deterministic


@pytest.mark.parametrize("method", ["ecc", "ecc-prior"])
def test_l1_effect_loss_uses_deterministic_inverse_models(synthetic_data, method):
    source, target = synthetic_data
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, method=method, config=tiny_config("train.effect_loss=l1"), seed=0)
    inverse_models = (wrapper.model.inv_X, wrapper.model.inv_Y)
    before = [inv.net[-1].weight[len(inv.low):].clone() for inv in inverse_models]  # the rows that give the std
    wrapper.fit(source, target, progress=False)
    assert all(torch.equal(inv.net[-1].weight[len(inv.low):], rows) for inv, rows in zip(inverse_models, before))
    effects = [h["effect_FH"] for h in wrapper.report.history if "effect_FH" in h]
    assert effects and all(0 <= e < float("inf") for e in effects)


def test_unknown_effect_loss_is_refused(synthetic_data):
    source, target = synthetic_data
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, config=tiny_config("train.effect_loss=mse"), seed=0)
    with pytest.raises(ValueError, match="unknown effect_loss 'mse'"):
        wrapper.fit(source, target, progress=False)
