"""The morphtransfer command line, end to end on the synthetic pair."""

from __future__ import annotations

import csv
import dataclasses
import json

import numpy as np
import pytest
import torch

from morphtransfer.cli import main
from morphtransfer.config import CONFIG_DIR
from tests.helpers import TINY

SETS = [arg for item in TINY for arg in ("--set", item)] + ["--set", "eval.episodes=2"]


def test_transfer_then_evaluate(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["transfer", "pointmass-linear", "--out", str(out), *SETS]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results["method"] == "ecc-prior" and results["selection"]["uses_target_reward"] is False  # the default recipe
    assert len(results["transfer"]["returns"]) == 2
    assert "oracle_in_source" in results and "random_policy_in_target" in results and "still_in_target" in results
    rows = list(csv.DictReader((out / "alignment.csv").open()))
    assert len(rows) == 50 and float(rows[0]["alignment_l2"]) >= 0
    assert (out / "data" / "source.npz").exists() and (out / "model.pt").exists()

    again = tmp_path / "eval"
    assert main(["evaluate", "pointmass-linear", "--model", str(out / "model.pt"), "--episodes", "2", "--no-baselines", "--out", str(again)]) == 0
    evaluated = json.loads((again / "results.json").read_text())
    assert evaluated["transfer"]["returns"] == results["transfer"]["returns"]  # same maps, same seeds
    assert "reusing" not in capsys.readouterr().out


def test_fit_reuses_collected_data(tmp_path, capsys):
    data = tmp_path / "data"
    assert main(["collect", "pointmass-linear", "--out", str(data), *SETS]) == 0
    assert main(["fit", "pointmass-linear", "--method", "ecc-nosym", "--data", str(data), "--out", str(tmp_path / "m.pt"), *SETS]) == 0
    assert (tmp_path / "m.pt").exists()
    assert main(["collect", "pointmass-linear", "--out", str(data), *SETS]) == 0
    assert "reusing" in capsys.readouterr().out


def test_bad_input_exits_with_a_message(tmp_path, capsys):
    assert main(["transfer", "octopus-9arm", "--out", str(tmp_path)]) == 2
    assert "known pairs" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:  # --method's choices are METHODS
        main(["fit", "pointmass-linear", "--method", "telepathy", "--out", str(tmp_path / "m.pt"), *SETS])
    assert exit_.value.code == 2 and "invalid choice: 'telepathy'" in capsys.readouterr().err
    assert main(["fit", "pointmass-linear", "--set", "method=telepathy", "--out", str(tmp_path / "m.pt"), *SETS]) == 2
    assert "method: 'telepathy' is not one of 'ecc', 'ecc-nosym', 'ecc-prior'" in capsys.readouterr().err
    assert main(["evaluate", "pointmass-linear", "--model", str(tmp_path / "missing.pt"), "--out", str(tmp_path)]) == 2
    assert "not found" in capsys.readouterr().err
    assert main(["transfer", "pointmass-linear", "--set", "train.iterations=many", "--out", str(tmp_path)]) == 2
    assert "expected an integer" in capsys.readouterr().err


def test_ecc_prior_needs_a_prior_and_takes_presets(tmp_path, capsys):
    data = tmp_path / "data"
    assert main(["collect", "pointmass-linear", "--out", str(data), *SETS]) == 0
    fit = ["fit", "pointmass-linear", "--method", "ecc-prior", "--data", str(data), "--out", str(tmp_path / "m.pt"), *SETS]
    no_prior = ["--set", "action_prior.source_to_target=[]", "--set", "action_prior.target_to_source=[]"]
    assert main([*fit, *no_prior]) == 2
    assert "needs an action prior" in capsys.readouterr().err
    assert main([*fit, "--preset", "fixed-state-maps"]) == 0  # the pair config's prior
    saved = torch.load(tmp_path / "m.pt", weights_only=False)
    assert saved["config"]["train"]["phase2_state_lr_scale"] == 0.0 and saved["config"]["method"] == "ecc-prior"


@pytest.mark.parametrize("command", ["fit", "transfer"])
def test_help_names_every_method(command, capsys):
    from morphtransfer.methods import METHODS

    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = capsys.readouterr().out
    assert "{" + ",".join(sorted(METHODS)) + "}" in text, text  # argparse's choices, taken from METHODS


@pytest.mark.parametrize("pair", ["pointmass-linear", "halfcheetah-3leg", "swimmer-4link", "ant-5leg"])
@pytest.mark.parametrize("preset", sorted(p.stem for p in (CONFIG_DIR / "presets").glob("*.yaml")))
def test_presets_load_on_every_pair(pair, preset):
    from morphtransfer import load_transfer_config

    base, config = load_transfer_config(pair), load_transfer_config(pair, overlays=[preset])
    assert config != base and config.pair == base.pair  # the preset changes something, never the pair
    if preset in ("public-code", "fixed-state-maps", "dcc-minutes"):  # the recipes of committed runs, whatever the pair chooses by
        assert config.selection.criterion == "unpaired" and not config.shared_state.source  # and every state entry learned
        assert config.shared_state.derive == "none"
    if preset == "public-code":
        assert config.method == "ecc-prior" and config.train.effect_loss == "l1" and config.action_prior.given
    if preset == "dcc-minutes":  # the main job's recipe (results/dcc-minutes/)
        assert config.method == "dcc" and config.data.episodes == 100 and config.train.iterations == 1
    if preset == "dcc-table-minutes":  # dcc-minutes' state map with the joint table kept as the action maps
        assert config.method == "dcc-table" and config.data.episodes == 100 and config.selection.criterion == "last"
    if preset == "dcc-table-ensemble":  # the main job: three of dcc-table-minutes' fits, the one realism ranks first acting
        minutes = load_transfer_config(pair, overlays=["dcc-table-minutes"])
        assert config.ensemble.members == 3 and config.ensemble.pick == "realism" and config.ensemble != minutes.ensemble
        assert dataclasses.replace(config, ensemble=minutes.ensemble) == minutes  # and nothing else differs
    if preset == "pick-of-three":  # the pair's own recipe, three fits of it, the one realism ranks first acting
        assert config.ensemble.members == 3 and config.ensemble.pick == "realism"
        assert dataclasses.replace(config, ensemble=base.ensemble) == base


def test_public_code_preset_runs_ecc_prior_with_the_l1_effect(tmp_path):
    out = tmp_path / "run"
    assert main(["transfer", "pointmass-linear", "--preset", "public-code", "--out", str(out), *SETS]) == 0
    results = json.loads((out / "results.json").read_text())
    saved = json.loads((out / "config.json").read_text())
    assert results["method"] == "ecc-prior" and saved["train"]["effect_loss"] == "l1"


def test_a_rank_sum_criterion_picks_the_seed_whose_parts_rank_first_among_the_seeds(tmp_path):
    """The rank sum ranks a fit's own checkpoints; over a run's seeds, the ranks of its parts' scores among the seeds."""
    from morphtransfer.training import rank_sum

    out = tmp_path / "run"
    assert main(["transfer", "pointmass-linear", "--seeds", "0-2", "--out", str(out), *SETS,
                 "--set", "selection.criterion=effect-realism+realism-nearest", "--set", "selection.realism_episodes=1"]) == 0
    summary = json.loads((out / "results.json").read_text())
    parts = [[r["selection"]["parts"][p] for r in summary["per_seed"]] for p in ("effect-realism", "realism-nearest")]
    sums = rank_sum(*parts).tolist()
    pick = summary["over_seeds"]["picked"]
    assert pick["by"] == "effect-realism+realism-nearest" and pick["score"] == min(sums) and pick["seed"] == sums.index(min(sums))
    assert pick["return_mean"] == summary["per_seed"][pick["seed"]]["return_mean"]


def test_transfer_with_several_seeds_writes_each_seed_and_the_summary(tmp_path):
    out = tmp_path / "run"
    assert main(["transfer", "pointmass-linear", "--seeds", "0-1", "--out", str(out), *SETS,
                 "--set", "selection.criterion=realism", "--set", "selection.realism_episodes=1"]) == 0
    summary = json.loads((out / "results.json").read_text())
    assert summary["seeds"] == [0, 1] and [r["seed"] for r in summary["per_seed"]] == [0, 1]
    returns = [r["return_mean"] for r in summary["per_seed"]]
    assert summary["over_seeds"]["return_mean"] == pytest.approx(sum(returns) / 2)
    # realism scores every seed on the same rollouts: the summary names the seed it ranks first, with that seed's return
    realism = [r["selection"]["best_realism"] for r in summary["per_seed"]]
    pick = summary["over_seeds"]["picked"]
    assert pick["by"] == "realism" and pick["score"] == min(realism)
    assert pick["seed"] == realism.index(min(realism)) and pick["return_mean"] == returns[pick["seed"]]
    oracle = summary["oracle_in_source"]["return_mean"]
    assert pick["share_of_oracle"] == (pick["return_mean"] / oracle if oracle > 0 else None)
    for seed in (0, 1):
        own = json.loads((out / f"seed{seed}" / "results.json").read_text())
        assert own["seed"] == seed and own["seeds_fitted_together"] == 2 and (out / f"seed{seed}" / "data" / "source.npz").exists()
    assert returns[0] != returns[1]  # each seed its own data and maps
    again = tmp_path / "eval"  # a member's model is a single-seed model
    assert main(["evaluate", "pointmass-linear", "--model", str(out / "seed1" / "model.pt"), "--episodes", "2", "--no-baselines",
                 "--out", str(again)]) == 0
    own = json.loads((out / "seed1" / "results.json").read_text())["transfer"]["returns"]
    assert json.loads((again / "results.json").read_text())["transfer"]["returns"] == own


def test_transfer_of_an_ensemble_collects_each_members_data_and_saves_one_model(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["transfer", "pointmass-linear", "--seed", "1", "--out", str(out), *SETS, "--set", "ensemble.members=2"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results["seed"] == 1 and results["ensemble"]["seeds"] == [2, 3] and results["ensemble"]["combine"] == "median"
    assert len(results["ensemble"]["member_checkpoints"]) == 2 and results["seeds_fitted_together"] == 1
    assert [p["found_by"] for p in results["ensemble"]["action_priors"]] == ["given in the config"] * 2  # ecc-prior's pairing
    for member in (2, 3):  # each member's data, with its own dataset seeds
        assert (out / "data" / f"member{member}" / "source.npz").exists()
    assert "the median of 2 members, seeds 2-3" in capsys.readouterr().out
    again = tmp_path / "eval"  # the one model file evaluates as the run did
    assert main(["evaluate", "pointmass-linear", "--model", str(out / "model.pt"), "--episodes", "2", "--no-baselines",
                 "--out", str(again)]) == 0
    assert json.loads((again / "results.json").read_text())["transfer"]["returns"] == results["transfer"]["returns"]


def test_an_ensembles_collected_data_is_each_members_in_fit(tmp_path, capsys):
    sets = [*SETS, "--set", "ensemble.members=2", "--seed", "1"]
    assert main(["collect", "pointmass-linear", "--out", str(tmp_path / "data"), *sets]) == 0
    assert sorted(p.name for p in (tmp_path / "data").iterdir()) == ["member2", "member3"]
    assert main(["fit", "pointmass-linear", "--data", str(tmp_path / "data"), "--out", str(tmp_path / "m.pt"), *sets,
                 "--set", "ensemble.pick=realism", "--set", "selection.realism_episodes=1"]) == 0
    from morphtransfer import load_maps
    from morphtransfer.data import Transitions

    maps = load_maps(tmp_path / "m.pt")
    pick = maps.selection["ensemble"]["pick"]  # the fit ran the source policy through the candidates
    assert pick["by"] == "realism" and len(pick["member_scores"]) == 2
    assert f"picked by realism: {pick['chosen']} acts" in capsys.readouterr().out
    for member, seed in zip(maps.members, (2, 3)):  # each member normalised by its own dataset
        own = Transitions.load(tmp_path / "data" / f"member{seed}" / "source.npz")
        assert member.config.seed == seed
        np.testing.assert_allclose(member.source_normalizer.mean, own.normalizer.mean)


def test_seeds_are_parsed_and_checked():
    from morphtransfer.cli import parse_seeds

    assert parse_seeds("0-4") == [0, 1, 2, 3, 4] and parse_seeds("0,2,5-6") == [0, 2, 5, 6]
    with pytest.raises(ValueError, match="distinct"):
        parse_seeds("0-2,1")
    with pytest.raises(ValueError, match="expected seeds"):
        parse_seeds("a-b")


def test_transfer_saves_and_evaluates_the_checkpoint_each_recorded_criterion_chose(tmp_path):
    # one fit answers for the criteria it records: the recorded pick evaluates as a fit choosing by it does (where
    # scoring draws no training noise: the L1 effect loss, Method.selection_draws_noise)
    recording, choosing = tmp_path / "recording", tmp_path / "choosing"
    sets = [*SETS, "--set", "train.effect_loss=l1"]
    assert main(["transfer", "pointmass-linear", "--out", str(recording), *sets, "--set", "selection.record=[target-return]"]) == 0
    assert main(["transfer", "pointmass-linear", "--out", str(choosing), *sets, "--set", "selection.criterion=target-return"]) == 0
    pick = json.loads((recording / "results.json").read_text())["recorded_picks"]["target-return"]
    own = json.loads((choosing / "results.json").read_text())
    assert pick["folder"] == "recorded/target-return" and pick["chosen"] == own["selection"]["chosen"]
    assert pick["return_mean"] == own["transfer"]["return_mean"]
    saved = json.loads((recording / pick["folder"] / "results.json").read_text())
    assert saved["transfer"]["returns"] == own["transfer"]["returns"] and saved["selection"]["criterion"] == "target-return"
    again = tmp_path / "eval"  # the saved maps are that checkpoint's
    assert main(["evaluate", "pointmass-linear", "--model", str(recording / pick["folder"] / "model.pt"), "--episodes", "2",
                 "--no-baselines", "--out", str(again)]) == 0
    assert json.loads((again / "results.json").read_text())["transfer"]["returns"] == own["transfer"]["returns"]
