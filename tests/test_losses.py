"""Each loss equals its equation on hand-computed tensors."""

from __future__ import annotations

import math

import pytest
import torch

from morphtransfer import losses


def test_l1_is_sum_over_dims_mean_over_batch():
    a = torch.tensor([[1.0, -2.0], [0.0, 0.0]])
    b = torch.tensor([[0.0, 0.0], [3.0, 1.0]])
    # rows: |1|+|-2| = 3 and |-3|+|-1| = 4 -> mean 3.5
    assert losses.l1(a, b).item() == pytest.approx(3.5)


def test_state_cycle_loss_eq6():
    x = torch.tensor([[1.0, 2.0]])
    x_cyc = torch.tensor([[1.5, 1.0]])  # 0.5 + 1.0
    y = torch.tensor([[0.0, 0.0, 1.0]])
    y_cyc = torch.tensor([[0.0, 2.0, 1.0]])  # 2.0
    assert losses.state_cycle_loss(x, x_cyc, y, y_cyc).item() == pytest.approx(3.5)


def test_gaussian_kl_closed_form():
    mp, sp = torch.tensor([[0.0, 1.0]]), torch.tensor([[1.0, 0.5]])
    mq, sq = torch.tensor([[1.0, 1.0]]), torch.tensor([[2.0, 0.5]])
    # dim 0: log(2/1) + (1 + 1)/(2*4) - 1/2 ; dim 1: identical Gaussians -> 0
    expected = math.log(2.0) + 2.0 / 8.0 - 0.5
    assert losses.gaussian_kl(mp, sp, mq, sq).item() == pytest.approx(expected, rel=1e-6)
    assert losses.gaussian_kl(mq, sq, mq, sq).abs().max().item() == pytest.approx(0.0, abs=1e-7)


def test_gaussian_kl_matches_torch_distributions():
    torch.manual_seed(0)
    mp, mq = torch.randn(5, 3), torch.randn(5, 3)
    sp, sq = torch.rand(5, 3) + 0.1, torch.rand(5, 3) + 0.1
    ref = torch.distributions.kl_divergence(torch.distributions.Normal(mp, sp), torch.distributions.Normal(mq, sq)).sum(-1)
    torch.testing.assert_close(losses.gaussian_kl(mp, sp, mq, sq), ref)


def test_effect_cycle_loss_eq7_is_kl_from_inverse_model_to_map():
    inv_m, inv_s = torch.tensor([[0.0]]), torch.tensor([[1.0]])
    map_m, map_s = torch.tensor([[0.0]]), torch.tensor([[2.0]])
    forward = losses.effect_cycle_loss(inv_m, inv_s, map_m, map_s).item()
    assert forward == pytest.approx(math.log(2.0) + 1.0 / 8.0 - 0.5)
    # KL is asymmetric: the direction of Eq. 7 (T_inv || H) must be the one computed.
    assert forward != pytest.approx(losses.effect_cycle_loss(map_m, map_s, inv_m, inv_s).item())


def test_inverse_dynamics_loss_eq8_reparameterised():
    action = torch.tensor([[1.0, -1.0]])
    mean, std = torch.tensor([[0.5, 0.0]]), torch.tensor([[0.1, 2.0]])
    noise = torch.tensor([[1.0, -0.25]])
    # mu + eps*sigma = [0.6, -0.5] -> |1-0.6| + |-1+0.5| = 0.9
    assert losses.inverse_dynamics_loss(action, mean, std, noise).item() == pytest.approx(0.9)
    # the gradient reaches std through the sample (reparameterisation)
    std.requires_grad_(True)
    losses.inverse_dynamics_loss(action, mean, std, noise).backward()
    assert std.grad is not None and std.grad.abs().sum() > 0


def test_adversarial_losses_eq4_5():
    real, fake = torch.tensor([2.0, 0.0]), torch.tensor([-1.0, 1.0])
    # LSGAN: D: mean((real-1)^2) + mean(fake^2) = (1 + 1)/2 + (1 + 1)/2 = 2 ; G: mean((fake-1)^2) = (4 + 0)/2 = 2
    assert losses.adversarial_discriminator_loss(real, fake, "lsgan").item() == pytest.approx(2.0)
    assert losses.adversarial_generator_loss(fake, "lsgan").item() == pytest.approx(2.0)
    # GAN (log loss): -mean(log sigmoid(real)) - mean(log(1 - sigmoid(fake)))
    sig = torch.sigmoid
    d_expected = -(torch.log(sig(real)).mean() + torch.log(1 - sig(fake)).mean())
    g_expected = -torch.log(sig(fake)).mean()
    assert losses.adversarial_discriminator_loss(real, fake, "gan").item() == pytest.approx(d_expected.item(), rel=1e-6)
    assert losses.adversarial_generator_loss(fake, "gan").item() == pytest.approx(g_expected.item(), rel=1e-6)
    with pytest.raises(ValueError, match="unknown adversarial loss"):
        losses.adversarial_generator_loss(fake, "wgan")


def test_effect_prior_loss_is_the_inverse_objective_with_prior_labels():
    prior = torch.tensor([[1.0, -1.0]])
    mean, std = torch.tensor([[0.5, 0.0]]), torch.tensor([[0.1, 0.2]])
    noise = torch.tensor([[1.0, -1.0]])
    # sample = mean + noise * std = [0.6, -0.2]; |1 - 0.6| + |-1 + 0.2| = 1.2
    assert losses.effect_prior_loss(prior, mean, std, noise).item() == pytest.approx(1.2)


def test_per_dim_reduction_divides_each_term_by_its_dims():
    x, x_cyc = torch.tensor([[1.0, 2.0]]), torch.tensor([[1.5, 1.0]])  # |.|_1 = 1.5 over 2 dims
    y, y_cyc = torch.tensor([[0.0, 0.0, 1.0]]), torch.tensor([[0.0, 2.0, 1.0]])  # 2.0 over 3 dims
    assert losses.state_cycle_loss(x, x_cyc, y, y_cyc, per_dim=True).item() == pytest.approx(1.5 / 2 + 2.0 / 3)
    mp, sp = torch.tensor([[0.0, 1.0]]), torch.tensor([[1.0, 0.5]])
    mq, sq = torch.tensor([[1.0, 1.0]]), torch.tensor([[2.0, 0.5]])
    total = losses.effect_cycle_loss(mp, sp, mq, sq).item()
    assert losses.effect_cycle_loss(mp, sp, mq, sq, per_dim=True).item() == pytest.approx(total / 2)


def test_effect_l1_loss_is_the_public_codes_distance_between_means():
    inverse_mean, map_mean = torch.tensor([[0.5, -1.0], [0.0, 0.0]]), torch.tensor([[0.0, 1.0], [1.0, 0.0]])
    # rows: |0.5| + |-2| = 2.5 and 1.0; batch mean 1.75; per dim / 2
    assert losses.effect_l1_loss(inverse_mean, map_mean).item() == pytest.approx(1.75)
    assert losses.effect_l1_loss(inverse_mean, map_mean, per_dim=True).item() == pytest.approx(0.875)


def test_loss_options_pick_the_effect_loss():
    from morphtransfer.methods import LossOptions

    inv_mean, inv_std = torch.tensor([[0.5, 0.0]]), torch.tensor([[0.1, 0.2]])
    map_mean, map_std = torch.tensor([[0.0, 0.0]]), torch.tensor([[0.3, 0.3]])
    kl = LossOptions(per_dim=False).effect_loss(inv_mean, inv_std, map_mean, map_std)
    assert kl.item() == pytest.approx(losses.effect_cycle_loss(inv_mean, inv_std, map_mean, map_std).item())
    assert LossOptions(per_dim=False, effect="l1").effect_loss(inv_mean, inv_std, map_mean, map_std).item() == pytest.approx(0.5)
    # against a prior: the mean alone for a deterministic inverse model (no sampled noise)
    prior = torch.tensor([[1.0, -1.0]])
    assert LossOptions(per_dim=False, effect="l1").effect_prior_loss(prior, inv_mean, inv_std).item() == pytest.approx(1.5)


def test_effect_relabel_loss_is_l1_between_the_target_action_and_h_of_the_relabelled_one():
    u, relabelled = torch.tensor([[1.0, 0.0, -1.0]]), torch.tensor([[0.5, 0.5, -1.0]])  # |.|_1 = 1.0 over 3 dims
    assert losses.effect_relabel_loss(u, relabelled).item() == pytest.approx(1.0)
    assert losses.effect_relabel_loss(u, relabelled, per_dim=True).item() == pytest.approx(1.0 / 3)
