"""The paper's loss terms, one small pure function each.

Equation numbers are those of the paper (``shared/paper/effect_cycle_consistency.tex``)
counted in order; the LaTeX label is given too, as it is unambiguous. All functions
return the mean over the batch axis (the last axis once dimensions are reduced), keeping
any leading axes: ``[batch, dim]`` inputs give a scalar, ``[members, batch, dim]`` inputs
one value per member (seeds trained together). Norms and KLs sum over dimensions, as the
equations write them; ``per_dim=True`` averages over dimensions instead (the public
code's ``nn.L1Loss``), a constant rescaling of each term that keeps the public code's
weights 10/50/50 meaning what they meant there.
"""

from __future__ import annotations

import torch
from torch.nn import functional as F_


def adversarial_discriminator_loss(real_logits: torch.Tensor, fake_logits: torch.Tensor, kind: str = "lsgan") -> torch.Tensor:
    """The discriminator's side of L_adv: tell real states from translated ones.

    Eq. 4-5 (eq:1, eq:2): max_D E[log D(real)] + E[log(1 - D(fake))], written as a
    loss to minimise; ``"lsgan"`` is the least-squares variant the public code uses:
    E[(D(real) - 1)^2] + E[D(fake)^2].
    """
    if kind == "gan":
        return (F_.binary_cross_entropy_with_logits(real_logits, torch.ones_like(real_logits), reduction="none").mean(dim=-1)
                + F_.binary_cross_entropy_with_logits(fake_logits, torch.zeros_like(fake_logits), reduction="none").mean(dim=-1))
    if kind == "lsgan":
        return ((real_logits - 1) ** 2).mean(dim=-1) + (fake_logits**2).mean(dim=-1)
    raise ValueError(f"unknown adversarial loss {kind!r}; use 'gan' or 'lsgan'")


def adversarial_generator_loss(fake_logits: torch.Tensor, kind: str = "lsgan") -> torch.Tensor:
    """The state map's side of L_adv: make translated states look real.

    Eq. 4-5 (eq:1, eq:2), min over the map, in the non-saturating form
    -E[log D(fake)] (``"gan"``) or E[(D(fake) - 1)^2] (``"lsgan"``).
    """
    if kind == "gan":
        return F_.binary_cross_entropy_with_logits(fake_logits, torch.ones_like(fake_logits), reduction="none").mean(dim=-1)
    if kind == "lsgan":
        return ((fake_logits - 1) ** 2).mean(dim=-1)
    raise ValueError(f"unknown adversarial loss {kind!r}; use 'gan' or 'lsgan'")


def l1(a: torch.Tensor, b: torch.Tensor, per_dim: bool = False) -> torch.Tensor:
    """E[||a - b||_1]: the L1 norm over the last axis, averaged over the batch (``per_dim``: / dims)."""
    norm = (a - b).abs().sum(dim=-1).mean(dim=-1)
    return norm / a.shape[-1] if per_dim else norm


def state_cycle_loss(x: torch.Tensor, x_cycled: torch.Tensor, y: torch.Tensor, y_cycled: torch.Tensor,
                     per_dim: bool = False) -> torch.Tensor:
    """Eq. 6 (eq:3): L_cyc = E||x - G(F(x))||_1 + E||y - F(G(y))||_1."""
    return l1(x, x_cycled, per_dim) + l1(y, y_cycled, per_dim)


def inverse_dynamics_loss(action: torch.Tensor, mean: torch.Tensor, std: torch.Tensor, noise: torch.Tensor | None = None,
                          per_dim: bool = False) -> torch.Tensor:
    """Eq. 8-9 (eq:inverse_train1/2): E||a_t - (mu + eps * sigma)||_1, eps ~ N(0, I)."""
    if noise is None:
        noise = torch.randn_like(mean)
    return l1(action, mean + noise * std, per_dim)


def gaussian_kl(mean_p: torch.Tensor, std_p: torch.Tensor, mean_q: torch.Tensor, std_q: torch.Tensor) -> torch.Tensor:
    """KL(N(mean_p, std_p^2) || N(mean_q, std_q^2)) of diagonal Gaussians, summed over dims."""
    var_p, var_q = std_p**2, std_q**2
    kl = torch.log(std_q / std_p) + (var_p + (mean_p - mean_q) ** 2) / (2 * var_q) - 0.5
    return kl.sum(dim=-1)


def effect_cycle_loss(inverse_mean: torch.Tensor, inverse_std: torch.Tensor, map_mean: torch.Tensor, map_std: torch.Tensor,
                      per_dim: bool = False) -> torch.Tensor:
    """Eq. 7 (eq:act_mapping_train): L_eff(F, H) = KL(T^inv_Y(F(x_t), F(x_t+1)) || H(x_t, a_t)).

    The same function gives L_eff(G, P) with the roles of the domains swapped. The
    KL from the inverse model to the map keeps H mode-covering.
    """
    kl = gaussian_kl(inverse_mean, inverse_std, map_mean, map_std).mean(dim=-1)
    return kl / inverse_mean.shape[-1] if per_dim else kl


def effect_l1_loss(inverse_mean: torch.Tensor, map_mean: torch.Tensor, per_dim: bool = False) -> torch.Tensor:
    """Eq. 7 as the public code computes it: E||T^inv_Y(F(x_t), F(x_t+1)) - H(x_t, a_t)||_1 (deterministic maps)."""
    return l1(inverse_mean, map_mean, per_dim)


def effect_prior_loss(prior_action: torch.Tensor, inverse_mean: torch.Tensor, inverse_std: torch.Tensor,
                      noise: torch.Tensor | None = None, per_dim: bool = False) -> torch.Tensor:
    """Effect term against a fixed action prior H0 (the public code's first phase; not in the paper).

    Eq. 8-9's objective on translated transitions: E||H0(a_t) - (mu + eps * sigma)||_1 with
    (mu, sigma) = T^inv_Y(F(x_t), F(x_t+1)): F must make transitions whose effect the
    target's inverse model reads as the prior's action.
    """
    return inverse_dynamics_loss(prior_action, inverse_mean, inverse_std, noise, per_dim)


def effect_relabel_loss(action: torch.Tensor, relabelled: torch.Tensor, per_dim: bool = False) -> torch.Tensor:
    """Effect relabelling on target transitions (not in the paper): E||u_t - H(G(y_t), a'_t)||_1.

    ``a'_t = T^inv_X(G(y_t), G(y_t+1))`` is the source action whose effect the translated
    transition shows; the action map must send it back to the target action that made
    the transition. ``relabelled`` is H's output for it.
    """
    return l1(action, relabelled, per_dim)


# ---------------------------------------------------------------------------- baselines (methods dcc, cyclegan)
def action_cycle_loss(a: torch.Tensor, a_cycled: torch.Tensor, u: torch.Tensor, u_cycled: torch.Tensor,
                      per_dim: bool = False) -> torch.Tensor:
    """The action maps' cycle (DCC, CycleGAN): E||a - P(H(a))||_1 + E||u - H(P(u))||_1."""
    return l1(a, a_cycled, per_dim) + l1(u, u_cycled, per_dim)


def forward_model_loss(next_state: torch.Tensor, predicted: torch.Tensor, per_dim: bool = False) -> torch.Tensor:
    """DCC's source forward model: E||x_t+1 - T_X(x_t, a_t)||_1."""
    return l1(next_state, predicted, per_dim)


def dynamics_cycle_loss(predicted_next: torch.Tensor, translated_next: torch.Tensor, per_dim: bool = False) -> torch.Tensor:
    """DCC's dynamics cycle: E||T_X(G(y_t), P(u_t)) - G(y_t+1)||_1.

    The source's forward model, run on the translated state and action, must land where
    the translated next state is.
    """
    return l1(predicted_next, translated_next, per_dim)
