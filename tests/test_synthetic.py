"""Known-answer tests on the synthetic pair (morphtransfer_envs.synthetic)."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
import torch

from morphtransfer import CrossDomainTransferWrapper, collect, evaluate_transfer, fit, load_transfer_config
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer_envs.synthetic import PointMassController, find_linear_env
from tests.helpers import SOURCE_ID, TARGET_ID, tiny_config, true_state_maps, untrained_maps

#: The pair's config cut to ~15 s of CPU: 100 episodes (5k transitions) per domain, one iteration.
SMALL = ["data.episodes=100", "inverse_dynamics.steps=1000", "train.iterations=1"]


def test_inverse_dynamics_recovers_the_true_actions(fitted, synthetic_data):
    _, target = synthetic_data
    y, u, y_next = (torch.as_tensor(a) for a in target.as_tensors().values())
    with torch.no_grad():
        mean, _ = fitted.maps.model.inv_Y(y[None], y_next[None])  # [members = 1, batch, dim]
    err = (mean[0] - u).abs().mean(dim=0).numpy()
    half_range = gym.make(TARGET_ID).action_space.high
    assert np.all(err < 0.25 * half_range), err  # predicting 0 errs 0.5 * half_range on average
    assert not any(p.requires_grad for p in fitted.maps.model.inv_Y.parameters())  # frozen


@pytest.fixture(scope="module")
def with_true_state_maps(synthetic_data):
    """ECC's effect phase alone, with F and G fixed to the known correspondence."""
    source, target = synthetic_data
    target_env = gym.make(TARGET_ID)
    config = tiny_config(
        "train.phase1_steps=0", "train.phase2_steps=1500", "train.phase2_state_lr_scale=0",
        "train.lr_maps=0.003", "inverse_dynamics.steps=1500", "selection.criterion=last",
    )
    init = untrained_maps(config, source, target)
    init.model.F, init.model.G = true_state_maps(find_linear_env(target_env), source.normalizer, target.normalizer)
    maps, _ = fit(source, target, config=config, init=init, progress=False)
    return CrossDomainTransferWrapper(target_env, maps)


def test_a_realism_pick_finds_the_recovered_member_among_untrained_ones(with_true_state_maps, synthetic_data):
    """Known answer: of an ensemble of two untrained members and the recovered maps, state realism picks the recovered
    maps to act alone, with a score far below the others' and their median's."""
    from morphtransfer import EnsembleMaps, pick_by_realism

    source, target = synthetic_data
    good = with_true_state_maps.maps
    config = dataclasses.replace(good.config, selection=dataclasses.replace(good.config.selection, realism_episodes=2))
    wrong = [untrained_maps(dataclasses.replace(good.config, seed=s), source, target) for s in (5, 6)]
    envs = gym.make(SOURCE_ID), gym.make(TARGET_ID)
    picked = pick_by_realism(EnsembleMaps([wrong[0], good, wrong[1]], config), PointMassController(), *envs)
    scores = picked.selection["ensemble"]["pick"]
    assert picked.chosen == 1, scores
    assert scores["member_scores"][1] < 0.5 * min(scores["member_scores"][0], scores["member_scores"][2], scores["combine_score"])
    assert scores["chosen"] == f"member {good.config.seed}"


def test_effect_loss_recovers_the_action_map(with_true_state_maps, synthetic_data):
    source, _ = synthetic_data
    lin = find_linear_env(with_true_state_maps.env)
    rng = np.random.default_rng(0)
    x = source.obs[rng.choice(len(source), 500)]
    a = rng.uniform(-1, 1, size=(500, 2)).astype(np.float32)
    err = np.abs(with_true_state_maps.maps.translate_action(x, a) - lin.true_target_action(a)).mean(axis=0)
    print(f"H error per action {err.round(3)} for half-ranges {np.abs(lin.scale)}")  # quoted in the README (pytest -s)
    assert np.all(err < 0.15 * np.abs(lin.scale)), err  # box +-|scale|; a random map errs ~0.5|scale|


def test_policy_keeps_its_return_through_the_wrapper(with_true_state_maps):
    kept = kept_share(with_true_state_maps)
    print(f"return kept through the wrapper: {kept:.0%}")  # quoted in the README (pytest -s)
    assert kept > 0.8, kept
    transferred = evaluate_transfer(with_true_state_maps, PointMassController(), episodes=2, seed=100, progress=False)
    assert transferred["alignment_l2_mean"] < 1e-3  # G is exact here


def test_random_maps_lose_the_return_and_the_alignment(with_true_state_maps, synthetic_data):
    source, target = synthetic_data
    random_maps = CrossDomainTransferWrapper(gym.make(TARGET_ID), untrained_maps(tiny_config("seed=1"), source, target))
    policy = PointMassController()
    good = evaluate_transfer(with_true_state_maps, policy, episodes=5, seed=100, progress=False)
    bad = evaluate_transfer(random_maps, policy, episodes=5, seed=100, progress=False)
    assert bad["alignment_l2_mean"] > 100 * max(good["alignment_l2_mean"], 1e-4)
    assert kept_share(random_maps) < 0.4 < 0.8 < kept_share(with_true_state_maps)
    assert len(good["alignment_l1_per_step"]) == gym.make(TARGET_ID).spec.max_episode_steps


def test_unpaired_selection_picks_the_lowest_held_out_loss(fitted):
    selection = fitted.report.selection
    assert selection["criterion"] == "unpaired" and selection["uses_target_reward"] is False
    scores = [(h["step"], h["selection_score"]) for h in fitted.report.history if "selection_score" in h]
    assert scores, "phase 2 must be scored"
    best_step, best_score = min(scores, key=lambda s: s[1])
    assert selection["chosen"]["step"] == best_step and selection["best_score"] == pytest.approx(best_score)


def test_target_return_selection_is_labelled_and_needs_a_policy(synthetic_data):
    source, target = synthetic_data
    config = tiny_config("selection.criterion=target-return", "selection.target_return_episodes=1")
    with pytest.raises(ValueError, match="policy"):
        fit(source, target, config=config, progress=False)
    with pytest.raises(ValueError, match="needs its env"):  # the target is data alone here
        fit(source, target, config=config, policy=PointMassController(), progress=False)
    maps, report = fit(source, gym.make(TARGET_ID), config=config, policy=PointMassController(), progress=False)
    assert report.selection["uses_target_reward"] is True and maps.selection == report.selection
    returns = [(h["step"], -h["selection_score"]) for h in report.history if "selection_score" in h]
    assert report.selection["chosen"]["step"] == max(returns, key=lambda r: r[1])[0]


def test_throughput_is_reported(fitted):
    phases = fitted.report.throughput
    assert len(phases) == 2 and all(p["grad_steps_per_s"] > 0 and p["transitions_per_s"] > 0 for p in phases)


def kept_share(wrapper: CrossDomainTransferWrapper, episodes: int = 5, seed: int = 100) -> float:
    """(transferred - random) / (oracle - random) for the point-mass controller."""
    policy = PointMassController()
    oracle = evaluate_in_env(gym.make(SOURCE_ID), policy, episodes=episodes, seed=seed)["return_mean"]
    random_policy = evaluate_in_env(gym.make(SOURCE_ID), None, episodes=episodes, seed=seed)["return_mean"]
    transferred = evaluate_transfer(wrapper, policy, episodes=episodes, seed=seed, progress=False)["return_mean"]
    return (transferred - random_policy) / (oracle - random_policy)


@pytest.fixture(scope="module", params=["fixed-state-maps", "public-code"])
def learned_maps(request):
    """All maps learned from unpaired data by ecc-prior (the joint pairing only): with the paper's KL and F, G
    fixed after the warm start, or with the public code's L1 effect loss and F, G learning throughout."""
    torch.set_num_threads(1)
    config = load_transfer_config("pointmass-linear", overlays=[request.param], overrides=SMALL)
    source = collect(SOURCE_ID, config.data.episodes, seed=0, progress=False)
    target = collect(TARGET_ID, config.data.episodes, seed=99, progress=False)
    maps, _ = fit(source, target, method="ecc-prior", config=config, seed=0, progress=False)
    return CrossDomainTransferWrapper(gym.make(TARGET_ID), maps), source, target


def test_learned_maps_recover_the_known_correspondence(learned_maps):
    wrapper, source, target = learned_maps
    lin = find_linear_env(wrapper.env)
    y = target.obs[:2000]
    g_error = lin.state_map_error(wrapper.maps.translate_observation, y, source.normalizer.std)
    rng = np.random.default_rng(0)
    x, a = source.obs[rng.choice(len(source), 500)], rng.uniform(-1, 1, size=(500, 2)).astype(np.float32)
    h_error = lin.action_map_error(wrapper.maps.translate_action, x, a)
    print(f"{wrapper.config.train.effect_loss}, phase-2 state lr x {wrapper.config.train.phase2_state_lr_scale}: "
          f"learned G error per source dim (px py vx vy, normalised) {g_error.round(3)}; H error / |S| {h_error.round(3)}")
    assert np.all(g_error < 0.2), g_error  # an unrelated map errs ~1.1, a sign flip ~1.6
    assert np.all(h_error < 0.2), h_error  # a random map errs ~0.5


def test_learned_maps_align_and_keep_the_return(learned_maps):
    wrapper, source, target = learned_maps
    random_maps = CrossDomainTransferWrapper(gym.make(TARGET_ID), untrained_maps(tiny_config("seed=1"), source, target))
    learned = evaluate_transfer(wrapper, PointMassController(), episodes=5, seed=100, progress=False)["alignment_l2_mean"]
    baseline = evaluate_transfer(random_maps, PointMassController(), episodes=5, seed=100, progress=False)["alignment_l2_mean"]
    kept = kept_share(wrapper)
    print(f"{wrapper.config.train.effect_loss}: learned maps: alignment L2 {learned:.4f} (random maps {baseline:.3f}); return kept {kept:.0%}")
    assert learned < 0.05 * baseline, (learned, baseline)
    assert kept > 0.8, kept


@pytest.mark.parametrize("spring", [0.0, 1.0])
def test_controller_holds_the_mass_at_the_goal_against_spring_and_current(spring):
    from morphtransfer_envs.synthetic import PointMassEnv

    env = PointMassEnv(spring=spring)
    policy = PointMassController(env)
    x, _ = env.reset(seed=0)
    for _ in range(200):
        x, *_ = env.step(policy.predict(x)[0])
    assert np.allclose(x[:2], env.goal, atol=0.02) and np.allclose(x[2:], 0, atol=0.02), x


def test_linear_target_checks_its_action_scale():
    from morphtransfer_envs.synthetic import make_point_mass_linear

    env = make_point_mass_linear(action_scale=(-2.0, 0.5))
    assert env.action_space.high.tolist() == [2.0, 0.5] and env.true_target_action(np.array([1.0, 1.0])).tolist() == [-2.0, 0.5]
    with pytest.raises(ValueError, match="non-zero"):
        make_point_mass_linear(action_scale=(1.0, 0.0))


@pytest.mark.parametrize("learned_maps", ["public-code"], indirect=True)  # the recipe whose F and G keep learning
def test_a_policy_data_round_keeps_the_known_correspondence(learned_maps):
    """A round of policy data (source controller in the source, transferred controller in the target, no target
    reward read) refines the recovered maps without making their known-answer errors worse."""
    import dataclasses

    from morphtransfer.config import RoundsConfig
    from morphtransfer.rounds import policy_transitions, refine

    wrapper, source, target = learned_maps
    lin = find_linear_env(wrapper.env)
    rng = np.random.default_rng(0)
    y = target.obs[:2000]
    x, a = source.obs[rng.choice(len(source), 500)], rng.uniform(-1, 1, size=(500, 2)).astype(np.float32)

    def errors(maps) -> tuple[float, float]:
        return (float(lin.state_map_error(maps.translate_observation, y, source.normalizer.std).mean()),
                float(lin.action_map_error(maps.translate_action, x, a).mean()))

    # the target rollouts are the raw (y, u, y') the transferred controller made
    added = policy_transitions(wrapper, PointMassController(), episodes=2, seed=5)
    assert added.obs.shape[1] == target.obs.shape[1] and added.actions.shape[1] == 2 and added.n_episodes == 2
    assert np.allclose(wrapper.maps.translate_observation(added.obs[:5]).shape, (5, 4))
    config = dataclasses.replace(wrapper.config, rounds=RoundsConfig(rounds=1, episodes=10, steps=500, inverse_dynamics_steps=500))
    refined, history = refine(wrapper.maps, SOURCE_ID, TARGET_ID, source, target, PointMassController(), config, progress=False)
    assert len(history) == 1 and history[0]["target_transitions_added"] > 0 and history[0]["selection"]["uses_target_reward"] is False
    (g0, h0), (g1, h1) = errors(wrapper.maps), errors(refined)
    kept = kept_share(CrossDomainTransferWrapper(gym.make(TARGET_ID), refined))
    print(f"{wrapper.config.train.effect_loss}: a policy-data round: G error {g0:.3f} -> {g1:.3f}, H error {h0:.3f} -> {h1:.3f}, "
          f"return kept {kept:.0%}")
    assert g1 < max(1.25 * g0, g0 + 0.02) and h1 < max(1.25 * h0, h0 + 0.02), (g0, g1, h0, h1)
    assert kept > 0.8, kept


def test_a_blend_search_drives_a_held_motor_as_the_true_map_does(synthetic_data, tmp_path):
    """Known answer: with G the true state map and the table's target motor 0 held, the realism search over that motor's
    blends of the two source motors (weights -1, 0, 1) finds the pair's own copy of source motor 1."""
    from morphtransfer.config import ActionPriorConfig
    from morphtransfer.pairing import blend_candidates, blend_strategy, held_motors, search_blends

    source, target = synthetic_data
    held = ActionPriorConfig(source_to_target=[1, 0], target_to_source=[1, 0], source_to_target_signs=[0, 1])
    config = tiny_config("method=dcc-table", "selection.realism_episodes=2")
    config = dataclasses.replace(config, action_prior=held)
    maps = untrained_maps(config, source, target)
    maps.model.F, maps.model.G = true_state_maps(find_linear_env(gym.make(TARGET_ID)), source.normalizer, target.normalizer)
    assert held_motors(held, 2) == [0]
    found, search = search_blends(maps, PointMassController(), gym.make(SOURCE_ID), gym.make(TARGET_ID), values=(-1.0, 0.0, 1.0))
    assert len(search.scores) == 9 and search.rows[search.chosen] == [[0.0, 1.0]], search.scores
    assert search.scores[search.chosen] < 0.5 * search.scores[search.rows.index([[0.0, 0.0]])]  # far more realistic than held
    a = np.random.default_rng(0).uniform(-1, 1, size=(50, 2)).astype(np.float32)
    lin = find_linear_env(gym.make(TARGET_ID))
    assert np.allclose(found.translate_action(source.obs[:50], a), lin.true_target_action(a), atol=1e-5)
    assert found.config.action_prior.source_to_target_weights[0] == [0.0, 1.0] and maps.config.action_prior == held  # a copy
    from morphtransfer import TransferMaps
    from morphtransfer.pairing import with_action_prior

    blended = with_action_prior(untrained_maps(config, source, target), found.config.action_prior)  # learned G: one that saves
    loaded = TransferMaps.load(blended.save(tmp_path / "blend.pt"))  # the blend is the saved config's: it loads as it was
    assert np.array_equal(loaded.translate_action(source.obs[:50], a), found.translate_action(source.obs[:50], a))
    # the beam search from the held table, a row at a time, finds the same copy with fewer blends scored
    _, walk = search_blends(maps, PointMassController(), gym.make(SOURCE_ID), gym.make(TARGET_ID), strategy="beam")
    assert walk.strategy == "beam" and walk.rows[0] == [[0.0, 0.0]] and walk.rows[walk.chosen] == [[0.0, 1.0]], list(zip(walk.rows, walk.scores))
    assert len(walk.scores) < 5 ** 2 and len({str(r) for r in walk.rows}) == len(walk.rows)  # each blend scored once
    with pytest.raises(ValueError, match="is 3125 candidates in all; the limit is 125"):
        blend_candidates(held, [0], 5)
    assert blend_strategy([0], 5) == "beam" and blend_strategy([0], 2) == "exhaustive"  # 3125 blends in all; 25
    with pytest.raises(ValueError, match="is 960 candidates a sweep; the limit is 512"):  # 3 kept x 40 source motors x 8 rows
        blend_strategy([0], 40)
    ecc = untrained_maps(tiny_config(), source, target)
    with pytest.raises(ValueError, match="learns its own action maps"):
        search_blends(ecc, PointMassController(), gym.make(SOURCE_ID), gym.make(TARGET_ID))


def test_a_fit_with_held_motors_blend_searches_them_after_the_fit_and_saves_the_blend(synthetic_data):
    from morphtransfer.config import ActionPriorConfig

    source, target = synthetic_data
    held = ActionPriorConfig(source_to_target=[1, 0], target_to_source=[1, 0], source_to_target_signs=[0, 1], held_motors="blend")
    config = dataclasses.replace(tiny_config("method=dcc-table", "selection.realism_episodes=1"), action_prior=held)
    with pytest.raises(ValueError, match="held_motors='blend' runs the source policy"):
        fit(SOURCE_ID, TARGET_ID, config=config, progress=False)
    copies = dataclasses.replace(config, action_prior=dataclasses.replace(held, source_to_target_signs=[]))
    with pytest.raises(ValueError, match="the joint table holds none still"):  # before any data is collected
        fit(source, target, config=copies, policy=PointMassController(), progress=False)
    maps, report = fit(SOURCE_ID, TARGET_ID, config=config, policy=PointMassController(), progress=False)
    blend = report.action_prior["blend"]
    assert blend["motors"] == [0] and len(blend["candidates"]) == 25 and len(blend["scores"]) == 25
    assert maps.config.action_prior.source_to_target_weights[0] == blend["chosen_rows"][0]
    assert blend["scores"][blend["chosen"]] == min(blend["scores"])
    assert maps.selection["criterion"] == config.selection.criterion  # the checkpoint's selection, kept
    # a method that learns its action maps keeps its table's held motors as a prior: nothing is searched
    _, learned = fit(SOURCE_ID, TARGET_ID, config=dataclasses.replace(config, method="ecc-prior"), policy=PointMassController(),
                     progress=False)
    assert "blend" not in learned.action_prior


def test_held_blend_rows_drive_the_held_motors_after_a_fit_that_holds_them(synthetic_data):
    from morphtransfer.config import ActionPriorConfig

    source, target = synthetic_data
    held = ActionPriorConfig(source_to_target=[1, 0], target_to_source=[1, 0], source_to_target_signs=[0, 1])
    config = dataclasses.replace(tiny_config("method=dcc-table"), action_prior=held)
    plain, _ = fit(source, target, config=config, progress=False)
    given = dataclasses.replace(config, action_prior=dataclasses.replace(held, held_blend=[[0.0, -1.0]]))
    maps, report = fit(source, target, config=given, progress=False)
    assert report.action_prior["blend"]["chosen_rows"] == [[0.0, -1.0]] and maps.selection == plain.selection  # the same fit
    assert maps.config.action_prior.source_to_target_weights == [[0.0, -1.0], [1.0, 0.0]] and not maps.config.action_prior.held_blend
    y = target.obs[:20]
    assert np.array_equal(maps.translate_observation(y), plain.translate_observation(y))  # G trains as with the motor held
    a = np.random.default_rng(0).uniform(-1, 1, size=(20, 2)).astype(np.float32)
    scale = gym.make(TARGET_ID).action_space.high
    assert np.allclose(maps.translate_action(source.obs[:20], a), np.stack([-a[:, 1] * scale[0], a[:, 0] * scale[1]], axis=1), atol=1e-5)
    with pytest.raises(ValueError, match="1 blend rows of \\[3\\] weights for the held target motors \\[0\\], 2 source motors"):
        fit(source, target, config=dataclasses.replace(config, action_prior=dataclasses.replace(held, held_blend=[[0.0, 1.0, 0.0]])),
            progress=False)
    with pytest.raises(ValueError, match="held_blend gives the held motors' rows and held_motors='blend'"):
        ActionPriorConfig(source_to_target=[1, 0], target_to_source=[1, 0], held_motors="blend", held_blend=[[1.0, 0.0]])


def test_an_ensemble_pick_chooses_under_the_held_table_and_then_blends_every_member(synthetic_data):
    """held_blend with ensemble.pick: realism scores the members with their motors held, as the checkpoints were
    scored, and the rows drive them after the pick."""
    from morphtransfer.config import ActionPriorConfig

    source, target = synthetic_data
    held = ActionPriorConfig(source_to_target=[1, 0], target_to_source=[1, 0], source_to_target_signs=[0, 1])
    config = dataclasses.replace(tiny_config("method=dcc-table", "ensemble.members=2", "ensemble.pick=realism",
                                             "selection.realism_episodes=1"), action_prior=held)
    plain, _ = fit(SOURCE_ID, TARGET_ID, config=config, policy=PointMassController(), progress=False)  # the pick runs the envs
    given = dataclasses.replace(config, action_prior=dataclasses.replace(held, held_blend=[[0.0, -1.0]]))
    maps, report = fit(SOURCE_ID, TARGET_ID, config=given, policy=PointMassController(), progress=False)
    assert maps.selection["ensemble"]["pick"] == plain.selection["ensemble"]["pick"] and maps.chosen == plain.chosen
    assert all(m.config.action_prior.source_to_target_weights == [[0.0, -1.0], [1.0, 0.0]] for m in maps.members)
    assert all(r.action_prior["blend"]["chosen_rows"] == [[0.0, -1.0]] for r in report.members)
    a = np.random.default_rng(0).uniform(-1, 1, size=(20, 2)).astype(np.float32)
    scale = gym.make(TARGET_ID).action_space.high
    assert np.allclose(maps.translate_action(source.obs[:20], a), np.stack([-a[:, 1] * scale[0], a[:, 0] * scale[1]], axis=1), atol=1e-5)
