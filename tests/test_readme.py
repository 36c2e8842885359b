"""The README's guide runs as written, and its generated tables are up to date."""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import torch

from morphtransfer.cli import main
from morphtransfer_envs import get_pair, list_pairs, reload_plugins

REPO = Path(__file__).resolve().parent.parent
README = (REPO / "README.md").read_text()


def snippets(heading: str) -> dict[str, str]:
    """The fenced code blocks of the README section under ``heading``, by language."""
    section = README.split(heading, 1)[1].split("\n### ", 1)[0].split("\n## ", 1)[0]
    return {lang: code for lang, code in re.findall(r"```(\w+)\n(.*?)```", section, re.S)}


def test_own_robot_snippet_runs(tmp_path, monkeypatch):
    torch.set_num_threads(1)
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "readme_own_robot"}
    exec(compile(snippets("### (a)")["python"], "README.md (a)", "exec"), namespace)
    env, maps = namespace["env"], namespace["maps"]
    assert env.observation_space == gym.make("Pendulum-v1").observation_space
    assert maps.target_action_space.shape == (2,) and maps.model.has_action_prior
    assert namespace["info"]["target_action"].shape == (2,)


@pytest.fixture
def plugin_package(tmp_path, monkeypatch):
    """The README's plugin package, installed on sys.path with its entry point."""
    code = snippets("### (b)")
    package = tmp_path / "my_robots"
    package.mkdir()
    (package / "__init__.py").write_text(code["python"])
    group, name, target = re.search(r'\[project\.entry-points\."([\w.]+)"\]\n([\w-]+) = "([\w:.]+)"', code["toml"]).groups()
    info = tmp_path / "my_robots-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: my_robots\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[{group}]\n{name} = {target}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    reload_plugins()
    yield package
    sys.modules.pop("my_robots", None)
    gym.registry.pop("MyRobots/LongTailSwimmer-v0", None)
    reload_plugins()


def test_plugin_snippet_adds_a_pair_that_fits(plugin_package, tmp_path, capsys):
    assert "swimmer-longtail" in list_pairs()
    pair = get_pair("swimmer-longtail")
    env = gym.make(pair.target_id)
    model = env.unwrapped.model
    back = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "back")
    tail = model.geom_size[model.body_geomadr[back]]
    assert tail[1] == pytest.approx(0.75)  # capsule half-length: the tail is 1.5 long (stock 1.0)
    assert main(["pairs"]) == 0 and "swimmer-longtail" in capsys.readouterr().out
    sets = ["data.episodes=4", "data.max_episode_steps=50", "data.workers=1", "inverse_dynamics.steps=100",
            "train.iterations=1", "train.phase1_steps=50", "train.phase2_steps=50", "train.log_every=25", "train.select_every=25"]
    out = tmp_path / "m.pt"
    assert main(["fit", "swimmer-longtail", "--out", str(out), *[a for s in sets for a in ("--set", s)]]) == 0
    saved = torch.load(out, weights_only=True)
    assert saved["config"]["pair"] == "swimmer-longtail" and saved["target"]["env_id"] == "MyRobots/LongTailSwimmer-v0"
    assert np.all(np.isfinite(saved["normalizers"]["target_std"].numpy()))


def test_results_tables_are_up_to_date():
    result = subprocess.run([sys.executable, str(REPO / "benchmarks" / "summarize.py"), "--check"], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_readme_opens_with_the_two_commands():
    first = re.search(r"```bash\n(.*?)```", README, re.S).group(1)
    assert "morphtransfer transfer" in first and "pytest" in first
    assert textwrap.dedent(first).count("\npython3 -m pytest") == 1
