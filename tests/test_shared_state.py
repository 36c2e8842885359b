"""``shared_state``: observation entries both robots share, copied by G and F instead of learned."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

import morphtransfer.domains
import morphtransfer_envs
from morphtransfer import CrossDomainTransferWrapper, fit, fit_seeds
from morphtransfer.bench import _identity
from morphtransfer.config import SharedStateConfig, load_transfer_config
from morphtransfer.maps import _with_shared_state
from morphtransfer.shared_state import body_label, body_reads, derive_shared_state, root_reads
from morphtransfer_envs.synthetic import find_linear_env
from tests.helpers import SOURCE_ID, TARGET_ID, tiny_config, untrained_maps

#: the synthetic target observes y = [p, W x]: its first two entries are the source's position x[0:2]
POSITION = ["shared_state.source=[0,1]", "shared_state.target=[0,1]"]
#: a pair fit of seconds: what is checked is which entries it copies, not how well it transfers
SMALL_FIT = ["method=dcc-table", "data.episodes=2", "data.max_episode_steps=50", "data.workers=1", "inverse_dynamics.steps=20",
             "train.iterations=1", "train.phase1_steps=10", "train.log_every=10", "train.select_every=10",
             "selection.criterion=last"]


def test_config_checks_the_entries():
    with pytest.raises(ValueError, match="one target entry per source entry"):
        SharedStateConfig(source=[0, 1], target=[0])
    with pytest.raises(ValueError, match=r"shared_state.target names an entry twice: \[2\]"):
        SharedStateConfig(source=[0, 1], target=[2, 2])
    with pytest.raises(ValueError, match="shared_state.source"):
        SharedStateConfig(source=[-1], target=[0])
    with pytest.raises(ValueError, match=r"entries \[6\] are outside the target observation's 6 dims"):
        tiny_config("shared_state.source=[0]", "shared_state.target=[6]").shared_state.check_dims(4, 6)


def test_untrained_maps_copy_the_shared_entries_exactly_in_raw_units(synthetic_data):
    source, target = synthetic_data
    maps = untrained_maps(tiny_config("shared_state.source=[0,3]", "shared_state.target=[5,1]"), source, target)
    y = target.obs[:50]
    x = maps.translate_observation(y)
    np.testing.assert_allclose(x[:, [0, 3]], y[:, [5, 1]], rtol=1e-5, atol=1e-5)
    assert np.abs(x[:, 1] - y[:, 1]).max() > 0.1  # the other entries are the network's
    norm_x, norm_y = maps.source_normalizer, maps.target_normalizer
    with torch.no_grad():
        y_back = maps.model.F(torch.as_tensor(((x - norm_x.mean) / norm_x.std).astype(np.float32))[None])[0].numpy() * norm_y.std + norm_y.mean
    np.testing.assert_allclose(y_back[:, [5, 1]], x[:, [0, 3]], rtol=1e-5, atol=1e-5)


def test_a_fit_keeps_the_copy_learns_the_rest_and_saves_it(synthetic_data, tmp_path):
    torch.set_num_threads(1)
    source, target = synthetic_data
    config = tiny_config(*POSITION)
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), SOURCE_ID, method="ecc", config=config, seed=0)
    untrained = untrained_maps(config, source, target).model
    wrapper.fit(source, target, progress=False)
    assert not all(torch.equal(a, b) for a, b in zip(untrained.G.parameters(), wrapper.maps.model.G.parameters()))
    truth = find_linear_env(gym.make(TARGET_ID))
    error = truth.state_map_error(wrapper.maps.translate_observation, target.obs[:500], source.normalizer.std)
    assert error[:2].max() < 1e-5  # the position: the known answer, exactly
    path = tmp_path / "shared.pt"
    wrapper.save(path)
    loaded = CrossDomainTransferWrapper.load(path, gym.make(TARGET_ID))
    assert loaded.config.shared_state.source == [0, 1]
    np.testing.assert_array_equal(loaded.maps.translate_observation(target.obs[:20]), wrapper.maps.translate_observation(target.obs[:20]))


def test_each_batched_member_copies_with_its_own_normalisers():
    torch.set_num_threads(1)
    config = tiny_config(*POSITION, "train.phase1_steps=20", "train.phase2_steps=20", "inverse_dynamics.steps=20")
    members = fit_seeds(SOURCE_ID, TARGET_ID, [0, 1], config=config, progress=False)
    means = [maps.source_normalizer.mean for maps, _ in members]
    assert not np.allclose(means[0], means[1])  # their own data: the copies' constants differ
    y = np.random.default_rng(0).normal(size=(30, 6)).astype(np.float32)
    for maps, _ in members:
        np.testing.assert_allclose(maps.translate_observation(y)[:, :2], y[:, :2], rtol=1e-5, atol=1e-4)


def test_entries_outside_the_robots_fail_before_any_data_is_collected():
    with pytest.raises(ValueError, match=r"shared_state.source: entries \[4\] are outside the source observation's 4 dims"):
        fit_seeds(SOURCE_ID, TARGET_ID, [0], config=tiny_config("shared_state.source=[4]", "shared_state.target=[0]"),
                  progress=False)


def test_runs_without_shared_entries_keep_their_bench_keys():
    assert "shared_state" not in _identity(tiny_config())
    assert _identity(tiny_config(*POSITION))["shared_state"] == {"source": [0, 1], "target": [0, 1]}
    given = _identity(tiny_config(*POSITION))["shared_state"]
    assert given == {"source": [0, 1], "target": [0, 1]}  # as keyed before the entries could be derived
    assert _identity(tiny_config("shared_state.derive=root"))["shared_state"]["derive"] == "root"


# ------------------------------------------------------------------ derive: root
def _pair_envs(name: str) -> tuple[gym.Env, gym.Env]:
    pair = morphtransfer_envs.get_pair(name)
    return gym.make(pair.source_id), gym.make(pair.target_id)


def test_the_root_entries_of_the_locomotion_pairs_are_their_torsos():
    cheetah = derive_shared_state(*_pair_envs("halfcheetah-3leg"))
    # the coordinates x, z; rootz, rooty; their velocities (the second back leg's entries sit before the target's)
    assert cheetah.prior == SharedStateConfig([0, 1, 2, 3, 10, 11, 12], [0, 1, 2, 3, 13, 14, 15])
    assert load_transfer_config("halfcheetah-3leg").shared_state == cheetah.prior  # the pair config's copy of them
    assert "1 <- 1 (qpos[1] (rootz))" in cheetah.report() and "root joints: rootx (slide), rootz (slide), rooty (hinge)" in cheetah.report()
    ant = derive_shared_state(*_pair_envs("ant-5leg"))
    # x, y, z, the quaternion, the six velocities; no contact force (each moves with the legs too)
    assert ant.prior == SharedStateConfig([*range(7), *range(15, 21)], [*range(7), *range(17, 23)])
    swimmer = derive_shared_state(*_pair_envs("swimmer-4link"))
    assert swimmer.prior == SharedStateConfig([0, 1, 2, 5, 6, 7], [0, 1, 2, 6, 7, 8])
    assert root_reads(gym.make(morphtransfer_envs.get_pair("ant-5leg").target_id)).joints == ["root (free)"]


def test_root_and_bodies_adds_the_ants_contact_forces_paired_body_by_body():
    source, target = _pair_envs("ant-5leg")
    ant = derive_shared_state(source, target, bodies=True)
    # the torso's 13 entries, then the contact forces of the torso and legs 1-4 (6 a body); leg 5's 18 stay learned
    assert ant.prior == SharedStateConfig([*range(7), *range(15, 21), *range(29, 107)], [*range(7), *range(17, 23), *range(33, 111)])
    assert "29 <- 33 (cfrc_ext[torso][0])" in ant.report() and "106 <- 110 (cfrc_ext[aux_4/0][5])" in ant.report()
    root = derive_shared_state(source, target)
    assert (ant.roots, root.roots) == (13, 13) and ant.prior.source[:ant.roots] == root.prior.source  # the root's entries come first
    reads = body_reads(target)
    assert reads.entries == list(range(33, 129)) and {r[0] for r in reads.reads} == {"cfrc_ext"}
    assert reads.reads[-1] == ("cfrc_ext", "aux_5/0", 5)  # the added leg's foot: unnamed, known by its place
    model = target.unwrapped.model
    assert [body_label(model, b) for b in (1, 4, 14)] == ["torso", "aux_1/0", "right_back_leg_5"]
    for name in ("halfcheetah-3leg", "swimmer-4link"):  # no observed body array: the root's entries alone
        assert derive_shared_state(*_pair_envs(name), bodies=True).prior == derive_shared_state(*_pair_envs(name)).prior
    # the pair config asks for them, and the fit reads them before any data is collected
    pair, config = morphtransfer_envs.get_pair("ant-5leg"), load_transfer_config("ant-5leg")
    assert config.shared_state == SharedStateConfig(derive="root+bodies")
    (derived,), how = _with_shared_state([config], *(morphtransfer.domains.as_domain(i, r) for i, r in
                                                      ((pair.source_id, "source"), (pair.target_id, "target"))))
    assert derived.shared_state == ant.prior and "or one body's row of a body array" in how["found_by"]


def test_robots_whose_roots_differ_or_that_are_not_mujoco_envs_share_nothing_by_name():
    with pytest.raises(ValueError, match=r"the robots' roots differ \(source \['rootx \(slide\)'"):
        derive_shared_state(gym.make(morphtransfer_envs.get_pair("halfcheetah-3leg").source_id),
                            gym.make(morphtransfer_envs.get_pair("ant-5leg").target_id))
    with pytest.raises(ValueError, match="not a MuJoCo env with an observation function"):
        root_reads(gym.make(TARGET_ID))
    with pytest.raises(ValueError, match="give one or the other"):
        SharedStateConfig(source=[0], target=[0], derive="root")
    with pytest.raises(ValueError, match="shared_state.derive: 'torso' is not one of"):
        SharedStateConfig(derive="torso")


def test_a_fit_reads_the_root_entries_off_the_envs_and_saves_them_as_the_lists_it_used():
    torch.set_num_threads(1)
    pair = morphtransfer_envs.get_pair("halfcheetah-3leg")
    config = load_transfer_config("halfcheetah-3leg", overrides=[*SMALL_FIT, "shared_state.source=[]", "shared_state.target=[]",
                                                                 "shared_state.derive=root"])
    maps, report = fit(pair.source_id, pair.target_id, config=config, progress=False)
    assert maps.config.shared_state == SharedStateConfig([0, 1, 2, 3, 10, 11, 12], [0, 1, 2, 3, 13, 14, 15])
    assert report.shared_state["found_by"].startswith("derived from the MuJoCo envs")
    y = np.random.default_rng(0).normal(size=(20, 25)).astype(np.float32)
    np.testing.assert_allclose(maps.translate_observation(y)[:, [0, 1, 2, 3, 10, 11, 12]], y[:, [0, 1, 2, 3, 13, 14, 15]],
                               rtol=1e-5, atol=1e-4)
    with pytest.raises(ValueError, match=r"the source domain is data alone .*give shared_state.source"):
        fit(maps_data(pair.source_id), pair.target_id, config=config, progress=False)


def maps_data(env_id: str):
    """Two random episodes of ``env_id`` as a dataset alone (no env to read)."""
    from morphtransfer.data import collect

    return collect(env_id, 2, seed=0, max_episode_steps=20, progress=False)
