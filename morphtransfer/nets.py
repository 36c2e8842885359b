"""Networks: MLPs, state maps, Gaussian action maps and inverse-dynamics models.

State maps work in normalised state space (see :class:`morphtransfer.data.Normalizer`);
action maps and inverse-dynamics models output a diagonal Gaussian whose mean lies
inside the action box of their domain.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F_


def mlp(in_dim: int, out_dim: int, hidden: Sequence[int], activation: type[nn.Module] = nn.ReLU) -> nn.Sequential:
    """A plain multilayer perceptron."""
    layers: list[nn.Module] = []
    last = in_dim
    for width in hidden:
        layers += [nn.Linear(last, width), activation()]
        last = width
    layers.append(nn.Linear(last, out_dim))
    return nn.Sequential(*layers)


class StateMap(nn.Module):
    """A state map between domains (F: X -> Y or G: Y -> X), normalised in and out."""

    def __init__(self, in_dim: int, out_dim: int, hidden: Sequence[int]):
        super().__init__()
        self.net = mlp(in_dim, out_dim, hidden)

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        return self.net(state)


class Discriminator(nn.Module):
    """D_X or D_Y: a logit saying "this state is real" (Eq. 4-5)."""

    def __init__(self, state_dim: int, hidden: Sequence[int]):
        super().__init__()
        self.net = mlp(state_dim, 1, hidden, activation=lambda: nn.LeakyReLU(0.2))

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        return self.net(state).squeeze(-1)


class GaussianHead(nn.Module):
    """An MLP whose output is a diagonal Gaussian with its mean inside ``[low, high]``.

    The mean is ``low + (tanh(m) + 1) / 2 * (high - low)``; the std is a softplus
    clamped to ``[min_std, max_std]`` times the half-width of the box, so the
    distribution is scaled like the actions it describes.
    """

    def __init__(self, in_dim: int, low: np.ndarray, high: np.ndarray, hidden: Sequence[int], min_std: float, max_std: float):
        super().__init__()
        out_dim = len(low)
        self.net = mlp(in_dim, 2 * out_dim, hidden)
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
    """H: (x, a) -> u or P: (y, u) -> a, a Gaussian over the other domain's actions."""

    def __init__(self, state_dim: int, action_dim: int, low: np.ndarray, high: np.ndarray, hidden: Sequence[int], min_std: float, max_std: float):
        super().__init__(state_dim + action_dim, low, high, hidden, min_std, max_std)

    def forward(self, state: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:  # type: ignore[override]
        return super().forward(torch.cat([state, action], dim=-1))


class InverseDynamics(GaussianHead):
    """T^inv(s_t, s_{t+1}): a Gaussian over the action that led from s_t to s_{t+1}."""

    def __init__(self, state_dim: int, low: np.ndarray, high: np.ndarray, hidden: Sequence[int], min_std: float, max_std: float):
        super().__init__(2 * state_dim, low, high, hidden, min_std, max_std)

    def forward(self, state: torch.Tensor, next_state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:  # type: ignore[override]
        return super().forward(torch.cat([state, next_state], dim=-1))

    def freeze(self) -> InverseDynamics:
        """Fix the parameters: gradients still flow *through* the model, never into it."""
        for p in self.parameters():
            p.requires_grad_(False)
        return self.eval()
