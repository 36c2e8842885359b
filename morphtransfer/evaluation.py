"""Rollouts of transferred policies: returns and the per-step alignment error.

Alignment error (paper Fig. 4): at each time step of a transferred rollout, the
distance between the agent's 2D coordinates in the real target observation
``y[target_coords]`` and in the translated state ``G(y)[source_coords]``. Both the
1-norm (the paper's text) and the 2-norm (the public code) are reported, as
``alignment_l1`` and ``alignment_l2``.

Episodes can run side by side in ``num_envs`` copies of the env: one ``predict``
and one G/H call per step for all of them. Episode ``k`` is reset with seed
``seed + k`` whichever copy runs it, so the episodes are the ones a single env runs
(up to the rounding of a batched forward pass).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple, Protocol

import gymnasium as gym
import numpy as np
import torch
from tqdm.auto import tqdm

from morphtransfer.config import REALISM_REFERENCES


class Policy(Protocol):
    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


# act(observations (n, d), their episode indices, the envs they run in) -> (actions (n, k), per-row extras or None)
ActFn = Callable[[np.ndarray, list[int], list[gym.Env]], tuple[np.ndarray, list[Any] | None]]
# on_step(episode, observation after the step, info, terminated) and on_reset(episode, first observation, info)
StepFn = Callable[[int, np.ndarray, dict[str, Any], bool], None]
ResetFn = Callable[[int, np.ndarray, dict[str, Any]], None]


def env_copies(env: gym.Env, num_envs: int, make_env: Callable[[], gym.Env] | None) -> list[gym.Env]:
    """``env`` and ``num_envs - 1`` more made by ``make_env``."""
    if num_envs < 1:
        raise ValueError(f"num_envs must be >= 1, got {num_envs}")
    if num_envs == 1:
        return [env]
    if make_env is None:  # an instance is never re-made from its spec: it may have been changed since
        raise ValueError(f"num_envs={num_envs} needs make_env, a function returning a new env like {env}, "
                         "for the other episodes run beside it (or num_envs=1)")
    return [env] + [make_env() for _ in range(num_envs - 1)]


def run_episodes(envs: Sequence[gym.Env], act: ActFn, episodes: int, seed: int, progress: bool = False,
                 desc: str = "evaluate", on_step: StepFn | None = None, on_reset: ResetFn | None = None,
                 max_steps: int | None = None) -> list[dict[str, Any]]:
    """Run ``episodes`` episodes on ``envs`` side by side; episode ``k`` is reset with seed ``seed + k``.

    ``act`` gets the observations of every running episode at once (with their episode
    indices and envs); each env's action space is seeded with its episode's seed at reset, for
    random actions. ``on_reset(k, obs, info)`` sees each episode's first observation and
    ``on_step(k, obs, info, terminated)`` every step's outcome. ``max_steps`` ends an
    episode after that many steps (``None``: when the env ends it). Returns one record per
    episode, in episode order: ``return``, ``length``, ``steps`` (the per-step extras
    ``act`` returned, if any) and, where the env's ``info`` has ``is_success`` (the arm
    tasks), ``success``: its value at the episode's last step.
    """
    records: list[dict[str, Any]] = [{"return": 0.0, "length": 0, "steps": []} for _ in range(episodes)]
    running: dict[int, tuple[int, np.ndarray]] = {}  # env slot -> (episode, current observation)
    queue = iter(range(episodes))
    bar = tqdm(total=episodes, desc=desc, disable=not progress, dynamic_ncols=True)

    def start(slot: int) -> None:
        k = next(queue, None)
        if k is not None:
            obs, info = envs[slot].reset(seed=seed + k)
            envs[slot].action_space.seed(seed + k)
            running[slot] = (k, obs)
            if on_reset is not None:
                on_reset(k, obs, info)

    for slot in range(min(len(envs), episodes)):
        start(slot)
    while running:
        slots = sorted(running)
        ks = [running[s][0] for s in slots]
        actions, extras = act(np.stack([running[s][1] for s in slots]), ks, [envs[s] for s in slots])
        for row, (slot, k) in enumerate(zip(slots, ks)):
            obs, reward, terminated, truncated, info = envs[slot].step(actions[row])
            records[k]["return"] += float(reward)
            records[k]["length"] += 1
            if extras is not None:
                records[k]["steps"].append(extras[row])
            if on_step is not None:
                on_step(k, obs, info, terminated)
            if "is_success" in info:
                records[k]["success"] = bool(info["is_success"])
            if terminated or truncated or (max_steps is not None and records[k]["length"] >= max_steps):
                del running[slot]
                bar.update(1)
                start(slot)
            else:
                running[slot] = (k, obs)
    bar.close()
    return records


def predict_batch(policy: Policy, observations: np.ndarray, deterministic: bool) -> np.ndarray:
    """Actions for a batch; one row goes in as a single observation, so any ``predict`` works."""
    if len(observations) == 1:
        return np.asarray(policy.predict(observations[0], deterministic=deterministic)[0])[None]
    return np.asarray(policy.predict(observations, deterministic=deterministic)[0])


def _per_step_mean(series: list[np.ndarray]) -> tuple[list[float], list[int]]:
    """Mean over the episodes still running at each step, and how many were."""
    horizon = max(len(s) for s in series)
    means, counts = [], []
    for t in range(horizon):
        alive = [s[t] for s in series if len(s) > t]
        means.append(float(np.mean(alive)))
        counts.append(len(alive))
    return means, counts


def evaluate_transfer(
    wrapper: gym.Env,
    policy: Policy,
    episodes: int = 10,
    seed: int = 0,
    deterministic: bool = True,
    source_coords: slice = slice(0, 2),
    target_coords: slice = slice(0, 2),
    progress: bool = True,
    num_envs: int = 1,
    make_env: Callable[[], gym.Env] | None = None,
) -> dict[str, Any]:
    """Run ``policy`` through a :class:`CrossDomainTransferWrapper` with maps.

    Each step does what the wrapper's ``step`` does (x = G(y), a = pi(x), u = H(x, a)),
    for ``num_envs`` episodes at a time: the wrapper's env and ``num_envs - 1`` more made
    by ``make_env``. With ``num_envs > 1`` the policy's
    ``predict`` gets a batch of observations, as SB3's does. Episode ``k`` is reset with
    seed ``seed + k``. Returns the per-episode returns, their mean/std, and the alignment
    error per time step and overall.
    """
    maps = wrapper._require_maps()
    envs = env_copies(wrapper.env, min(num_envs, episodes), make_env)
    obs_dtype = wrapper.observation_space.dtype
    generators: dict[int, torch.Generator] = {}

    def act(y: np.ndarray, ks: list[int], _: list[gym.Env]) -> tuple[np.ndarray, list[Any]]:
        x = maps.translate_observation(y).astype(obs_dtype)
        a = predict_batch(policy, x, deterministic)
        if wrapper.deterministic_actions:
            u = maps.translate_action(x, a)
        else:  # each episode draws from its own stream, seeded as the wrapper's reset seeds it
            for k in ks:
                generators.setdefault(k, torch.Generator(device="cpu").manual_seed(seed + k))
            u = np.stack([maps.translate_action(x[i], a[i], generator=generators[k]) for i, k in enumerate(ks)])
        delta = y[:, target_coords] - x[:, source_coords]
        return u, list(zip(np.abs(delta).sum(axis=1).tolist(), np.sqrt((delta**2).sum(axis=1)).tolist()))

    records = run_episodes(envs, act, episodes, seed, progress)
    returns = [r["return"] for r in records]
    l1s = [np.array([s[0] for s in r["steps"]]) for r in records]
    l2s = [np.array([s[1] for s in r["steps"]]) for r in records]
    l1_t, alive = _per_step_mean(l1s)
    l2_t, _ = _per_step_mean(l2s)
    return {
        "episodes": episodes,
        "seed": seed,
        "returns": returns,
        "return_mean": float(np.mean(returns)),
        "return_std": float(np.std(returns)),
        "episode_lengths": [r["length"] for r in records],
        "alignment_l1_mean": float(np.mean(np.concatenate(l1s))),
        "alignment_l2_mean": float(np.mean(np.concatenate(l2s))),
        "alignment_l1_per_step": l1_t,
        "alignment_l2_per_step": l2_t,
        "episodes_alive_per_step": alive,
        **success_rate(records),
    }


def evaluate_in_env(env: gym.Env, policy: Policy | None, episodes: int = 10, seed: int = 0, deterministic: bool = True,
                    num_envs: int = 1, make_env: Callable[[], gym.Env] | None = None) -> dict[str, Any]:
    """Returns of ``policy`` acting directly in ``env`` (``None``: uniform random actions).

    ``num_envs`` and ``make_env`` as in :func:`evaluate_transfer`. Through a
    :class:`~morphtransfer.wrapper.CrossDomainTransferWrapper` (whose ``info`` carries
    ``target_action``) it also reports ``target_actions_at_bounds``: the share of
    executed target actions within 1% of the range from a bound (saturation).
    """
    envs = env_copies(env, min(num_envs, episodes), make_env)

    def act(obs: np.ndarray, _: list[int], row_envs: list[gym.Env]) -> tuple[np.ndarray, None]:
        if policy is not None:
            return predict_batch(policy, obs, deterministic), None
        return np.stack([e.action_space.sample() for e in row_envs]), None

    at_bounds: list[float] = []

    def on_step(k: int, obs: np.ndarray, info: dict[str, Any], terminated: bool) -> None:
        if "target_action" in info:
            at_bounds.append(_at_bounds(info["target_action"], env.unwrapped.action_space))

    records = run_episodes(envs, act, episodes, seed, on_step=on_step)
    returns = [r["return"] for r in records]
    result = {"episodes": episodes, "seed": seed, "returns": returns, "return_mean": float(np.mean(returns)),
              "return_std": float(np.std(returns)), "episode_lengths": [r["length"] for r in records]}
    if at_bounds:
        result["target_actions_at_bounds"] = float(np.mean(at_bounds))
    result.update(success_rate(records))
    return result


def success_rate(records: Sequence[dict[str, Any]]) -> dict[str, float]:
    """``{"success_rate": share of episodes that ended in success}`` where the env reports success; else ``{}``."""
    flags = [r["success"] for r in records if "success" in r]
    return {"success_rate": float(np.mean(flags))} if flags and len(flags) == len(records) else {}


class VisitedEpisode(NamedTuple):
    """One episode of a policy: every observation it saw, ``[steps, dim]``, and the episode's return."""

    states: np.ndarray
    ret: float


def visited_episodes(env: gym.Env, policy: Policy, episodes: int = 2, seed: int = 0, deterministic: bool = True,
                     num_envs: int = 1, make_env: Callable[[], gym.Env] | None = None) -> list[VisitedEpisode]:
    """Each of ``episodes`` episodes of ``policy`` in ``env``, in episode order (episode ``k`` from seed ``seed + k``).

    Through a :class:`~morphtransfer.wrapper.CrossDomainTransferWrapper` the states are the
    translated states G(y_t) of the transferred policy's rollouts, and the return is the
    target's: callers that must not read target rewards use the states alone.
    """
    seen: list[list[np.ndarray]] = [[] for _ in range(episodes)]

    def act(obs: np.ndarray, ks: list[int], _: list[gym.Env]) -> tuple[np.ndarray, None]:
        for row, k in enumerate(ks):
            seen[k].append(np.asarray(obs[row], dtype=np.float64))
        return predict_batch(policy, obs, deterministic), None

    records = run_episodes(env_copies(env, min(num_envs, episodes), make_env), act, episodes, seed)
    return [VisitedEpisode(np.stack(states), r["return"]) for states, r in zip(seen, records)]


def visited_states(env: gym.Env, policy: Policy, episodes: int = 2, seed: int = 0, deterministic: bool = True,
                   num_envs: int = 1, make_env: Callable[[], gym.Env] | None = None) -> np.ndarray:
    """Every observation ``policy`` sees in ``episodes`` episodes of ``env``, stacked ``[steps, dim]`` in episode order.

    Through a :class:`~morphtransfer.wrapper.CrossDomainTransferWrapper` these are the
    translated states G(y_t) of the transferred policy's rollouts.
    """
    return np.concatenate([e.states for e in visited_episodes(env, policy, episodes, seed, deterministic, num_envs, make_env)])


def typical_episodes(returns: Sequence[float], spread: float = 3.0) -> np.ndarray:
    """Which episodes are not low outliers: return ``>= median - spread * 1.4826 * MAD`` (a robust ``spread`` sigmas).

    The source policy's own episodes where it failed at its task (an ant that tipped over and
    lay for the rest of the episode) are not what its translated states should look like.
    """
    r = np.asarray(returns, dtype=np.float64)
    if r.ndim != 1 or not len(r) or not np.isfinite(r).all():
        raise ValueError(f"returns must be a non-empty list of finite numbers, got {returns!r}")
    median = np.median(r)
    return r >= median - spread * 1.4826 * np.median(np.abs(r - median))


def source_reference(env: gym.Env, policy: Policy, episodes: int, seed: int, reference: str = "all") -> np.ndarray:
    """The source policy's own states in its own robot, ``[steps, dim]``: what translated states should look like.

    ``reference``: ``"all"`` (every one of ``episodes`` episodes) or ``"typical"`` (those
    :func:`typical_episodes` keeps by their source return: the source's own reward, which a
    transfer may read; no target reward enters).
    """
    return np.concatenate(source_reference_episodes(env, policy, episodes, seed, reference))


def source_reference_episodes(env: gym.Env, policy: Policy, episodes: int, seed: int, reference: str = "all") -> list[np.ndarray]:
    """:func:`source_reference`'s states episode by episode, each ``[steps, dim]``."""
    if reference not in REALISM_REFERENCES:
        raise ValueError(f"reference must be one of {REALISM_REFERENCES}, got {reference!r}")
    own = visited_episodes(env, policy, episodes, seed)
    keep = typical_episodes([e.ret for e in own]) if reference == "typical" else np.ones(len(own), dtype=bool)
    return [e.states for e, k in zip(own, keep) if k]


def state_realism(translated: np.ndarray, source: np.ndarray, drop: slice | Sequence[int] | None = None, min_std: float = 1e-6) -> float:
    """How far translated states lie from the source policy's own states (0: the same first two moments; lower is better).

    Per source dimension, ``|mean_T - mean_S| / std_S + |log(std_T / std_S)|``, averaged
    over dimensions; ``translated`` (T) are the states G(y_t) of the transferred policy's
    rollouts (:func:`visited_states` through the wrapper), ``source`` (S) those of the
    source policy in its own robot. Left out: ``drop`` (e.g. the agent's coordinates, which
    drift with the distance travelled) and dimensions that never move in the source
    (``std_S <= min_std``, as a contact force that stays 0), whose log-ratio would say
    nothing but dominate. A reward-free score: no reward enters it.
    """
    t, s, keep = _moving_dims(translated, source, drop, min_std)
    std_s, std_t = s.std(axis=0), t.std(axis=0)
    mean_gap = np.abs(t.mean(axis=0) - s.mean(axis=0))[keep] / std_s[keep]
    spread = np.abs(np.log(np.maximum(std_t[keep], 1e-12) / std_s[keep]))
    return float(np.mean(mean_gap + spread))


def _moving_dims(translated: np.ndarray, source: np.ndarray, drop: slice | Sequence[int] | None, min_std: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Both state sets as float64 ``[steps, dim]`` and the mask of the source dims that move and are not dropped."""
    t, s = np.asarray(translated, dtype=np.float64), np.asarray(source, dtype=np.float64)
    if t.ndim != 2 or s.ndim != 2 or t.shape[1] != s.shape[1]:
        raise ValueError(f"translated and source states must be [steps, dim] of one dim, got {t.shape} and {s.shape}")
    keep = np.ones(s.shape[1], dtype=bool)
    if drop is not None:
        keep[drop if isinstance(drop, slice) else list(drop)] = False
    keep &= s.std(axis=0) > min_std
    if not keep.any():
        raise ValueError("no source dimension moves (all have std <= min_std) or all were dropped")
    return t, s, keep


def _nearest(a: np.ndarray, b: np.ndarray, chunk: int = 1024) -> np.ndarray:
    """Each row of ``a``'s Euclidean distance to its nearest row of ``b``."""
    b2 = (b * b).sum(axis=1)
    out = [np.sqrt(np.maximum((a[i:i + chunk] ** 2).sum(axis=1, keepdims=True) + b2 - 2.0 * a[i:i + chunk] @ b.T, 0.0).min(axis=1))
           for i in range(0, len(a), chunk)]
    return np.concatenate(out)


def nearest_state_realism(translated: np.ndarray, source: np.ndarray, drop: slice | Sequence[int] | None = None,
                          min_std: float = 1e-6, max_points: int = 4000) -> float:
    """How far translated states lie from the source policy's own, state by state (0: the same set; lower is better).

    The symmetric nearest-neighbour (Chamfer) distance in the source's per-dim std units,
    per dim: ``(mean_t min_s |t - s| + mean_s min_t |s - t|) / (2 sqrt(dims))``. Unlike
    :func:`state_realism`'s per-dim moments it sees how the dims move together (a gait whose
    joints each swing as far as the source's but out of phase is far from it), and the
    second term asks that the translations cover the source policy's states (a robot
    holding one of its poses is near some source states, but far from the rest). Dims left
    out as :func:`state_realism` leaves them out; each set is thinned to at most
    ``max_points`` states (every k-th, in order) to bound the pairwise distances. No reward
    enters it.
    """
    t, s, keep = _moving_dims(translated, source, drop, min_std)
    mean_s, std_s = s.mean(axis=0)[keep], s.std(axis=0)[keep]
    t, s = (t[:, keep] - mean_s) / std_s, (s[:, keep] - mean_s) / std_s
    t, s = t[::-(-len(t) // max_points)], s[::-(-len(s) // max_points)]  # every k-th state, k = ceil(n / max_points)
    return float((_nearest(t, s).mean() + _nearest(s, t).mean()) / (2.0 * np.sqrt(t.shape[1])))


#: the state-realism criteria (:attr:`~morphtransfer.config.SelectionConfig.criterion`) and the distance each computes
REALISM_MEASURES: dict[str, Callable[..., float]] = {"realism": state_realism, "realism-nearest": nearest_state_realism}


class CentreActions:
    """A policy that sends the centre of the action box at every step: a robot that holds still (zero torques)."""

    def __init__(self, action_space: gym.spaces.Box):
        self.centre = ((action_space.low + action_space.high) / 2.0).astype(action_space.dtype)

    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, None]:
        obs = np.asarray(observation)
        return (np.broadcast_to(self.centre, (len(obs), *self.centre.shape)).copy() if obs.ndim > 1 else self.centre.copy()), None


def reference_returns(source: Any, target: Any, policy: Policy, eval_config: Any,
                      only: Sequence[str] | None = None) -> dict[str, dict[str, Any]]:
    """The reference rows of a transfer: the source policy in its own robot (the oracle), random actions in the target,
    and the target holding still (the action box's centre at every step).

    Holding still matters where a reward pays for staying alive: Ant's healthy reward makes a
    motionless ant score about 1000 in 1000 steps, a third of the oracle, with no transfer at all.
    ``source``/``target``: env IDs, instances or factories (:func:`morphtransfer.domains.as_domain`);
    ``eval_config``: an :class:`~morphtransfer.config.EvalConfig` (episodes, seed, envs side by side);
    ``only``: the rows to run (default: all three).
    """
    from morphtransfer.domains import as_domain

    e = eval_config
    out = {}
    source_domain, target_domain = as_domain(source, "source"), as_domain(target, "target")  # each robot probed once
    rows = (("oracle_in_source", source_domain, "source", policy), ("random_policy_in_target", target_domain, "target", None),
            ("still_in_target", target_domain, "target", CentreActions(target_domain.action_space)))
    for key, domain, role, who in rows:
        if only is not None and key not in only:
            continue
        out[key] = evaluate_in_env(domain.make_env(role), who, e.episodes, e.seed, num_envs=e.num_envs, make_env=domain.env_factory())
    return out


def _at_bounds(u: np.ndarray, space: gym.spaces.Box) -> float:
    margin = 0.01 * (space.high - space.low)
    return float(np.mean((u <= space.low + margin) | (u >= space.high - margin)))
