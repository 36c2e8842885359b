"""`morphtransfer bench`: the smoke bench end to end, caching and resuming, bad bench files, the statistics."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import morphtransfer_envs
from morphtransfer.bench import BenchSpec, adopt_fit, iqm, iqm_interval, load_bench, run_bench
from morphtransfer.cli import main

SMOKE = Path(__file__).resolve().parent.parent / "benchmarks" / "smoke.yaml"


def two_smoke_runs() -> str:
    """The smoke bench cut to two of its runs: ecc and random, reward-free selection."""
    return (SMOKE.read_text().replace("methods: [ecc, ecc-nosym, ecc-prior, cyclegan, dcc, random]", "methods: [ecc, random]")
            .replace("criteria: [unpaired, target-return]", "criteria: [unpaired]"))


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "smoke"
    assert main(["bench", str(SMOKE), "--out", str(out), "--workers", "2", "--data-cache", str(out.parent / "data")]) == 0
    return out


def test_the_smoke_bench_writes_table_json_and_csv_for_every_method(smoke):
    spec = load_bench(SMOKE)

    def refuse(constant):  # JSON has no NaN or Infinity: strict readers (browsers, jq) refuse them
        raise AssertionError(f"results.json holds {constant}")

    results = json.loads((smoke / "results.json").read_text(), parse_constant=refuse)
    assert all(json.loads(p.read_text(), parse_constant=refuse) for p in (smoke / "runs").glob("*/run.json"))
    assert next(c for c in results["cells"] if c["method"] == "ecc")["iqm_ci95"] == [None, None]  # one seed: no interval
    untrained = next(r for r in results["runs"] if r["run"]["method"] == "random" and r["run"]["criterion"] == "target-return")
    assert untrained["selection"]["best_score"] is None and untrained["selection"]["uses_target_reward"] is False  # nothing scored
    assert {c["method"] for c in results["cells"]} == set(spec.methods) == {"ecc", "ecc-nosym", "ecc-prior", "cyclegan", "dcc", "random"}
    assert {c["criterion"] for c in results["cells"]} == {"unpaired", "target-return"}
    assert len(results["runs"]) == len(spec.runs()) == 12
    assert all(len(r["returns"]) == 3 and r["machine"]["cpus"] for r in results["runs"])
    rows = (smoke / "results.csv").read_text().splitlines()
    assert len(rows) == 1 + 12 and rows[0].startswith("pair,variant,method,criterion,seed")
    table = (smoke / "TABLE.md").read_text()
    assert "reward-free selection" in table and "target-return selection" in table and "| pointmass-linear |" in table
    assert "| holding still |" in table and all(np.isfinite(c["holding_still"]) for c in results["cells"])
    # the target-return runs read target rewards, the reward-free ones never
    uses = {r["run"]["criterion"]: r["selection"].get("uses_target_reward") for r in results["runs"] if r["run"]["method"] == "ecc"}
    assert uses == {"unpaired": False, "target-return": True}
    # a method's two criteria share one fit (each run names the other), unless scoring draws training noise:
    # ecc-prior with this pair's Gaussian effect loss
    for method in spec.methods:
        runs = [r for r in results["runs"] if r["run"]["method"] == method]
        if method == "ecc-prior":
            assert "fit_shared_with" not in runs[0] and "fit_shared_with" not in runs[1]
        else:
            assert [r["fit_shared_with"] for r in runs] == [[runs[1]["key"]], [runs[0]["key"]]]
            assert runs[0]["fit_seconds"] == runs[1]["fit_seconds"]


def test_rerunning_recomputes_nothing_and_an_interrupted_bench_resumes(smoke):
    before = (smoke / "TABLE.md").read_text()
    again = run_bench(load_bench(SMOKE), out=smoke, progress=False, data_cache=smoke.parent / "data")
    assert again.computed == 0 and (smoke / "TABLE.md").read_text() == before
    lost = next((smoke / "runs").glob("*/run.json"))  # as if the bench had stopped before this run
    kept = {p: p.stat().st_mtime_ns for p in (smoke / "runs").glob("*/run.json") if p != lost}
    lost.unlink()
    partial = run_bench(load_bench(SMOKE), out=smoke, progress=False, make_missing=False, data_cache=smoke.parent / "data")
    assert partial.computed == 0 and len(partial.runs) == 11 and not lost.exists()
    resumed = run_bench(load_bench(SMOKE), out=smoke, progress=False, data_cache=smoke.parent / "data")
    assert resumed.computed == 1 and lost.exists()
    assert all(p.stat().st_mtime_ns == t for p, t in kept.items())  # nothing already saved was touched
    assert (smoke / "TABLE.md").read_text() == before  # the same run computes the same result
    # a baselines file from before the holding-still row gets the row; what it held stays
    path = next((smoke / "baselines").glob("*.json"))
    full = json.loads(path.read_text())
    path.write_text(json.dumps({k: v for k, v in full.items() if k != "still"}))
    assert run_bench(load_bench(SMOKE), out=smoke, progress=False, make_missing=False).computed == 0
    assert json.loads(path.read_text()) == full and (smoke / "TABLE.md").read_text() == before


def test_runs_share_their_datasets_and_sharing_changes_no_result(smoke):
    from morphtransfer.bench import run_one

    cache = smoke.parent / "data"
    datasets = sorted(cache.glob("*.npz"))
    assert len(datasets) == 2  # one source and one target dataset serve every method and criterion of seed 0
    run = next(r for r in load_bench(SMOKE).runs() if r.method == "ecc" and r.criterion == "unpaired")
    recorded = json.loads((smoke / "runs" / run.key() / "run.json").read_text())
    assert run_one(run, data_dir=None)["returns"] == recorded["returns"]  # collected afresh: the same result
    datasets[0].write_bytes(b"not a dataset")  # a damaged cache file is collected again
    assert run_one(run, data_dir=str(cache))["returns"] == recorded["returns"]
    assert datasets[0].stat().st_size > 1000
    # the target-return run, made by the fit it shared with the reward-free one, is the run a fit of its own makes
    by_return = next(r for r in load_bench(SMOKE).runs() if r.method == "ecc" and r.criterion == "target-return")
    shared, alone = json.loads((smoke / "runs" / by_return.key() / "run.json").read_text()), run_one(by_return, data_dir=str(cache))
    assert alone["returns"] == shared["returns"] and alone["selection"] == shared["selection"] and "fit_shared_with" not in alone
    # the shared fit records every checkpoint's score under both criteria; each run's choice is its criterion's least
    reward_free = json.loads((smoke / "runs" / run.key() / "run.json").read_text())
    assert reward_free["checkpoints"] == shared["checkpoints"] and len(shared["checkpoints"]) >= 2
    for record, criterion in ((reward_free, "unpaired"), (shared, "target-return")):
        best = min(shared["checkpoints"], key=lambda c: c["scores"][criterion])
        assert record["selection"]["best_score"] == best["scores"][criterion] and record["selection"]["chosen"]["step"] == best["step"]


def test_runs_that_differ_in_criterion_alone_share_a_fit_unless_scoring_draws_training_noise():
    from morphtransfer.bench import Run, run_group, shares_fit

    runs = [Run("pointmass-linear", "ecc-prior", 0, c, ("train.effect_loss=l1",), ()) for c in ("unpaired", "target-return")]
    assert shares_fit(runs[0]) == shares_fit(runs[1]) is not None
    sampled = [Run("pointmass-linear", "ecc-prior", 0, c, ("train.effect_loss=kl",), ()) for c in ("unpaired", "target-return")]
    assert shares_fit(sampled[0]) is None  # its held-out score draws from the noise stream that training reads
    assert shares_fit(Run("pointmass-linear", "ecc", 0, "unpaired", ("rounds.rounds=1",), ())) is None
    with pytest.raises(ValueError, match="cannot share one fit"):
        run_group([runs[0], sampled[1]])


def test_a_fit_made_by_transfer_is_adopted_as_the_bench_run_it_is(smoke, tmp_path):
    spec = load_bench(SMOKE)
    run = next(r for r in spec.runs() if r.method == "ecc-prior" and r.criterion == "unpaired")
    sets = [*spec.set, f"train.threads={run.threads}", f"selection.criterion={run.criterion}"]
    fitted = tmp_path / "fit"
    assert main(["transfer", run.pair, "--method", run.method, "--seed", str(run.seed), *[a for s in sets for a in ("--set", s)],
                 "--out", str(fitted)]) == 0
    out = tmp_path / "bench"
    other = tmp_path / "other"  # the same fit with one setting changed in its config: no run of the bench
    shutil.copytree(fitted, other)
    config = json.loads((other / "config.json").read_text())
    config["train"]["phase2_steps"] += 1
    (other / "config.json").write_text(json.dumps(config))
    with pytest.raises(ValueError, match="train.phase2_steps: 100 in the bench, 101 in the folder"):
        adopt_fit(spec, other, out)
    shutil.copy(fitted / "config.json", other / "config.json")
    results = json.loads((other / "results.json").read_text())
    (other / "results.json").write_text(json.dumps({**results, "seeds_fitted_together": 5}))
    with pytest.raises(ValueError, match="one of 5 batched seeds"):  # a member of a batched fit: another draw
        adopt_fit(spec, other, out)
    (other / "model.pt").unlink()
    with pytest.raises(FileNotFoundError, match="no model.pt"):
        adopt_fit(spec, other, out)
    assert not out.exists()

    adopted, path, added = adopt_fit(spec, fitted, out)
    assert adopted == run and added and path == out / "runs" / run.key() / "run.json"
    record, made = json.loads(path.read_text()), json.loads((smoke / "runs" / run.key() / "run.json").read_text())
    assert record["returns"] == made["returns"]  # the bench's own fit of this run: the same maps
    assert record["selection"]["chosen"] == made["selection"]["chosen"] and record["adopted_from"]["folder"] == str(fitted)
    kept = path.stat().st_mtime_ns
    assert adopt_fit(spec, fitted, out)[2] is False and path.stat().st_mtime_ns == kept  # adopted once, never again
    assert run_bench(spec, out=out, progress=False, make_missing=False).computed == 0
    assert "1 adopted" in (out / "TABLE.md").read_text()


def test_a_bench_that_changes_a_setting_is_a_new_run():
    spec = load_bench(SMOKE)
    base = {r.key() for r in spec.runs()}
    changed = BenchSpec(**{**spec.__dict__, "set": [*spec.set, "train.phase2_steps=101"]})
    assert not base & {r.key() for r in changed.runs()}


def test_open_motors_plays_no_part_in_a_runs_key_where_the_table_is_given():
    spec = load_bench(SMOKE)  # the synthetic pair's config gives its table

    def keys(*overrides: str) -> set[str]:
        return {r.key() for r in BenchSpec(**{**spec.__dict__, "set": [*spec.set, *overrides]}).runs()}

    assert keys() == keys("action_prior.open_motors=nearest") == keys("action_prior.open_motors=auto")
    no_table = [f"action_prior.{k}=[]" for k in ("source_to_target", "target_to_source", "source_to_target_signs", "target_to_source_signs")]
    derived = {mode: keys(*no_table, f"action_prior.open_motors={mode}") for mode in ("nearest", "auto", "discover")}
    assert keys(*no_table) == derived["auto"]  # the default
    assert not (derived["nearest"] & derived["auto"]) and not (derived["auto"] & derived["discover"]) and not keys() & derived["nearest"]


def test_auto_effect_loss_and_the_value_it_gives_are_one_run():
    spec = load_bench(SMOKE)  # the synthetic pair's config pins the KL: unpin it, then name each method's own
    auto = BenchSpec(**{**spec.__dict__, "set": [*spec.set, "train.effect_loss=auto"]})
    explicit = BenchSpec(**{**spec.__dict__, "set": [*spec.set, "train.effect_loss=kl"],
                            "method_set": {"ecc-prior": ["train.effect_loss=l1"]}})
    keys = {r.key() for r in auto.runs()}
    assert keys == {r.key() for r in explicit.runs()} and keys != {r.key() for r in spec.runs()}


def test_pair_set_overrides_only_its_pairs_runs():
    spec = load_bench(SMOKE)
    two = BenchSpec(**{**spec.__dict__, "pairs": [*spec.pairs, "swimmer-4link"], "methods": ["ecc"],
                       "pair_set": {"swimmer-4link": ["train.batch_size=64"]}})
    batch = {r.pair: r.config().train.batch_size for r in two.runs()}
    assert batch["swimmer-4link"] == 64 and batch[spec.pairs[0]] == spec.runs()[0].config().train.batch_size != 64
    # for a pair's runs, pair_set is the same as set: the same runs, the same keys
    via_set = BenchSpec(**{**spec.__dict__, "set": [*spec.set, "train.batch_size=64"]})
    via_pair = BenchSpec(**{**spec.__dict__, "pair_set": {spec.pairs[0]: ["train.batch_size=64"]}})
    assert [r.key() for r in via_set.runs()] == [r.key() for r in via_pair.runs()] != [r.key() for r in spec.runs()]


def test_bad_bench_files_fail_before_any_work(tmp_path):
    def bench(text: str) -> Path:
        path = tmp_path / "b.yaml"
        path.write_text(text)
        return path

    good = "pairs: [pointmass-linear]\nmethods: [ecc]\nseeds: [0]\n"
    with pytest.raises(ValueError, match="unknown method.*'eccc'"):
        load_bench(bench(good.replace("[ecc]", "[eccc]")))
    with pytest.raises(ValueError, match="unknown pair"):
        load_bench(bench(good.replace("pointmass-linear", "cheetah")))
    with pytest.raises(ValueError, match="pair_set names pairs the bench does not run: \\['swimmer-4link'\\]"):
        load_bench(bench(good + "pair_set: {swimmer-4link: [seed=1]}\n"))
    with pytest.raises(ValueError, match="unknown keys.*'seed'"):
        load_bench(bench(good.replace("seeds", "seed")))
    with pytest.raises(ValueError, match="train.batch_size"):
        load_bench(bench(good + "set: [train.batch_size=0]\n"))
    with pytest.raises(ValueError, match="unknown criterion"):
        load_bench(bench(good + "criteria: [best]\n"))
    with pytest.raises(ValueError, match="sweep takes one config key"):
        load_bench(bench(good + "sweep: {data.episodes: [10, 20], seed: [1]}\n"))
    with pytest.raises(ValueError, match="ensemble.members=3"):
        load_bench(bench(good + "set: [ensemble.members=3]\n"))
    assert [r.seed for r in load_bench(bench(good.replace("[0]", "0-2"))).runs()] == [0, 1, 2]


def test_a_sweep_makes_one_run_per_value(tmp_path):
    path = tmp_path / "t3.yaml"
    path.write_text("pairs: [pointmass-linear]\nmethods: [ecc]\nseeds: [0, 1]\nsweep: {data.episodes: [10, 20]}\n")
    runs = load_bench(path).runs()
    assert [(r.variant, r.seed) for r in runs] == [("data.episodes=10", 0), ("data.episodes=10", 1),
                                                    ("data.episodes=20", 0), ("data.episodes=20", 1)]
    assert [r.config().data.episodes for r in runs] == [10, 10, 20, 20]


def test_a_sweep_reads_back_the_run_another_bench_made_and_names_it_by_its_value(smoke, tmp_path):
    """Table III's 1000-episode runs are Table I's: the same config, the same key, read back and labelled by the sweep."""
    path = tmp_path / "swept.yaml"
    path.write_text(two_smoke_runs().replace("name: smoke", "name: swept") + "sweep: {data.episodes: [40]}\n")
    out = tmp_path / "out"
    for folder in ("runs", "baselines"):
        shutil.copytree(smoke / folder, out / folder)
    swept = run_bench(load_bench(path), out=out, progress=False, make_missing=False)
    assert swept.computed == 0 and len(swept.runs) == 2
    assert {r["run"]["variant"] for r in swept.runs} == {"data.episodes=40"}
    made = {json.loads(p.read_text())["key"]: json.loads(p.read_text()) for p in (smoke / "runs").glob("*/run.json")}
    assert all(made[r["key"]]["run"]["variant"] == "" and made[r["key"]]["returns"] == r["returns"] for r in swept.runs)
    assert "(data.episodes=40)" in (out / "TABLE.md").read_text()


def test_iqm_and_its_interval():
    assert iqm([1.0, 2.0, 3.0, 4.0]) == pytest.approx(2.5)  # the middle two
    assert iqm([0.0, 1.0, 2.0, 3.0, 100.0]) == pytest.approx(2.0)  # one trimmed from each end of five
    lo, hi = iqm_interval([0.0, 1.0, 2.0, 3.0, 100.0])
    assert 0.0 <= lo <= 2.0 <= hi <= 100.0
    assert np.isnan(iqm_interval([1.0])[0])
    scipy_stats = pytest.importorskip("scipy.stats")
    x = np.random.default_rng(0).normal(size=10)
    assert iqm(x) == pytest.approx(scipy_stats.trim_mean(x, 0.25))  # rliable's IQM


def test_on_a_local_ray_cluster_runs_give_the_same_results(smoke, tmp_path, monkeypatch):
    ray = pytest.importorskip("ray")
    monkeypatch.setenv("RAY_worker_niceness", "0")  # Ray nices its workers by default: beside other tests they would starve
    path = tmp_path / "two.yaml"  # two of the smoke bench's runs
    path.write_text(two_smoke_runs())
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        result = run_bench(load_bench(path), out=tmp_path / "two", ray_address="auto", progress=False, data_cache=tmp_path / "data")
    finally:
        ray.shutdown()
    assert result.computed == 2
    for record in (tmp_path / "two" / "runs").glob("*/run.json"):
        local = json.loads((smoke / "runs" / record.parent.name / "run.json").read_text())
        assert json.loads(record.read_text())["returns"] == local["returns"]


def test_the_handmade_reference_row_is_the_pairs_index_maps_run_once(tmp_path):
    import sys

    from morphtransfer import load_transfer_config
    from morphtransfer.bench import handmade_maps

    sys.path.insert(0, str(SMOKE.parent))
    from handmade_maps import index_maps  # the script that wrote results/handmade-maps.json

    rng = np.random.default_rng(0)
    for pair in ("halfcheetah-3leg", "swimmer-4link", "ant-5leg"):
        config = load_transfer_config(pair)
        maps = handmade_maps(pair, config)
        import morphtransfer_envs

        g0 = index_maps(list(morphtransfer_envs.get_pair(pair).handmade_state_index), [])[0]
        weights = np.asarray(config.action_prior.weights("source_to_target", maps.action_space.shape[0]))
        if config.action_prior.held_blend:  # the swimmer's third joint, held in the table, blended after
            weights[2] = config.action_prior.held_blend[0]
        y = rng.normal(size=(5, maps.target_observation_space.shape[0])).astype(np.float32)
        a = rng.uniform(-1, 1, size=(5, maps.action_space.shape[0])).astype(np.float32)
        assert np.array_equal(maps.translate_observation(y), g0(y))
        assert np.allclose(maps.translate_action(g0(y), a), np.clip(a @ weights.T, -1, 1))  # both boxes are [-1, 1]
        if not config.action_prior.held_blend:  # a table of copies: the script's index copy
            h0 = index_maps([], config.action_prior.source_to_target, config.action_prior.signs("source_to_target"))[1]
            assert np.allclose(maps.translate_action(g0(y), a), h0(None, a))
    with pytest.raises(ValueError, match="defines no hand-made maps"):
        handmade_maps("pointmass-linear", load_transfer_config("pointmass-linear"))

    path = tmp_path / "hand.yaml"
    path.write_text("pairs: [swimmer-4link, pointmass-linear]\nmethods: [handmade]\nseeds: 0-2\ncriteria: [unpaired, target-return]\n"
                    "set: [eval.episodes=1, eval.num_envs=1]\n")
    result = run_bench(load_bench(path), out=tmp_path / "out", progress=False, data_cache=tmp_path / "data")
    assert [(r["run"]["pair"], r["run"]["criterion"]) for r in result.runs] == [("swimmer-4link", "none")]  # once; none for the point mass
    table = (tmp_path / "out" / "TABLE.md").read_text()
    assert table.count("| swimmer-4link |") == 2  # in both criteria's tables


def test_a_failing_run_is_reported_and_the_others_kept(tmp_path, monkeypatch):
    import morphtransfer.bench as bench

    path = tmp_path / "b.yaml"
    path.write_text(two_smoke_runs())
    real = bench.run_group

    def diverges_for_ecc(runs, data_dir=None):
        if runs[0].method == "ecc":
            raise RuntimeError("non-finite loss")
        return real(runs, data_dir)

    monkeypatch.setattr(bench, "run_group", diverges_for_ecc)
    with pytest.raises(bench.BenchRunsFailed, match="pointmass-linear / ecc / unpaired, seed 0: RuntimeError: non-finite loss"):
        run_bench(load_bench(path), out=tmp_path / "out", progress=False, data_cache=tmp_path / "data")
    assert len(list((tmp_path / "out" / "runs").glob("*/run.json"))) == 1  # random's run was saved
    monkeypatch.setattr(bench, "run_group", real)
    assert run_bench(load_bench(path), out=tmp_path / "out", progress=False, data_cache=tmp_path / "data").computed == 1  # only the failed one

    saved = next((tmp_path / "out" / "runs").glob("*/run.json"))
    saved.write_text("{not json")
    assert run_bench(load_bench(path), out=tmp_path / "out", progress=False, data_cache=tmp_path / "data").computed == 1
    assert saved.with_suffix(".json.corrupt").exists() and json.loads(saved.read_text())["returns"]


@pytest.mark.parametrize("path", sorted(SMOKE.parent.glob("*.yaml")), ids=lambda p: p.name)
def test_every_committed_bench_file_loads_with_every_run_configured(path):
    spec = load_bench(path)  # builds (and so validates) every run's config
    runs = spec.runs()
    assert {r.pair for r in runs} == set(spec.pairs) and {r.seed for r in runs} <= set(spec.seeds)
    if path.name == "arms.yaml":  # Table I's manipulation rows: both arm pairs, every method of the one loop
        assert set(spec.pairs) == {"jaco-kinova3", "ur5e-panda"} and len(runs) == 2 * 5 * len(spec.methods)


def test_the_selection_studys_rank_correlation_is_spearmans():
    import sys

    scipy_stats = pytest.importorskip("scipy.stats")
    sys.path.insert(0, str(SMOKE.parent))
    from selection_study import spearman  # the script that wrote results/selection/seeds.md

    assert spearman([0.9, 1.6, 1.1, 4.9, 1.7], [1429.5, 336.4, 1382.2, -198.9, 139.5]) == pytest.approx(-1.0)
    rng = np.random.default_rng(1)
    for _ in range(5):
        a, b = rng.integers(0, 4, 7).astype(float), rng.normal(size=7)  # with ties
        assert spearman(a, b) == pytest.approx(scipy_stats.spearmanr(a, b).statistic)


def test_the_label_ceiling_is_one_for_a_quiet_label_and_falls_with_its_noise():
    """benchmarks/label_ceiling.py: a perfect ranking against a label whose noise swamps the spread correlates weakly."""
    import sys

    sys.path.insert(0, str(SMOKE.parent))
    from label_ceiling import ceiling, seed_noise

    returns = np.linspace(0.0, 100.0, 21)
    rng = np.random.default_rng(0)
    quiet, noisy, swamped = (ceiling(returns, noise, 500, rng) for noise in (0.1, 20.0, 200.0))
    assert quiet["mean"] > 0.999 and quiet["shrink"] == pytest.approx(1.0, abs=1e-5)
    assert 0.5 < noisy["mean"] < 0.99 and noisy["p5"] < noisy["mean"] < noisy["p95"]
    assert swamped["shrink"] == 0.0 and abs(swamped["mean"]) < 0.2  # noise beyond the spread: nothing left to rank
    record = {"transfer": {"episodes": 10, "return_std": 3.0}, "recorded_picks": {"realism": {"return_std": 4.0}}}
    assert seed_noise(record) == (pytest.approx(np.sqrt(12.5)), 20)


def test_the_checkpoint_study_reads_recorded_scores_and_picks_by_each(tmp_path):
    """benchmarks/checkpoint_study.py on two hand-made seeds: its correlations, picks and regrets by hand."""
    import json
    import sys

    sys.path.insert(0, str(SMOKE.parent))
    from checkpoint_study import by_pair, load_seeds, study

    def seed(s: int, returns: list[float], realism: list[float], unpaired: list[float], evaluated: float, unpaired_pick: float) -> None:
        folder = tmp_path / f"swimmer-4link-seed{s}"
        folder.mkdir()
        checkpoints = [{"step": 1000 * (i + 1), "selection_score": r, "scores": {"realism": r, "unpaired": u, "target-return": -g}}
                       for i, (g, r, u) in enumerate(zip(returns, realism, unpaired))]
        (folder / "results.json").write_text(json.dumps({
            "pair": "swimmer-4link", "seed": s, "transfer": {"return_mean": evaluated}, "selection": {"criterion": "realism"},
            "oracle_in_source": {"return_mean": 350.0}, "random_policy_in_target": {"return_mean": -7.5}, "checkpoints": checkpoints,
            "recorded_picks": {"unpaired": {"return_mean": unpaired_pick}}}))  # the recorded criterion's pick, evaluated

    seed(0, [10.0, 50.0, 30.0], realism=[3.0, 1.0, 2.0], unpaired=[0.1, 0.3, 0.2], evaluated=48.0, unpaired_pick=12.0)  # realism ranks exactly
    seed(1, [5.0, 0.0, 20.0], realism=[1.5, 1.2, 2.0], unpaired=[0.3, 0.2, 0.1], evaluated=1.0, unpaired_pick=19.0)  # realism picks a poor one
    [seeds] = by_pair(load_seeds(tmp_path))
    result = study(seeds)
    s0, s1 = result["per_seed"]
    assert s0["realism"]["spearman"] == pytest.approx(-1.0) and s0["unpaired"]["spearman"] == pytest.approx(1.0)
    assert s0["realism"]["picked_step"] == 2000 and s0["realism"]["regret"] == 0.0
    assert s1["realism"]["picked_recorded"] == 0.0 and s1["realism"]["regret"] == 20.0
    assert s1["unpaired"]["picked_step"] == 3000 and s1["unpaired"]["regret"] == 0.0
    # concordance past 5% of the random-to-oracle gap (17.875): seed 0's three pairs all count, seed 1's (0, 20) alone
    assert (s0["realism"]["concordant"], s0["realism"]["pairs_past_margin"]) == (1.0, 3) and s0["unpaired"]["concordant"] == 0.0
    assert (s1["realism"]["concordant"], s1["realism"]["pairs_past_margin"]) == (0.0, 1) and s1["unpaired"]["concordant"] == 1.0
    from checkpoint_study import concordance

    assert concordance([1.0, 1.0, 0.0], [0.0, 10.0, 20.0], margin=5.0) == (pytest.approx(2.5 / 3), 3)  # the tie counts half
    assert concordance([1.0, 2.0], [0.0, 1.0], margin=5.0) == (None, 0)
    # seeds as an ensemble: the lowest best score over seeds (realism: seed 0's 1.0; unpaired: seed 0's 0.1)
    assert result["ensemble"]["realism"] == {"picked_seed": 0, "picked_recorded": 50.0, "picked_evaluated": 48.0}
    assert result["ensemble"]["unpaired"] == {"picked_seed": 0, "picked_recorded": 10.0, "picked_evaluated": 12.0}
    assert result["evaluated_mean"] == pytest.approx(24.5)
    assert result["evaluated_by"]["unpaired"] == {"mean": pytest.approx(15.5), "std": pytest.approx(3.5)}
    (tmp_path / "swimmer-4link-seed1" / "results.json").write_text(json.dumps({"pair": "swimmer-4link", "checkpoints": []}))
    with pytest.raises(SystemExit, match="no checkpoints"):
        load_seeds(tmp_path)


def test_the_checkpoint_study_picks_among_every_three_seeds():
    """Seeds as ensembles of three: in each triple the seed whose chosen checkpoint scores lowest acts (by hand, 4 seeds)."""
    import sys

    sys.path.insert(0, str(SMOKE.parent))
    from checkpoint_study import study

    def seed(s: int, best_score: float, evaluated: float) -> dict:
        return {"pair": "p", "seed": s, "criterion": "realism", "evaluated": {"realism": evaluated},
                "oracle": 100.0, "random": 0.0, "fit_seconds": 1.0, "steps": [1, 2], "returns": [0.0, 1.0],
                "realism": [best_score + 1.0, best_score]}

    # seed 0 scores lowest and is the worst; seed 1 scores second and is the best
    result = study([seed(0, 1.0, 10.0), seed(1, 2.0, 90.0), seed(2, 3.0, 30.0), seed(3, 4.0, 80.0)])
    triples = result["ensemble"]["realism"]["triples"]
    # picks: (0,1,2)->10 (0,1,3)->10 (0,2,3)->10 (1,2,3)->90; the best of each three: 90, 90, 80, 90
    assert triples == {"count": 4, "pick_mean": 30.0, "members_mean": 52.5, "best_mean": 87.5, "pick_is_best": 1}
    # seeds 0-1 and 2-3 as ensembles of two (as --seeds 0-1 with ensemble.members=2 seeds its members); a group with a
    # member missing (seed 5 of 4-5) is left out
    seeds = [seed(0, 1.0, 10.0), seed(1, 2.0, 90.0), seed(2, 3.0, 30.0), seed(3, 4.0, 80.0), seed(4, 0.5, 5.0)]
    groups = study(seeds, groups=2)["ensemble"]["realism"]["groups"]
    assert [(g["members"], g["picked_seed"], g["picked_evaluated"]) for g in groups["ensembles"]] == [([0, 1], 0, 10.0), ([2, 3], 2, 30.0)]
    assert groups["pick_mean"] == 20.0 and groups["pick_std"] == 10.0


def test_the_checkpoint_study_reads_a_benchs_recorded_checkpoints(tmp_path):
    """checkpoint_study --bench: each fit's reward-free run, its checkpoints, grouped by pair, method and variant."""
    import json
    import sys

    sys.path.insert(0, str(SMOKE.parent))
    from checkpoint_study import by_pair, load_bench_seeds, markdown, study

    (tmp_path / "baselines").mkdir()
    (tmp_path / "baselines" / "p-0.json").write_text(json.dumps({"pair": "p", "oracle": [90.0, 110.0], "random": [-10.0, 10.0]}))

    def run(key: str, seed: int, criterion: str, returns: list[float], checkpoints: list[tuple[float, float, float]] | None,
            shared: list[str] = ()) -> None:
        record = {"run": {"pair": "p", "method": "dcc", "seed": seed, "criterion": criterion, "variant": "data.episodes=5"},
                  "returns": returns, "fit_seconds": 1.0, "fit_shared_with": list(shared)}
        if checkpoints is not None:
            record["checkpoints"] = [{"step": 10 * (i + 1), "where": "w", "scores": {"unpaired": u, "realism": m, "target-return": -g}}
                                     for i, (u, m, g) in enumerate(checkpoints)]
        (tmp_path / "runs" / key).mkdir(parents=True)
        (tmp_path / "runs" / key / "run.json").write_text(json.dumps(record))

    # the held-out score ranks the returns exactly; realism ranks them backwards
    recorded = [(0.5, 1.0, 1.0), (0.3, 3.0, 3.0), (0.4, 2.0, 2.0)]
    run("a", 0, "unpaired", [30.0, 32.0], recorded, shared=["b", "d"])
    run("b", 0, "target-return", [40.0, 40.0], recorded, shared=["a", "d"])  # the same fit's other criteria: not more seeds
    run("d", 0, "realism", [6.0, 8.0], recorded, shared=["a", "b"])
    run("c", 1, "unpaired", [5.0], None)  # made before checkpoints were recorded
    [seeds] = by_pair(load_bench_seeds(tmp_path))
    assert [s["seed"] for s in seeds] == [0] and seeds[0]["pair"] == "p / dcc / data.episodes=5"
    result = study(seeds)
    assert result["scores"] == ["realism", "unpaired"] and result["oracle"] == 100.0 and result["random"] == 0.0
    row = result["per_seed"][0]
    assert row["unpaired"]["spearman"] == pytest.approx(-1.0) and row["unpaired"]["picked_step"] == 20
    assert row["realism"]["spearman"] == pytest.approx(1.0) and row["realism"]["picked_step"] == 10
    assert row["realism"]["regret"] == 2.0
    # each criterion's pick is evaluated by the run of that criterion that shared the fit
    assert row["evaluated"] == {"unpaired": 31.0, "target-return": 40.0, "realism": 7.0}
    assert list(result["evaluated_by"]) == ["realism", "unpaired", "target-return"]
    assert result["evaluated_by"]["realism"]["mean"] == 7.0 and result["ensemble"]["realism"]["picked_evaluated"] == 7.0
    assert row["evaluated_return"] == 31.0 and result["ensemble"]["unpaired"]["picked_evaluated"] == 31.0
    assert "evaluated (realism pick, 10 episodes)" in markdown(result)


def test_the_realism_study_keeps_each_checkpoints_rollouts_and_rescores_them(tmp_path):
    """benchmarks/realism_study.py: the kept episodes are the ones each recorded realism score was computed on."""
    import sys

    from morphtransfer import evaluation
    from tests.helpers import TINY

    sys.path.insert(0, str(SMOKE.parent))
    from realism_study import analyse, record

    original = evaluation.visited_episodes
    sets = [arg for item in [*TINY, "eval.episodes=2", "selection.realism_episodes=3", "selection.record=[realism,target-return]"]
            for arg in ("--set", item)]
    dump, run = tmp_path / "dump", tmp_path / "run"
    assert record(dump, ["transfer", "pointmass-linear", "--seeds", "0-1", "--out", str(run), *sets]) == 0
    assert evaluation.visited_episodes is original  # put back for whatever runs next
    for seed in (0, 1):
        checkpoints = json.loads((run / f"seed{seed}" / "results.json").read_text())["checkpoints"]
        kept = [np.load(dump / f"seed{seed}" / f"ck{k:02d}.npz") for k in range(len(checkpoints))]
        assert all(len(r["lengths"]) == 3 and r["states"].shape[0] == r["lengths"].sum() for r in kept)
        assert (dump / f"seed{seed}" / f"ck{len(checkpoints) - 1:02d}.pt").exists()
        assert [-c["scores"]["target-return"] for c in checkpoints] == pytest.approx([r["returns"].mean() for r in kept])
    study = analyse(dump, run, [1, 3], evaluate=False, with_closed_loop=True)
    assert [s["recorded_matches"] for s in study["per_seed"]] == [True, True]
    source, first = np.load(dump / "source.npz"), np.load(dump / "seed0" / "ck00.npz")
    n, m = first["lengths"][0], source["lengths"][0]  # the first checkpoint's realism on one episode, by hand
    by_hand = evaluation.state_realism(first["states"][:n].astype(np.float64), source["states"][:m].astype(np.float64))
    forms = study["per_seed"][0]["forms"]
    assert set(forms) == {f"{f}@{k}{ref}" for f in ("realism", "realism-nearest", "realism-nearest-transition",
                                                        "realism-nearest-action", "realism-episode-median")
                          for k in (1, 3) for ref in ("", ", typical source")} | {f"{f}@{k}" for f in ("closed-loop", "effect-realism", "effect-realism+realism-nearest")
                                                                          for k in (1, 3)}
    assert forms["realism@1"]["scores"][0] == pytest.approx(by_hand)
    assert forms["realism-episode-median@1"]["scores"][0] == pytest.approx(by_hand)  # the median of one episode is itself
    # transitions: rows [x_t, x_t+1] of one episode each, never across an episode's end
    t, s = first["states"][:n].astype(np.float64), source["states"][:m].astype(np.float64)
    pairs = evaluation.nearest_state_realism(np.hstack([t[:-1], t[1:]]), np.hstack([s[:-1], s[1:]]))
    assert forms["realism-nearest-transition@1"]["scores"][0] == pytest.approx(pairs)
    from morphtransfer import zoo

    policy = zoo.load_policy(morphtransfer_envs.get_pair("pointmass-linear").source_id)
    acts = [evaluation.predict_batch(policy, x.astype(np.float32), True).astype(np.float64) for x in (t, s)]
    assert forms["realism-nearest-action@1"]["scores"][0] == pytest.approx(evaluation.nearest_state_realism(*acts))
    # the closed-loop error of the kept episodes is the one a rollout of those maps measures
    from morphtransfer import load_maps
    from morphtransfer.domains import as_domain
    from morphtransfer.pairing import closed_loop_effect_error

    config = json.loads((run / "seed0" / "config.json").read_text())
    pair = morphtransfer_envs.get_pair("pointmass-linear")
    rolled = closed_loop_effect_error(load_maps(dump / "seed0" / "ck00.pt"), as_domain(pair.target_id, "target").make_env("target"),
                                      zoo.load_policy(pair.source_id), episodes=3, seed=config["eval"]["seed"] + 7919)
    assert forms["closed-loop@3"]["scores"][0] == pytest.approx(rolled, rel=1e-5)
    # effect realism: that error against the one of the source policy's own transitions, read by the same maps
    from morphtransfer.pairing import transition_effect_error

    maps, home = load_maps(dump / "seed0" / "ck00.pt"), source["states"][:m].astype(np.float32)
    at_home = transition_effect_error(maps, home[:-1], home[1:], evaluation.predict_batch(policy, home, True)[:-1])
    translated = closed_loop_effect_error(maps, as_domain(pair.target_id, "target").make_env("target"), policy, episodes=1,
                                          seed=config["eval"]["seed"] + 7919)
    assert forms["effect-realism@1"]["scores"][0] == pytest.approx(abs(np.log(translated / at_home)), rel=1e-4)
    # their rank sum: each checkpoint's rank under one plus its rank under the other
    effect, nearest = (np.array(forms[f"{f}@3"]["scores"]) for f in ("effect-realism", "realism-nearest"))
    ranks = lambda v: np.array([np.sum(v < x) + (np.sum(v == x) + 1) / 2 for x in v])  # noqa: E731
    assert forms["effect-realism+realism-nearest@3"]["scores"] == pytest.approx(ranks(effect) + ranks(nearest))
