"""Policy-data rounds (morphtransfer.rounds): rollouts recorded as transitions, added to the data, refined from."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from morphtransfer import CrossDomainTransferWrapper, fit
from morphtransfer.data import Transitions, collect
from morphtransfer.rounds import merged, policy_transitions
from morphtransfer_envs.synthetic import PointMassController
from tests.helpers import SOURCE_ID, TARGET_ID, tiny_config

ROUNDS = ["rounds.rounds=2", "rounds.episodes=3", "rounds.steps=50", "rounds.inverse_dynamics_steps=50"]


def test_policy_transitions_are_what_the_policy_did():
    env, policy = gym.make(SOURCE_ID), PointMassController()
    data = policy_transitions(env, policy, episodes=2, seed=7, max_episode_steps=20)
    assert len(data) == 40 and data.n_episodes == 2
    obs, _ = env.reset(seed=7)  # replayed by hand: the same first episode
    for t in range(20):
        action = policy.predict(obs)[0]
        assert np.allclose(data.obs[t], obs) and np.allclose(data.actions[t], action)
        obs, *_ = env.step(action)
        assert np.allclose(data.next_obs[t], obs)
    noisy = policy_transitions(env, policy, episodes=2, seed=7, action_noise=0.3, max_episode_steps=20)
    assert not np.allclose(noisy.actions, data.actions) and np.all(np.abs(noisy.actions) <= 1.0)


def test_merged_data_keeps_its_normaliser_and_the_episodes_apart():
    data = collect(SOURCE_ID, 3, seed=0, progress=False)
    added = policy_transitions(gym.make(SOURCE_ID), PointMassController(), episodes=2, seed=1)
    both = merged(data, added)
    assert len(both) == len(data) + len(added) and both.n_episodes == 5
    assert both.normalizer is data.normalizer and both.meta["added"][0]["episodes"] == 2
    with pytest.raises(ValueError, match="cannot add"):
        merged(data, Transitions(added.obs[:, :3], added.actions, added.next_obs[:, :3], added.episode, added.terminated))


def test_fit_with_rounds_refines_on_rollouts_of_both_robots():
    config = tiny_config("method=ecc-prior", *ROUNDS)
    with pytest.raises(ValueError, match="rounds.rounds=2.*policy"):
        fit(SOURCE_ID, TARGET_ID, config=config, progress=False)  # before any data is collected
    with pytest.raises(ValueError, match="rounds.action_noise"):
        tiny_config("rounds.action_noise=-1")
    maps, report = fit(SOURCE_ID, TARGET_ID, config=config, policy=PointMassController(), progress=False)
    assert [r["round"] for r in report.rounds] == [1, 2]
    steps = report.rounds[0]["target_transitions_added"]
    assert steps == 3 * gym.make(TARGET_ID).spec.max_episode_steps  # three whole episodes of the transferred controller
    assert all(r["selection"]["uses_target_reward"] is False for r in report.rounds)
    assert maps.config.rounds.rounds == 2 and maps.config.train.phase1_steps == 100  # the run's config, not a round's
    assert maps.selection == report.rounds[-1]["selection"]
    CrossDomainTransferWrapper(gym.make(TARGET_ID), maps).reset(seed=0)
    # refine itself, with a hook after each round (a study's evaluation): called once a round with that round's maps
    import dataclasses

    from morphtransfer.config import RoundsConfig
    from morphtransfer.data import collect as collect_random
    from morphtransfer.rounds import refine

    seen = []
    once = dataclasses.replace(maps.config, rounds=RoundsConfig(rounds=1, episodes=2, steps=50, inverse_dynamics_steps=10))
    refined, history = refine(maps, SOURCE_ID, TARGET_ID, collect_random(SOURCE_ID, 5, progress=False),
                              collect_random(TARGET_ID, 5, seed=1, progress=False), PointMassController(), once, progress=False,
                              after_round=lambda k, m: seen.append((k, m)) or {"hook": k})
    assert [k for k, _ in seen] == [1] and seen[0][1] is refined and history[0]["hook"] == 1 and refined is not maps


def test_relabel_term_reads_its_equation_and_vanishes_when_h_gives_back_u():
    import torch

    from morphtransfer import losses
    from morphtransfer.methods import LOSS_TERMS, LossOptions, get_method
    from tests.helpers import spaces

    (obs, act), (tobs, tact) = spaces(SOURCE_ID), spaces(TARGET_ID)
    config = tiny_config("method=ecc-prior-relabel")
    torch.manual_seed(0)
    m = get_method("ecc-prior-relabel").build(obs.shape[0], act.low, act.high, tobs.shape[0], tact.low, tact.high, config.nets,
                                              config.action_prior)
    g = torch.Generator().manual_seed(1)
    y, y_next = torch.randn(1, 8, tobs.shape[0], generator=g), torch.randn(1, 8, tobs.shape[0], generator=g)
    u = torch.rand(1, 8, tact.shape[0], generator=g) * 2 - 1
    term, weight = LOSS_TERMS["effect_relabel_H"]
    x, x_next = m.G(y), m.G(y_next)
    relabelled = m.H(x, m.inv_X(x, x_next)[0])[0]  # H of the source action the translated transition shows
    value = term(m, {"y": y, "u": u, "y_next": y_next}, LossOptions())
    assert weight == "effect" and value.item() == pytest.approx(losses.l1(u, relabelled, per_dim=True).item()) and value.item() > 0
    assert term(m, {"y": y, "u": relabelled.detach(), "y_next": y_next}, LossOptions()).item() == pytest.approx(0.0, abs=1e-7)
    assert "effect_relabel_H" in get_method("ecc-prior-relabel").phases[-1].terms
    assert "effect_relabel_H" not in get_method("ecc-prior").phases[-1].terms


@pytest.mark.parametrize("policy_data, added", [("none", (0, 0)), ("target", (0, 1)), ("source", (1, 0))])
def test_a_round_adds_the_rollouts_its_policy_data_names(policy_data, added):
    import dataclasses

    from morphtransfer.config import RoundsConfig
    from morphtransfer.rounds import refine

    with pytest.raises(ValueError, match="rounds.policy_data"):
        RoundsConfig(policy_data="all")
    config = tiny_config("method=ecc-prior-relabel", "train.iterations=1", "train.phase1_steps=10", "train.phase2_steps=10",
                         "inverse_dynamics.steps=10")
    maps, _ = fit(SOURCE_ID, TARGET_ID, config=config, progress=False)
    once = dataclasses.replace(config, rounds=RoundsConfig(rounds=1, episodes=2, steps=10, inverse_dynamics_steps=10,
                                                           policy_data=policy_data))
    _, history = refine(maps, SOURCE_ID, TARGET_ID, collect(SOURCE_ID, 5, progress=False), collect(TARGET_ID, 5, seed=1, progress=False),
                        PointMassController(), once, progress=False)
    steps = gym.make(SOURCE_ID).spec.max_episode_steps
    assert (history[0]["source_transitions_added"], history[0]["target_transitions_added"]) == (2 * steps * added[0], 2 * steps * added[1])


@pytest.mark.parametrize("adversarial_data", ["random", "all"])
def test_adversarial_terms_can_leave_the_added_policy_data_out(adversarial_data, monkeypatch):
    import dataclasses

    from morphtransfer import training

    source, target = collect(SOURCE_ID, 10, seed=0, progress=False), collect(TARGET_ID, 10, seed=1, progress=False)
    added = policy_transitions(gym.make(SOURCE_ID), PointMassController(), episodes=3, seed=2)
    far = dataclasses.replace(added, obs=added.obs + 100.0, next_obs=added.next_obs + 100.0)  # rows anyone can tell apart
    both = merged(source, far)
    assert both.added_episodes.sum() == len(far) and not both.added_episodes[: len(source)].any()
    assert both.split(0.2, seed=0)[0].added_episodes.sum() > 0  # the mark survives the split
    seen = {"discriminators": [], "terms": []}
    real_disc, real_terms = training.discriminators_loss, training.weighted_loss

    def discriminators(names, m, b, o):
        seen["discriminators"].append(b["x"].abs().max().item())
        return real_disc(names, m, b, o)

    def terms(phase, m, b, w, o, adversarial_batch=None):
        seen["terms"].append(b["x"].abs().max().item())
        if adversarial_batch is not None:
            seen.setdefault("adversarial", []).append(adversarial_batch["x"].abs().max().item())
        return real_terms(phase, m, b, w, o, adversarial_batch)

    monkeypatch.setattr(training, "discriminators_loss", discriminators)
    monkeypatch.setattr(training, "weighted_loss", terms)
    config = tiny_config("method=ecc-prior", f"train.adversarial_data={adversarial_data}", "train.phase1_steps=20",
                         "train.phase2_steps=20", "inverse_dynamics.steps=10", "data.holdout_fraction=0.2")
    fit(both, target, config=config, progress=False)
    far_away = 50.0  # in the random data's normalised units the added rows lie ~100 / std away
    assert max(seen["terms"]) > far_away  # the per-transition terms read the added rows
    assert (max(seen["discriminators"]) > far_away) == (adversarial_data == "all")
    # the maps' adversarial terms read the same random-only batches ("all": the one batch of every term)
    assert (max(seen.get("adversarial", [0.0])) < far_away) and (("adversarial" in seen) == (adversarial_data == "random"))


def test_without_added_data_the_adversarial_data_setting_changes_nothing(synthetic_data):
    source, target = synthetic_data
    short = ["method=ecc-prior", "train.phase1_steps=20", "train.phase2_steps=50", "inverse_dynamics.steps=20", "train.select_every=25"]
    runs = [fit(source, target, config=tiny_config(*short, f"train.adversarial_data={v}"), progress=False)[1] for v in ("all", "random")]
    totals = [[h["total"] for h in r.history if "total" in h] for r in runs]
    assert totals[0] == totals[1] and runs[0].selection["best_score"] == runs[1].selection["best_score"]
    with pytest.raises(ValueError, match="train.adversarial_data"):
        tiny_config("train.adversarial_data=policy")
