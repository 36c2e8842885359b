"""Episodes run side by side (``num_envs``) are the episodes one env runs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from morphtransfer import CrossDomainTransferWrapper, evaluate_transfer, load_transfer_config
from morphtransfer.data import Normalizer
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer.maps import FunctionMaps, TransferMaps
from morphtransfer_envs.synthetic import PointMassController, find_linear_env
from tests.helpers import SOURCE_ID, TARGET_ID, spaces, tiny_config


def true_maps() -> tuple[CrossDomainTransferWrapper, FunctionMaps]:
    """The synthetic pair's known correspondence as plain numpy maps (no batched matmul rounding)."""
    env = gym.make(TARGET_ID)
    lin = find_linear_env(env)
    maps = FunctionMaps(spaces(SOURCE_ID), spaces(TARGET_ID), lin.true_source_state, lambda x, a: lin.true_target_action(a))
    return CrossDomainTransferWrapper(env, maps), maps


def test_transferred_episodes_side_by_side_equal_one_at_a_time():
    wrapper, _ = true_maps()
    policy = PointMassController()
    one = evaluate_transfer(wrapper, policy, episodes=5, seed=100, progress=False)
    three = evaluate_transfer(wrapper, policy, episodes=5, seed=100, progress=False, num_envs=3, make_env=lambda: gym.make(TARGET_ID))
    assert one["returns"] == three["returns"] and one["episode_lengths"] == three["episode_lengths"]
    np.testing.assert_allclose(one["alignment_l2_per_step"], three["alignment_l2_per_step"], atol=1e-12)  # ~0: the true G
    assert len(set(one["returns"])) == 5  # five different episodes, each reset with its own seed


def test_one_env_evaluation_is_the_wrappers_own_loop_with_sampled_actions():
    source, target = spaces(SOURCE_ID), spaces(TARGET_ID)
    norm = lambda box: Normalizer(np.zeros(box.shape, np.float32), np.ones(box.shape, np.float32))  # noqa: E731
    maps = TransferMaps.build(tiny_config(), source, target, norm(source[0]), norm(target[0]))
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), maps, deterministic_actions=False)
    policy = PointMassController()
    returns = []
    for k in range(3):  # the wrapper's reset/step, as a user runs it
        obs, _ = wrapper.reset(seed=7 + k)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = wrapper.step(policy.predict(obs)[0])
            total, done = total + float(reward), terminated or truncated
        returns.append(total)
    assert evaluate_transfer(wrapper, policy, episodes=3, seed=7, progress=False)["returns"] == returns
    batched = evaluate_transfer(wrapper, policy, episodes=3, seed=7, progress=False, num_envs=3, make_env=lambda: gym.make(TARGET_ID))
    np.testing.assert_allclose(batched["returns"], returns, rtol=1e-4)  # the same noise; batched H rounds differently


def test_random_and_policy_rollouts_side_by_side():
    make = lambda: gym.make(SOURCE_ID)  # noqa: E731
    for policy in (None, PointMassController()):
        one = evaluate_in_env(make(), policy, episodes=4, seed=3)
        two = evaluate_in_env(make(), policy, episodes=4, seed=3, num_envs=2, make_env=make)
        assert one["returns"] == two["returns"] and one["episode_lengths"] == two["episode_lengths"]


def test_side_by_side_needs_a_way_to_make_envs_and_a_valid_count():
    wrapper, _ = true_maps()
    with pytest.raises(ValueError, match="make_env"):
        evaluate_transfer(wrapper, PointMassController(), episodes=2, progress=False, num_envs=2)
    with pytest.raises(ValueError, match="num_envs"):
        evaluate_in_env(gym.make(SOURCE_ID), None, episodes=2, num_envs=0)
    with pytest.raises(ValueError, match="eval.num_envs"):
        load_transfer_config(None, overrides=["eval.num_envs=0"])


def test_state_realism_by_hand():
    from morphtransfer.evaluation import state_realism

    source = np.array([[0.0, 5.0, 1.0], [2.0, 5.0, 3.0]])  # dim 0: mean 1 std 1; dim 1 never moves; dim 2: mean 2 std 1
    shifted = source + np.array([1.0, 0.0, 0.0])  # dim 0 one std off, the same spread
    assert state_realism(source, source) == pytest.approx(0.0)
    assert state_realism(shifted, source) == pytest.approx(1.0 / 2)  # dims 0 and 2 count; the constant dim 1 is left out
    wider = np.array([[1 - np.e, 9.0, 2 - np.e], [1 + np.e, 9.0, 2 + np.e]])  # std e: |log e| = 1 on dims 0 and 2
    assert state_realism(wider, source) == pytest.approx(1.0)
    assert state_realism(shifted, source, drop=slice(0, 1)) == pytest.approx(0.0)
    with pytest.raises(ValueError, match="one dim"):
        state_realism(source[:, :2], source)


def test_nearest_state_realism_by_hand():
    from morphtransfer.evaluation import nearest_state_realism

    source = np.array([[0.0, 5.0, 0.0], [2.0, 5.0, 2.0]])  # dims 0 and 2: mean 1 std 1, in their units -1 and +1; dim 1 constant
    assert nearest_state_realism(source, source) == pytest.approx(0.0)
    # one pose of the source's, held: its own state is 0 away, the other source state 2 * sqrt(2) (units) away
    held = source[:1].repeat(3, axis=0)
    assert nearest_state_realism(held, source) == pytest.approx((0.0 + (0.0 + 2 * np.sqrt(2)) / 2) / (2 * np.sqrt(2)))
    # the same marginals with the dims moving against each other: per-dim moments cannot tell, states can
    against = np.array([[0.0, 5.0, 2.0], [2.0, 5.0, 0.0]])
    from morphtransfer.evaluation import state_realism

    assert state_realism(against, source) == pytest.approx(0.0)
    assert nearest_state_realism(against, source) == pytest.approx((2.0 + 2.0) / (2 * np.sqrt(2)))  # each state 2 units from both
    assert nearest_state_realism(against, source, drop=[2]) == pytest.approx(0.0)  # dim 0 alone: the same set
    thinned = nearest_state_realism(np.tile(source, (10, 1)), source, max_points=4)  # every 5th of 20 states: both kept
    assert thinned == pytest.approx(0.0)
    with pytest.raises(ValueError, match="one dim"):
        nearest_state_realism(source[:, :2], source)


@pytest.mark.parametrize("measure", ["state_realism", "nearest_state_realism"])
def test_state_realism_ranks_the_true_maps_far_above_wrong_ones(measure):
    """On the synthetic pair: G* gives translated states the source policy's own; a swapped or mirrored G does not."""
    from morphtransfer import evaluation
    from morphtransfer.evaluation import visited_states

    state_realism = getattr(evaluation, measure)

    source, lin = gym.make(SOURCE_ID), find_linear_env(gym.make(TARGET_ID))
    both = (spaces(SOURCE_ID), spaces(TARGET_ID))
    h = lambda x, a: lin.true_target_action(a)  # noqa: E731
    policy = PointMassController()
    own = visited_states(source, policy, episodes=4, seed=7)

    def realism(g) -> float:
        return state_realism(visited_states(CrossDomainTransferWrapper(gym.make(TARGET_ID), FunctionMaps(*both, g, h)), policy, 4, 100), own)

    right = realism(lin.true_source_state)
    swapped = realism(lambda y: lin.true_source_state(y)[..., [1, 0, 3, 2]])
    mirrored = realism(lambda y: lin.true_source_state(y) * np.array([1.0, -1.0, 1.0, -1.0]))
    assert right < 0.2 and swapped > 10 * right and mirrored > 10 * right, (right, swapped, mirrored)


def test_realism_selection_keeps_the_checkpoint_with_the_most_realistic_rollouts():
    """selection.criterion=realism: the transferred policy is run in the target (no reward read), every checkpoint
    scored by state_realism against the source policy's own states, and the lowest kept."""
    from morphtransfer.evaluation import state_realism, visited_states
    from morphtransfer.maps import fit

    config = tiny_config("selection.criterion=realism", "selection.realism_episodes=1")
    with pytest.raises(ValueError, match="'realism' needs fit\\(policy"):
        fit(SOURCE_ID, TARGET_ID, config=config, progress=False)
    policy = PointMassController()
    maps, report = fit(SOURCE_ID, TARGET_ID, config=config, policy=policy, progress=False)
    selection = report.selection
    assert selection["criterion"] == "realism" and selection["uses_target_reward"] is False
    scores = [h["selection_score"] for h in report.history if "selection_score" in h]
    assert len(scores) >= 2 and selection["best_realism"] == min(scores)
    # the maps returned are the chosen checkpoint's: scored again, they give the best score
    seed = config.eval.seed + 7919
    own = visited_states(gym.make(SOURCE_ID), policy, episodes=1, seed=seed)
    again = state_realism(visited_states(CrossDomainTransferWrapper(gym.make(TARGET_ID), maps), policy, episodes=1, seed=seed), own)
    assert again == pytest.approx(selection["best_realism"], rel=1e-5)


def test_typical_episodes_leave_out_low_outliers_by_hand():
    from morphtransfer.evaluation import typical_episodes

    # median 10, absolute deviations 0, 1, 1, 0, 60: MAD 1, so the cut is 10 - 3 * 1.4826 = 5.55
    assert typical_episodes([10.0, 11.0, 9.0, 10.0, -50.0]).tolist() == [True, True, True, True, False]
    assert typical_episodes([10.0, 11.0, 9.0, 10.0, -50.0], spread=0.5).tolist() == [True, True, False, True, False]  # cut 9.26
    assert typical_episodes([3.0, 3.0]).tolist() == [True, True]  # no spread: nothing is an outlier
    assert typical_episodes([1e6, 10.0, 11.0]).tolist() == [True, True, True]  # only low returns are left out
    for bad in ([], [1.0, float("nan")]):
        with pytest.raises(ValueError, match="finite"):
            typical_episodes(bad)


def test_the_typical_source_reference_keeps_the_episodes_where_the_source_policy_did_its_task(monkeypatch):
    from morphtransfer import evaluation
    from morphtransfer.config import SelectionConfig

    episodes = [evaluation.VisitedEpisode(np.full((3, 2), float(k)), ret) for k, ret in enumerate([10.0, 11.0, -50.0, 9.0])]
    monkeypatch.setattr(evaluation, "visited_episodes", lambda env, policy, n, seed: episodes[:n])
    assert evaluation.source_reference(None, None, 4, 0, "all")[:, 0].tolist() == [0.0] * 3 + [1.0] * 3 + [2.0] * 3 + [3.0] * 3
    assert evaluation.source_reference(None, None, 4, 0, "typical")[:, 0].tolist() == [0.0] * 3 + [1.0] * 3 + [3.0] * 3
    with pytest.raises(ValueError, match="reference must be one of"):
        evaluation.source_reference(None, None, 4, 0, "best")
    with pytest.raises(ValueError, match="selection.realism_reference"):
        SelectionConfig(realism_reference="best")


def test_realism_selection_compares_with_the_reference_it_is_given(monkeypatch):
    """selection.realism_reference=typical: each checkpoint's realism is against the source episodes typical_episodes keeps."""
    from morphtransfer import evaluation
    from morphtransfer.maps import fit

    monkeypatch.setattr(evaluation, "typical_episodes", lambda returns: np.arange(len(returns)) > 0)  # the first one left out
    config = tiny_config("selection.criterion=realism", "selection.realism_episodes=2", "selection.realism_reference=typical")
    policy = PointMassController()
    maps, report = fit(SOURCE_ID, TARGET_ID, config=config, policy=policy, progress=False)
    seed = config.eval.seed + 7919
    translated = evaluation.visited_states(CrossDomainTransferWrapper(gym.make(TARGET_ID), maps), policy, episodes=2, seed=seed)
    second = evaluation.visited_states(gym.make(SOURCE_ID), policy, episodes=1, seed=seed + 1)
    both = evaluation.visited_states(gym.make(SOURCE_ID), policy, episodes=2, seed=seed)
    assert report.selection["best_realism"] == pytest.approx(evaluation.state_realism(translated, second), rel=1e-5)
    assert report.selection["best_realism"] != pytest.approx(evaluation.state_realism(translated, both), rel=1e-3)


def test_realism_criteria_share_one_rollout_per_checkpoint(monkeypatch):
    """realism and realism-nearest scored together roll the transferred policy out once per checkpoint, not once each."""
    from morphtransfer import evaluation
    from morphtransfer.maps import fit

    rollouts = []
    visited = evaluation.visited_episodes
    monkeypatch.setattr(evaluation, "visited_episodes", lambda env, *a, **kw: rollouts.append(env) or visited(env, *a, **kw))
    config = tiny_config("selection.criterion=realism", "selection.record=[realism-nearest]", "selection.realism_episodes=1")
    _, report = fit(SOURCE_ID, TARGET_ID, config=config, policy=PointMassController(), progress=False)
    checkpoints = [h for h in report.history if "selection_score" in h]
    assert len(checkpoints) >= 2 and len(rollouts) == 1 + len(checkpoints)  # the source policy's own states, then one a checkpoint
    for name in ("realism", "realism-nearest"):  # each checkpoint scored from its own rollout, none from the last one's
        assert len({h["scores"][name] for h in checkpoints}) == len(checkpoints)


def test_rank_sum_by_hand():
    """Each score's ranks (1 the lowest, ties their mean, a non-number last), summed."""
    from morphtransfer.training import rank_sum

    assert rank_sum([3.0, 1.0, 2.0], [10.0, 30.0, 20.0]).tolist() == [4.0, 4.0, 4.0]
    assert rank_sum([1.0, 1.0, 5.0], [0.3, 0.2, 0.1]).tolist() == [1.5 + 3, 1.5 + 2, 3 + 1]
    assert rank_sum([1.0, np.nan, 2.0, np.inf]).tolist() == [1.0, 3.5, 2.0, 3.5]


def test_effect_realism_ranks_the_true_maps_above_wrong_ones():
    """On the synthetic pair: G*'s translated transitions are read by the source's inverse model as the source policy's
    own are (effect realism near 0); a swapped or mirrored G's are not. The maps that read them are a fit's."""
    from morphtransfer.evaluation import visited_episodes
    from morphtransfer.maps import fit
    from morphtransfer.pairing import effect_realism, episodes_effect_error

    fitted, _ = fit(SOURCE_ID, TARGET_ID, config=tiny_config("inverse_dynamics.steps=1500"), progress=False)
    lin = find_linear_env(gym.make(TARGET_ID))
    both = (spaces(SOURCE_ID), spaces(TARGET_ID))
    h = lambda x, a: lin.true_target_action(a)  # noqa: E731
    policy = PointMassController()
    home = [e.states for e in visited_episodes(gym.make(SOURCE_ID), policy, episodes=4, seed=7)]

    def translated(g) -> list[np.ndarray]:
        return [e.states for e in visited_episodes(CrossDomainTransferWrapper(gym.make(TARGET_ID), FunctionMaps(*both, g, h)), policy, 4, 100)]

    right = effect_realism(fitted, policy, translated(lin.true_source_state), home)
    swapped = effect_realism(fitted, policy, translated(lambda y: lin.true_source_state(y)[..., [1, 0, 3, 2]]), home)
    mirrored = effect_realism(fitted, policy, translated(lambda y: lin.true_source_state(y) * np.array([1.0, -1.0, 1.0, -1.0])), home)
    assert right < 0.3 and swapped > right + 0.5 and mirrored > right + 0.5, (right, swapped, mirrored)
    assert effect_realism(fitted, policy, home, home) == 0.0
    # |log| of the two errors, each that of the within-episode transitions alone
    errors = [episodes_effect_error(fitted, policy, e) for e in (translated(lin.true_source_state), home)]
    assert right == pytest.approx(abs(np.log(errors[0] / errors[1])))
    split = [home[0][:5], home[0][5:]]
    assert episodes_effect_error(fitted, policy, split) != pytest.approx(episodes_effect_error(fitted, policy, [home[0]]))


def test_the_rank_sum_criterion_keeps_the_checkpoint_its_parts_rank_first():
    """selection.criterion=effect-realism+realism-nearest: both parts scored at every checkpoint (one rollout each),
    the checkpoint with the lowest sum of ranks kept; its maps are that checkpoint's, scored again."""
    from morphtransfer.evaluation import nearest_state_realism, visited_episodes
    from morphtransfer.maps import fit
    from morphtransfer.pairing import effect_realism
    from morphtransfer.training import rank_sum

    with pytest.raises(ValueError, match="'effect-realism' reads the translated transitions"):  # at load, before any data
        tiny_config("method=cyclegan", "selection.criterion=effect-realism+realism-nearest")
    policy = PointMassController()
    config = tiny_config("selection.criterion=effect-realism+realism-nearest", "selection.realism_episodes=1",
                         "train.select_every=20")
    maps, report = fit(SOURCE_ID, TARGET_ID, config=config, policy=policy, progress=False)
    checkpoints = [h for h in report.history if "selection_score" in h]
    parts = {p: [h["scores"][p] for h in checkpoints] for p in ("effect-realism", "realism-nearest")}
    sums = rank_sum(*parts.values())
    assert len(checkpoints) >= 4 and len(set(sums.tolist())) > 1  # a choice to make
    assert [h["selection_score"] for h in checkpoints] == sums.tolist()
    k = int(np.argmin(sums))
    selection = report.selection
    assert selection["chosen"]["step"] == checkpoints[k]["step"] and selection["best_score"] == sums[k]
    assert selection["parts"] == {p: v[k] for p, v in parts.items()} and selection["uses_target_reward"] is False
    seed = config.eval.seed + 7919
    home = [e.states for e in visited_episodes(gym.make(SOURCE_ID), policy, episodes=1, seed=seed)]
    episodes = [e.states for e in visited_episodes(CrossDomainTransferWrapper(gym.make(TARGET_ID), maps), policy, 1, seed)]
    assert effect_realism(maps, policy, episodes, home) == pytest.approx(parts["effect-realism"][k], rel=1e-5)
    assert nearest_state_realism(np.concatenate(episodes), np.concatenate(home)) == pytest.approx(parts["realism-nearest"][k], rel=1e-5)
    # recorded beside another criterion, it chooses nothing and its sums are in the history
    _, recorded = fit(SOURCE_ID, TARGET_ID, config=tiny_config("selection.record=[effect-realism+realism-nearest]",
                                                               "selection.realism_episodes=1"), policy=policy, progress=False)
    marks = [h for h in recorded.history if "selection_score" in h]
    assert [h["scores"]["effect-realism+realism-nearest"] for h in marks] == rank_sum(
        *([h["scores"][p] for h in marks] for p in ("effect-realism", "realism-nearest"))).tolist()
    assert recorded.selection["criterion"] == "unpaired"
    assert recorded.selection["recorded_best"]["effect-realism+realism-nearest"]["chosen"]["step"] == marks[
        int(np.argmin([h["scores"]["effect-realism+realism-nearest"] for h in marks]))]["step"]


def test_recorded_criteria_are_scored_at_every_checkpoint_and_choose_nothing():
    """selection.record: the other criteria are scored beside the one that chooses, into the history alone."""
    from morphtransfer.maps import fit

    with pytest.raises(ValueError, match="selection.record: 'last'"):
        tiny_config("selection.record=[last]")
    with pytest.raises(ValueError, match="twice"):
        tiny_config("selection.record=[realism,realism]")
    with pytest.raises(ValueError, match="method 'cyclegan' trains neither"):  # at load, before any data is collected
        tiny_config("method=cyclegan", "selection.record=[closed-loop]")
    tiny_config("method=dcc", "selection.criterion=closed-loop")  # DCC's forward model reads them
    with pytest.raises(ValueError, match="'target-return' needs fit\\(policy"):
        fit(SOURCE_ID, TARGET_ID, config=tiny_config("selection.record=[target-return]"), progress=False)
    policy = PointMassController()
    plain_maps, plain = fit(SOURCE_ID, TARGET_ID, config=tiny_config(), progress=False)
    config = tiny_config("selection.record=[realism,realism-nearest,closed-loop,target-return]", "selection.realism_episodes=1",
                         "selection.target_return_episodes=1")
    maps, report = fit(SOURCE_ID, TARGET_ID, config=config, policy=policy, progress=False)
    checkpoints = [h for h in report.history if "selection_score" in h]
    assert len(checkpoints) >= 2
    for h in checkpoints:
        assert set(h["scores"]) == {"unpaired", "realism", "realism-nearest", "closed-loop", "target-return"}
        assert h["scores"]["unpaired"] == h["selection_score"]
    # the rollouts read nothing the training draws from: the fit, its scores and its choice are the plain one's
    assert [h["selection_score"] for h in checkpoints] == [h["selection_score"] for h in plain.history if "selection_score" in h]
    assert report.selection["chosen"] == plain.selection["chosen"] and report.selection["uses_target_reward"] is False
    # the recorded target return is that of the checkpoint's maps: the chosen one's, scored again
    chosen = next(h for h in checkpoints if h["step"] == report.selection["chosen"]["step"])
    again = evaluate_transfer(CrossDomainTransferWrapper(gym.make(TARGET_ID), maps), policy, episodes=1,
                              seed=config.eval.seed + 7919, progress=False)["return_mean"]
    assert -chosen["scores"]["target-return"] == pytest.approx(again, rel=1e-5)
    from morphtransfer.pairing import closed_loop_effect_error

    again = closed_loop_effect_error(maps, gym.make(TARGET_ID), policy, episodes=1, seed=config.eval.seed + 7919)
    assert chosen["scores"]["closed-loop"] == pytest.approx(again, rel=1e-5)
    assert len({h["scores"]["realism"] for h in checkpoints}) > 1  # scored afresh each time
    from morphtransfer.evaluation import nearest_state_realism, visited_states

    own = visited_states(gym.make(SOURCE_ID), policy, episodes=1, seed=config.eval.seed + 7919)
    again = nearest_state_realism(visited_states(CrossDomainTransferWrapper(gym.make(TARGET_ID), maps), policy, episodes=1,
                                                 seed=config.eval.seed + 7919), own)
    assert chosen["scores"]["realism-nearest"] == pytest.approx(again, rel=1e-5)  # the state-by-state distance of the same rollouts

    # one fit answers for every criterion it records: the checkpoint a recorded criterion would have chosen
    # (recorded_choice) is the one a fit choosing by it chooses, to the bit, where scoring draws no training noise
    # (the L1 effect loss; this pair's KL draws the held-out score's noise from the training stream, and that fit
    # trains on from another point of it: Method.selection_draws_noise)
    import torch

    from morphtransfer.maps import recorded_choice

    sound = ("train.effect_loss=l1", "train.phase2_steps=300", "selection.realism_episodes=1", "selection.target_return_episodes=1")
    maps, report = fit(SOURCE_ID, TARGET_ID, config=tiny_config("selection.record=[realism,closed-loop,target-return]", *sound),
                       policy=policy, progress=False)
    checkpoints = [h for h in report.history if "selection_score" in h]
    by_return, alone = fit(SOURCE_ID, TARGET_ID, config=tiny_config("selection.criterion=target-return", *sound), policy=policy, progress=False)
    assert [-h["scores"]["target-return"] for h in checkpoints] == [-h["selection_score"] for h in alone.history if "selection_score" in h]
    recorded = recorded_choice(maps, report, "target-return")
    assert recorded.selection["chosen"] == alone.selection["chosen"]
    assert recorded.selection["best_target_return"] == alone.selection["best_target_return"] and recorded.selection["uses_target_reward"]
    own = by_return.model.state_dict()
    assert all(torch.equal(v, own[k]) for k, v in recorded.model.state_dict().items())
    assert recorded.config.selection.criterion == "target-return" and maps.config.selection.criterion == "unpaired"
    # each recorded criterion: its best-scored checkpoint, whose parameters are the fit's own only where the criteria agree
    for criterion in ("realism", "closed-loop", "target-return"):
        best = min(checkpoints, key=lambda h: h["scores"][criterion])["step"]
        choice = recorded_choice(maps, report, criterion)
        assert choice.selection["chosen"]["step"] == best
        same = all(torch.equal(v, maps.model.state_dict()[k]) for k, v in choice.model.state_dict().items())
        assert same == (best == maps.selection["chosen"]["step"])
    # the maps are the recorded state's, whatever the fit chose (here a state no checkpoint had)
    report.recorded_states["closed-loop"] = {k: torch.zeros_like(v) for k, v in report.recorded_states["closed-loop"].items()}
    zeroed = recorded_choice(maps, report, "closed-loop").model.state_dict()
    assert all(not v.any() for v in zeroed.values()) and any(v.any() for v in maps.model.state_dict().values())
    with pytest.raises(ValueError, match="'unpaired' was not recorded by this fit"):
        recorded_choice(maps, report, "unpaired")  # the criterion that chose: the fit's own maps


def test_holding_still_is_a_reference_row_of_centre_actions():
    from morphtransfer.config import EvalConfig
    from morphtransfer.evaluation import CentreActions, reference_returns

    box = gym.spaces.Box(np.array([-2.0, 0.0], np.float32), np.array([4.0, 1.0], np.float32))
    still = CentreActions(box)
    assert still.predict(np.zeros(3))[0].tolist() == [1.0, 0.5] and still.predict(np.zeros((5, 3)))[0].shape == (5, 2)
    rows = reference_returns(SOURCE_ID, TARGET_ID, PointMassController(), EvalConfig(episodes=2, seed=4))
    env, returns = gym.make(TARGET_ID), []
    for k in range(2):  # by hand: the target's action box centre at every step
        env.reset(seed=4 + k)
        total, done = 0.0, False
        while not done:
            _, r, terminated, truncated, _ = env.step((env.action_space.low + env.action_space.high) / 2)
            total, done = total + r, terminated or truncated
        returns.append(total)
    assert rows["still_in_target"]["returns"] == pytest.approx(returns)
    assert set(rows) == {"oracle_in_source", "random_policy_in_target", "still_in_target"}
