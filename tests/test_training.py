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


@pytest.mark.parametrize("method, effect_loss, deterministic", [
    ("ecc", "l1", True), ("ecc-prior", "l1", True),
    ("ecc-prior", "auto", True), ("ecc", "auto", False),  # auto: the public code's L1 for ecc-prior, the paper's KL for ecc
])
def test_l1_effect_loss_uses_deterministic_inverse_models(synthetic_data, method, effect_loss, deterministic):
    source, target = synthetic_data
    config = tiny_config(f"train.effect_loss={effect_loss}", f"method={method}")
    assert config.resolved_effect_loss() == ("l1" if deterministic else "kl")
    untrained = untrained_maps(config, source, target).model  # the fit starts from the same initialisation
    maps, report = fit(source, target, config=config, progress=False)
    pairs = ((untrained.inv_X, maps.model.inv_X), (untrained.inv_Y, maps.model.inv_Y))
    # the rows of the last layer that give the std never change with deterministic inverse models
    std_kept = [torch.equal(a.net[-1].weight[:, len(a.low):], b.net[-1].weight[:, len(b.low):]) for a, b in pairs]
    assert all(std_kept) if deterministic else not any(std_kept)
    assert not all(torch.equal(a.net[-1].weight, b.net[-1].weight) for a, b in pairs)  # the means did train
    effects = [h["effect_FH"] for h in report.history if "effect_FH" in h]
    assert effects and all(0 <= e < float("inf") for e in effects)


def test_init_maps_of_another_method_take_this_fits_prior_or_say_what_they_lack(synthetic_data):
    source, target = synthetic_data
    ecc = untrained_maps(tiny_config("method=ecc"), source, target)  # built without the joint pairing
    assert not ecc.model.has_action_prior
    config = tiny_config("method=ecc-prior", "train.phase1_steps=20", "train.phase2_steps=20", "inverse_dynamics.steps=20")
    maps, report = fit(source, target, config=config, init=ecc, progress=False)
    assert maps.model.has_action_prior and not ecc.model.has_action_prior  # init itself is never changed
    assert maps.model._prior_u_index.tolist() == [config.action_prior.source_to_target]
    assert any("effect_prior_FH" in h for h in report.history)
    nosym = untrained_maps(tiny_config("method=ecc-nosym"), source, target)  # no P
    with pytest.raises(ValueError, match="built for method 'ecc-nosym' cannot be trained by method 'ecc': it needs P"):
        fit(source, target, config=tiny_config("method=ecc"), init=nosym, progress=False)


def test_unknown_effect_loss_is_refused():
    with pytest.raises(ValueError, match="train.effect_loss: 'mse' is not one of 'auto', 'kl', 'l1'"):
        tiny_config("train.effect_loss=mse")


def test_parameter_average_is_the_exponential_moving_average_and_swaps_back():
    from morphtransfer.training import ParameterAverage

    p = torch.nn.Parameter(torch.tensor([0.0, 2.0]))
    average = ParameterAverage([p], decay=0.5)
    with torch.no_grad():
        p.copy_(torch.tensor([1.0, 2.0]))
    average.update()  # 0.5 * 0 + 0.5 * 1; 2 stays 2
    with torch.no_grad():
        p.copy_(torch.tensor([3.0, 0.0]))
    average.update()  # 0.5 * 0.5 + 0.5 * 3 = 1.75; 0.5 * 2 + 0.5 * 0 = 1
    with average.swapped_in():
        assert p.tolist() == pytest.approx([1.75, 1.0])
    assert p.tolist() == [3.0, 0.0]  # the trained values are back
    with pytest.raises(ValueError, match="decay"):
        ParameterAverage([p], decay=1.0)


def test_ema_keeps_the_averaged_maps_and_does_not_change_training(synthetic_data):
    source, target = synthetic_data
    with pytest.raises(ValueError, match="train.ema_decay"):
        tiny_config("train.ema_decay=1")
    runs = {}
    for decay in (0.0, 0.9):
        config = tiny_config("selection.criterion=last", f"train.ema_decay={decay}", "inverse_dynamics.steps=20", "train.phase1_steps=20")
        runs[decay] = fit(source, target, config=config, progress=False)
    (raw, raw_report), (averaged, averaged_report) = runs[0.0], runs[0.9]
    losses_of = lambda r: [h["total"] for h in r.history if "total" in h]  # noqa: E731
    assert losses_of(raw_report) == losses_of(averaged_report)  # the average is kept beside training, not fed back
    assert averaged_report.selection["ema_decay"] == 0.9 and "ema_decay" not in raw_report.selection
    for name in ("F", "G", "H"):
        a, b = getattr(raw.model, name).state_dict(), getattr(averaged.model, name).state_dict()
        assert not all(torch.equal(a[k], b[k]) for k in a), name  # the averaged maps, not the last step's
    assert all(torch.equal(raw.model.inv_X.state_dict()[k], v) for k, v in averaged.model.inv_X.state_dict().items())
