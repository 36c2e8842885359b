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
                       max_episode_steps: int | None = None, num_envs: int = 1,
                       make_env: Callable[[], gym.Env] | None = None) -> Transitions:
    """Transitions of ``policy`` acting in ``env`` for ``episodes`` episodes (episode ``i`` seeded ``seed + i``).

    ``action_noise``: Gaussian noise added to each action, as a fraction of the action
    box's half-range (then clipped to the box), for coverage around the policy's path;
    episode ``i`` draws it from its own generator seeded ``seed + i``. Through a
    :class:`~morphtransfer.wrapper.CrossDomainTransferWrapper` the transitions are the raw
    target ones (y_t, u_t, y_t+1) that the transferred policy made; the rewards are never
    read. ``num_envs``/``make_env``: episodes side by side, as in
    :func:`~morphtransfer.evaluation.evaluate_transfer` (the same transitions).
    """
    from morphtransfer.evaluation import env_copies, predict_batch, run_episodes
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    space = env.action_space
    assert isinstance(space, gym.spaces.Box)
    half = (space.high - space.low) / 2.0
    raw = isinstance(env, CrossDomainTransferWrapper)  # record what the target robot saw and did
    rows: dict[int, list[tuple]] = {}  # episode -> its transitions, in order
    current: dict[int, np.ndarray] = {}
    chosen: dict[int, np.ndarray] = {}
    noise: dict[int, np.random.Generator] = {}

    def on_reset(k: int, obs: np.ndarray, info: dict[str, Any]) -> None:
        current[k], rows[k], noise[k] = (info["target_obs"] if raw else obs), [], np.random.default_rng(seed + k)

    def act(obs: np.ndarray, ks: list[int], _: list[gym.Env]) -> tuple[np.ndarray, None]:
        actions = predict_batch(policy, obs, deterministic=True).astype(np.float64)
        if action_noise:
            actions = actions + action_noise * half * np.stack([noise[k].standard_normal(space.shape) for k in ks])
        actions = np.clip(actions, space.low, space.high).astype(np.float32)
        chosen.update(zip(ks, actions))
        return actions, None

    def on_step(k: int, obs: np.ndarray, info: dict[str, Any], terminated: bool) -> None:
        following = info["target_obs"] if raw else obs
        rows[k].append((current[k], info["target_action"] if raw else chosen[k], following, terminated))
        current[k] = following

    run_episodes(env_copies(env, min(num_envs, episodes), make_env), act, episodes, seed, on_step=on_step, on_reset=on_reset,
                 max_steps=max_episode_steps)
    steps = [(k, *t) for k in range(episodes) for t in rows[k]]
    observation_space = env.maps.target_observation_space if raw else env.observation_space  # type: ignore[attr-defined]
    action_space = env.maps.target_action_space if raw else space  # type: ignore[attr-defined]
    meta = {"env": str(env), "policy": type(policy).__name__, "episodes": episodes, "seed": seed, "action_noise": action_noise,
            "observation_space": box_dict(observation_space), "action_space": box_dict(action_space)}
    column = lambda i, dtype=np.float32: np.asarray([t[i] for t in steps], dtype)  # noqa: E731
    return Transitions(column(1), column(2), column(3), column(0, np.int64), column(4, bool), meta)


def merged(data: Transitions, added: Transitions) -> Transitions:
    """``data`` with ``added``'s transitions after it, as episodes of their own; ``data``'s normaliser is kept.

    The added episodes are listed in ``meta["added_episodes"]`` (:attr:`Transitions.added_episodes`),
    so that terms that match distributions can leave them out (``train.adversarial_data``).
    """
    if data.obs.shape[1:] != added.obs.shape[1:] or data.actions.shape[1:] != added.actions.shape[1:]:
        raise ValueError(f"cannot add transitions of dims {added.obs.shape[1:]}/{added.actions.shape[1:]} to data of "
                         f"{data.obs.shape[1:]}/{data.actions.shape[1:]}")
    offset = int(data.episode.max()) + 1 if len(data) else 0
    meta = {**data.meta, "added": [*data.meta.get("added", []), {k: v for k, v in added.meta.items() if "space" not in k}],
            "added_episodes": [*data.meta.get("added_episodes", []), *(int(e) + offset for e in np.unique(added.episode))]}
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
