"""The action pairing read off the robots' MuJoCo models (morphtransfer.pairing)."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import torch

from morphtransfer import fit, load_transfer_config
from morphtransfer.config import ActionPriorConfig, SharedStateConfig
from morphtransfer.pairing import action_changing_wrapper, align, derive_action_prior, motors, mujoco_model, open_candidates
from morphtransfer_envs.morphologies._spec import load_stock, move_actuators_to_end
from tests.helpers import SOURCE_ID, TARGET_ID, tiny_config
from tests.test_action_prior import build

PAIRS = {"halfcheetah-3leg": ("MorphTransfer/HalfCheetah-v0", "MorphTransfer/HalfCheetah3Leg-v0"),
         "swimmer-4link": ("MorphTransfer/Swimmer-v0", "MorphTransfer/Swimmer4Link-v0"),
         "ant-5leg": ("MorphTransfer/Ant-v0", "MorphTransfer/Ant5Leg-v0")}


def derived(pair: str):
    source, target = PAIRS[pair]
    return derive_action_prior(gym.make(source), gym.make(target))


def test_the_three_leg_cheetah_gets_the_hand_written_table():
    d, hand = derived("halfcheetah-3leg"), load_transfer_config("halfcheetah-3leg").action_prior
    assert d.prior.source_to_target == hand.source_to_target and d.prior.target_to_source == hand.target_to_source
    assert set(d.prior.source_to_target_signs + d.prior.target_to_source_signs) == {1}  # every hinge turns about y alike
    assert "no partner of its own" in d.target_matches[3].why  # the second back leg copies the back leg


def test_the_swimmers_new_last_joint_copies_the_nearest_joint_not_the_first():
    """Kinematics put motor3 next to motor2; the hand-written table holds it (a choice made from returns)."""
    d, hand = derived("swimmer-4link"), load_transfer_config("swimmer-4link").action_prior
    assert d.prior.source_to_target == [0, 1, 1] and hand.signs("source_to_target") == [1, 1, 0]
    assert d.prior.target_to_source == hand.target_to_source == [0, 1]


def test_the_five_leg_ant_pairs_legs_by_where_they_sit_and_mirrors_a_mirrored_ankle():
    d, hand = derived("ant-5leg"), load_transfer_config("ant-5leg").action_prior
    # legs 4, 1, 2 (action pairs 0-1, 2-3, 4-5) keep their own, as in the hand-written table
    assert d.prior.source_to_target[:6] == hand.source_to_target[:6] == [0, 1, 2, 3, 4, 5]
    # the turned back leg (171 deg) is nearer the stock leg 2 (135) than leg 3 (225); leg 5 (243) takes leg 3
    assert d.prior.source_to_target[6:] == [4, 5, 6, 7] and d.prior.target_to_source[6:] == [8, 9]
    # leg 5 is built from leg 4, whose ankle turns the other way from leg 3's: copied mirrored
    assert d.prior.source_to_target_signs == [1] * 9 + [-1] and d.prior.target_to_source_signs == [1] * 7 + [-1]


def test_the_models_leave_open_a_chains_extra_tip_joint_and_a_limb_with_no_partner():
    swimmer, cheetah, ant = derived("swimmer-4link"), derived("halfcheetah-3leg"), derived("ant-5leg")
    assert swimmer.open_motors == [2] and swimmer.target_matches[2].open_to == (0, 1)  # past the source chain's tip
    assert cheetah.open_motors == [3, 4, 5] and {m.open_to for m in cheetah.target_matches if m.open} == {(0, 1, 2)}  # leg 2
    assert ant.open_motors == [6, 7] and ant.target_matches[6].open_to == (4, 5)  # the turned back leg: no stock leg its own
    assert not any(m.open for m in swimmer.source_matches + cheetah.source_matches + ant.source_matches)  # each has a partner
    assert "open: could copy [0, 1]" in swimmer.report()


def test_open_candidates_copy_each_open_motor_from_each_option_with_either_sign_or_hold_it():
    swimmer = derived("swimmer-4link")
    # the candidates of benchmarks/discover_swimmer_motor3.py (results/pairing/), in its order; holding last
    assert open_candidates(swimmer) == [*(ActionPriorConfig([0, 1, j], [0, 1], [1, 1, s], [1, 1]) for j in (0, 1) for s in (1, -1)),
                                        ActionPriorConfig([0, 1, 1], [0, 1], [1, 1, 0], [1, 1])]  # held: the derived index kept
    ant = open_candidates(derived("ant-5leg"))
    assert len(ant) == 25 and len({(tuple(c.source_to_target), tuple(c.source_to_target_signs)) for c in ant}) == 25
    assert all(c.source_to_target[:6] + c.source_to_target[8:] == [0, 1, 2, 3, 4, 5, 6, 7] for c in ant)  # settled ones kept
    assert all(c.target_to_source_signs == [1] * 7 + [-1] for c in ant)
    assert ant[-1].source_to_target_signs[6:8] == [0, 0] and sum(0 in c.source_to_target_signs[6:8] for c in ant) == 9
    with pytest.raises(ValueError, match=r"3 open target motors \(\[3, 4, 5\]\) give 343 candidate pairings, over the limit of 25"):
        open_candidates(derived("halfcheetah-3leg"))
    assert open_candidates(derive_action_prior(*(gym.make(PAIRS["swimmer-4link"][0]),) * 2)) == []  # a robot against itself


def test_open_motors_is_a_choice_for_derived_pairings_only():
    with pytest.raises(ValueError, match="action_prior.open_motors.*'sometimes'"):
        ActionPriorConfig(open_motors="sometimes")
    with pytest.raises(ValueError, match="applies to a pairing derived from the robots' models"):
        ActionPriorConfig([0, 1, 0], [0, 1], open_motors="discover")
    assert ActionPriorConfig([0, 1, 0], [0, 1]).open_motors == "auto"  # the default, which a given table leaves unused


def test_the_chain_alignment_keeps_the_order_and_leaves_out_what_has_no_counterpart():
    # rows z, y against columns z, x, y: the y pairs with the y past the x, which is left out
    assert align(np.array([[0, 1, 1], [1, 1, 0.0]]), 0.5) == [(0, 0), (1, 2)]
    # crossed pairs are never made: one is kept, the other left out
    assert align(np.array([[1, 0], [0, 1.0]]), 0.5) == [(1, 0)]
    # a pair is kept while it costs less than leaving both out (2 x 0.5)
    assert align(np.array([[0.9]]), 0.5) == [(0, 0)] and align(np.array([[1.1]]), 0.5) == []
    # exact ties pair from the root: a longer chain's extra joints are its last
    assert align(np.zeros((3, 2)), 0.5) == [(0, 0), (1, 1)]


def arm(axes: list[str]) -> mujoco.MjModel:
    """A serial arm: one hinge a link, each about the axis given, a motor on each."""
    xml, close = "", ""
    for k, axis in enumerate(axes):
        xml += f'<body name="l{k}" pos="0 0 0.1"><joint name="j{k}" axis="{axis}" range="-1 1"/><geom type="capsule" size="0.02" fromto="0 0 0 0 0 0.1"/>'
        close += "</body>"
    motors_xml = "".join(f'<motor joint="j{k}"/>' for k in range(len(axes)))
    return mujoco.MjModel.from_xml_string(f"<mujoco><worldbody>{xml}{close}</worldbody><actuator>{motors_xml}</actuator></mujoco>")


def test_a_joint_between_paired_joints_is_held_still_and_one_past_them_copies_its_neighbour():
    # a roll joint between two pitch joints that the other arm lacks: held still (sign 0), both ways round
    d = derive_action_prior(arm(["0 0 1", "0 1 0", "0 1 0"]), arm(["0 0 1", "0 1 0", "0 0 1", "0 -1 0"]))
    assert d.prior.source_to_target == [0, 1, 0, 2] and d.prior.source_to_target_signs == [1, 1, 0, -1]
    assert d.prior.target_to_source == [0, 1, 3] and d.prior.target_to_source_signs == [1, 1, -1]
    assert "held still" in d.target_matches[2].why
    # an extra joint at the tip extends the chain: it copies the nearest joint
    d = derive_action_prior(arm(["0 0 1", "0 1 0"]), arm(["0 0 1", "0 1 0", "0 1 0"]))
    assert d.prior.source_to_target == [0, 1, 1] and d.prior.source_to_target_signs == [1, 1, 1]
    assert "beyond the paired joints" in d.target_matches[2].why


def test_a_users_robot_with_reordered_and_reversed_motors_is_read_exactly():
    """A stock cheetah whose back-leg motors come last and whose fshin motor pushes the other way."""
    spec = load_stock("half_cheetah.xml")
    move_actuators_to_end(spec, ["bthigh", "bshin", "bfoot"])
    spec.actuator("fshin").gear = -spec.actuator("fshin").gear
    edited = spec.compile()
    stock = gym.make("MorphTransfer/HalfCheetah-v0").unwrapped.model
    assert [m.name for m in motors(edited)] == ["fthigh", "fshin", "ffoot", "bthigh", "bshin", "bfoot"]
    d = derive_action_prior(stock, edited)
    assert d.prior.source_to_target == [3, 4, 5, 0, 1, 2] and d.prior.target_to_source == [3, 4, 5, 0, 1, 2]
    assert d.prior.source_to_target_signs == [1, -1, 1, 1, 1, 1] and d.prior.target_to_source_signs == [1, 1, 1, 1, -1, 1]


def test_a_mirrored_copy_flips_the_command_within_the_box():
    model = build(ActionPriorConfig(source_to_target=[1, 0, 0], target_to_source=[2, 0], source_to_target_signs=[1, -1, 1],
                                    target_to_source_signs=[-1, 1]))
    # u1 <- a0 = 0.5, 3/4 up its box, mirrored: 1/4 up [0, 1] ; the others as unmirrored
    assert model.prior_target_action(torch.tensor([[0.5, -1.0]]))[0].tolist() == pytest.approx([-2.0, 0.25, 0.5])
    # a0 <- u2 = -0.5 mirrored in [-1, 1]: 0.5
    assert model.prior_source_action(torch.tensor([[2.0, 0.0, -0.5]]))[0].tolist() == pytest.approx([0.5, 1.0])


def test_signs_are_checked():
    with pytest.raises(ValueError, match=r"1, -1 or 0 \(no counterpart\)"):
        ActionPriorConfig(source_to_target=[0], target_to_source=[0], source_to_target_signs=[2])
    with pytest.raises(ValueError, match="2 entries for 1"):
        ActionPriorConfig(source_to_target=[0], target_to_source=[0], target_to_source_signs=[1, 1])


#: a swimmer fit of seconds: what is checked is which table it used, not how well it transfers
SMALL_FIT = ["method=ecc-prior", "data.episodes=2", "data.max_episode_steps=50", "data.workers=1", "inverse_dynamics.steps=20",
             "train.iterations=1", "train.phase1_steps=10", "train.phase2_steps=10", "train.log_every=10", "train.select_every=10"]


def test_a_fit_without_a_table_derives_it_and_says_so():
    maps, report = fit(*PAIRS["swimmer-4link"], config=load_transfer_config(None, overrides=SMALL_FIT), progress=False)
    assert report.action_prior["found_by"].startswith("derived from the MuJoCo models")
    assert report.action_prior["open_motors"] == "[2] copy the nearest motor: no source policy to discover them with"
    assert maps.config.action_prior.source_to_target == [0, 1, 1]  # saved with the maps: the checkpoint says what was used
    given = load_transfer_config("swimmer-4link", overrides=[*SMALL_FIT, "selection.criterion=unpaired"])  # realism needs the policy
    maps, report = fit(*PAIRS["swimmer-4link"], config=given, progress=False)
    # ecc-prior learns its action maps: the table's held_blend plays no part (dcc-table applies it: tests/test_synthetic.py)
    assert report.action_prior == {"found_by": "given in the config"} and maps.config.action_prior.source_to_target == [0, 1, 0]


def test_by_default_a_fit_given_the_policy_discovers_the_swimmers_open_joint_per_seed_and_keeps_the_closed_loop_pick():
    """The wiring on small data (what the choice is worth: results/pairing/swimmer-4link-discovery-seed*.json)."""
    import functools

    from morphtransfer.maps import fit_seeds
    from morphtransfer.zoo import load_policy

    config = load_transfer_config(None, overrides=SMALL_FIT)
    source, target_id = PAIRS["swimmer-4link"]
    target = functools.partial(gym.make, target_id, max_episode_steps=50)  # short scoring rollouts
    with pytest.raises(ValueError, match=r"open target motors \[2\].*give fit\(policy=\.\.\.\)"):
        fit(source, target, config=dataclasses.replace(config, action_prior=ActionPriorConfig(open_motors="discover")),
            progress=False)
    policy = load_policy(source)
    fitted = fit_seeds(source, target, config=config, seeds=[0, 1], policy=policy, progress=False)
    for maps, report in fitted:
        found = report.action_prior
        assert found["found_by"].startswith("derived from the MuJoCo models, open motors [2] discovered")
        assert found["candidates"] == 5 and found["scores"][found["chosen"]] == min(found["scores"])
        chosen = open_candidates(derived("swimmer-4link"))[found["chosen"]]
        assert maps.config.action_prior == chosen  # saved with the maps as the table it is
        assert any("open: could copy [0, 1]" in line for line in found["report"])
    assert fitted[0][1].action_prior["scores"] != fitted[1][1].action_prior["scores"]  # each seed's own discovery
    nearest = dataclasses.replace(config, action_prior=ActionPriorConfig(open_motors="nearest"))
    maps, report = fit(source, target, config=nearest, policy=policy, progress=False)
    assert maps.config.action_prior.source_to_target == [0, 1, 1] and "scores" not in report.action_prior


def test_auto_copies_the_nearest_where_discovery_would_need_too_many_members():
    maps, report = fit(*PAIRS["halfcheetah-3leg"], config=load_transfer_config(None, overrides=SMALL_FIT),
                       policy=_ZeroPolicy(6), progress=False)
    assert maps.config.action_prior.source_to_target == load_transfer_config("halfcheetah-3leg").action_prior.source_to_target
    assert report.action_prior["open_motors"] == ("[3, 4, 5] copy the nearest motor: 343 candidates, over auto's 5 "
                                                  "(action_prior.open_motors: discover fits them)")


class _ZeroPolicy:
    """A source policy that is never run (auto decides before any rollout)."""

    def __init__(self, dim: int) -> None:
        self.dim = dim

    def predict(self, obs, deterministic=True):
        return np.zeros((*np.shape(obs)[:-1], self.dim), np.float32), None


def test_robots_that_are_not_mujoco_models_need_a_table():
    no_prior = tiny_config("method=ecc-prior", "action_prior.source_to_target=[]", "action_prior.target_to_source=[]")
    with pytest.raises(ValueError, match="needs an action prior.*not a MuJoCo model"):
        fit(SOURCE_ID, TARGET_ID, config=no_prior, progress=False)


class SwappedMotors(gym.ActionWrapper):
    """A robot made by wrapping a stock env: its two motors trade places before the model sees them."""

    def action(self, action):
        return action[::-1]


def test_a_wrapper_that_changes_the_actions_hides_the_model():
    stock = gym.make("Reacher-v5")
    assert action_changing_wrapper(stock) is None  # TimeLimit, OrderEnforcing, the env checker pass actions through
    assert action_changing_wrapper(gym.wrappers.ClipAction(gym.wrappers.RescaleAction(stock, -2.0, 2.0))) is None
    assert action_changing_wrapper(gym.make("MorphTransfer/Swimmer-v0")) is None  # an observation wrapper
    assert mujoco_model(stock) is stock.unwrapped.model
    swapped = SwappedMotors(stock)
    assert action_changing_wrapper(swapped) == "SwappedMotors" and mujoco_model(swapped) is None
    with pytest.raises(TypeError, match="wrapped by SwappedMotors, which may change its actions"):
        derive_action_prior(stock, swapped)


def test_the_pairing_command_prints_a_table_the_config_reads(capsys):
    import yaml

    from morphtransfer.cli import main

    assert main(["pairing", "swimmer-4link"]) == 0
    out = capsys.readouterr().out
    config = yaml.safe_load(out[out.index("action_prior:"):])
    assert ActionPriorConfig(**config["action_prior"]) == derived("swimmer-4link").prior
    assert SharedStateConfig(**config["shared_state"]) == SharedStateConfig([0, 1, 2, 5, 6, 7], [0, 1, 2, 6, 7, 8])  # the head
    assert "shared_state:  # or shared_state.derive: root\n" in out  # the head's entries are all the root's
    assert main(["pairing", "ant-5leg"]) == 0
    assert "# or shared_state.derive: root+bodies (derive: root gives the first 13)" in capsys.readouterr().out
    assert main(["pairing", "pointmass-linear"]) == 2 and "not a MuJoCo model" in capsys.readouterr().err


def test_candidate_pairings_are_every_signed_pairing_that_uses_every_motor():
    from morphtransfer.pairing import candidate_pairings

    square = candidate_pairings(2, 2)
    assert len(square) == 8 and len({str(c) for c in square}) == 8  # 2 permutations x 4 sign patterns
    swap_mirrored = ActionPriorConfig([1, 0], [1, 0], [-1, 1], [1, -1])  # the synthetic pair with its motor 0 reversed
    assert swap_mirrored in square
    wider = candidate_pairings(2, 3)  # 3 target motors copying 2 source motors, both used: 6 maps x 8 signs
    assert len(wider) == 48 and all(sorted(set(c.source_to_target)) == [0, 1] for c in wider)
    for c in wider:  # each source motor copies the first target motor that copies it, with its sign
        assert [c.source_to_target[i] for i in c.target_to_source] == [0, 1]
        assert [c.source_to_target_signs[i] for i in c.target_to_source] == c.target_to_source_signs
    with pytest.raises(ValueError, match="exceed the limit"):
        candidate_pairings(4, 6)


def test_robots_without_models_and_a_policy_get_a_discovered_pairing():
    """The default path's wiring on small data (whether discovery finds the truth: benchmarks/discover_pairing.py)."""
    from morphtransfer_envs.synthetic import PointMassController

    no_prior = tiny_config("method=ecc-prior", "action_prior.source_to_target=[]", "action_prior.target_to_source=[]")
    maps, report = fit(SOURCE_ID, TARGET_ID, config=no_prior, policy=PointMassController(), progress=False)
    found = report.action_prior
    assert found["found_by"].startswith("discovered") and found["candidates"] == 8 and len(found["scores"]) == 8
    assert found["scores"][found["chosen"]] == min(found["scores"])
    assert maps.config.action_prior.source_to_target == found["source_to_target"]
    # the maps are the chosen candidate's fit, not a second fit: discovery's own choice, scored again, is what it scored
    from morphtransfer.pairing import closed_loop_effect_error

    env = gym.make(TARGET_ID)
    again = closed_loop_effect_error(maps, env, PointMassController(), 5, seed=no_prior.eval.seed + 104_729,
                                     num_envs=no_prior.eval.num_envs, make_env=lambda: gym.make(TARGET_ID))
    assert again == pytest.approx(found["scores"][found["chosen"]], rel=1e-6)
    assert report.selection["chosen"] is not None and report.history  # a full fit report all the same


def test_discovery_finds_the_synthetic_pairs_permutation_and_reversed_motor():
    """The target swaps the motors and reverses its motor 0; discovery must pick exactly that among its neighbours.

    Four candidates (the truth, the truth with motor 0 unreversed, the motors unswapped
    with the truth's signs, and both wrong) on the pair's own config cut to one iteration
    (closed-loop effect errors 0.023 for the truth, 0.109 for the best wrong one).
    benchmarks/discover_pairing.py runs all 8 on the full config over 5 seeds (results/synthetic/discovery.json).
    """
    import functools

    from morphtransfer.pairing import discover_action_prior
    from morphtransfer_envs.synthetic import PointMassController

    torch.set_num_threads(1)
    truth = ActionPriorConfig([1, 0], [1, 0], [-1, 1], [1, -1])
    candidates = [ActionPriorConfig([1, 0], [1, 0]), ActionPriorConfig([0, 1], [0, 1], [1, -1], [1, -1]),
                  truth, ActionPriorConfig([0, 1], [0, 1])]
    target = functools.partial(gym.make, TARGET_ID, action_scale=(-2.0, 0.5))
    config = load_transfer_config("pointmass-linear", overrides=["train.iterations=1"])
    found, _ = discover_action_prior(SOURCE_ID, target, PointMassController(), config=config, seed=0,
                                     candidates=candidates, progress=False)
    assert found.prior == truth, found.scores
    assert sorted(found.scores)[1] > 2 * found.scores[2]  # by a clear margin


@pytest.mark.parametrize("method", ["ecc-prior", "dcc-table", "ecc"])
def test_discovery_fits_its_candidates_with_the_method_it_is_given(method):
    """ecc-prior by default, whatever the config's method (the measured score is for its fits); a method without a table
    is refused before any data is collected."""
    from morphtransfer.pairing import discover_action_prior
    from morphtransfer_envs.synthetic import PointMassController

    candidates = [ActionPriorConfig([1, 0], [1, 0]), ActionPriorConfig([0, 1], [0, 1], [1, 0], [1, 1])]
    config = load_transfer_config("pointmass-linear", overrides=["method=dcc", "data.episodes=2", "train.iterations=1",
                                                                 "train.phase1_steps=10", "train.phase2_steps=10",
                                                                 "inverse_dynamics.steps=10", "train.select_every=10"])
    given = {} if method == "ecc-prior" else {"method": method}
    if method == "ecc":
        with pytest.raises(ValueError, match="a method that uses the table; 'ecc' does not"):
            discover_action_prior(SOURCE_ID, TARGET_ID, PointMassController(), config=config, candidates=candidates, **given)
        return
    found, members = discover_action_prior(SOURCE_ID, TARGET_ID, PointMassController(), config=config, seed=0,
                                           candidates=candidates, episodes=1, progress=False, **given)
    assert [maps.config.method for maps, _ in members] == [method] * 2
    assert [maps.config.action_prior for maps, _ in members] == candidates and found.prior in candidates
