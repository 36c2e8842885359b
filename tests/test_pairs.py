"""The pair registry and its entry-point plugins."""

from __future__ import annotations

import sys
import textwrap

import pytest

import morphtransfer_envs
from morphtransfer_envs import Pair, get_pair, list_pairs, plugin_errors, reload_plugins


def test_builtin_pairs():
    assert {"halfcheetah-3leg", "swimmer-4link", "ant-5leg"} <= set(list_pairs())
    pair = get_pair("halfcheetah-3leg")
    assert pair.source_id == "MorphTransfer/HalfCheetah-v0"
    assert pair.target_id == "MorphTransfer/HalfCheetah3Leg-v0"
    assert pair.source_coords == slice(0, 2) and pair.target_coords == slice(0, 2)


def test_unknown_pair_lists_known_pairs():
    with pytest.raises(KeyError) as err:
        get_pair("octopus-9arm")
    assert "octopus-9arm" in str(err.value)
    for name in ("halfcheetah-3leg", "swimmer-4link", "ant-5leg"):
        assert name in str(err.value)


@pytest.fixture
def installed_plugins(tmp_path, monkeypatch):
    """Install two plugin distributions on sys.path: one good, one broken."""
    (tmp_path / "good_pairs.py").write_text(textwrap.dedent("""
        from morphtransfer_envs import Pair
        def pairs():
            return [Pair("swimmer-mirror", "MorphTransfer/Swimmer-v0", "MorphTransfer/Swimmer4Link-v0")]
    """))
    (tmp_path / "bad_pairs.py").write_text("raise RuntimeError('plugin exploded')\n")
    for dist, module in (("good_pairs", "good_pairs:pairs"), ("bad_pairs", "bad_pairs:pairs")):
        info = tmp_path / f"{dist}-1.0.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n")
        (info / "entry_points.txt").write_text(f"[morphtransfer.pairs]\n{dist} = {module}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    reload_plugins()
    yield
    for module in ("good_pairs", "bad_pairs"):
        sys.modules.pop(module, None)
    reload_plugins()


def test_plugin_pairs_are_found_and_broken_plugin_reported(installed_plugins):
    with pytest.warns(UserWarning, match="bad_pairs"):
        names = list_pairs()
    assert "swimmer-mirror" in names
    assert "halfcheetah-3leg" in names  # built-ins survive a broken plugin
    assert get_pair("swimmer-mirror").target_id == "MorphTransfer/Swimmer4Link-v0"
    errors = plugin_errors()
    assert list(errors) == ["bad_pairs"] and "plugin exploded" in errors["bad_pairs"]


def test_register_pair_rejects_non_pairs():
    with pytest.raises(TypeError):
        morphtransfer_envs.register_pair({"name": "x"})


def test_every_builtin_pair_has_registered_envs():
    import gymnasium as gym

    for name in list_pairs():
        pair = get_pair(name)
        assert pair.source_id in gym.registry and pair.target_id in gym.registry
        assert isinstance(pair, Pair)
