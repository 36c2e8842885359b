"""The one training loop every method runs: inverse dynamics, then Algorithm 2.

The hot loop never calls ``.item()``: losses are stacked as tensors and read once
every ``log_every`` steps, which is also when non-finite losses are caught.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import torch
from tqdm.auto import tqdm

from morphtransfer import losses
from morphtransfer.config import InverseDynamicsConfig, TransferConfig
from morphtransfer.data import DatasetError, Transitions
from morphtransfer.methods import LOSS_TERMS, Batch, LossOptions, Method, TransferModel, discriminator_loss, weighted_loss
from morphtransfer.nets import InverseDynamics

#: Held-out transitions used by the unpaired selection criterion (a fixed subset).
MAX_HOLDOUT = 20_000


class TrainingDivergedError(RuntimeError):
    """A loss became NaN or infinite; the model was restored to its last finite state.

    :func:`morphtransfer.fit` sets ``maps`` to the maps so restored.
    """

    maps = None


@dataclass
class FitReport:
    """What a fit did: logged losses, selection, throughput."""

    history: list[dict] = field(default_factory=list)
    selection: dict = field(default_factory=dict)
    throughput: list[dict] = field(default_factory=list)
    inverse_dynamics: dict = field(default_factory=dict)


def _sampler(tensors: dict[str, torch.Tensor], batch_size: int, generator: torch.Generator) -> Callable[[], dict[str, torch.Tensor]]:
    n = next(iter(tensors.values())).shape[0]

    def sample() -> dict[str, torch.Tensor]:
        idx = torch.randint(0, n, (batch_size,), generator=generator)
        return {k: v[idx] for k, v in tensors.items()}

    return sample


def domain_tensors(source: Transitions, target: Transitions) -> tuple[dict[str, torch.Tensor], dict[str, torch.Tensor]]:
    """Normalised tensors, source keyed x/a/x_next and target keyed y/u/y_next."""
    for role, data in (("source", source), ("target", target)):
        for name in ("obs", "actions", "next_obs"):
            if not torch.isfinite(torch.as_tensor(getattr(data, name))).all():
                raise DatasetError(f"{role} data has NaN or infinite values in {name!r}")
    sx = source.as_tensors()
    ty = target.as_tensors()
    return sx, {"y": ty["x"], "u": ty["a"], "y_next": ty["x_next"]}


def train_inverse_dynamics(
    model: InverseDynamics, data: dict[str, torch.Tensor], cfg: InverseDynamicsConfig, seed: int, name: str, progress: bool = True,
    log_every: int = 500, deterministic: bool = False,
) -> dict:
    """Fit T^inv with the reparameterised L1 objective (Eq. 8-9), then freeze it.

    ``deterministic``: L1 on the mean alone (the public code's inverse model; its std is unused).
    """
    generator = torch.Generator().manual_seed(seed)
    sample = _sampler(data, cfg.batch_size, generator)
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    milestones = [int(f * cfg.steps) for f in cfg.lr_halve_at]
    schedule = torch.optim.lr_scheduler.MultiStepLR(opt, milestones=milestones, gamma=0.5)
    bar = tqdm(range(cfg.steps), desc=f"inverse dynamics {name}", disable=not progress, dynamic_ncols=True)
    pending: list[torch.Tensor] = []
    history = []
    start = time.perf_counter()
    for step in bar:
        b = sample()
        mean, std = model(b["x"], b["x_next"])
        loss = losses.inverse_dynamics_loss(b["a"], mean, std, noise=torch.zeros_like(mean) if deterministic else None)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        schedule.step()
        pending.append(loss.detach())
        if (step + 1) % log_every == 0 or step + 1 == cfg.steps:
            value = torch.stack(pending).mean().item()
            pending.clear()
            if not math.isfinite(value):
                raise TrainingDivergedError(f"inverse dynamics {name}: loss became {value} at step {step + 1}")
            history.append({"step": step + 1, "loss": value})
            bar.set_postfix(loss=f"{value:.3f}")
    elapsed = time.perf_counter() - start
    model.freeze()
    rate = cfg.steps / max(elapsed, 1e-9)
    if progress:
        print(f"inverse dynamics {name}: {rate:.0f} grad steps/s, {rate * cfg.batch_size:.0f} transitions/s")
    return {"history": history, "grad_steps_per_s": rate}


def unpaired_criterion(model: TransferModel, method: Method, batch: Batch, options: LossOptions) -> float:
    """Reward-free selection score (lower is better): held-out cycle + effect losses."""
    was_training = model.training
    model.eval()
    with torch.no_grad():
        score = sum(LOSS_TERMS[name][0](model, batch, options) for name in method.selection_terms)
    model.train(was_training)
    return float(score)


def fit_maps(
    model: TransferModel,
    method: Method,
    config: TransferConfig,
    source: Transitions,
    target: Transitions,
    source_holdout: Transitions | None = None,
    target_holdout: Transitions | None = None,
    target_return: Callable[[TransferModel], float] | None = None,
    progress: bool = True,
) -> FitReport:
    """Train the inverse-dynamics models, then the maps with ``method``'s phases.

    Args:
        model: the networks (freshly built).
        method: which terms each phase uses.
        config: the run's configuration.
        source, target: training data of each domain.
        source_holdout, target_holdout: held-out data for the unpaired criterion.
        target_return: ``model -> mean return`` of the transferred policy, needed only
            for ``selection.criterion == "target-return"`` (an oracle: uses rewards).
        progress: show progress bars and print throughput.

    Returns:
        A :class:`FitReport`; ``model`` ends holding the selected parameters.
    """
    train, selection = config.train, config.selection
    # Choice fields were checked when the config was built (morphtransfer.config); these depend on the call.
    if selection.criterion == "target-return" and target_return is None:
        raise ValueError("selection criterion 'target-return' needs a source policy and the target env")
    if selection.criterion == "unpaired" and (source_holdout is None or target_holdout is None or not len(source_holdout) or not len(target_holdout)):
        raise ValueError("selection criterion 'unpaired' needs held-out data (data.holdout_fraction > 0)")
    if train.threads:
        torch.set_num_threads(train.threads)
    torch.manual_seed(config.seed)
    report = FitReport()
    sx, ty = domain_tensors(source, target)

    options = LossOptions(adversarial=train.adversarial_loss, per_dim=train.loss_reduction == "mean", effect=train.effect_loss)
    deterministic = options.deterministic_inverse
    report.inverse_dynamics["source"] = train_inverse_dynamics(
        model.inv_X, sx, config.inverse_dynamics, config.seed, "source", progress, deterministic=deterministic)
    report.inverse_dynamics["target"] = train_inverse_dynamics(
        model.inv_Y, {"x": ty["y"], "a": ty["u"], "x_next": ty["y_next"]}, config.inverse_dynamics, config.seed + 1, "target", progress,
        deterministic=deterministic,
    )

    holdout: Batch | None = None
    if source_holdout is not None and target_holdout is not None and len(source_holdout) and len(target_holdout):
        hx, hy = domain_tensors(source_holdout, target_holdout)
        n = min(len(source_holdout), len(target_holdout), MAX_HOLDOUT)
        holdout = {**{k: v[:n] for k, v in hx.items()}, **{k: v[:n] for k, v in hy.items()}}

    generator = torch.Generator().manual_seed(config.seed + 2)
    sample_x = _sampler(sx, train.batch_size, generator)
    sample_y = _sampler(ty, train.batch_size, generator)
    opt_maps = torch.optim.Adam(
        [{"params": model.state_map_parameters()}, {"params": model.action_map_parameters()}],
        lr=train.lr_maps, betas=tuple(train.adam_betas),
    )
    opt_disc = torch.optim.Adam(model.discriminator_parameters(), lr=train.lr_discriminators, betas=tuple(train.adam_betas))

    best_state, best_score, best_at = None, math.inf, None
    last_good = copy.deepcopy(model.state_dict())
    global_step = 0

    def consider(where: str) -> None:
        nonlocal best_state, best_score, best_at
        if selection.criterion == "unpaired":
            assert holdout is not None
            score = unpaired_criterion(model, method, holdout, options)
        elif selection.criterion == "target-return":
            assert target_return is not None
            score = -float(target_return(model))
        else:
            score = -float(global_step)  # "last": the latest is always the best
        report.history.append({"step": global_step, "where": where, "selection_score": score})
        if score < best_score:
            best_state, best_score, best_at = copy.deepcopy(model.state_dict()), score, {"step": global_step, "where": where}

    for iteration in range(train.iterations):
        for phase_index, phase in enumerate(method.phases):
            if phase.first_iteration_only and iteration > 0:
                continue
            steps = int(getattr(train, phase.steps))
            selects = phase_index == len(method.phases) - 1  # after the maps of actions are trained
            label = f"iter {iteration + 1}/{train.iterations} {phase.name}"
            scale = float(getattr(train, phase.state_lr_scale)) if phase.state_lr_scale else 1.0
            opt_maps.param_groups[0]["lr"] = train.lr_maps * scale  # group 0: F and G
            bar = tqdm(total=steps, desc=label, disable=not progress, dynamic_ncols=True)
            pending: list[torch.Tensor] = []
            start = time.perf_counter()
            for step in range(steps):
                batch = {**sample_x(), **sample_y()}
                if phase.adversarial:
                    d_loss = discriminator_loss(model, batch, options)
                    opt_disc.zero_grad(set_to_none=True)
                    d_loss.backward()
                    opt_disc.step()
                loss, parts = weighted_loss(phase, model, batch, train.weights, options)
                opt_maps.zero_grad(set_to_none=True)
                loss.backward()
                opt_maps.step()
                pending.append(torch.stack([loss.detach(), *(p.detach() for p in parts.values())]))
                global_step += 1
                last = step + 1 == steps
                if (step + 1) % train.log_every == 0 or last:
                    values = torch.stack(pending).mean(dim=0).tolist()  # the one host sync per log period
                    bar.update(len(pending))
                    pending.clear()
                    if not all(math.isfinite(v) for v in values):
                        model.load_state_dict(last_good)
                        raise TrainingDivergedError(
                            f"non-finite loss {dict(zip(['total', *parts], values))} at {label}, step {step + 1}; "
                            "the maps were restored to their last finite state and nothing saved was touched"
                        )
                    last_good = copy.deepcopy(model.state_dict())
                    record = {"step": global_step, "iteration": iteration + 1, "phase": phase.name, "total": values[0]}
                    record.update(dict(zip(parts, values[1:])))
                    report.history.append(record)
                    bar.set_postfix({k: f"{v:.3g}" for k, v in zip(["loss", *parts], values)})
                if selects and ((step + 1) % train.select_every == 0 or last):
                    consider(label)
            bar.close()
            elapsed = time.perf_counter() - start
            rate = steps / max(elapsed, 1e-9)
            throughput = {"phase": label, "grad_steps_per_s": rate, "transitions_per_s": rate * train.batch_size * 2}
            report.throughput.append(throughput)
            if progress:
                print(f"{label}: {rate:.0f} grad steps/s, {throughput['transitions_per_s']:.0f} transitions/s")

    if best_state is not None and selection.criterion != "last":
        model.load_state_dict(best_state)
    report.selection = {"criterion": selection.criterion, "uses_target_reward": selection.criterion == "target-return",
                        "best_score": best_score, "chosen": best_at}
    if selection.criterion == "target-return":
        report.selection["best_target_return"] = -best_score  # scores are negated returns
    return report
