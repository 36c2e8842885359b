"""Methods = which components exist + which loss terms each phase of the loop uses.

Every method runs through the one loop in :mod:`morphtransfer.training`; adding a
method is one entry in :data:`METHODS` (and, if it needs one, a loss term in
:data:`LOSS_TERMS`).

The baselines: ``cyclegan`` (the ECC paper's one sentence; no public code exists) and
``dcc``, as the official DCC code (sjtuzq/Cycle_Dynamics, ``cross_morphology/cycle_transfer/``)
trains it. The ECC paper writes DCC's equations mirrored (F: X -> Y and a forward model
of the target) but says it followed the official code; so do we: one state map G: Y -> X
and a forward model of the source, T_X.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from morphtransfer import losses
from morphtransfer.config import ActionPriorConfig, LossWeights, NetConfig, SharedStateConfig
from morphtransfer.nets import ActionMap, Discriminator, ForwardModel, InverseDynamics, MemberLinear, StateMap, stack_members


class TransferModel(nn.Module):
    """All networks of a transfer: F, G, H, optionally P, D_X, D_Y and the inverse models.

    Shapes are in the normalised state space of each domain; actions are raw (in the
    action boxes). ``members`` independent copies (seeds) share the module: every
    network maps ``[members, batch, dim]`` (:mod:`morphtransfer.nets`).

    The baselines add components: ``state_free_actions`` builds H: a -> u and P: u -> a
    (no state input), ``action_discriminators`` D_A and D_U on source and target actions,
    ``forward_model`` the source's dynamics model T_X(x, a) -> x' (DCC).
    """

    def __init__(self, x_dim: int, a_low: np.ndarray, a_high: np.ndarray, y_dim: int, u_low: np.ndarray, u_high: np.ndarray,
                 nets: NetConfig, symmetric: bool = True, action_prior: ActionPriorConfig | Sequence[ActionPriorConfig] | None = None,
                 members: int = 1, state_free_actions: bool = False, action_discriminators: bool = False,
                 forward_model: bool = False):
        super().__init__()
        self.members = members
        a_dim, u_dim = len(a_low), len(u_low)
        self.has_action_prior = False
        self.blends = False  #: whether the prior is held as weight matrices (:func:`blend_actuators`) rather than copies
        self._action_dims = (len(a_low), len(u_low))
        self.set_action_prior(action_prior)
        k = members
        self.F = StateMap(x_dim, y_dim, nets.map_hidden, k)
        self.G = StateMap(y_dim, x_dim, nets.map_hidden, k)
        h_state, p_state = (0, 0) if state_free_actions else (x_dim, y_dim)
        self.H = ActionMap(h_state, a_dim, u_low, u_high, nets.action_map_hidden, nets.min_std, nets.max_std, k)
        self.P = ActionMap(p_state, u_dim, a_low, a_high, nets.action_map_hidden, nets.min_std, nets.max_std, k) if symmetric else None
        self.D_X = Discriminator(x_dim, nets.discriminator_hidden, k)
        self.D_Y = Discriminator(y_dim, nets.discriminator_hidden, k)
        self.inv_X = InverseDynamics(x_dim, a_low, a_high, nets.inverse_hidden, nets.min_std, nets.max_std, k)
        self.inv_Y = InverseDynamics(y_dim, u_low, u_high, nets.inverse_hidden, nets.min_std, nets.max_std, k)
        # Built after the ECC networks, so that the ECC methods' initialisation under a seed is unchanged.
        self.D_A = Discriminator(a_dim, nets.discriminator_hidden, k) if action_discriminators else None
        self.D_U = Discriminator(u_dim, nets.discriminator_hidden, k) if action_discriminators else None
        self.T_X = ForwardModel(x_dim, a_dim, nets.inverse_hidden, k) if forward_model else None

    def set_action_prior(self, action_prior: ActionPriorConfig | Sequence[ActionPriorConfig] | None) -> None:
        """The joint pairing the prior terms read: one for every member, or one per member (``None``: none).

        Not saved in the state dict: it comes from the config, which checkpoints hold.
        """
        priors = [action_prior] * self.members if isinstance(action_prior, ActionPriorConfig) else list(action_prior or [])
        if not (priors and all(p.given for p in priors)):
            return
        if len(priors) != self.members:
            raise ValueError(f"{len(priors)} action priors for {self.members} members")
        a_dim, u_dim = self._action_dims
        device = next(self.parameters(), torch.empty(0)).device  # none yet while the model is being built
        if any(p.blends for p in priors):  # every member's table as a matrix [members, drives, reads]
            for prior in priors:
                for name, reads, drives, roles in (("source_to_target", a_dim, u_dim, ("source", "target")),
                                                   ("target_to_source", u_dim, a_dim, ("target", "source"))):
                    if getattr(prior, name):  # an index list: its indices checked before it becomes rows
                        _check_prior(getattr(prior, name), reads, drives, name, *roles)
                    _check_weights(prior.weights(name, reads), reads, drives, name, *roles)
            for name, direction, reads in (("_prior_u_weight", "source_to_target", a_dim), ("_prior_a_weight", "target_to_source", u_dim)):
                weights = [p.weights(direction, reads) for p in priors]
                self.register_buffer(name, torch.as_tensor(weights, dtype=torch.float32, device=device), persistent=False)
            self.has_action_prior = self.blends = True
            return
        for prior in priors:
            _check_prior(prior.source_to_target, a_dim, u_dim, "source_to_target", "source", "target")
            _check_prior(prior.target_to_source, u_dim, a_dim, "target_to_source", "target", "source")
        # [members, dims]: a member may have its own pairing
        rows = {"_prior_u_index": [p.source_to_target for p in priors], "_prior_a_index": [p.target_to_source for p in priors]}
        # sign per copy: +1 copy, -1 mirrored copy, 0 no counterpart (held at the box's centre)
        signs = {"_prior_u_sign": [p.signs("source_to_target") for p in priors], "_prior_a_sign": [p.signs("target_to_source") for p in priors]}
        for name, value in rows.items():
            self.register_buffer(name, torch.as_tensor(value, dtype=torch.long, device=device), persistent=False)
        for name, value in signs.items():
            self.register_buffer(name, torch.as_tensor(value, device=device), persistent=False)
        self.has_action_prior, self.blends = True, False

    def set_shared_state(self, shared: SharedStateConfig, source_normalizers: Sequence[Any], target_normalizers: Sequence[Any]) -> None:
        """G and F copy the entries both robots share (``shared``) instead of learning them, one normaliser pair a member.

        In normalised units the copy of ``y_t`` into ``x_s`` is ``y_t * sd_y,t / sd_x,s + (mu_y,t - mu_x,s) / sd_x,s``
        (and the other way for F), so that in raw units it is exact.
        """
        if not shared.source:
            return
        if not len(source_normalizers) == len(target_normalizers) == self.members:
            raise ValueError(f"{len(source_normalizers)} source and {len(target_normalizers)} target normalisers for {self.members} members")
        src, tgt = np.asarray(shared.source), np.asarray(shared.target)
        mx, sx = (np.stack([np.asarray(getattr(n, f))[src] for n in source_normalizers]) for f in ("mean", "std"))  # [members, n]
        my, sy = (np.stack([np.asarray(getattr(n, f))[tgt] for n in target_normalizers]) for f in ("mean", "std"))
        device = next(self.parameters()).device
        rows = lambda v: torch.as_tensor(v, dtype=torch.float32, device=device)  # noqa: E731
        index = lambda i: torch.as_tensor(i, dtype=torch.long, device=device)  # noqa: E731
        self.G.pin(index(src), index(tgt), rows(sy / sx), rows((my - mx) / sx))
        self.F.pin(index(tgt), index(src), rows(sx / sy), rows((mx - my) / sy))

    def member(self, k: int) -> TransferModel:
        """Member ``k`` alone, as a one-member model (a single-seed model)."""
        one = copy.deepcopy(self)
        for layer in one.modules():
            if isinstance(layer, MemberLinear):
                for p in ("weight", "bias"):
                    full = getattr(layer, p)
                    setattr(layer, p, nn.Parameter(full.data[k : k + 1].clone(), requires_grad=full.requires_grad))
        if self.has_action_prior:
            names = ("_prior_u_weight", "_prior_a_weight") if self.blends else ("_prior_u_index", "_prior_a_index", "_prior_u_sign", "_prior_a_sign")
            for name in names:
                setattr(one, name, getattr(self, name)[k : k + 1].clone())
        one.F.pin_member(k)
        one.G.pin_member(k)
        one.members = 1
        return one

    def prior_target_action(self, a: torch.Tensor) -> torch.Tensor:
        """H0(a): each target actuator copies its source actuator, rescaled between the boxes (mirrored where its sign is -1,
        the box's centre where it is 0), or blends them as its row of weights says."""
        if self.blends:
            return blend_actuators(a, self._prior_u_weight, self.inv_X, self.inv_Y)
        return copy_actuators(a, self._prior_u_index, self._prior_u_sign, self.inv_X, self.inv_Y)

    def prior_source_action(self, u: torch.Tensor) -> torch.Tensor:
        """P0(u): each source actuator copies its target actuator, rescaled between the boxes (mirrored where its sign is -1,
        the box's centre where it is 0), or blends them as its row of weights says."""
        if self.blends:
            return blend_actuators(u, self._prior_a_weight, self.inv_Y, self.inv_X)
        return copy_actuators(u, self._prior_a_index, self._prior_a_sign, self.inv_Y, self.inv_X)

    def state_map_parameters(self) -> list[nn.Parameter]:
        """Parameters of the state maps F and G."""
        return list(self.F.parameters()) + list(self.G.parameters())

    def action_map_parameters(self) -> list[nn.Parameter]:
        """Parameters of the action maps H (and P)."""
        maps = [self.H] + ([self.P] if self.P is not None else [])
        return [p for m in maps for p in m.parameters()]

    def discriminator_parameters(self) -> list[nn.Parameter]:
        """Parameters of every discriminator (D_X, D_Y and, where built, D_A, D_U)."""
        return [p for d in (self.D_X, self.D_Y, self.D_A, self.D_U) if d is not None for p in d.parameters()]


def copy_actuators(action: torch.Tensor, index: torch.Tensor, sign: torch.Tensor, from_box: Any, to_box: Any) -> torch.Tensor:
    """``out_i = action[index_i]`` mapped from ``from_box``'s action box to ``to_box``'s, flipped where ``sign_i`` is -1
    and the centre of ``to_box`` where it is 0.

    ``index``/``sign`` are ``[members, dims]``: member k's rows of ``action``
    (``[members, batch, dim]``; ``[batch, dim]`` for one member) use row k. The boxes are
    those of the domains' inverse models (their ``low``/``high`` buffers), or any object
    with ``low``/``high`` tensors: the hand-made maps of ``bench.handmade_maps`` use the
    action spaces'.
    """
    if action.dim() == 2 or len(index) == 1:
        index, sign = index[0], sign[0]
        picked = action[..., index]
    else:
        picked = torch.gather(action, -1, index[:, None, :].expand(*action.shape[:-1], index.shape[-1]))
        index, sign = index[:, None, :], sign[:, None, :]
    unit = (picked - from_box.low[index]) / (from_box.high[index] - from_box.low[index])
    unit = torch.where(sign < 0, 1.0 - unit, unit)
    unit = torch.where(sign == 0, torch.full_like(unit, 0.5), unit)
    return to_box.low + unit * (to_box.high - to_box.low)


def blend_actuators(action: torch.Tensor, weights: torch.Tensor, from_box: Any, to_box: Any) -> torch.Tensor:
    """``out_i = c_i + r_i * clip(sum_k w_ik (action_k - c_k) / r_k, -1, 1)``: each output actuator a blend of the input
    ones in their boxes' units (``c`` a box's centre, ``r`` its half-width).

    ``weights`` is ``[members, out, in]``: member k's rows of ``action`` (``[members, batch, in]``;
    ``[batch, in]`` for one member) use matrix k. A one-hot row is :func:`copy_actuators`' copy
    (``-1``: mirrored), a row of zeros holds the actuator at its box's centre.
    """
    c_in, r_in = (from_box.high + from_box.low) / 2, (from_box.high - from_box.low) / 2
    c_out, r_out = (to_box.high + to_box.low) / 2, (to_box.high - to_box.low) / 2
    unit = (action - c_in) / r_in
    if action.dim() == 2 or len(weights) == 1:
        mixed = unit @ weights[0].T
    else:
        mixed = torch.einsum("mbi,moi->mbo", unit, weights)
    return c_out + r_out * mixed.clamp(-1.0, 1.0)


def _check_weights(weights: list[list[float]], from_dim: int, to_dim: int, name: str, from_role: str, to_role: str) -> None:
    if len(weights) != to_dim or len(weights[0]) != from_dim:
        raise ValueError(f"action_prior.{name}_weights is {len(weights)} x {len(weights[0])}; the {to_role} action has {to_dim} dims "
                         f"and the {from_role} action {from_dim} (a row per {to_role} actuator, a weight per {from_role} one)")


def _check_prior(index: list[int], from_dim: int, to_dim: int, name: str, from_role: str, to_role: str) -> None:
    if len(index) != to_dim:
        raise ValueError(f"action_prior.{name} has {len(index)} entries; the {to_role} action has {to_dim} dims")
    bad = [i for i in index if not 0 <= i < from_dim]
    if bad:
        raise ValueError(f"action_prior.{name}: indices {bad} are outside the {from_role} action's {from_dim} dims")


#: keys x, a, x_next (source) and y, u, y_next (target), each ``[members, batch, dim]``; and the
#: reparameterisation noise of the terms in :data:`NOISE`, as ``"noise:<term>"``
Batch = dict[str, torch.Tensor]


@dataclass(frozen=True)
class LossOptions:
    """How the terms are computed: the adversarial loss kind and the reduction over dims."""

    adversarial: str = "lsgan"  # "lsgan" | "gan"
    per_dim: bool = True  # average norms/KLs over dimensions (the public code) instead of summing
    effect: str = "kl"  # "kl" (Eq. 7, Gaussian) | "l1" (the public code: means only, deterministic inverse models)

    @property
    def deterministic_inverse(self) -> bool:
        """Inverse models read as their mean alone (trained and used without sampling)."""
        return self.effect == "l1"

    def effect_loss(self, inv_mean, inv_std, map_mean, map_std) -> torch.Tensor:
        """The effect term between an inverse model's reading and an action map's output."""
        if self.effect == "l1":
            return losses.effect_l1_loss(inv_mean, map_mean, per_dim=self.per_dim)
        return losses.effect_cycle_loss(inv_mean, inv_std, map_mean, map_std, per_dim=self.per_dim)

    def effect_prior_loss(self, prior_action, inv_mean, inv_std, noise: torch.Tensor | None = None) -> torch.Tensor:
        """The effect term against a fixed prior action (no sampling for a deterministic inverse model)."""
        noise = torch.zeros_like(inv_mean) if self.deterministic_inverse else noise
        return losses.effect_prior_loss(prior_action, inv_mean, inv_std, noise=noise, per_dim=self.per_dim)


LossTerm = Callable[[TransferModel, Batch, LossOptions], torch.Tensor]


def adversarial_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """L_adv(G, D_X) + L_adv(F, D_Y), the maps' side (Eq. 4-5)."""
    return (losses.adversarial_generator_loss(m.D_X(m.G(b["y"])), o.adversarial)
            + losses.adversarial_generator_loss(m.D_Y(m.F(b["x"])), o.adversarial))


def state_cycle_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """L_cyc(G, F) (Eq. 6)."""
    return losses.state_cycle_loss(b["x"], m.G(m.F(b["x"])), b["y"], m.F(m.G(b["y"])), o.per_dim)


def effect_fh_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """L_eff(F, H) = KL(T^inv_Y(F(x_t), F(x_t+1)) || H(x_t, a_t)) (Eq. 7; L1 of the means with effect "l1")."""
    return o.effect_loss(*m.inv_Y(m.F(b["x"]), m.F(b["x_next"])), *m.H(b["x"], b["a"]))


def effect_gp_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """L_eff(G, P) = KL(T^inv_X(G(y_t), G(y_t+1)) || P(y_t, u_t)) (Eq. 7; L1 of the means with effect "l1")."""
    assert m.P is not None, "the symmetric effect term needs the map P"
    return o.effect_loss(*m.inv_X(m.G(b["y"]), m.G(b["y_next"])), *m.P(b["y"], b["u"]))


def effect_prior_fh_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """L1(T^inv_Y(F(x_t), F(x_t+1)), H0(a_t)) with the fixed action prior H0 (public code's phase 1)."""
    return o.effect_prior_loss(m.prior_target_action(b["a"]), *m.inv_Y(m.F(b["x"]), m.F(b["x_next"])), b.get("noise:effect_prior_FH"))


def effect_prior_gp_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """L1(T^inv_X(G(y_t), G(y_t+1)), P0(u_t)) with the fixed action prior P0."""
    return o.effect_prior_loss(m.prior_source_action(b["u"]), *m.inv_X(m.G(b["y"]), m.G(b["y_next"])), b.get("noise:effect_prior_GP"))


def effect_relabel_h_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """L1(H(G(y_t), T^inv_X(G(y_t), G(y_t+1))), u_t): the source-side effect of a target transition, mapped by H,
    is the target action that made it (on target data; the inverse model read at its mean)."""
    x, x_next = m.G(b["y"]), m.G(b["y_next"])
    return losses.effect_relabel_loss(b["u"], m.H(x, m.inv_X(x, x_next)[0])[0], o.per_dim)


# ---- the baselines' terms (state-free action maps: their state argument is ignored)
def _translated_source_action(m: TransferModel, b: Batch, prior: bool) -> torch.Tensor:
    """P(u_t), or the action prior's copy P0(u_t) (DCC's first state-map phase)."""
    if prior:
        return m.prior_source_action(b["u"])
    assert m.P is not None, "DCC's terms need the map P"
    return m.P(b["y"], b["u"])[0]


def _dcc_adversarial(m: TransferModel, b: Batch, o: LossOptions, prior: bool) -> torch.Tensor:
    assert m.T_X is not None, "DCC's terms need the forward model T_X"
    x = m.G(b["y"])
    return (losses.adversarial_generator_loss(m.D_X(x), o.adversarial)
            + losses.adversarial_generator_loss(m.D_X(m.T_X(x, _translated_source_action(m, b, prior))), o.adversarial))


def _dynamics_cycle(m: TransferModel, b: Batch, o: LossOptions, prior: bool) -> torch.Tensor:
    assert m.T_X is not None, "DCC's terms need the forward model T_X"
    return losses.dynamics_cycle_loss(m.T_X(m.G(b["y"]), _translated_source_action(m, b, prior)), m.G(b["y_next"]), o.per_dim)


def dcc_adversarial_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """DCC's state adversarial: G(y_t) and the predicted T_X(G(y_t), P(u_t)) should look like source states."""
    return _dcc_adversarial(m, b, o, prior=False)


def dcc_adversarial_prior_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """:func:`dcc_adversarial_term` with the action prior P0 in place of P."""
    return _dcc_adversarial(m, b, o, prior=True)


def dynamics_cycle_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """DCC's dynamics cycle: L1(T_X(G(y_t), P(u_t)), G(y_t+1))."""
    return _dynamics_cycle(m, b, o, prior=False)


def dynamics_cycle_prior_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """:func:`dynamics_cycle_term` with the action prior P0 in place of P."""
    return _dynamics_cycle(m, b, o, prior=True)


def action_adversarial_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """H(a_t) should look like target actions to D_U, P(u_t) like source actions to D_A (DCC, CycleGAN)."""
    assert m.P is not None and m.D_A is not None and m.D_U is not None, "the action adversarial needs P, D_A and D_U"
    return (losses.adversarial_generator_loss(m.D_U(m.H(b["x"], b["a"])[0]), o.adversarial)
            + losses.adversarial_generator_loss(m.D_A(m.P(b["y"], b["u"])[0]), o.adversarial))


def action_cycle_term(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """L1(P(H(a)), a) + L1(H(P(u)), u) (DCC, CycleGAN); a stateful map reads the translated state."""
    assert m.P is not None, "the action cycle needs the map P"
    u_of_a, a_of_u = m.H(b["x"], b["a"])[0], m.P(b["y"], b["u"])[0]
    y_of_x, x_of_y = (m.F(b["x"]), m.G(b["y"])) if m.H.uses_state else (b["y"], b["x"])  # ignored by state-free maps
    return losses.action_cycle_loss(b["a"], m.P(y_of_x, u_of_a)[0], b["u"], m.H(x_of_y, a_of_u)[0], o.per_dim)


#: term name -> (function, name of its weight in :class:`LossWeights`)
LOSS_TERMS: dict[str, tuple[LossTerm, str]] = {
    "adversarial": (adversarial_term, "adversarial"),
    "state_cycle": (state_cycle_term, "state_cycle"),
    "effect_FH": (effect_fh_term, "effect"),
    "effect_GP": (effect_gp_term, "effect"),
    "effect_prior_FH": (effect_prior_fh_term, "effect"),
    "effect_prior_GP": (effect_prior_gp_term, "effect"),
    "effect_relabel_H": (effect_relabel_h_term, "effect"),
    "dcc_adversarial": (dcc_adversarial_term, "adversarial"),
    "dcc_adversarial_prior": (dcc_adversarial_prior_term, "adversarial"),
    "dynamics_cycle": (dynamics_cycle_term, "dynamics_cycle"),
    "dynamics_cycle_prior": (dynamics_cycle_prior_term, "dynamics_cycle"),
    "action_adversarial": (action_adversarial_term, "action_adversarial"),
    "action_cycle": (action_cycle_term, "action_cycle"),
}


#: Terms that sample (the reparameterised inverse-model reading, unless it is deterministic),
#: and the domain whose action dims their noise has: the loop draws it from each member's
#: own generator, so that a member's run does not depend on the others.
NOISE: dict[str, str] = {"effect_prior_FH": "target", "effect_prior_GP": "source"}


def discriminator_loss(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """Both discriminators' losses on real states vs (detached) translated states."""
    with torch.no_grad():
        fake_x, fake_y = m.G(b["y"]), m.F(b["x"])
    return losses.adversarial_discriminator_loss(m.D_X(b["x"]), m.D_X(fake_x), o.adversarial) + losses.adversarial_discriminator_loss(
        m.D_Y(b["y"]), m.D_Y(fake_y), o.adversarial
    )


def action_discriminator_loss(m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """D_A on real source actions vs P(u), D_U on real target actions vs H(a) (detached)."""
    assert m.P is not None and m.D_A is not None and m.D_U is not None
    with torch.no_grad():
        fake_u, fake_a = m.H(b["x"], b["a"])[0], m.P(b["y"], b["u"])[0]
    return (losses.adversarial_discriminator_loss(m.D_U(b["u"]), m.D_U(fake_u), o.adversarial)
            + losses.adversarial_discriminator_loss(m.D_A(b["a"]), m.D_A(fake_a), o.adversarial))


def _dcc_state_discriminator_loss(m: TransferModel, b: Batch, o: LossOptions, prior: bool) -> torch.Tensor:
    assert m.T_X is not None
    with torch.no_grad():
        x = m.G(b["y"])
        predicted = m.T_X(x, _translated_source_action(m, b, prior))
    real = m.D_X(b["x"])
    return (losses.adversarial_discriminator_loss(real, m.D_X(x), o.adversarial)
            + losses.adversarial_discriminator_loss(real, m.D_X(predicted), o.adversarial))


#: discriminator set -> its loss; a phase names the sets it trains (:attr:`Phase.adversarial`)
DISCRIMINATORS: dict[str, LossTerm] = {
    "states": discriminator_loss,  # D_X and D_Y on translated states (ECC, CycleGAN)
    "actions": action_discriminator_loss,  # D_A and D_U (DCC, CycleGAN)
    "source_states": lambda m, b, o: _dcc_state_discriminator_loss(m, b, o, prior=False),  # D_X on G(y) and T_X(G(y), P(u)) (DCC)
    "source_states_prior": lambda m, b, o: _dcc_state_discriminator_loss(m, b, o, prior=True),  # the same with P0
}


def discriminators_loss(names: Sequence[str], m: TransferModel, b: Batch, o: LossOptions) -> torch.Tensor:
    """The summed losses of the discriminator sets ``names``."""
    return sum(DISCRIMINATORS[name](m, b, o) for name in names)  # type: ignore[return-value]


@dataclass(frozen=True)
class Phase:
    """One phase of an outer iteration of Algorithm 2.

    Attributes:
        name: for logs.
        terms: loss terms (keys of :data:`LOSS_TERMS`) summed, with their weights.
        steps: name of the :class:`~morphtransfer.config.TrainConfig` field with its length.
        adversarial: the discriminator sets trained in this phase.
    """

    name: str
    terms: tuple[str, ...]
    steps: str
    #: the discriminator sets (keys of :data:`DISCRIMINATORS`) trained in this phase
    adversarial: tuple[str, ...] = ()
    #: name of the TrainConfig field scaling the state maps' learning rate (None: 1)
    state_lr_scale: str | None = None
    #: run only in the first outer iteration (a warm start)
    first_iteration_only: bool = False
    #: run in every outer iteration but the first (what replaces a warm start)
    after_first_iteration: bool = False
    #: which maps this phase's updates move ("state_maps", "action_maps"); the others are held
    trains: tuple[str, ...] = ("state_maps", "action_maps")


@dataclass(frozen=True)
class Method:
    """A transfer method: its components and the phases of the shared loop."""

    name: str
    description: str
    phases: tuple[Phase, ...]
    symmetric: bool = True
    #: terms of the reward-free selection criterion, evaluated on held-out data
    selection_terms: tuple[str, ...] = ()
    #: needs ``config.action_prior`` (a hand-made joint correspondence)
    needs_action_prior: bool = False
    #: trains the inverse-dynamics models first (the effect terms read them)
    inverse_models: bool = True
    #: trains and freezes the source's forward model T_X first (DCC)
    forward_model: bool = False
    #: H: a -> u and P: u -> a take no state (DCC, CycleGAN)
    state_free_actions: bool = False
    #: builds D_A and D_U on actions (DCC, CycleGAN)
    action_discriminators: bool = False
    #: the effect loss that ``train.effect_loss: auto`` gives it: "kl" (the paper) or "l1" (the public code)
    effect_loss: str = "kl"
    #: the action maps are the pair's joint table (``action_prior``) itself: u = H0(a); H and P are not trained
    table_actions: bool = False

    def effect_loss_of(self, setting: str) -> str:
        """The effect loss a ``train.effect_loss`` setting gives this method: ``"auto"`` is its own."""
        return self.effect_loss if setting == "auto" else setting

    def selection_draws_noise(self, effect_loss: str) -> bool:
        """Whether scoring a checkpoint by the reward-free criterion draws from the members' training noise streams.

        Its sampled terms (:data:`NOISE`) do so under a Gaussian effect loss, so that a fit
        that scores them trains on from another point of the stream; otherwise no criterion
        changes what is trained, and one fit's checkpoints serve every criterion.
        """
        return self.effect_loss_of(effect_loss) != "l1" and any(t in NOISE for t in self.selection_terms)

    def check_model(self, model: TransferModel, built_for: str = "") -> None:
        """Raise a ValueError naming what ``model`` (maps built for method ``built_for``) lacks to be trained by this method."""
        uses_state = getattr(model.H, "uses_state", None)  # unknown for a hand-made H
        wanted = {"P, the target-to-source action map": self.symmetric and model.P is None,
                  "the source's forward model T_X": self.forward_model and model.T_X is None,
                  "the action discriminators D_A, D_U": self.action_discriminators and model.D_A is None,
                  "state-free action maps (a -> u)": self.state_free_actions and uses_state is True,
                  "action maps that read the state": not self.state_free_actions and uses_state is False}
        missing = [name for name, lacking in wanted.items() if lacking]
        if missing:
            raise ValueError(f"maps built{f' for method {built_for!r}' if built_for else ''} cannot be trained by method "
                             f"{self.name!r}: it needs {', '.join(missing)}")

    def check_action_priors(self, priors: Sequence[ActionPriorConfig | None]) -> None:
        """Fail, naming what to set, if the method needs an action prior and a member has none."""
        if self.needs_action_prior and not all(p is not None and p.given for p in priors):
            raise ValueError(f"method {self.name!r} needs an action prior: set action_prior.source_to_target and "
                             "action_prior.target_to_source in the pair's config")

    def build(self, x_dim: int, a_low, a_high, y_dim: int, u_low, u_high, nets: NetConfig,
              action_prior: ActionPriorConfig | Sequence[ActionPriorConfig] | None = None,
              seeds: Sequence[int] | None = None) -> TransferModel:
        """The networks, one member per seed in ``seeds``, each initialised as a fit with that seed alone would be.

        ``action_prior``: one for every member, or one per member (candidate pairings
        side by side). ``seeds=None``: one member, initialised from torch's current random state.
        """
        priors = [action_prior] if isinstance(action_prior, ActionPriorConfig) or action_prior is None else list(action_prior)
        self.check_action_priors(priors)
        if len(priors) > 1 and len(priors) != len(seeds or [None]):
            raise ValueError(f"{len(priors)} action priors for {len(seeds or [None])} members")

        def make(members: int = 1, prior=None) -> TransferModel:
            return TransferModel(x_dim, a_low, a_high, y_dim, u_low, u_high, nets, symmetric=self.symmetric,
                                 action_prior=prior if self.needs_action_prior else None, members=members,
                                 state_free_actions=self.state_free_actions, action_discriminators=self.action_discriminators,
                                 forward_model=self.forward_model)

        if seeds is None:
            return make(prior=priors[0])
        per_member = priors * len(seeds) if len(priors) == 1 else priors
        members = []
        for seed, prior in zip(seeds, per_member):
            torch.manual_seed(seed)
            members.append(make(prior=prior))
        if len(members) == 1:
            return members[0]
        return stack_members(members, make(len(members), per_member))  # type: ignore[return-value]


# lambda2 = 0: adversarial + state cycle (Eq. 4-6) train G and F.
STATE_PHASE = Phase("phase1 (lambda2=0)", ("adversarial", "state_cycle"), "phase1_steps", adversarial=("states",))
# The public code's warm start: the effect terms read the hand-made joint correspondence (action_prior).
PRIOR_WARM_START = Phase("warm start (action prior)", ("adversarial", "state_cycle", "effect_prior_FH", "effect_prior_GP"),
                         "phase1_steps", adversarial=("states",), first_iteration_only=True)
PRIOR_JOINT_TERMS = ("adversarial", "state_cycle", "effect_FH", "effect_prior_GP")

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
    "ecc-prior": Method(
        "ecc-prior",
        "ECC as the public code trains it: a warm start whose effect terms use a hand-made joint "
        "correspondence (action_prior), then all terms together with a learned H and P kept at the prior",
        (PRIOR_WARM_START, Phase("joint (lambda1, lambda2 > 0)", PRIOR_JOINT_TERMS, "phase2_steps", adversarial=("states",),
                                 state_lr_scale="phase2_state_lr_scale")),
        symmetric=True,  # P is built (and saved) but never trained: the public code keeps it at the prior
        selection_terms=("state_cycle", "effect_FH", "effect_prior_GP"),
        needs_action_prior=True,
        effect_loss="l1",
    ),
    "ecc-prior-relabel": Method(
        "ecc-prior-relabel",
        "ecc-prior whose joint phase adds effect relabelling on target transitions: H(G(y_t), T^inv_X(G(y_t), G(y_t+1))) "
        "should be u_t (most useful on the target policy data of rounds)",
        (PRIOR_WARM_START, Phase("joint + relabel", (*PRIOR_JOINT_TERMS, "effect_relabel_H"), "phase2_steps",
                                 adversarial=("states",), state_lr_scale="phase2_state_lr_scale")),
        symmetric=True,
        selection_terms=("state_cycle", "effect_FH", "effect_prior_GP", "effect_relabel_H"),
        needs_action_prior=True,
        effect_loss="l1",
    ),
    "cyclegan": Method(
        "cyclegan",
        "CycleGAN baseline: state maps by adversarial + state cycle, state-free action maps by action adversarial + "
        "action cycle; no dynamics or effect term",
        (STATE_PHASE, Phase("actions", ("action_adversarial", "action_cycle"), "phase2_steps", adversarial=("actions",))),
        selection_terms=("state_cycle", "action_cycle"),
        inverse_models=False,
        state_free_actions=True,
        action_discriminators=True,
    ),
    # DCC as its official code (sjtuzq/Cycle_Dynamics, cross_morphology/cycle_transfer/) trains it: the ECC paper
    # writes DCC's equations mirrored (F: X -> Y and a target forward model) but says it followed that code, as we do.
    # `trains` says which maps a phase moves (the code's learning rates of 0); every discriminator trains in every
    # phase. Not reproduced: the code's pool of 128 past fakes for the discriminators.
    "dcc": Method(
        "dcc",
        "Dynamics cycle-consistency (DCC) baseline: G alone, the source's frozen forward model, state-free action maps; "
        "alternating state-map and action-map phases, the first state-map phase with the action prior as H and P",
        (
            Phase("state map (action prior)", ("dcc_adversarial_prior", "dynamics_cycle_prior"), "phase1_steps",
                  adversarial=("source_states_prior",), first_iteration_only=True, trains=("state_maps",)),
            Phase("state map", ("dcc_adversarial", "dynamics_cycle"), "phase1_steps",
                  adversarial=("source_states", "actions"), after_first_iteration=True, trains=("state_maps",)),
            Phase("action maps", ("dcc_adversarial", "dynamics_cycle", "action_adversarial", "action_cycle"), "phase2_steps",
                  adversarial=("source_states", "actions"), trains=("action_maps",)),
        ),
        selection_terms=("dynamics_cycle", "action_cycle"),
        needs_action_prior=True,
        inverse_models=False,
        forward_model=True,
        state_free_actions=True,
        action_discriminators=True,
    ),
    # DCC's first state-map phase alone, the joint table kept as the action maps: on halfcheetah-3leg the table beats the
    # action maps DCC then learns on 6 of 8 seeds measured (results/dcc-minutes/). The networks are those of `dcc` (H, P,
    # D_A, D_U built and never trained), so that a seed's G is the one dcc's first phase trains.
    "dcc-table": Method(
        "dcc-table",
        "DCC's state map G learned against the pair's joint table (the source's frozen forward model, a discriminator on "
        "source states), the table itself the action maps: no action-map phase",
        (
            Phase("state map (action prior)", ("dcc_adversarial_prior", "dynamics_cycle_prior"), "phase1_steps",
                  adversarial=("source_states_prior",), trains=("state_maps",)),
        ),
        selection_terms=("dynamics_cycle_prior",),
        needs_action_prior=True,
        inverse_models=False,
        forward_model=True,
        state_free_actions=True,
        action_discriminators=True,
        table_actions=True,
    ),
    "random": Method(
        "random",
        "Reference row: the maps as initialised, untrained (what no learning gives)",
        (),
        inverse_models=False,
    ),
}


def get_method(name: str) -> Method:
    """The method called ``name``; a ``ValueError`` naming the known ones otherwise."""
    if name not in METHODS:
        raise ValueError(f"unknown method {name!r}; known methods: {', '.join(sorted(METHODS))}")
    return METHODS[name]


#: Terms that match distributions (of translated states or actions against real ones): with
#: ``train.adversarial_data: random`` they read the random-action batch alone.
ADVERSARIAL_TERMS = frozenset({"adversarial", "dcc_adversarial", "dcc_adversarial_prior", "action_adversarial"})


def weighted_loss(method_phase: Phase, model: TransferModel, batch: Batch, weights: LossWeights,
                  options: LossOptions, adversarial_batch: Batch | None = None) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """Sum of a phase's weighted terms, and each term's (unweighted) value.

    ``adversarial_batch``: the batch the :data:`ADVERSARIAL_TERMS` read (``None``: ``batch``).
    """
    read = lambda name: adversarial_batch if adversarial_batch is not None and name in ADVERSARIAL_TERMS else batch  # noqa: E731
    parts = {name: LOSS_TERMS[name][0](model, read(name), options) for name in method_phase.terms}
    total = sum(getattr(weights, LOSS_TERMS[name][1]) * value for name, value in parts.items())
    return total, parts  # type: ignore[return-value]
