"""The baselines as methods of the one loop: CycleGAN, DCC and the random-maps reference row."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

from morphtransfer import CrossDomainTransferWrapper, TransferMaps, collect, fit, losses
from morphtransfer.methods import LOSS_TERMS, LossOptions, get_method
from tests.helpers import SOURCE_ID, TARGET_ID, spaces, tiny_config


# ---------------------------------------------------------------------------- the new terms, by hand
def test_action_cycle_loss_by_hand():
    a, a_cycled = torch.tensor([[1.0, -1.0]]), torch.tensor([[0.5, -0.5]])  # |.|_1 = 1.0
    u, u_cycled = torch.tensor([[0.0, 0.0, 3.0]]), torch.tensor([[0.0, 1.0, 1.0]])  # |.|_1 = 3.0
    assert losses.action_cycle_loss(a, a_cycled, u, u_cycled).item() == pytest.approx(4.0)
    assert losses.action_cycle_loss(a, a_cycled, u, u_cycled, per_dim=True).item() == pytest.approx(1.0 / 2 + 3.0 / 3)


def test_forward_model_and_dynamics_cycle_losses_by_hand():
    nxt = torch.tensor([[1.0, 2.0], [0.0, 0.0]])
    pred = torch.tensor([[0.0, 2.0], [1.0, -1.0]])  # per-row L1: 1 and 2 -> batch mean 1.5
    assert losses.forward_model_loss(nxt, pred).item() == pytest.approx(1.5)
    assert losses.dynamics_cycle_loss(pred, nxt, per_dim=True).item() == pytest.approx(0.75)
    # one value per member for [members, batch, dim]
    assert losses.dynamics_cycle_loss(torch.stack([pred, nxt]), torch.stack([nxt, nxt])).tolist() == pytest.approx([1.5, 0.0])


def _model(method: str):
    (obs, act), (tobs, tact) = spaces(SOURCE_ID), spaces(TARGET_ID)
    config = tiny_config(f"method={method}")
    torch.manual_seed(0)
    return get_method(method).build(obs.shape[0], act.low, act.high, tobs.shape[0], tact.low, tact.high, config.nets, config.action_prior)


def _batch(m, n: int = 8) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(1)
    x_dim, y_dim = m.G.net[-1].weight.shape[1], m.F.net[-1].weight.shape[1]
    a_dim, u_dim = len(m.inv_X.low), len(m.inv_Y.low)
    return {"x": torch.randn(1, n, x_dim, generator=g), "a": torch.rand(1, n, a_dim, generator=g) * 2 - 1,
            "x_next": torch.randn(1, n, x_dim, generator=g), "y": torch.randn(1, n, y_dim, generator=g),
            "u": torch.rand(1, n, u_dim, generator=g) * 2 - 1, "y_next": torch.randn(1, n, y_dim, generator=g)}


def test_dcc_terms_read_their_equations_and_the_prior_replaces_p():
    m, o = _model("dcc"), LossOptions()
    b = _batch(m)
    x, x_next, p_u, p0_u = m.G(b["y"]), m.G(b["y_next"]), m.P(b["y"], b["u"])[0], m.prior_source_action(b["u"])
    term = lambda name: LOSS_TERMS[name][0](m, b, o).item()  # noqa: E731
    assert term("dynamics_cycle") == pytest.approx(losses.l1(m.T_X(x, p_u), x_next, per_dim=True).item())
    assert term("dynamics_cycle_prior") == pytest.approx(losses.l1(m.T_X(x, p0_u), x_next, per_dim=True).item())
    assert term("dynamics_cycle") != pytest.approx(term("dynamics_cycle_prior"))
    want = ((m.D_X(x) - 1) ** 2).mean() + ((m.D_X(m.T_X(x, p_u)) - 1) ** 2).mean()  # LSGAN, both on source states
    assert term("dcc_adversarial") == pytest.approx(want.item())
    assert LOSS_TERMS["dynamics_cycle"][1] == "dynamics_cycle" and LOSS_TERMS["action_cycle"][1] == "action_cycle"


def test_state_free_action_maps_ignore_the_state():
    m = _model("cyclegan")
    b = _batch(m)
    u1, u2 = m.H(b["x"], b["a"])[0], m.H(torch.zeros_like(b["x"]), b["a"])[0]
    assert torch.equal(u1, u2) and not m.H.uses_state
    assert m.D_A is not None and m.D_U is not None and m.T_X is None
    want = losses.action_cycle_loss(b["a"], m.P(b["y"], u1)[0], b["u"], m.H(b["x"], m.P(b["y"], b["u"])[0])[0], per_dim=True)
    assert LOSS_TERMS["action_cycle"][0](m, b, LossOptions()).item() == pytest.approx(want.item())


# ---------------------------------------------------------------------------- the loop
@pytest.fixture(scope="module")
def data():
    return collect(SOURCE_ID, 40, seed=0, progress=False), collect(TARGET_ID, 40, seed=1, progress=False)


def _params(module: torch.nn.Module) -> list[torch.Tensor]:
    return [p.detach().clone() for p in module.parameters()]


def _same(a: list[torch.Tensor], b: list[torch.Tensor]) -> bool:
    return all(torch.equal(x, y) for x, y in zip(a, b))


def test_dcc_phases_move_only_their_maps(data):
    source, target = data
    init = TransferMaps.build(tiny_config("method=dcc"), spaces(SOURCE_ID), spaces(TARGET_ID), source.normalizer, target.normalizer)
    g0, h0, p0, f0 = (_params(getattr(init.model, n)) for n in "GHPF")
    # the first iteration's state-map phase alone (with the action prior as H and P)
    only_state = fit(source, target, config=tiny_config("method=dcc", "train.phase2_steps=0", "selection.criterion=last"),
                     init=init, progress=False)[0].model
    assert not _same(_params(only_state.G), g0)
    assert _same(_params(only_state.H), h0) and _same(_params(only_state.P), p0) and _same(_params(only_state.F), f0)
    # the action-map phase alone
    only_actions = fit(source, target, config=tiny_config("method=dcc", "train.phase1_steps=0", "selection.criterion=last"),
                       init=init, progress=False)[0].model
    assert _same(_params(only_actions.G), g0)
    assert not _same(_params(only_actions.H), h0) and not _same(_params(only_actions.P), p0)
    assert not any(p.requires_grad for p in only_actions.T_X.parameters())  # pretrained, then frozen


def test_dcc_table_is_dccs_first_phase_with_the_table_as_its_action_maps(data, tmp_path):
    source, target = data
    sets = ("train.iterations=1", "selection.criterion=last")
    table, report = fit(source, target, config=tiny_config("method=dcc-table", *sets), progress=False)
    dcc = fit(source, target, config=tiny_config("method=dcc", "train.phase2_steps=0", *sets), progress=False)[0]
    # the same networks from the same seed, the same first phase: the same state map, and H, P untouched
    assert _same(_params(table.model.G), _params(dcc.model.G))
    assert {r["phase"] for r in report.history if "phase" in r} == {"state map (action prior)"}
    x, a = source.obs[:16], source.actions[:16]
    copied = table.model.prior_target_action(torch.as_tensor(a, dtype=torch.float32))
    expected = np.clip(copied.numpy(), spaces(TARGET_ID)[1].low, spaces(TARGET_ID)[1].high)
    assert np.allclose(table.translate_action(x, a), expected)  # u = H0(a), the table's copy, whatever the state
    assert not np.allclose(dcc.translate_action(x, a), expected)  # dcc acts with its (here untrained) H
    env = CrossDomainTransferWrapper(gym.make(TARGET_ID), table)
    check_env(env, skip_render_check=True)
    table.save(tmp_path / "m.pt")
    assert np.array_equal(TransferMaps.load(tmp_path / "m.pt", gym.make(TARGET_ID)).translate_action(x, a), table.translate_action(x, a))


def test_closed_loop_error_reads_dcc_maps_by_their_forward_model(data):
    """DCC trains no inverse models: its closed-loop score is the source forward model's error on the translated
    transitions, so it moves with T_X and not with the (untrained) inverse model; ECC's is the inverse model's."""
    from morphtransfer.pairing import closed_loop_effect_error
    from morphtransfer_envs.synthetic import PointMassController

    source, target = data
    policy, env = PointMassController(), gym.make(TARGET_ID)
    score = lambda maps: closed_loop_effect_error(maps, env, policy, episodes=2, seed=5)  # noqa: E731
    dcc = fit(source, target, config=tiny_config("method=dcc-table", "train.iterations=1"), progress=False)[0]
    ecc = fit(source, target, config=tiny_config(), progress=False)[0]
    before = {"dcc": score(dcc), "ecc": score(ecc)}
    assert before["dcc"] == score(dcc)  # the same episodes, the same score
    with torch.no_grad():
        for maps in (dcc, ecc):
            for p in maps.model.inv_X.parameters():
                p.add_(0.5)
    assert score(dcc) == before["dcc"] and score(ecc) != before["ecc"]
    with torch.no_grad():
        for p in dcc.model.T_X.parameters():
            p.mul_(0.0)  # T_X(x, a) = 0: the error becomes the mean |G(y_t+1)| in normalised units
    assert score(dcc) != before["dcc"]
    inv_free = TransferMaps.build(tiny_config("method=cyclegan"), spaces(SOURCE_ID), spaces(TARGET_ID), source.normalizer,
                                  target.normalizer)
    with pytest.raises(ValueError, match="neither trained inverse models nor a forward model"):
        score(inv_free)


def test_dcc_pretrains_a_forward_model_that_predicts_the_source(data):
    source, _ = data
    maps, report = fit(source, data[1], config=tiny_config("method=dcc", "inverse_dynamics.steps=600"), progress=False)
    history = report.inverse_dynamics["source forward model"]["history"]
    assert history[-1]["loss"] < 0.5 * history[0]["loss"]
    assert "source" not in report.inverse_dynamics  # DCC has no inverse models to train


def test_random_is_the_untrained_maps(data):
    source, target = data
    config = tiny_config("method=random", "seed=3")
    maps, report = fit(source, target, config=config, progress=False)
    torch.manual_seed(3)
    fresh = TransferMaps.build(config, spaces(SOURCE_ID), spaces(TARGET_ID), source.normalizer, target.normalizer)
    y = target.obs[:16]
    assert np.array_equal(maps.translate_observation(y), fresh.translate_observation(y))
    assert report.history == [] and report.selection["chosen"] is None


@pytest.mark.parametrize("method", ["cyclegan", "dcc"])
def test_baselines_act_through_the_wrapper_and_reload(method, data, tmp_path):
    source, target = data
    maps, _ = fit(source, target, config=tiny_config(f"method={method}"), progress=False)
    env = CrossDomainTransferWrapper(gym.make(TARGET_ID), maps)
    check_env(env, skip_render_check=True)
    maps.save(tmp_path / "m.pt")
    again = TransferMaps.load(tmp_path / "m.pt", gym.make(TARGET_ID))
    x, a = source.obs[:16], source.actions[:16]
    assert np.array_equal(again.translate_action(x, a), maps.translate_action(x, a))
    assert np.array_equal(again.translate_observation(target.obs[:16]), maps.translate_observation(target.obs[:16]))


def test_weighted_loss_gives_the_adversarial_terms_their_own_batch():
    from morphtransfer.config import LossWeights
    from morphtransfer.methods import ADVERSARIAL_TERMS, weighted_loss

    m, o = _model("ecc-prior"), LossOptions(effect="l1")  # deterministic: no term samples
    b, other = _batch(m), {k: v + 1.0 for k, v in _batch(m).items()}
    phase = get_method("ecc-prior").phases[-1]
    _, parts = weighted_loss(phase, m, b, LossWeights(), o, adversarial_batch=other)
    _, alone = weighted_loss(phase, m, b, LossWeights(), o)
    for name in phase.terms:
        want = LOSS_TERMS[name][0](m, other if name in ADVERSARIAL_TERMS else b, o)
        assert parts[name].item() == pytest.approx(want.item()), name
    assert parts["adversarial"].item() != pytest.approx(alone["adversarial"].item())
    assert parts["effect_FH"].item() == pytest.approx(alone["effect_FH"].item())
