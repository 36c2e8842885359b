"""Ensembles: K independently seeded fits whose maps act as one (``config.ensemble``, ``EnsembleMaps``)."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

from morphtransfer import (
    CheckpointError,
    CrossDomainTransferWrapper,
    EnsembleMaps,
    TransferMaps,
    fit,
    fit_seeds,
    load_maps,
    pick_by_realism,
)
from morphtransfer.config import EnsembleConfig
from morphtransfer.data import Normalizer
from morphtransfer.evaluation import state_realism, visited_states
from morphtransfer.maps import rollout_seed_of
from morphtransfer_envs.synthetic import PointMassController
from tests.helpers import SOURCE_ID, TARGET_ID, spaces, tiny_config

Y = np.random.default_rng(0).normal(size=(9, 6)).astype(np.float32)  # target observations of the synthetic pair
A = np.random.default_rng(1).uniform(-1, 1, size=(9, 2)).astype(np.float32)


def untrained(seed: int, method: str = "ecc") -> TransferMaps:
    """Untrained maps of ``seed`` with normalisers of their own (members differ in data as in networks)."""
    rng = np.random.default_rng(seed)
    source, target = spaces(SOURCE_ID), spaces(TARGET_ID)
    norm = [Normalizer(rng.normal(size=s[0].shape).astype(np.float32), rng.uniform(0.5, 2, size=s[0].shape).astype(np.float32))
            for s in (source, target)]
    return TransferMaps.build(tiny_config(f"method={method}", f"seed={seed}"), source, target, *norm)


def test_ensemble_config_is_checked_and_its_members_do_not_overlap():
    with pytest.raises(ValueError, match="ensemble.members"):
        EnsembleConfig(members=0)
    with pytest.raises(ValueError, match="ensemble.combine"):
        EnsembleConfig(combine="max")
    with pytest.raises(ValueError, match="ensemble.combine"):
        tiny_config("ensemble.members=3", "ensemble.combine=vote")  # at load, before any work
    with pytest.raises(ValueError, match="ensemble.pick"):
        tiny_config("ensemble.members=3", "ensemble.pick=best")
    with pytest.raises(ValueError, match="ensemble.pick='realism' chooses among an ensemble's members"):
        tiny_config("ensemble.pick=realism")  # one fit: nothing to choose among
    config = EnsembleConfig(members=3)
    assert config.member_seeds(0) == [0, 1, 2] and config.member_seeds(2) == [6, 7, 8]
    assert not set(config.member_seeds(1)) & set(config.member_seeds(2))


@pytest.mark.parametrize("combine, reduce", [("median", np.median), ("mean", np.mean)])
def test_translations_are_the_combine_of_the_members_in_raw_units(combine, reduce):
    members = [untrained(s) for s in (0, 1, 2)]
    ensemble = EnsembleMaps(members, members[0].config, combine)
    x = ensemble.translate_observation(Y)
    np.testing.assert_allclose(x, reduce(np.stack([m.translate_observation(Y) for m in members]), axis=0), rtol=1e-6)
    u = ensemble.translate_action(x, A)
    np.testing.assert_allclose(u, reduce(np.stack([m.translate_action(x, A) for m in members]), axis=0), rtol=1e-6)
    assert x.shape == (9, 4) and u.shape == (9, 2)
    assert ensemble.translate_observation(Y[0]).shape == (4,)  # one observation as well as a batch
    # the combine is of member outputs, not a member: it differs from each of them
    assert all(not np.allclose(x, m.translate_observation(Y)) for m in members)


def test_an_ensemble_of_one_is_its_member():
    member = untrained(4)
    ensemble = EnsembleMaps([member], member.config)
    np.testing.assert_array_equal(ensemble.translate_observation(Y), member.translate_observation(Y))


def test_members_must_agree_in_method_and_spaces():
    with pytest.raises(ValueError, match="at least one"):
        EnsembleMaps([], tiny_config())
    with pytest.raises(ValueError, match="different methods"):
        EnsembleMaps([untrained(0), untrained(1, "cyclegan")], tiny_config())
    other = untrained(1)
    other.target_action_space = gym.spaces.Box(-2, 2, (2,), np.float32)
    with pytest.raises(ValueError, match="target_action_space"):
        EnsembleMaps([untrained(0), other], tiny_config())


def test_saves_to_one_file_and_loads_through_the_wrapper(tmp_path):
    members = [untrained(s) for s in (0, 1, 2)]
    ensemble = EnsembleMaps(members, dataclasses.replace(members[0].config, ensemble=EnsembleConfig(3)))
    path = ensemble.save(tmp_path / "ensemble.pt")
    loaded = load_maps(path, gym.make(TARGET_ID))
    assert isinstance(loaded, EnsembleMaps) and loaded.combine == "median" and len(loaded.members) == 3
    np.testing.assert_array_equal(loaded.translate_observation(Y), ensemble.translate_observation(Y))
    np.testing.assert_array_equal(loaded.translate_action(A[:, :1].repeat(4, 1), A), ensemble.translate_action(A[:, :1].repeat(4, 1), A))
    wrapper = CrossDomainTransferWrapper.load(path, gym.make(TARGET_ID))
    assert isinstance(wrapper.maps, EnsembleMaps) and wrapper.config.ensemble.members == 3
    assert wrapper.selection["ensemble"]["seeds"] == [0, 1, 2]
    check_env(wrapper, skip_render_check=True)
    assert isinstance(load_maps(members[0].save(tmp_path / "one.pt")), TransferMaps)


def test_a_wrong_or_broken_ensemble_file_is_a_clear_error(tmp_path):
    members = [untrained(s) for s in (0, 1)]
    path = EnsembleMaps(members, members[0].config).save(tmp_path / "e.pt")
    with pytest.raises(CheckpointError, match="ensemble"):
        TransferMaps.load(path)
    with pytest.raises(CheckpointError, match="obs/action dims"):
        load_maps(path, gym.make(SOURCE_ID))  # made for another target
    with pytest.raises(CheckpointError, match="not an EnsembleMaps|EnsembleMaps checkpoint"):
        EnsembleMaps.load(members[0].save(tmp_path / "one.pt"))
    (tmp_path / "bad.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="not a readable"):
        load_maps(tmp_path / "bad.pt")
    payload = torch.load(path, weights_only=True)
    payload["members"][1]["state_dict"] = {k: v[..., :1] for k, v in payload["members"][1]["state_dict"].items()}
    torch.save(payload, tmp_path / "cut.pt")
    with pytest.raises(CheckpointError, match="member 1"):
        load_maps(tmp_path / "cut.pt")


@pytest.fixture(scope="module")
def fitted_ensembles():
    """Run seeds 0 and 1 as ensembles of 2, and the members' seeds as plain seeds, each as one batched fit."""
    torch.set_num_threads(1)
    config = tiny_config("ensemble.members=2")
    ensembles = fit_seeds(SOURCE_ID, TARGET_ID, [0, 1], config=config, progress=False)
    plain = fit_seeds(SOURCE_ID, TARGET_ID, [0, 1, 2, 3], config=tiny_config(), progress=False)
    return ensembles, plain


def test_each_ensemble_has_its_own_members_which_are_plain_fits_of_their_seeds(fitted_ensembles):
    ensembles, plain = fitted_ensembles
    for (ensemble, report), seeds in zip(ensembles, ([0, 1], [2, 3])):
        assert isinstance(ensemble, EnsembleMaps) and ensemble.config.seed == seeds[0] // 2
        assert [m.config.seed for m in ensemble.members] == seeds == ensemble.selection["ensemble"]["seeds"]
        assert all(m.config.ensemble.members == 1 for m in ensemble.members)
        assert [r.selection["seed"] for r in report.members] == seeds
        for member, seed in zip(ensemble.members, seeds):  # the same batch of four members: the same numbers
            np.testing.assert_array_equal(member.source_normalizer.mean, plain[seed][0].source_normalizer.mean)
            np.testing.assert_allclose(member.translate_observation(Y), plain[seed][0].translate_observation(Y), rtol=1e-5, atol=1e-5)


def test_fit_returns_an_ensemble_that_runs_through_the_wrapper(tmp_path):
    torch.set_num_threads(1)
    maps, report = fit(SOURCE_ID, TARGET_ID, config=tiny_config("ensemble.members=2", "ensemble.combine=mean"), seed=3, progress=False)
    assert isinstance(maps, EnsembleMaps) and [m.config.seed for m in maps.members] == [6, 7] and len(report.members) == 2
    env = CrossDomainTransferWrapper(gym.make(TARGET_ID), maps)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    np.testing.assert_allclose(obs, np.mean([m.translate_observation(info["target_obs"]) for m in maps.members], axis=0), rtol=1e-5)
    with pytest.raises(ValueError, match="init maps start one fit"):
        fit(SOURCE_ID, TARGET_ID, config=tiny_config("ensemble.members=2"), init=maps.members[0], progress=False)


def test_a_chosen_member_acts_alone_and_is_saved_with_the_whole_ensemble(tmp_path):
    members = [untrained(s) for s in (0, 1, 2)]
    ensemble = EnsembleMaps(members, members[0].config, chosen=1)
    np.testing.assert_array_equal(ensemble.translate_observation(Y), members[1].translate_observation(Y))
    x = members[1].translate_observation(Y)
    np.testing.assert_allclose(ensemble.translate_action(x, A), members[1].translate_action(x, A), rtol=1e-6)
    loaded = load_maps(ensemble.save(tmp_path / "e.pt"))
    assert loaded.chosen == 1 and len(loaded.members) == 3
    np.testing.assert_array_equal(loaded.translate_observation(Y), ensemble.translate_observation(Y))
    for bad in (3, -1, "1"):
        with pytest.raises(ValueError, match="member's index 0-2"):
            EnsembleMaps(members, members[0].config, chosen=bad)


def test_fit_with_a_realism_pick_keeps_the_lowest_scoring_candidate_and_reads_no_reward():
    torch.set_num_threads(1)
    config = tiny_config("ensemble.members=3", "ensemble.pick=realism", "selection.realism_episodes=2")
    with pytest.raises(ValueError, match="ensemble.pick='realism' runs the source policy"):
        fit(SOURCE_ID, TARGET_ID, config=config, progress=False)  # before any data is collected
    policy = PointMassController()
    maps, report = fit(SOURCE_ID, TARGET_ID, config=config, seed=1, policy=policy, progress=False)
    pick = maps.selection["ensemble"]["pick"]
    assert pick["by"] == "realism" and len(pick["member_scores"]) == 3 and len(report.members) == 3
    scores = pick["member_scores"]
    assert maps.chosen == int(np.argmin(scores)) and pick["chosen"] == f"member {maps.members[maps.chosen].config.seed}"
    assert np.isfinite(pick["combine_score"])  # recorded, not a candidate
    # scored again from the same episodes, the member that acts gives the lowest of the scores
    seed = rollout_seed_of(config)
    own = visited_states(gym.make(SOURCE_ID), policy, episodes=2, seed=seed)
    again = state_realism(visited_states(CrossDomainTransferWrapper(gym.make(TARGET_ID), maps), policy, episodes=2, seed=seed), own)
    assert again == pytest.approx(min(scores), rel=1e-5)
    assert not maps.selection["uses_target_reward"]
    # the pick is a new ensemble: picking again from the same members gives the same choice
    assert pick_by_realism(EnsembleMaps(maps.members, maps.config), policy, gym.make(SOURCE_ID), gym.make(TARGET_ID)).chosen == maps.chosen


def test_a_member_with_non_finite_translations_is_never_picked():
    members = [untrained(s) for s in (0, 1, 2)]
    with torch.no_grad():
        next(members[0].model.G.parameters()).fill_(float("nan"))  # member 0's G(y) is NaN everywhere
    assert np.isnan(members[0].translate_observation(Y)).all()
    config = dataclasses.replace(members[0].config, selection=dataclasses.replace(members[0].config.selection, realism_episodes=1))
    envs = gym.make(SOURCE_ID), gym.make(TARGET_ID)
    picked = pick_by_realism(EnsembleMaps(members, config), PointMassController(), *envs)
    assert not np.isfinite(picked.selection["ensemble"]["pick"]["member_scores"][0]) and picked.chosen in (1, 2)
    with pytest.raises(ValueError, match="no member's realism score is finite"):
        pick_by_realism(EnsembleMaps([members[0], members[0]], config), PointMassController(), *envs)
