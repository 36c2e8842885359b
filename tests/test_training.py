"""Options of the training loop: the public code's deterministic effect loss, bad values."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from morphtransfer import fit
from morphtransfer.config import InverseDynamicsConfig
from morphtransfer.nets import InverseDynamics
from morphtransfer.training import train_inverse_dynamics
from tests.helpers import tiny_config, untrained_maps


def test_deterministic_inverse_model_never_trains_its_std(synthetic_data):
    source, _ = synthetic_data
    data = source.as_tensors()
    cfg = InverseDynamicsConfig(steps=50, batch_size=64)
    for deterministic in (True, False):
        model = InverseDynamics(4, -np.ones(2), np.ones(2), [32], 0.01, 1.0)
        std_rows = model.net[-1].weight[0, 2:].clone()  # the last layer's outputs 2:4 are the std
        noise = None if deterministic else [torch.Generator().manual_seed(0)]
        train_inverse_dynamics(model, [data], cfg, seeds=[0], name="x", noise=noise, progress=False)
        assert torch.equal(model.net[-1].weight[0, 2:], std_rows) == deterministic


@pytest.mark.parametrize("method", ["ecc", "ecc-prior"])
def test_l1_effect_loss_uses_deterministic_inverse_models(synthetic_data, method):
    source, target = synthetic_data
    config = tiny_config("train.effect_loss=l1", f"method={method}")
    untrained = untrained_maps(config, source, target).model  # the fit starts from the same initialisation
    maps, report = fit(source, target, config=config, progress=False)
    pairs = ((untrained.inv_X, maps.model.inv_X), (untrained.inv_Y, maps.model.inv_Y))
    # the rows of the last layer that give the std never change
    assert all(torch.equal(a.net[-1].weight[:, len(a.low):], b.net[-1].weight[:, len(b.low):]) for a, b in pairs)
    assert not all(torch.equal(a.net[-1].weight, b.net[-1].weight) for a, b in pairs)  # the means did train
    effects = [h["effect_FH"] for h in report.history if "effect_FH" in h]
    assert effects and all(0 <= e < float("inf") for e in effects)


def test_unknown_effect_loss_is_refused():
    with pytest.raises(ValueError, match="train.effect_loss: 'mse' is not one of 'kl', 'l1'"):
        tiny_config("train.effect_loss=mse")
