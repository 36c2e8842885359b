"""Methods = which components exist + which loss terms each phase of the loop uses.

Every method runs through the one loop in :mod:`morphtransfer.training`; adding a
method is one entry in :data:`METHODS` (and, if it needs one, a loss term in
:data:`LOSS_TERMS`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import torch
from torch import nn

from morphtransfer import losses
from morphtransfer.config import LossWeights, NetConfig
from morphtransfer.nets import ActionMap, Discriminator, InverseDynamics, StateMap


class TransferModel(nn.Module):
    """All networks of a transfer: F, G, H, optionally P, D_X, D_Y and the inverse models.

    Shapes are in the normalised state space of each domain; actions are raw (in the
    action boxes).
    """

    def __init__(self, x_dim: int, a_low: np.ndarray, a_high: np.ndarray, y_dim: int, u_low: np.ndarray, u_high: np.ndarray,
                 nets: NetConfig, symmetric: bool = True):
        super().__init__()
        a_dim, u_dim = len(a_low), len(u_low)
        self.F = StateMap(x_dim, y_dim, nets.map_hidden)
        self.G = StateMap(y_dim, x_dim, nets.map_hidden)
        self.H = ActionMap(x_dim, a_dim, u_low, u_high, nets.action_map_hidden, nets.min_std, nets.max_std)
        self.P = ActionMap(y_dim, u_dim, a_low, a_high, nets.action_map_hidden, nets.min_std, nets.max_std) if symmetric else None
        self.D_X = Discriminator(x_dim, nets.discriminator_hidden)
        self.D_Y = Discriminator(y_dim, nets.discriminator_hidden)
        self.inv_X = InverseDynamics(x_dim, a_low, a_high, nets.inverse_hidden, nets.min_std, nets.max_std)
        self.inv_Y = InverseDynamics(y_dim, u_low, u_high, nets.inverse_hidden, nets.min_std, nets.max_std)

    def state_map_parameters(self) -> list[nn.Parameter]:
        """Parameters of the state maps F and G."""
        return list(self.F.parameters()) + list(self.G.parameters())

    def action_map_parameters(self) -> list[nn.Parameter]:
        """Parameters of the action maps H (and P)."""
        maps = [self.H] + ([self.P] if self.P is not None else [])
        return [p for m in maps for p in m.parameters()]

    def discriminator_parameters(self) -> list[nn.Parameter]:
        return list(self.D_X.parameters()) + list(self.D_Y.parameters())


Batch = dict[str, torch.Tensor]  # keys x, a, x_next (source) and y, u, y_next (target)
LossTerm = Callable[[TransferModel, Batch, str], torch.Tensor]


def adversarial_term(m: TransferModel, b: Batch, kind: str) -> torch.Tensor:
    """L_adv(G, D_X) + L_adv(F, D_Y), the maps' side (Eq. 4-5)."""
    return losses.adversarial_generator_loss(m.D_X(m.G(b["y"])), kind) + losses.adversarial_generator_loss(m.D_Y(m.F(b["x"])), kind)


def state_cycle_term(m: TransferModel, b: Batch, kind: str) -> torch.Tensor:
    """L_cyc(G, F) (Eq. 6)."""
    return losses.state_cycle_loss(b["x"], m.G(m.F(b["x"])), b["y"], m.F(m.G(b["y"])))


def effect_fh_term(m: TransferModel, b: Batch, kind: str) -> torch.Tensor:
    """L_eff(F, H) = KL(T^inv_Y(F(x_t), F(x_t+1)) || H(x_t, a_t)) (Eq. 7)."""
    inv_mean, inv_std = m.inv_Y(m.F(b["x"]), m.F(b["x_next"]))
    map_mean, map_std = m.H(b["x"], b["a"])
    return losses.effect_cycle_loss(inv_mean, inv_std, map_mean, map_std)


def effect_gp_term(m: TransferModel, b: Batch, kind: str) -> torch.Tensor:
    """L_eff(G, P) = KL(T^inv_X(G(y_t), G(y_t+1)) || P(y_t, u_t)) (Eq. 7)."""
    assert m.P is not None, "the symmetric effect term needs the map P"
    inv_mean, inv_std = m.inv_X(m.G(b["y"]), m.G(b["y_next"]))
    map_mean, map_std = m.P(b["y"], b["u"])
    return losses.effect_cycle_loss(inv_mean, inv_std, map_mean, map_std)


#: term name -> (function, name of its weight in :class:`LossWeights`)
LOSS_TERMS: dict[str, tuple[LossTerm, str]] = {
    "adversarial": (adversarial_term, "adversarial"),
    "state_cycle": (state_cycle_term, "state_cycle"),
    "effect_FH": (effect_fh_term, "effect"),
    "effect_GP": (effect_gp_term, "effect"),
}


def discriminator_loss(m: TransferModel, b: Batch, kind: str) -> torch.Tensor:
    """Both discriminators' losses on real states vs (detached) translated states."""
    with torch.no_grad():
        fake_x, fake_y = m.G(b["y"]), m.F(b["x"])
    return losses.adversarial_discriminator_loss(m.D_X(b["x"]), m.D_X(fake_x), kind) + losses.adversarial_discriminator_loss(
        m.D_Y(b["y"]), m.D_Y(fake_y), kind
    )


@dataclass(frozen=True)
class Phase:
    """One phase of an outer iteration of Algorithm 2.

    Attributes:
        name: for logs.
        terms: loss terms (keys of :data:`LOSS_TERMS`) summed, with their weights.
        steps: name of the :class:`~morphtransfer.config.TrainConfig` field with its length.
        adversarial: whether the discriminators are trained in this phase.
    """

    name: str
    terms: tuple[str, ...]
    steps: str
    adversarial: bool = False
    #: name of the TrainConfig field scaling the state maps' learning rate (None: 1)
    state_lr_scale: str | None = None


@dataclass(frozen=True)
class Method:
    """A transfer method: its components and the phases of the shared loop."""

    name: str
    description: str
    phases: tuple[Phase, ...]
    symmetric: bool = True
    #: terms of the reward-free selection criterion, evaluated on held-out data
    selection_terms: tuple[str, ...] = ()

    def build(self, x_dim: int, a_low, a_high, y_dim: int, u_low, u_high, nets: NetConfig) -> TransferModel:
        return TransferModel(x_dim, a_low, a_high, y_dim, u_low, u_high, nets, symmetric=self.symmetric)


# lambda2 = 0: adversarial + state cycle (Eq. 4-6) train G and F.
STATE_PHASE = Phase("phase1 (lambda2=0)", ("adversarial", "state_cycle"), "phase1_steps", adversarial=True)

METHODS: dict[str, Method] = {
    "ecc": Method(
        "ecc",
        "Effect cycle-consistency with the symmetric structure (the paper's method)",
        (STATE_PHASE, Phase("phase2 (lambda1=0)", ("effect_FH", "effect_GP"), "phase2_steps", state_lr_scale="phase2_state_lr_scale")),
        symmetric=True,
        selection_terms=("state_cycle", "effect_FH", "effect_GP"),
    ),
    "ecc-nosym": Method(
        "ecc-nosym",
        "Effect cycle-consistency without the symmetric structure (no P, no L_eff(G, P))",
        (STATE_PHASE, Phase("phase2 (lambda1=0)", ("effect_FH",), "phase2_steps", state_lr_scale="phase2_state_lr_scale")),
        symmetric=False,
        selection_terms=("state_cycle", "effect_FH"),
    ),
}


def get_method(name: str) -> Method:
    """The method called ``name``; a ``ValueError`` naming the known ones otherwise."""
    if name not in METHODS:
        raise ValueError(f"unknown method {name!r}; known methods: {', '.join(sorted(METHODS))}")
    return METHODS[name]


def weighted_loss(method_phase: Phase, model: TransferModel, batch: Batch, weights: LossWeights, kind: str) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """Sum of a phase's weighted terms, and each term's (unweighted) value."""
    parts = {name: LOSS_TERMS[name][0](model, batch, kind) for name in method_phase.terms}
    total = sum(getattr(weights, LOSS_TERMS[name][1]) * value for name, value in parts.items())
    return total, parts  # type: ignore[return-value]
