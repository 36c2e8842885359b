"""K seeds trained as one batched fit: each member is the single-seed fit with its seed."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
import torch

from morphtransfer import CrossDomainTransferWrapper, TransferMaps, fit, fit_seeds
from tests.helpers import SOURCE_ID, TARGET_ID, tiny_config

#: 500 map steps (250 in each phase) logged every 50, on small data: seconds of CPU.
STEPS = ["data.episodes=20", "train.phase1_steps=250", "train.phase2_steps=250", "train.log_every=50", "train.select_every=50"]
TERMS = ("total", "adversarial", "state_cycle", "effect_FH", "effect_GP", "effect_prior_FH", "effect_prior_GP")


def curves(report) -> np.ndarray:
    return np.array([[h[t] for t in TERMS if t in h] for h in report.history if "total" in h])


@pytest.fixture(scope="module")
def alone_and_together():
    """Seeds 1 and 2 fitted alone, as members of [0, 1, 2] and of [2, 1], in float64.

    In float32 the batched kernels round differently in the last bit (vectorised and
    scalar paths of elementwise ops), and adversarial training amplifies that: on this
    pair the members' losses agree to ~1e-7 for ~130 steps and part by 1e-3 after ~150.
    In float64 the same rounding stays below 1e-9 over these 500 steps, so what is left
    to compare is the algorithm: init, data, sampling and noise streams, and updates.
    """
    torch.set_num_threads(1)
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    try:
        config = tiny_config(*STEPS)
        alone = {s: fit(SOURCE_ID, TARGET_ID, config=config, seed=s, progress=False) for s in (1, 2)}
        together = dict(zip((0, 1, 2), fit_seeds(SOURCE_ID, TARGET_ID, [0, 1, 2], config=config, progress=False)))
        pair = dict(zip((2, 1), fit_seeds(SOURCE_ID, TARGET_ID, [2, 1], config=config, progress=False)))
    finally:
        torch.set_default_dtype(previous)
    return alone, together, pair


def test_a_member_starts_from_the_single_seed_initialisation_and_data(alone_and_together):
    alone, together, _ = alone_and_together
    for s in (1, 2):
        np.testing.assert_array_equal(alone[s][0].source_normalizer.mean, together[s][0].source_normalizer.mean)  # its own data
        inverse_a = alone[s][1].inverse_dynamics["target"]["history"]
        inverse_b = together[s][1].inverse_dynamics["target"]["history"]
        np.testing.assert_allclose([h["loss"] for h in inverse_a], [h["loss"] for h in inverse_b], rtol=1e-9)
    assert not np.array_equal(together[1][0].source_normalizer.mean, together[2][0].source_normalizer.mean)


def test_a_member_tracks_its_single_seed_fit_whatever_runs_beside_it(alone_and_together):
    alone, together, pair = alone_and_together
    for s in (1, 2):
        a, b, c = curves(alone[s][1]), curves(together[s][1]), curves(pair[s][1])
        assert a.shape == b.shape == c.shape and len(a) == 10  # 500 steps, logged every 50
        np.testing.assert_allclose(b, a, rtol=1e-3)  # the speed issue's check; measured ~1e-9
        np.testing.assert_allclose(c, a, rtol=1e-3)
        chosen = [r[1].selection["chosen"] for r in (alone[s], together[s], pair[s])]
        assert chosen[0] == chosen[1] == chosen[2] and together[s][1].selection["seed"] == s  # its own selection
    assert not np.allclose(curves(together[0][1]), curves(together[1][1]), rtol=1e-2)  # members are not copies


def test_each_member_saves_and_loads_as_a_single_seed_model(tmp_path):
    torch.set_num_threads(1)
    (maps, report), _ = fit_seeds(SOURCE_ID, TARGET_ID, [3, 4], config=tiny_config(), progress=False)
    assert maps.config.seed == 3 and maps.selection["seed"] == 3 and maps.model.members == 1
    assert report.throughput[0]["members"] == 2
    path = maps.save(tmp_path / "seed3.pt")
    loaded = CrossDomainTransferWrapper.load(path, gym.make(TARGET_ID))
    y = np.random.default_rng(0).normal(size=(7, 6)).astype(np.float32)
    np.testing.assert_array_equal(loaded.maps.translate_observation(y), maps.translate_observation(y))
    assert isinstance(loaded.maps, TransferMaps) and loaded.config.seed == 3
    obs, _ = loaded.reset(seed=0)
    assert obs.shape == (4,)


def test_seeds_must_be_distinct():
    with pytest.raises(ValueError, match="distinct"):
        fit_seeds(SOURCE_ID, TARGET_ID, [1, 1], config=tiny_config(), progress=False)


def test_fused_adam_is_the_same_update(alone_and_together):
    """``train.fused_adam`` changes how Adam is computed, not what: in float64 the fit tracks the default one."""
    alone, _, _ = alone_and_together
    torch.set_num_threads(1)
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    try:
        fused = fit(SOURCE_ID, TARGET_ID, config=tiny_config(*STEPS, "train.fused_adam=true"), seed=1, progress=False)
    finally:
        torch.set_default_dtype(previous)
    np.testing.assert_allclose(curves(fused[1]), curves(alone[1][1]), rtol=1e-6)
    inverse = [[h["loss"] for h in r.inverse_dynamics["source"]["history"]] for r in (fused[1], alone[1][1])]
    np.testing.assert_allclose(*inverse, rtol=1e-6)


def totals(report) -> list[float]:
    return [h["total"] for h in report.history if "total" in h]


def test_candidate_pairings_side_by_side_are_their_single_fits():
    """Members with one seed and their own action priors: each tracks the fit with its prior alone."""
    from morphtransfer import fit_members
    from morphtransfer.config import ActionPriorConfig

    torch.set_num_threads(1)
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    try:
        base = tiny_config(*STEPS, "method=ecc-prior")
        pairings = [ActionPriorConfig([1, 0], [1, 0]), ActionPriorConfig([0, 1], [0, 1], [1, -1], [1, -1])]
        configs = [dataclasses.replace(base, action_prior=p) for p in pairings]
        together = fit_members(SOURCE_ID, TARGET_ID, configs, progress=False)
        alone = [fit(SOURCE_ID, TARGET_ID, config=c, progress=False) for c in configs]
    finally:
        torch.set_default_dtype(previous)
    for (maps, report), (_, report_alone), prior in zip(together, alone, pairings):
        assert maps.config.action_prior == prior and report.action_prior == {"found_by": "given in the config"}
        np.testing.assert_allclose(totals(report), totals(report_alone), rtol=1e-6)
    assert not np.allclose(totals(together[0][1]), totals(together[1][1]), rtol=1e-2)  # the pairing changes the fit
    with pytest.raises(ValueError, match=r"differ only in seed and action_prior; these differ: \['train'\]"):
        fit_members(SOURCE_ID, TARGET_ID, [base, dataclasses.replace(base, train=dataclasses.replace(base.train, batch_size=8))])


def test_a_fit_holds_no_whole_dataset_while_it_trains(tmp_path, monkeypatch):
    """Datasets read from files are split and let go before training: only the train and held-out parts stay."""
    import gc
    import weakref

    from morphtransfer import fit_members, maps
    from morphtransfer.data import Transitions, collect
    from morphtransfer.domains import as_domain

    domains = []
    for env_id, role, seed in ((SOURCE_ID, "source", 0), (TARGET_ID, "target", 1)):
        path = collect(env_id, 20, seed=seed, progress=False).save(tmp_path / f"{role}.npz")
        domains.append(dataclasses.replace(as_domain(env_id, role), data_file=path))
    read, load = [], Transitions.load
    monkeypatch.setattr(Transitions, "load", classmethod(lambda cls, path: read.append(weakref.ref(data := load(path))) or data))
    alive_in_training, fit_maps = [], maps.fit_maps

    def checking_fit_maps(*args, **kwargs):
        gc.collect()
        alive_in_training.extend(ref() is not None for ref in read)
        return fit_maps(*args, **kwargs)

    monkeypatch.setattr(maps, "fit_maps", checking_fit_maps)
    base = tiny_config(*STEPS)
    fitted = fit_members(*domains, [dataclasses.replace(base, seed=s) for s in (0, 1)], progress=False)
    assert len(fitted) == 2 and len(read) == 4  # each member's source and target, read from their files
    assert alive_in_training == [False] * 4
