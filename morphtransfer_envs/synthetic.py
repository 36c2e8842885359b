"""A tiny synthetic pair with a known correspondence, for tests and sanity checks.

``PointMassEnv`` is a 2D point mass with different gains and damping per axis (so
that no rotation or reflection of the plane is a symmetry of its dynamics), held by a
spring (so that its dynamics, and with them an inverse-dynamics model, depend on the
position as a robot's depend on its joint angles; a free point mass is translation
invariant, and nothing that reads transitions could tell where it is).
``LinearlyMappedEnv`` turns it into a "different robot" whose observation is
``y = [p, W x]`` (the true position first, then an invertible linear mix of the whole
state) and whose action is a permutation and scaling of the source's. The ground
truth maps are therefore known: ``G*(y) = W^-1 y[2:]`` and ``H*(x, a) = S a[perm]``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np


class PointMassEnv(gym.Env):
    """Drive a point mass to a goal, with lopsided thrusters, a current and a spring.

    Observation (px, py, vx, vy), action in [-1, 1]^2, reward ``-||p - goal||``. Each
    axis has its own gain and damping, and pushes harder forwards than backwards
    (``backward`` is the ratio); a current drifts the mass along +x and a spring of
    stiffness ``spring`` pulls it to ``center``. So every state dimension has its own
    skewed distribution under random actions, and the action that explains a
    transition depends on the position as well as on the change of velocity.
    """

    metadata = {"render_modes": []}

    def __init__(self, gains=(1.0, 0.6), damping=(0.8, 0.6), backward=(0.3, 0.5), current: float = 0.2,
                 goal=(1.5, 0.5), dt: float = 0.1, spring: float = 1.0, center=(0.75, 0.25)):
        self.gains, self.damping, self.backward = np.asarray(gains), np.asarray(damping), np.asarray(backward)
        self.dims = len(self.gains)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(2 * self.dims,), dtype=np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(self.dims,), dtype=np.float32)
        self.drift = np.zeros(self.dims)
        self.drift[0] = current
        self.dt, self.goal = dt, np.asarray(goal)
        self.spring, self.center = float(spring), np.asarray(center, dtype=np.float64)
        self.state = np.zeros(2 * self.dims)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        position = self.np_random.uniform(0.0, 0.3, size=self.dims)
        self.state = np.concatenate([position, np.zeros(self.dims)])
        return self.state.copy(), {}

    def step(self, action):
        action = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        thrust = self.gains * np.where(action > 0, action, self.backward * action)
        d = self.dims
        pull = -self.spring * (self.state[:d] - self.center)
        velocity = self.damping * self.state[d:] + (thrust + self.drift + pull) * self.dt * 10
        position = self.state[:d] + velocity * self.dt
        self.state = np.concatenate([position, velocity])
        reward = -float(np.linalg.norm(position - self.goal))
        return self.state.copy(), reward, False, False, {}


class LinearlyMappedEnv(gym.Wrapper):
    """The point mass seen as another robot: ``y = [p, W x]``, ``u = S a[perm]``."""

    def __init__(self, env: gym.Env, seed: int = 0, mixing: str = "permutation", action_scale=(2.0, 0.5, 1.5)):
        super().__init__(env)
        rng = np.random.default_rng(seed)
        n = env.observation_space.shape[0]
        if mixing == "permutation":  # signed, scaled permutation of the state dims
            self.W = np.zeros((n, n))
            self.W[np.arange(n), rng.permutation(n)] = rng.choice([-1.0, 1.0], n) * rng.uniform(0.5, 2.0, n)
        elif mixing == "dense":
            while True:  # a well-conditioned random mixing matrix
                self.W = rng.normal(size=(n, n))
                if np.linalg.cond(self.W) < 10:
                    break
        else:
            raise ValueError(f"mixing must be 'permutation' or 'dense', got {mixing!r}")
        self.k = env.action_space.shape[0]  # number of coordinates (= action dims)
        self.perm = np.arange(self.k)[::-1].copy()
        self.scale = np.asarray(action_scale, dtype=np.float64)[: self.k]  # default: a stretch, a shrink, a stretch
        if len(self.scale) != self.k or np.any(self.scale == 0):
            raise ValueError(f"action_scale needs {self.k} non-zero entries, got {action_scale!r}")
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(n + self.k,), dtype=np.float64)
        high = np.abs(self.scale).astype(np.float32)
        self.action_space = gym.spaces.Box(-high, high, dtype=np.float32)

    def _obs(self, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[: self.k], self.W @ x])

    def true_source_state(self, y: np.ndarray) -> np.ndarray:
        """G*(y): the source state that ``y`` corresponds to."""
        return np.linalg.solve(self.W, np.asarray(y)[..., self.k :].T).T

    def true_target_action(self, a: np.ndarray) -> np.ndarray:
        """H*(a): the target action that does what source action ``a`` does."""
        return self.scale * np.asarray(a)[..., self.perm]

    def state_map_error(self, translate_observation, y: np.ndarray, source_std: np.ndarray) -> np.ndarray:
        """Mean |G(y) - G*(y)| per source dimension, in units of ``source_std`` (~1.1: unrelated)."""
        return np.abs((translate_observation(y) - self.true_source_state(y)) / source_std).mean(axis=0)

    def action_map_error(self, translate_action, x: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Mean |H(x, a) - H*(a)| per target action, as a share of |S| (~0.5: unrelated)."""
        return np.abs(translate_action(x, a) - self.true_target_action(a)).mean(axis=0) / np.abs(self.scale)

    def reset(self, **kwargs):
        x, info = self.env.reset(**kwargs)
        return self._obs(x), info

    def step(self, u):
        a = np.empty(self.k)
        a[self.perm] = np.asarray(u, dtype=np.float64) / self.scale
        x, r, te, tr, info = self.env.step(a)
        return self._obs(x), r, te, tr, info


def find_linear_env(env: gym.Env) -> LinearlyMappedEnv:
    """The :class:`LinearlyMappedEnv` inside a made env: it knows the true correspondence."""
    while not isinstance(env, LinearlyMappedEnv):
        if not hasattr(env, "env"):
            raise TypeError("this env has no LinearlyMappedEnv inside (is it MorphTransfer/PointMassLinear-v0?)")
        env = env.env
    return env


def make_point_mass_linear(seed: int = 0, mixing: str = "permutation", action_scale=(2.0, 0.5, 1.5), **kwargs: Any) -> gym.Env:
    """The synthetic target: ``kwargs`` go to :class:`PointMassEnv`, the rest to :class:`LinearlyMappedEnv`."""
    return LinearlyMappedEnv(PointMassEnv(**kwargs), seed=seed, mixing=mixing, action_scale=action_scale)


class PointMassController:
    """A hand-written source policy with SB3's ``predict``: PD control to the goal.

    Its feedforward is the thrust that holds the mass at the goal against the spring
    and the current of ``env`` (a default :class:`PointMassEnv` if none is given).
    """

    def __init__(self, env: PointMassEnv | None = None, kp: float = 1.5, kd: float = 1.0):
        env = env if env is not None else PointMassEnv()
        self.goal, self.kp, self.kd = env.goal, kp, kd
        force = env.spring * (env.goal - env.center) - env.drift  # the thrust that balances them at the goal
        self.feedforward = force / (env.gains * np.where(force > 0, 1.0, env.backward))

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation)
        command = -self.kp * (obs[..., :2] - self.goal) - self.kd * obs[..., 2:4] + self.feedforward
        return np.clip(command, -1.0, 1.0).astype(np.float32), None
