"""Networks: MLPs, state maps, Gaussian action maps and inverse-dynamics models.

State maps work in normalised state space (see :class:`morphtransfer.data.Normalizer`);
action maps and inverse-dynamics models output a diagonal Gaussian whose mean lies
inside the action box of their domain.

Every network holds ``members`` independent copies of its weights (a leading member
axis) and maps inputs ``[members, batch, dim]``: K seeds train as one set of batched
ops (``torch.baddbmm``), which costs little more than one on small MLPs, where the
cost is per-op overhead. With one member a layer is exactly ``nn.Linear``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F_


class MemberLinear(nn.Module):
    """``members`` independent ``nn.Linear`` layers applied to ``[members, batch, in]``.

    Each member is initialised as ``nn.Linear`` would be, in member order, so that a
    one-member layer built under a seed equals ``nn.Linear`` built under it.
    """

    def __init__(self, in_features: int, out_features: int, members: int = 1):
        super().__init__()
        layers = [nn.Linear(in_features, out_features) for _ in range(members)]
        self.weight = nn.Parameter(torch.stack([layer.weight.detach() for layer in layers]))
        self.bias = nn.Parameter(torch.stack([layer.bias.detach() for layer in layers]))

    @property
    def members(self) -> int:
        return self.weight.shape[0]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.members == 1:  # the plain kernel: a single-seed fit computes what nn.Linear computes
            return F_.linear(x[0], self.weight[0], self.bias[0]).unsqueeze(0)
        return torch.baddbmm(self.bias.unsqueeze(1), x, self.weight.transpose(1, 2))


def mlp(in_dim: int, out_dim: int, hidden: Sequence[int], activation: type[nn.Module] = nn.ReLU, members: int = 1) -> nn.Sequential:
    """A multilayer perceptron with ``members`` independent sets of weights."""
    layers: list[nn.Module] = []
    last = in_dim
    for width in hidden:
        layers += [MemberLinear(last, width, members), activation()]
        last = width
    layers.append(MemberLinear(last, out_dim, members))
    return nn.Sequential(*layers)


def stack_members(models: Sequence[nn.Module], into: nn.Module) -> nn.Module:
    """Fill ``into`` (built with ``len(models)`` members) with the one-member ``models``' weights, in order."""
    for name, layer in into.named_modules():
        if isinstance(layer, MemberLinear):
            parts = [m.get_submodule(name) for m in models]
            layer.weight.data = torch.cat([p.weight.data for p in parts])
            layer.bias.data = torch.cat([p.bias.data for p in parts])
    return into


class StateMap(nn.Module):
    """A state map between domains (F: X -> Y or G: Y -> X), normalised in and out.

    :meth:`pin` makes some output entries affine copies of input entries (the entries both
    robots share, :class:`~morphtransfer.config.SharedStateConfig`); the network gives the rest.
    """

    def __init__(self, in_dim: int, out_dim: int, hidden: Sequence[int], members: int = 1):
        super().__init__()
        self.net = mlp(in_dim, out_dim, hidden, members=members)
        self.pinned = False

    def pin(self, out_index: torch.Tensor, in_index: torch.Tensor, scale: torch.Tensor, shift: torch.Tensor) -> None:
        """``out[..., out_index] = state[..., in_index] * scale + shift``: the indices ``[entries]``, the same for every
        member; ``scale`` and ``shift`` ``[members, entries]`` (a member's own normalisers give them). Not saved in the
        state dict: the config and the normalisers give it."""
        for name, value in (("_pin_out", out_index), ("_pin_in", in_index), ("_pin_scale", scale), ("_pin_shift", shift)):
            self.register_buffer(name, value, persistent=False)
        self.pinned = True

    def pin_member(self, k: int) -> None:
        """Keep member ``k``'s scale and shift alone (for :meth:`TransferModel.member`)."""
        if self.pinned:
            self._pin_scale, self._pin_shift = self._pin_scale[k : k + 1].clone(), self._pin_shift[k : k + 1].clone()

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        out = self.net(state)
        if not self.pinned:
            return out
        # [members, batch, dim], or [batch, dim] for a one-member map
        scale, shift = (self._pin_scale[0], self._pin_shift[0]) if state.dim() == 2 else (self._pin_scale[:, None], self._pin_shift[:, None])
        return out.index_copy(-1, self._pin_out, state[..., self._pin_in] * scale + shift)


class Discriminator(nn.Module):
    """D_X or D_Y: a logit saying "this state is real" (Eq. 4-5)."""

    def __init__(self, state_dim: int, hidden: Sequence[int], members: int = 1):
        super().__init__()
        self.net = mlp(state_dim, 1, hidden, activation=lambda: nn.LeakyReLU(0.2), members=members)

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        return self.net(state).squeeze(-1)


class GaussianHead(nn.Module):
    """An MLP whose output is a diagonal Gaussian with its mean inside ``[low, high]``.

    The mean is ``low + (tanh(m) + 1) / 2 * (high - low)``; the std is a softplus
    clamped to ``[min_std, max_std]`` times the half-width of the box, so the
    distribution is scaled like the actions it describes.
    """

    def __init__(self, in_dim: int, low: np.ndarray, high: np.ndarray, hidden: Sequence[int], min_std: float, max_std: float,
                 members: int = 1):
        super().__init__()
        out_dim = len(low)
        self.net = mlp(in_dim, 2 * out_dim, hidden, members=members)
        self.register_buffer("low", torch.as_tensor(low, dtype=torch.float32))
        self.register_buffer("high", torch.as_tensor(high, dtype=torch.float32))
        self.min_std, self.max_std = float(min_std), float(max_std)

    def forward(self, inputs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        raw_mean, raw_std = self.net(inputs).chunk(2, dim=-1)
        half = (self.high - self.low) / 2
        mean = self.low + (torch.tanh(raw_mean) + 1) * half
        std = half * F_.softplus(raw_std).clamp(self.min_std, self.max_std)
        return mean, std


class ActionMap(GaussianHead):
    """H: (x, a) -> u or P: (y, u) -> a, a Gaussian over the other domain's actions.

    ``state_dim=0`` makes a state-free map (DCC's and CycleGAN's a -> u): it takes the
    state argument, for one interface, and ignores it.
    """

    def __init__(self, state_dim: int, action_dim: int, low: np.ndarray, high: np.ndarray, hidden: Sequence[int], min_std: float, max_std: float,
                 members: int = 1):
        super().__init__(state_dim + action_dim, low, high, hidden, min_std, max_std, members)
        self.uses_state = state_dim > 0

    def forward(self, state: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:  # type: ignore[override]
        return super().forward(torch.cat([state, action], dim=-1) if self.uses_state else action)


class InverseDynamics(GaussianHead):
    """T^inv(s_t, s_{t+1}): a Gaussian over the action that led from s_t to s_{t+1}."""

    def __init__(self, state_dim: int, low: np.ndarray, high: np.ndarray, hidden: Sequence[int], min_std: float, max_std: float,
                 members: int = 1):
        super().__init__(2 * state_dim, low, high, hidden, min_std, max_std, members)

    def forward(self, state: torch.Tensor, next_state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:  # type: ignore[override]
        return super().forward(torch.cat([state, next_state], dim=-1))

    def freeze(self):
        """Fix the parameters: gradients still flow *through* the model, never into it."""
        for p in self.parameters():
            p.requires_grad_(False)
        return self.eval()


class ForwardModel(nn.Module):
    """T_X(x_t, a_t) -> x_t+1 in normalised state space (DCC's source dynamics model), deterministic."""

    def __init__(self, state_dim: int, action_dim: int, hidden: Sequence[int], members: int = 1):
        super().__init__()
        self.net = mlp(state_dim + action_dim, state_dim, hidden, members=members)

    def forward(self, state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([state, action], dim=-1))

    freeze = InverseDynamics.freeze  # the same: gradients flow through, never into it
