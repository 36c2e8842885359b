"""Data where the policy goes: rounds of policy rollouts added to the unpaired data.

Random-action data never shows a running cheetah, so the maps and the inverse models are
used far outside their training data as soon as a transfer works. A round runs the
source policy in the source robot and the transferred policy (through the current maps)
in the target robot, adds both sets of transitions to the unpaired data, and refines the
maps from where they are (:func:`morphtransfer.fit` with ``init``). No target reward is
read: the target rollouts keep only (y, u, y').
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from morphtransfer.config import RoundsConfig, TransferConfig
from morphtransfer.data import Transitions, box_dict
from morphtransfer.domains import DomainLike, as_domain, with_env

#: First episode seed of the rounds' rollouts (apart from the data's, the evaluation's and the selection's).
ROUND_SEED = 70_000


def policy_transitions(env: gym.Env, policy: Any, episodes: int, seed: int = 0, action_noise: float = 0.0,
                       max_episode_steps: int | None = None) -> Transitions:
    """Transitions of ``policy`` acting in ``env`` for ``episodes`` episodes (episode ``i`` seeded ``seed + i``).

    ``action_noise``: Gaussian noise added to each action, as a fraction of the action
    box's half-range (then clipped to the box), for coverage around the policy's path.
    Through a :class:`~morphtransfer.wrapper.CrossDomainTransferWrapper` the transitions
    are the raw target ones (y_t, u_t, y_t+1) that the transferred policy made; the
    rewards are never read.
    """
    space = env.action_space
    assert isinstance(space, gym.spaces.Box)
    half = (space.high - space.low) / 2.0
    rows: dict[str, list] = {"obs": [], "actions": [], "next_obs": [], "episode": [], "terminated": []}
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    raw = isinstance(env, CrossDomainTransferWrapper)  # record what the target robot saw and did
    for i in range(episodes):
        obs, info = env.reset(seed=seed + i)
        rng = np.random.default_rng(seed + i)
        current = info["target_obs"] if raw else obs
        steps = 0
        while True:
            action, _ = policy.predict(obs, deterministic=True)
            action = np.asarray(action, dtype=np.float64)
            if action_noise:
                action = action + action_noise * half * rng.standard_normal(action.shape)
            action = np.clip(action, space.low, space.high).astype(np.float32)
            obs, _, terminated, truncated, info = env.step(action)
            following = info["target_obs"] if raw else obs
            rows["obs"].append(current)
            rows["actions"].append(info["target_action"] if raw else action)
            rows["next_obs"].append(following)
            rows["episode"].append(i)
            rows["terminated"].append(terminated)
            current, steps = following, steps + 1
            if terminated or truncated or (max_episode_steps is not None and steps >= max_episode_steps):
                break
    observation_space = env.maps.target_observation_space if raw else env.observation_space  # type: ignore[attr-defined]
    action_space = env.maps.target_action_space if raw else space  # type: ignore[attr-defined]
    meta = {"env": str(env), "policy": type(policy).__name__, "episodes": episodes, "seed": seed, "action_noise": action_noise,
            "observation_space": box_dict(observation_space), "action_space": box_dict(action_space)}
    return Transitions(np.asarray(rows["obs"], np.float32), np.asarray(rows["actions"], np.float32),
                       np.asarray(rows["next_obs"], np.float32), np.asarray(rows["episode"]), np.asarray(rows["terminated"]), meta)


def merged(data: Transitions, added: Transitions) -> Transitions:
    """``data`` with ``added``'s transitions after it, as episodes of their own; ``data``'s normaliser is kept."""
    if data.obs.shape[1:] != added.obs.shape[1:] or data.actions.shape[1:] != added.actions.shape[1:]:
        raise ValueError(f"cannot add transitions of dims {added.obs.shape[1:]}/{added.actions.shape[1:]} to data of "
                         f"{data.obs.shape[1:]}/{data.actions.shape[1:]}")
    offset = int(data.episode.max()) + 1 if len(data) else 0
    meta = {**data.meta, "added": [*data.meta.get("added", []), {k: v for k, v in added.meta.items() if "space" not in k}]}
    return Transitions(np.concatenate([data.obs, added.obs]), np.concatenate([data.actions, added.actions]),
                       np.concatenate([data.next_obs, added.next_obs]), np.concatenate([data.episode, added.episode + offset]),
                       np.concatenate([data.terminated, added.terminated]), meta, data.normalizer)


def round_config(config: TransferConfig) -> TransferConfig:
    """The config of one refinement: the method's joint phase alone, for ``rounds.steps`` steps, from the current maps."""
    r = config.rounds
    train = dataclasses.replace(config.train, iterations=1, phase1_steps=0, phase2_steps=r.steps,
                                select_every=min(config.train.select_every, r.steps), log_every=min(config.train.log_every, r.steps))
    return dataclasses.replace(config, train=train, rounds=RoundsConfig(),  # a refinement has no rounds of its own
                               inverse_dynamics=dataclasses.replace(config.inverse_dynamics, steps=r.inverse_dynamics_steps))


def refine(maps: Any, source: DomainLike, target: DomainLike, source_data: Transitions, target_data: Transitions, policy: Any,
           config: TransferConfig | None = None, progress: bool = True,
           after_round: Callable[[int, Any], dict[str, Any]] | None = None) -> tuple[Any, list[dict[str, Any]]]:
    """Rounds of policy data (``config.rounds``): each adds rollouts of both robots and refines the maps.

    Args:
        maps: the fitted :class:`~morphtransfer.maps.TransferMaps` to start from (not changed).
        source, target: the robots (env IDs, instances or factories): the rollouts run there.
        source_data, target_data: the unpaired data the maps were fitted on.
        policy: the source policy (SB3's ``predict``).
        config: the run's config (``None``: the maps' own); ``rounds`` says how many rounds,
            how many episodes a robot and how many refinement steps. :func:`morphtransfer.fit`
            calls this itself when the config asks for rounds.
        after_round: ``(round, maps) -> dict`` called after each round, its result kept in
            the round's record (a study's evaluation, say).

    Returns:
        The refined maps and one record per round (transitions added, the fit's selection).
    """
    from morphtransfer.maps import fit
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    config = config or maps.config
    r: RoundsConfig = config.rounds
    src, tgt = as_domain(source, "source"), as_domain(target, "target")
    if src.env is None or tgt.env is None:
        raise ValueError("policy-data rounds run the policy in both robots: give envs, not data alone")
    source_env, target_env = src.make_env("source"), tgt.make_env("target")
    refined, history = maps, []
    for k in range(r.rounds):
        # the seeds do not depend on policy_data: an ablation row adds the very rollouts the full row does
        seed = ROUND_SEED + 1000 * k
        added_source = added_target = None
        if r.policy_data in ("both", "source"):
            added_source = policy_transitions(source_env, policy, r.episodes, seed, r.action_noise)
            source_data = merged(source_data, added_source)
        if r.policy_data in ("both", "target"):
            added_target = policy_transitions(CrossDomainTransferWrapper(target_env, refined), policy, r.episodes, seed + 500,
                                              r.action_noise)
            target_data = merged(target_data, added_target)
        refined, report = fit(with_env(as_domain(source_data, "source"), src.env), with_env(as_domain(target_data, "target"), tgt.env),
                              config=round_config(config), init=refined, policy=policy, progress=progress)
        history.append({"round": k + 1, "source_transitions_added": len(added_source or ()),
                        "target_transitions_added": len(added_target or ()),
                        "selection": report.selection})
        if after_round is not None:
            history[-1].update(after_round(k + 1, refined))
    if refined is not maps:
        refined.config = config  # the run's config (rounds included), not the last refinement's schedule
    return refined, history


__all__ = ["ROUND_SEED", "merged", "policy_transitions", "refine", "round_config"]
