"""The one training loop every method runs: inverse dynamics, then Algorithm 2.

K seeds (members) train at once: the networks carry a leading member axis
(:mod:`morphtransfer.nets`), each member has its own data, initialisation, sampling
stream and noise stream, and the loss is the sum of the members' losses, so each
member's gradients are its own (Adam is elementwise: a member's updates are what they
would be alone). A member's run therefore does not depend on which others ran with it,
up to the rounding of batched kernels.

The hot loop never calls ``.item()``: losses are stacked as tensors and read once
every ``log_every`` steps, which is also when non-finite losses are caught.
"""

from __future__ import annotations

import contextlib
import copy
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from tqdm.auto import tqdm

from morphtransfer import losses
from morphtransfer.config import RANK_SUM_CRITERIA, REALISM_CRITERIA, InverseDynamicsConfig, TransferConfig
from morphtransfer.data import DatasetError, Normalizer, Transitions
from morphtransfer.methods import LOSS_TERMS, NOISE, Batch, LossOptions, Method, TransferModel, discriminators_loss, weighted_loss
from morphtransfer.nets import ForwardModel, InverseDynamics, MemberLinear

#: Held-out transitions used by the unpaired selection criterion (a fixed subset).
MAX_HOLDOUT = 20_000


class TrainingDivergedError(RuntimeError):
    """A loss became NaN or infinite; the model was restored to its last finite state.

    :func:`morphtransfer.fit` sets ``maps`` to the maps so restored.
    """

    maps = None


@dataclass
class FitReport:
    """What a fit did for one member (seed): logged losses, selection, throughput."""

    history: list[dict] = field(default_factory=list)
    selection: dict = field(default_factory=dict)
    throughput: list[dict] = field(default_factory=list)
    inverse_dynamics: dict = field(default_factory=dict)
    action_prior: dict = field(default_factory=dict)  #: the pairing a method with a prior used, and how it was found
    shared_state: dict = field(default_factory=dict)  #: the state entries the maps copied (config.shared_state), and how they were found
    rounds: list[dict] = field(default_factory=list)  #: the policy-data rounds after the fit (config.rounds), one record each
    #: per criterion of ``selection.record``: the one-member state dict of the checkpoint it would have chosen
    #: (its score and place are in ``selection["recorded_best"]``). Not written with the report; read it as maps
    #: with :func:`morphtransfer.maps.recorded_choice`.
    recorded_states: dict[str, dict[str, torch.Tensor]] = field(default_factory=dict, repr=False)
    #: an ensemble's fit (``config.ensemble``): each member's own report (this one then holds the shared throughput)
    members: list[FitReport] = field(default_factory=list)


class MemberSampler:
    """Batches ``[members, batch, dim]``: member k's rows drawn from its own data with its own generator.

    The data stays raw and is normalised a batch at a time (``scale``: key -> each member's
    normaliser), the same float32 arithmetic as normalising it all up front, without a
    normalised copy: one member reads the datasets' own arrays, several read one padded copy.
    """

    def __init__(self, data: Sequence[dict[str, torch.Tensor]], batch_size: int, generators: Sequence[torch.Generator],
                 scale: dict[str, Sequence[Normalizer]] | None = None):
        self.sizes = [len(next(iter(d.values()))) for d in data]
        n = max(self.sizes)
        dtype = torch.get_default_dtype()  # float32 unless a caller (a test of rounding) asks for more

        def padded(t: torch.Tensor) -> torch.Tensor:
            return t if len(t) == n else torch.cat([t, t.new_zeros((n - len(t), *t.shape[1:]))])

        # One tensor per key with the member first: a batch is one gather; padding is never drawn.
        self.data = {key: (data[0][key].unsqueeze(0) if len(data) == 1 else torch.stack([padded(d[key]) for d in data])).to(dtype)
                     for key in data[0]}
        self.scale = {key: tuple(torch.stack([torch.as_tensor(getattr(nm, part)) for nm in norms]).unsqueeze(1).to(dtype)
                                 for part in ("mean", "std")) for key, norms in (scale or {}).items()}
        self.rows = torch.arange(len(data)).unsqueeze(1)
        self.batch_size, self.generators = batch_size, generators

    def indices(self) -> torch.Tensor:
        return torch.stack([torch.randint(0, n, (self.batch_size,), generator=g) for n, g in zip(self.sizes, self.generators)])

    def __call__(self) -> dict[str, torch.Tensor]:
        idx = self.indices()
        batch = {key: value[self.rows, idx] for key, value in self.data.items()}
        for key, (mean, std) in self.scale.items():
            batch[key] = (batch[key] - mean) / std
        return batch


def _noise(shape: tuple[int, ...], generators: Sequence[torch.Generator]) -> torch.Tensor:
    """Standard normal noise ``[members, *shape]``, member k's from its own generator."""
    return torch.stack([torch.randn(shape, generator=g) for g in generators])


def _check_finite(source: Transitions, target: Transitions) -> None:
    for role, data in (("source", source), ("target", target)):
        for name in ("obs", "actions", "next_obs"):
            if not np.isfinite(getattr(data, name)).all():
                raise DatasetError(f"{role} data has NaN or infinite values in {name!r}")


def raw_tensors(data: Transitions, keys: tuple[str, str, str] = ("x", "a", "x_next")) -> dict[str, torch.Tensor]:
    """The dataset's own float32 arrays as tensors (no copy where they are float32 already)."""
    as_t = lambda a: torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))  # noqa: E731
    return dict(zip(keys, (as_t(data.obs), as_t(data.actions), as_t(data.next_obs))))


def domain_tensors(source: Transitions, target: Transitions) -> tuple[dict[str, torch.Tensor], dict[str, torch.Tensor]]:
    """Normalised tensors, source keyed x/a/x_next and target keyed y/u/y_next (for held-out data)."""
    _check_finite(source, target)
    dtype = torch.get_default_dtype()  # float32 unless a caller (a test of rounding) asks for more
    sx = {k: v.to(dtype) for k, v in source.as_tensors().items()}
    ty = {k: v.to(dtype) for k, v in target.as_tensors().items()}
    return sx, {"y": ty["x"], "u": ty["a"], "y_next": ty["x_next"]}


def check_members_differ_only_in_seed_and_prior(configs: Sequence[TransferConfig]) -> None:
    """Raise ``ValueError`` naming the settings in which the members' configs differ, beyond seed and action prior."""
    rest = [{k: v for k, v in c.__dict__.items() if k not in ("seed", "action_prior")} for c in configs]
    differing = sorted({k for r in rest[1:] for k in r if r[k] != rest[0][k]})
    if differing:
        raise ValueError(f"the members of one fit may differ only in seed and action_prior; these differ: {differing}")


def train_inverse_dynamics(
    model: InverseDynamics, data: Sequence[dict[str, torch.Tensor]], cfg: InverseDynamicsConfig, seeds: Sequence[int], name: str,
    noise: Sequence[torch.Generator] | None = None, progress: bool = True, log_every: int = 500,
    scale: dict[str, Sequence[Normalizer]] | None = None, fused_adam: bool = False,
) -> list[dict]:
    """Fit T^inv with the reparameterised L1 objective (Eq. 8-9), then freeze it.

    Member k samples its data (keys x, a, x_next; ``scale`` normalises keys per batch,
    see :class:`MemberSampler`) with a generator seeded ``seeds[k]`` and its noise from ``noise[k]``; ``noise=None`` trains on the mean alone (the
    public code's deterministic inverse model; its std is unused). Returns each
    member's history and throughput.
    """
    action_dim = len(model.low)

    def loss(b: dict[str, torch.Tensor]) -> torch.Tensor:
        mean, std = model(b["x"], b["x_next"])
        eps = torch.zeros_like(mean) if noise is None else _noise((cfg.batch_size, action_dim), noise)
        return losses.inverse_dynamics_loss(b["a"], mean, std, noise=eps)  # one value per member

    return _pretrain(model, loss, data, cfg, seeds, f"inverse dynamics {name}", progress, log_every, scale, fused_adam)


def train_forward_model(
    model: ForwardModel, data: Sequence[dict[str, torch.Tensor]], cfg: InverseDynamicsConfig, seeds: Sequence[int],
    progress: bool = True, log_every: int = 500, scale: dict[str, Sequence[Normalizer]] | None = None,
    fused_adam: bool = False, per_dim: bool = True,
) -> list[dict]:
    """Fit the source's forward model T_X(x, a) -> x' with L1 (DCC), on the inverse models' schedule, then freeze it.

    Member k samples with a generator seeded ``seeds[k] + 3`` (the inverse models use ``seeds[k]`` and ``+ 1``).
    """

    def loss(b: dict[str, torch.Tensor]) -> torch.Tensor:
        return losses.forward_model_loss(b["x_next"], model(b["x"], b["a"]), per_dim)

    return _pretrain(model, loss, data, cfg, [s + 3 for s in seeds], "forward model source", progress, log_every, scale, fused_adam)


def _pretrain(model: InverseDynamics | ForwardModel, loss: Callable[[dict[str, torch.Tensor]], torch.Tensor],
              data: Sequence[dict[str, torch.Tensor]], cfg: InverseDynamicsConfig, seeds: Sequence[int], name: str,
              progress: bool, log_every: int, scale: dict[str, Sequence[Normalizer]] | None, fused_adam: bool) -> list[dict]:
    """Minimise ``loss(batch)`` (one value per member) on ``cfg``'s schedule, then freeze ``model``.

    A model that was trained and frozen before (a fit from ``init`` maps) trains on from where it is.
    """
    model.requires_grad_(True).train()
    sample = MemberSampler(data, cfg.batch_size, [torch.Generator().manual_seed(s) for s in seeds], scale)
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr, fused=fused_adam or None)
    milestones = [int(f * cfg.steps) for f in cfg.lr_halve_at]
    schedule = torch.optim.lr_scheduler.MultiStepLR(opt, milestones=milestones, gamma=0.5)
    bar = tqdm(range(cfg.steps), desc=name, disable=not progress, dynamic_ncols=True)
    pending: list[torch.Tensor] = []
    history: list[list[dict]] = [[] for _ in seeds]
    start = time.perf_counter()
    for step in bar:
        value = loss(sample())
        opt.zero_grad(set_to_none=True)
        value.sum().backward()
        opt.step()
        schedule.step()
        pending.append(value.detach())
        if (step + 1) % log_every == 0 or step + 1 == cfg.steps:
            values = torch.stack(pending).mean(dim=0).tolist()
            pending.clear()
            for k, v in enumerate(values):
                if not math.isfinite(v):
                    raise TrainingDivergedError(f"{name}: loss of seed {seeds[k]} became {v} at step {step + 1}")
                history[k].append({"step": step + 1, "loss": v})
            bar.set_postfix(loss=" ".join(f"{v:.3f}" for v in values))
    elapsed = time.perf_counter() - start
    model.freeze()
    rate = cfg.steps / max(elapsed, 1e-9)
    if progress:
        print(f"{name}: {rate:.0f} grad steps/s, {rate * cfg.batch_size * len(seeds):.0f} transitions/s")
    return [{"history": h, "grad_steps_per_s": rate, "members": len(seeds)} for h in history]


class ParameterAverage:
    """An exponential moving average of parameters: ``avg <- decay * avg + (1 - decay) * param`` at each :meth:`update`.

    Elementwise, so the members of a batched model are averaged each on its own.
    :meth:`swapped_in` puts the average into the parameters for a while (to score or
    snapshot the averaged model) and puts the trained values back afterwards.
    """

    def __init__(self, params: Sequence[torch.nn.Parameter], decay: float):
        if not 0.0 <= decay < 1.0:
            raise ValueError(f"decay must satisfy 0 <= decay < 1, got {decay!r}")
        self.params, self.decay = list(params), decay
        self.average = [p.detach().clone() for p in self.params]

    @torch.no_grad()
    def update(self) -> None:
        torch._foreach_lerp_(self.average, [p.detach() for p in self.params], 1.0 - self.decay)

    @contextlib.contextmanager
    def swapped_in(self):
        trained = [p.detach().clone() for p in self.params]
        with torch.no_grad():
            for p, a in zip(self.params, self.average):
                p.copy_(a)
        try:
            yield
        finally:
            with torch.no_grad():
                for p, t in zip(self.params, trained):
                    p.copy_(t)


def unpaired_criterion(model: TransferModel, method: Method, batch: Batch, options: LossOptions) -> float:
    """Reward-free selection score of a one-member model (lower is better): held-out cycle + effect losses."""
    was_training = model.training
    model.eval()
    with torch.no_grad():
        score = sum(LOSS_TERMS[name][0](model, batch, options) for name in method.selection_terms)
    model.train(was_training)
    return float(score)


def rank_sum(*scores: Sequence[float]) -> np.ndarray:
    """The sum of each score's ranks over the same candidates (1 the lowest; ties share their mean rank; a score that is
    not a number ranks last): scores on different scales weighed alike, lower is better."""
    from scipy.stats import rankdata

    return np.sum([rankdata(np.where(np.isfinite(s), s, np.inf)) for s in np.asarray(scores, dtype=float)], axis=0)


def _member_rows(model: TransferModel) -> list[str]:
    """State-dict keys whose first axis is the member."""
    return [f"{name}.{p}" for name, layer in model.named_modules() if isinstance(layer, MemberLinear) for p in ("weight", "bias")]


def selection_summary(criterion: str, best: Mapping[str, Any], seed: int) -> dict[str, Any]:
    """What a fit reports of its selection by ``criterion``: ``best`` is ``{"score", "at"}`` of its best checkpoint."""
    scored = best["at"] is not None  # a fit with no selecting phase (the untrained maps) scores no checkpoint
    out = {"criterion": criterion, "uses_target_reward": criterion == "target-return" and scored, "best_score": best["score"] if scored else None,
           "chosen": best["at"], "seed": seed}
    if not scored:
        return out
    if criterion in RANK_SUM_CRITERIA:  # a rank within this fit: its parts' scores compare with other fits'
        out["parts"] = best["parts"]
    if criterion == "target-return":
        out["best_target_return"] = -best["score"]  # scores are negated returns
    elif criterion in REALISM_CRITERIA:
        out["best_realism"] = best["score"]
    return out


def fit_maps(
    model: TransferModel,
    method: Method,
    configs: Sequence[TransferConfig],
    sources: Sequence[Transitions],
    targets: Sequence[Transitions],
    source_holdouts: Sequence[Transitions] | None = None,
    target_holdouts: Sequence[Transitions] | None = None,
    scorers: Mapping[str, Callable[[int, TransferModel], float]] | None = None,
    progress: bool = True,
) -> list[FitReport]:
    """Train the inverse-dynamics models, then the maps with ``method``'s phases, for every member.

    Args:
        model: the networks (freshly built), one member per config.
        method: which terms each phase uses.
        configs: the members' configurations; they differ in ``seed`` alone.
        sources, targets: each member's training data of each domain.
        source_holdouts, target_holdouts: each member's held-out data for the unpaired criterion.
        scorers: the rollout scores (``"realism"``, ``"realism-nearest"``, ``"effect-realism"``, ``"closed-loop"``,
            ``"target-return"``) that ``selection.computed`` names, each ``(member, one-member
            model) -> score``, lower is better (``"target-return"``: the negated mean
            return of the transferred policy, an oracle that reads rewards).
        progress: show progress bars and print throughput.

    Returns:
        One :class:`FitReport` per member; ``model`` ends holding each member's selected parameters.
    """
    config = configs[0]
    check_members_differ_only_in_seed_and_prior(configs)
    if model.members != len(configs):
        raise ValueError(f"the model has {model.members} members but {len(configs)} configs were given")
    seeds = [c.seed for c in configs]
    train, selection = config.train, config.selection
    # Choice fields were checked when the config was built (morphtransfer.config); these depend on the call.
    scorers = dict(scorers or {})
    needs = {"target-return": "a source policy and the target env", "realism": "a source policy and both envs",
             "realism-nearest": "a source policy and both envs", "effect-realism": "a source policy and both envs",
             "closed-loop": "a source policy and the target env"}
    for name in selection.computed:
        if name in needs and name not in scorers:
            raise ValueError(f"selection criterion {name!r} needs {needs[name]}")
    holdouts_given = source_holdouts is not None and target_holdouts is not None and all(map(len, [*source_holdouts, *target_holdouts]))
    if "unpaired" in selection.scored and not holdouts_given:
        raise ValueError("selection criterion 'unpaired' needs held-out data (data.holdout_fraction > 0)")
    if train.threads:
        torch.set_num_threads(train.threads)
    reports = [FitReport() for _ in configs]
    for s, t in zip(sources, targets):
        _check_finite(s, t)
    sx = [raw_tensors(s) for s in sources]
    ty = [raw_tensors(t, ("y", "u", "y_next")) for t in targets]
    source_norms, target_norms = [s.normalizer for s in sources], [t.normalizer for t in targets]

    options = LossOptions(adversarial=train.adversarial_loss, per_dim=train.loss_reduction == "mean", effect=method.effect_loss_of(train.effect_loss))
    # Each member's noise stream: what torch's global stream would be after torch.manual_seed(seed).
    noise = [torch.Generator().manual_seed(s) for s in seeds]
    inverse_noise = None if options.deterministic_inverse else noise
    state_keys = {"x": source_norms, "x_next": source_norms}
    target_data = [{"x": t["y"], "a": t["u"], "x_next": t["y_next"]} for t in ty]
    if method.inverse_models:
        for k, r in enumerate(train_inverse_dynamics(model.inv_X, sx, config.inverse_dynamics, seeds, "source", inverse_noise, progress,
                                                     scale=state_keys, fused_adam=train.fused_adam)):
            reports[k].inverse_dynamics["source"] = r
        for k, r in enumerate(train_inverse_dynamics(model.inv_Y, target_data, config.inverse_dynamics, [s + 1 for s in seeds], "target",
                                                     inverse_noise, progress, scale={"x": target_norms, "x_next": target_norms},
                                                     fused_adam=train.fused_adam)):
            reports[k].inverse_dynamics["target"] = r
    if method.forward_model:
        assert model.T_X is not None
        for k, r in enumerate(train_forward_model(model.T_X, sx, config.inverse_dynamics, seeds, progress, scale=state_keys,
                                                  fused_adam=train.fused_adam, per_dim=options.per_dim)):
            reports[k].inverse_dynamics["source forward model"] = r

    holdouts: list[Batch] = []
    if holdouts_given:
        assert source_holdouts is not None and target_holdouts is not None
        for sh, th in zip(source_holdouts, target_holdouts):
            hx, hy = domain_tensors(sh, th)
            n = min(len(sh), len(th), MAX_HOLDOUT)
            holdouts.append({k: v[:n].unsqueeze(0) for k, v in {**hx, **hy}.items()})

    generators = [torch.Generator().manual_seed(s + 2) for s in seeds]
    sample_x = MemberSampler(sx, train.batch_size, generators, state_keys)
    sample_y = MemberSampler(ty, train.batch_size, generators, {"y": target_norms, "y_next": target_norms})
    # The adversarial terms' own batches of random-action transitions, where rounds added policy data (own streams).
    sample_adversarial = None
    if train.adversarial_data == "random" and any(d.added_episodes.any() for d in [*sources, *targets]):
        random_rows = lambda tensors, data: {k: v[torch.from_numpy(~data.added_episodes)] for k, v in tensors.items()}  # noqa: E731
        adversarial_generators = [torch.Generator().manual_seed(s + 5) for s in seeds]
        x_random = MemberSampler([random_rows(t, d) for t, d in zip(sx, sources)], train.batch_size, adversarial_generators, state_keys)
        y_random = MemberSampler([random_rows(t, d) for t, d in zip(ty, targets)], train.batch_size, adversarial_generators,
                                 {"y": target_norms, "y_next": target_norms})
        sample_adversarial = lambda: {**x_random(), **y_random()}  # noqa: E731
    del sx, ty, target_data  # the samplers hold what training reads
    opt_maps = torch.optim.Adam(
        [{"params": model.state_map_parameters()}, {"params": model.action_map_parameters()}],
        lr=train.lr_maps, betas=tuple(train.adam_betas), fused=train.fused_adam or None,
    )
    opt_disc = torch.optim.Adam(model.discriminator_parameters(), lr=train.lr_discriminators, betas=tuple(train.adam_betas),
                                fused=train.fused_adam or None)
    action_dims = {"source": len(model.inv_X.low), "target": len(model.inv_Y.low)}

    rows = _member_rows(model)
    # every scored criterion keeps its own best checkpoint: the chosen one is loaded at the end, the recorded ones
    # are handed back (FitReport.recorded_states), so that one fit answers for every criterion it scored
    best_states = {name: copy.deepcopy(model.state_dict()) for name in selection.scored}
    bests = {name: [{"score": math.inf, "at": None} for _ in seeds] for name in selection.scored}
    best_state, best = best_states[selection.criterion], bests[selection.criterion]
    # a rank sum chooses once every checkpoint is scored, so it keeps every checkpoint's member rows
    ranked = [name for name in selection.scored if name in RANK_SUM_CRITERIA]
    kept: list[list[dict[str, torch.Tensor]]] = [[] for _ in seeds]
    last_good = copy.deepcopy(model.state_dict())
    global_step = 0

    def member_noise(terms: Sequence[str], rows: int, k: int | None = None) -> Batch:
        """The sampling terms' noise for ``rows`` transitions, drawn in term order (from member k's generator alone, if given)."""
        if options.deterministic_inverse:
            return {}
        gens = noise if k is None else [noise[k]]
        return {f"noise:{t}": _noise((rows, action_dims[NOISE[t]]), gens) for t in terms if t in NOISE}

    def score_of(name: str, k: int, member: TransferModel) -> float:
        if name == "unpaired":
            h = holdouts[k]
            batch = {**h, **member_noise(method.selection_terms, h["x"].shape[1], k)}
            return unpaired_criterion(member, method, batch, options)
        if name == "last":
            return -float(global_step)  # the latest is always the best
        return float(scorers[name](k, member))

    def consider(where: str) -> None:
        state = None
        for k in range(len(seeds)):
            member = model if len(seeds) == 1 else model.member(k)
            scores = {name: score_of(name, k, member) for name in selection.computed}
            score = scores.get(selection.criterion)  # a rank sum's is known at the end
            record: dict[str, Any] = {"step": global_step, "where": where, "selection_score": score}
            if selection.record or ranked:
                record["scores"] = scores
            reports[k].history.append(record)
            if ranked:
                state = state or model.state_dict()
                kept[k].append({key: state[key][k].clone() for key in rows})
            for name in selection.scored:
                value = scores.get(name, math.inf)
                if value < bests[name][k]["score"]:
                    bests[name][k] = {"score": value, "at": {"step": global_step, "where": where}}
                    state = state or model.state_dict()
                    for key in rows:  # the other entries (action boxes, prior indices) never change
                        best_states[name][key][k] = state[key][k]

    held = {"state_maps": model.state_map_parameters(), "action_maps": model.action_map_parameters()}
    average: ParameterAverage | None = None  # of the maps over the selecting phase (train.ema_decay)
    for iteration in range(train.iterations):
        for phase_index, phase in enumerate(method.phases):
            if (phase.first_iteration_only and iteration > 0) or (phase.after_first_iteration and iteration == 0):
                continue
            frozen = [p for group, params in held.items() if group not in phase.trains for p in params]
            steps = int(getattr(train, phase.steps))
            selects = phase_index == len(method.phases) - 1  # after the maps of actions are trained
            label = f"iter {iteration + 1}/{train.iterations} {phase.name}"
            scale = float(getattr(train, phase.state_lr_scale)) if phase.state_lr_scale else 1.0
            opt_maps.param_groups[0]["lr"] = train.lr_maps * scale  # group 0: F and G
            if selects and train.ema_decay:  # averaged from where the phase starts
                average = ParameterAverage(model.state_map_parameters() + model.action_map_parameters(), train.ema_decay)
            bar = tqdm(total=steps, desc=label, disable=not progress, dynamic_ncols=True)
            pending: list[torch.Tensor] = []
            start = time.perf_counter()
            for step in range(steps):
                batch = {**sample_x(), **sample_y()}
                adversarial_batch = sample_adversarial() if sample_adversarial is not None and phase.adversarial else None
                if phase.adversarial:
                    d_loss = discriminators_loss(phase.adversarial, model, adversarial_batch or batch, options)
                    opt_disc.zero_grad(set_to_none=True)
                    d_loss.sum().backward()
                    opt_disc.step()
                batch.update(member_noise(phase.terms, train.batch_size))
                loss, parts = weighted_loss(phase, model, batch, train.weights, options, adversarial_batch)
                opt_maps.zero_grad(set_to_none=True)
                loss.sum().backward()
                for p in frozen:  # held maps: no update and no change to their Adam moments
                    p.grad = None
                opt_maps.step()
                if average is not None and selects:
                    average.update()
                pending.append(torch.stack([loss.detach(), *(p.detach() for p in parts.values())]))  # [terms + 1, members]
                global_step += 1
                last = step + 1 == steps
                if (step + 1) % train.log_every == 0 or last:
                    values = torch.stack(pending).mean(dim=0)  # the one host sync per log period
                    bar.update(len(pending))
                    pending.clear()
                    names = ["total", *parts]
                    if not torch.isfinite(values).all():
                        model.load_state_dict(last_good)
                        bad = [seeds[k] for k in range(len(seeds)) if not torch.isfinite(values[:, k]).all()]
                        raise TrainingDivergedError(
                            f"non-finite loss {dict(zip(names, values[:, 0].tolist()))} at {label}, step {step + 1}, seed(s) {bad}; "
                            "the maps were restored to their last finite state and nothing saved was touched"
                        )
                    last_good = copy.deepcopy(model.state_dict())
                    for k, member_values in enumerate(values.T.tolist()):
                        record = {"step": global_step, "iteration": iteration + 1, "phase": phase.name}
                        record.update(dict(zip(names, member_values)))
                        reports[k].history.append(record)
                    bar.set_postfix({n: f"{v:.3g}" for n, v in zip(names, values[:, 0].tolist())})
                if selects and ((step + 1) % train.select_every == 0 or last):
                    if average is not None:
                        with average.swapped_in():  # the averaged maps are scored and kept
                            consider(label)
                    else:
                        consider(label)
            bar.close()
            elapsed = time.perf_counter() - start
            rate = steps / max(elapsed, 1e-9)
            throughput = {"phase": label, "grad_steps_per_s": rate, "transitions_per_s": rate * train.batch_size * 2 * len(seeds),
                          "members": len(seeds)}
            for report in reports:
                report.throughput.append(dict(throughput))
            if progress:
                print(f"{label}: {rate:.0f} grad steps/s, {throughput['transitions_per_s']:.0f} transitions/s ({len(seeds)} seed(s))")

    for name in ranked:
        parts = RANK_SUM_CRITERIA[name]
        for k in range(len(seeds)):
            checkpoints = [r for r in reports[k].history if "where" in r]
            if not checkpoints:
                continue
            sums = rank_sum(*([c["scores"][p] for c in checkpoints] for p in parts))
            i = int(np.argmin(sums))
            bests[name][k] = {"score": float(sums[i]), "at": {"step": checkpoints[i]["step"], "where": checkpoints[i]["where"]},
                              "parts": {p: checkpoints[i]["scores"][p] for p in parts}}
            for key in rows:
                best_states[name][key][k] = kept[k][i][key]
            for c, value in zip(checkpoints, sums):
                c["scores"][name] = float(value)
                if name == selection.criterion:
                    c["selection_score"] = float(value)
    recorded = [name for name in selection.record if name != selection.criterion]
    if recorded:
        final = copy.deepcopy(model.state_dict())
        for name in recorded:  # with no checkpoint to choose from (no selecting phase), the maps as they end
            model.load_state_dict(best_states[name] if any(b["at"] is not None for b in bests[name]) else final)
            for k in range(len(seeds)):
                member = model if len(seeds) == 1 else model.member(k)
                reports[k].recorded_states[name] = copy.deepcopy(member.state_dict())
        model.load_state_dict(final)
    # "last" keeps the model as it ends, unless it is averaged: then the last checkpoint's average
    if (selection.criterion != "last" or average is not None) and any(b["at"] is not None for b in best):
        model.load_state_dict(best_state)
    for k, report in enumerate(reports):
        report.selection = selection_summary(selection.criterion, bests[selection.criterion][k], seeds[k])
        if selection.record:  # scored into the history only; "target-return" there read target rewards but chose nothing
            report.selection["recorded"] = list(selection.record)
            report.selection["recorded_best"] = {name: selection_summary(name, bests[name][k], seeds[k]) for name in recorded}
        if average is not None:
            report.selection["ema_decay"] = train.ema_decay
    return reports
