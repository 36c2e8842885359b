"""Minari datasets as the data of a fit: written by `collect --format minari`, read back exactly."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from morphtransfer import CrossDomainTransferWrapper, DatasetError, Transitions, fit
from morphtransfer.cli import main
from tests.helpers import SOURCE_ID, TARGET_ID, TINY

pytest.importorskip("minari")
pytest.importorskip("h5py")

SETS = [arg for item in TINY for arg in ("--set", item)]


@pytest.fixture(scope="module")
def both_formats(tmp_path_factory):
    """The synthetic pair's data collected once as .npz and once as Minari datasets, with one config."""
    root = tmp_path_factory.mktemp("data")
    assert main(["collect", "pointmass-linear", "--out", str(root / "npz"), *SETS]) == 0
    assert main(["collect", "pointmass-linear", "--format", "minari", "--out", str(root / "minari"), *SETS]) == 0
    return root


def test_minari_round_trip_is_exact(both_formats):
    from morphtransfer.minari_data import from_minari, load_minari

    npz = Transitions.load(both_formats / "npz" / "target.npz")
    dataset = load_minari("morphtransfer/pointmass-linear-target-v0", root=both_formats / "minari")
    assert dataset.total_episodes == npz.n_episodes and dataset.action_space.shape == (2,)
    back = from_minari(dataset)
    for name in ("obs", "actions", "next_obs", "episode", "terminated"):
        np.testing.assert_array_equal(getattr(back, name), getattr(npz, name))
    assert back.meta["seed"] == npz.meta["seed"] and back.meta["env_id"] == TARGET_ID


def test_fit_from_minari_gives_the_same_maps_as_from_npz(both_formats, tmp_path):
    torch.set_num_threads(1)
    assert main(["fit", "pointmass-linear", "--data", str(both_formats / "npz"), "--out", str(tmp_path / "a.pt"), *SETS]) == 0
    assert main(["fit", "pointmass-linear", "--data", str(both_formats / "minari"), "--out", str(tmp_path / "b.pt"), *SETS]) == 0
    a, b = (torch.load(tmp_path / f, weights_only=True)["state_dict"] for f in ("a.pt", "b.pt"))
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_a_minari_folder_is_a_domain_and_must_fit_the_env(both_formats):
    from tests.helpers import tiny_config

    folders = both_formats / "minari" / "morphtransfer"
    # data alone on both sides: the spaces come from the datasets
    maps, _ = fit(str(folders / "pointmass-linear-source-v0"), str(folders / "pointmass-linear-target-v0"),
                  config=tiny_config(), progress=False)
    assert maps.target_observation_space.shape == (6,) and maps.source_name == SOURCE_ID  # the env the data came from
    wrong = CrossDomainTransferWrapper(gym.make("MorphTransfer/Swimmer4Link-v0"), SOURCE_ID)
    with pytest.raises(DatasetError, match="target data has obs/action dims 6/2"):
        wrong.fit(target=str(folders / "pointmass-linear-target-v0"), progress=False)
