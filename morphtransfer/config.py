"""Typed configuration objects, loaded from the YAML files in ``configs/``.

Unknown keys are an error, so a typo in a YAML file never silently falls back to a
default.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml

CONFIG_DIR = Path(__file__).resolve().parent / "configs"

T = TypeVar("T")

#: The values of the fields that take one of a fixed set (checked when a config is built).
ADVERSARIAL_LOSSES = ("lsgan", "gan")
LOSS_REDUCTIONS = ("mean", "sum")
EFFECT_LOSSES = ("auto", "kl", "l1")
SELECTION_CRITERIA = ("unpaired", "realism", "realism-nearest", "effect-realism", "effect-realism+realism-nearest", "closed-loop",
                      "target-return", "last")
#: The criteria that run the transferred source policy in the target (they need the policy and the envs).
ROLLOUT_CRITERIA = ("realism", "realism-nearest", "effect-realism", "effect-realism+realism-nearest", "closed-loop", "target-return")
#: Those of them that compare the translated rollouts with the source policy's own (they need the source env too).
REALISM_CRITERIA = ("realism", "realism-nearest", "effect-realism")
#: The criteria that rank a fit's checkpoints by several scores at once, each one's parts: the sum of a checkpoint's
#: ranks under each part (lower is better), known once every checkpoint is scored.
RANK_SUM_CRITERIA = {"effect-realism+realism-nearest": ("effect-realism", "realism-nearest")}
#: which of the source policy's own episodes state realism compares translations with (SelectionConfig.realism_reference)
REALISM_REFERENCES = ("all", "typical")


def from_dict(cls: type[T], data: dict[str, Any], where: str = "") -> T:
    """Build dataclass ``cls`` from ``data``, recursing into nested dataclasses."""
    if not isinstance(data, dict):
        raise TypeError(f"{where or cls.__name__}: expected a mapping, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ValueError(f"{where or cls.__name__}: unknown key(s) {unknown}; allowed: {sorted(fields)}")
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for name, value in data.items():
        sub = _NESTED.get((cls.__name__, name))
        key = f"{where or cls.__name__}.{name}"
        kwargs[name] = from_dict(sub, value, key) if sub else _coerce(value, hints[name], key)
    return cls(**kwargs)


def _coerce(value: Any, hint: Any, where: str) -> Any:
    """Check ``value`` against a field's type; read numbers written as strings (YAML's ``1e-4``)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        hint = next(a for a in args if a is not type(None))
        origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint in (float, int):
        try:
            number = float(value) if not isinstance(value, bool) else None
        except (TypeError, ValueError):
            number = None
        if number is None or (hint is int and number != int(number)):
            raise TypeError(f"{where}: expected {'an integer' if hint is int else 'a number'}, got {value!r}")
        return int(number) if hint is int else number
    if hint is bool and not isinstance(value, bool):
        raise TypeError(f"{where}: expected true/false, got {value!r}")
    if hint is str and not isinstance(value, str):
        raise TypeError(f"{where}: expected a string, got {value!r}")
    if origin is list:
        if not isinstance(value, (list, tuple)):
            raise TypeError(f"{where}: expected a list, got {value!r}")
        return [_coerce(v, args[0], f"{where}[{i}]") for i, v in enumerate(value)] if args else list(value)
    if origin is dict and not isinstance(value, dict):
        raise TypeError(f"{where}: expected a mapping, got {value!r}")
    return value


def to_dict(obj: Any) -> dict[str, Any]:
    """Plain-dict form of a config dataclass (for YAML/JSON and checkpoints)."""
    return dataclasses.asdict(obj)


def load_yaml(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"config file not found: {path}")
    with path.open() as fh:
        data = yaml.safe_load(fh) or {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a YAML mapping at the top level")
    return data


def _check_choice(where: str, value: str, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ValueError(f"{where}: {value!r} is not one of {', '.join(repr(c) for c in choices)}")


def _check_range(where: str, value: float, low: float | None = None, high: float | None = None,
                 low_open: bool = False, high_open: bool = False) -> None:
    """``low <= value <= high`` (``<`` where open), else a ``ValueError`` naming the field."""
    too_low = low is not None and (value <= low if low_open else value < low)
    too_high = high is not None and (value >= high if high_open else value > high)
    if too_low or too_high:
        lo = "" if low is None else f"{low} {'<' if low_open else '<='} "
        hi = "" if high is None else f" {'<' if high_open else '<='} {high}"
        raise ValueError(f"{where} must satisfy {lo}value{hi}, got {value!r}")


# --------------------------------------------------------------------------- sources

#: SB3 algorithms ``train-source`` knows (``morphtransfer.sources.ALGORITHMS``), and those with a replay buffer.
SOURCE_ALGORITHMS = ("td3", "sac", "ppo")
OFF_POLICY_ALGORITHMS = ("td3", "sac")


@dataclass
class SourceConfig:
    """How to train a source policy with Stable-Baselines3 (``configs/sources/*.yaml``).

    Attributes:
        env_id: Gymnasium ID of the env to train in.
        algo: SB3 algorithm name (``td3``, ``sac``, ``ppo``).
        total_steps: environment steps to train for.
        seed: seed of the algorithm and of the training env.
        checkpoint_every: steps between checkpoints (model + replay buffer).
        eval_episodes: episodes of the final evaluation.
        eval_seed: first seed of the evaluation episodes (distinct from ``seed``).
        drop_coordinates: feed the policy the observation without ``obs[0:2]``,
            the agent's absolute 2D coordinates, which grow without bound.
        action_noise_std: std of Gaussian exploration noise (off-policy algorithms).
        demonstrations: episodes of the env's scripted expert (its ``expert_action()``)
            put in the replay buffer before learning, with ``action_noise_std`` of noise on
            the expert's actions (off-policy algorithms; 0: none). Learning from a few
            demonstrations in the buffer is how DDPG/TD3 are helped past exploration on
            reaching tasks (Vecerik et al. 2017; Nair et al. 2018).
        imitation_rounds: DAgger rounds (``morphtransfer.sources.imitate``) that fit the
            actor to the scripted expert before RL: the first on the demonstrations, each
            later one on the actor's own ``demonstrations`` episodes labelled by the expert
            (TD3; 0: none). With ``total_steps: 0`` the policy is the imitation alone.
        imitation_steps: gradient steps of the actor's regression in each round.
        hyperparams: keyword arguments passed to the SB3 algorithm's constructor.
    """

    env_id: str
    algo: str = "td3"
    total_steps: int = 300_000
    seed: int = 0
    checkpoint_every: int = 25_000
    eval_episodes: int = 10
    eval_seed: int = 10_000
    drop_coordinates: bool = True
    action_noise_std: float = 0.1
    demonstrations: int = 0
    imitation_rounds: int = 0
    imitation_steps: int = 2000
    hyperparams: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        _check_choice("algo", self.algo.lower(), SOURCE_ALGORITHMS)
        _check_range("total_steps", self.total_steps, 0)
        _check_range("checkpoint_every", self.checkpoint_every, 0)
        _check_range("eval_episodes", self.eval_episodes, 1)
        _check_range("action_noise_std", self.action_noise_std, 0.0)
        _check_range("demonstrations", self.demonstrations, 0)
        _check_range("imitation_rounds", self.imitation_rounds, 0)
        _check_range("imitation_steps", self.imitation_steps, 1)
        if self.demonstrations and self.algo.lower() not in OFF_POLICY_ALGORITHMS:
            raise ValueError(f"demonstrations go into a replay buffer: algo {self.algo!r} has none "
                             f"(use one of {', '.join(OFF_POLICY_ALGORITHMS)})")
        if self.imitation_rounds and (self.algo.lower() != "td3" or not self.demonstrations):
            raise ValueError(f"imitation_rounds fits TD3's deterministic actor to demonstrations: it needs algo td3 "
                             f"and demonstrations > 0 (got algo {self.algo!r}, demonstrations {self.demonstrations})")


def source_config_path(env_id: str) -> Path:
    """``configs/sources/<Name>-v0.yaml`` for ``MorphTransfer/<Name>-v0``."""
    return CONFIG_DIR / "sources" / f"{env_id.split('/')[-1]}.yaml"


def load_source_config(env_id_or_path: str, **overrides: Any) -> SourceConfig:
    """Load the source-training config of an env ID (or from a YAML path)."""
    path = Path(env_id_or_path)
    if path.suffix not in (".yaml", ".yml"):
        path = source_config_path(env_id_or_path)
        if not path.exists():
            known = sorted(p.stem for p in (CONFIG_DIR / "sources").glob("*.yaml"))
            raise FileNotFoundError(f"no source-training config for {env_id_or_path!r} ({path}); known: {known}")
    data = load_yaml(path)
    data.update({k: v for k, v in overrides.items() if v is not None})
    return from_dict(SourceConfig, data, str(path))


#: (dataclass name, field) -> nested dataclass type, for :func:`from_dict`.
_NESTED: dict[tuple[str, str], type] = {}


# --------------------------------------------------------------------------- transfer


@dataclass
class DataConfig:
    """Unpaired random-action datasets (one per domain).

    Attributes:
        episodes: random-action episodes collected in each domain.
        max_episode_steps: cap on an episode's length (``None``: the env's own limit).
        seed: base seed; episode ``i`` of a domain is seeded ``seed + i``.
        workers: worker processes for collection (results do not depend on it).
        holdout_fraction: share of episodes kept out of training, for the
            reward-free model-selection criterion.
        std_floor: per-dimension std below this is replaced by 1 when normalising
            (constant dimensions would otherwise blow up).
    """

    episodes: int = 1000
    max_episode_steps: int | None = None
    seed: int = 0
    workers: int = 2
    holdout_fraction: float = 0.05
    std_floor: float = 1e-3

    def __post_init__(self) -> None:
        _check_range("data.episodes", self.episodes, 1)
        if self.max_episode_steps is not None:
            _check_range("data.max_episode_steps", self.max_episode_steps, 1)
        _check_range("data.workers", self.workers, 1)
        _check_range("data.holdout_fraction", self.holdout_fraction, 0, 1, high_open=True)
        _check_range("data.std_floor", self.std_floor, 0, low_open=True)


@dataclass
class NetConfig:
    """Sizes of the networks (hidden layers of each MLP)."""

    map_hidden: list[int] = field(default_factory=lambda: [256, 256])
    action_map_hidden: list[int] = field(default_factory=lambda: [256, 256])
    discriminator_hidden: list[int] = field(default_factory=lambda: [256, 256])
    inverse_hidden: list[int] = field(default_factory=lambda: [256, 256])
    min_std: float = 0.01
    max_std: float = 1.0

    def __post_init__(self) -> None:
        for name in ("map_hidden", "action_map_hidden", "discriminator_hidden", "inverse_hidden"):
            for width in getattr(self, name):
                _check_range(f"nets.{name}", width, 1)
        _check_range("nets.min_std", self.min_std, 0, low_open=True)
        if self.max_std <= self.min_std:
            raise ValueError(f"nets.max_std ({self.max_std}) must be above nets.min_std ({self.min_std})")


@dataclass
class InverseDynamicsConfig:
    """Supervised training of the frozen inverse-dynamics models (Eq. 8-9)."""

    steps: int = 20_000
    batch_size: int = 256
    lr: float = 1e-3
    #: fractions of ``steps`` at which the learning rate is halved (reference: epochs 3, 7 of 10)
    lr_halve_at: list[float] = field(default_factory=lambda: [0.3, 0.7])

    def __post_init__(self) -> None:
        _check_range("inverse_dynamics.steps", self.steps, 1)
        _check_range("inverse_dynamics.batch_size", self.batch_size, 1)
        _check_range("inverse_dynamics.lr", self.lr, 0, low_open=True)
        for f in self.lr_halve_at:
            _check_range("inverse_dynamics.lr_halve_at", f, 0, 1)


@dataclass
class LossWeights:
    """Weights of the loss terms (lambda1 scales the first three, lambda2 the effect).

    ``dynamics_cycle``, ``action_adversarial`` and ``action_cycle`` are the baselines'
    terms (methods ``dcc`` and ``cyclegan``), at the official DCC code's weights; the
    ECC methods never read them.
    """

    adversarial: float = 10.0
    state_cycle: float = 50.0
    effect: float = 50.0
    dynamics_cycle: float = 100.0
    action_adversarial: float = 10.0
    action_cycle: float = 30.0

    def __post_init__(self) -> None:
        for name in ("adversarial", "state_cycle", "effect", "dynamics_cycle", "action_adversarial", "action_cycle"):
            _check_range(f"train.weights.{name}", getattr(self, name), 0)


@dataclass
class TrainConfig:
    """The alternating schedule of Algorithm 2 and its optimisers.

    Attributes:
        iterations: outer iterations ``e``.
        phase1_steps: gradient steps with lambda2 = 0 (adversarial + state cycle).
        phase2_steps: gradient steps with lambda1 = 0 (effect cycle-consistency).
        batch_size: transitions per domain per step.
        lr_maps: Adam learning rate of F, G, H, P.
        lr_discriminators: Adam learning rate of D_X, D_Y.
        adam_betas: Adam's betas for maps and discriminators ((0.5, 0.999) is the usual
            choice for adversarial training, as in CycleGAN).
        adversarial_loss: ``"lsgan"`` (least squares, as the public code) or ``"gan"``
            (the log loss of Eq. 4-5).
        log_every: steps between host syncs for logging and the NaN check.
        select_every: steps between reward-free selection evaluations in phase 2.
        threads: torch threads of the fit (0: torch's default). One: on 2 cores a second
            thread buys ~10% alone and costs ~3.5x beside another busy process.
        phase2_state_lr_scale: learning-rate factor of F and G in phase 2, where the
            effect loss back-propagates into them (1: the paper; 0: F and G fixed).
        loss_reduction: ``"mean"``: L1 norms and KLs averaged over dimensions, as the
            public code's ``nn.L1Loss`` (its weights 10/50/50 were tuned so);
            ``"sum"``: summed, as the equations write the norms. With 19-25 state
            dims, ``sum`` makes the cycle term ~20x heavier against the adversarial one.
        effect_loss: ``"kl"``: Gaussian inverse models (Eq. 8-9) and the KL of Eq. 7,
            as the paper; ``"l1"``: as the public code, deterministic inverse models
            (trained with L1 on their mean) and the L1 distance between their mean
            and the action map's mean; ``"auto"``: the method's own
            (:attr:`morphtransfer.methods.Method.effect_loss`: ``l1`` for the
            public code's ``ecc-prior``, ``kl`` for the paper's ``ecc`` and the rest),
            read through :meth:`TransferConfig.resolved_effect_loss`.
        ema_decay: 0 (off), or the decay of an exponential moving average of the maps'
            weights (F, G, H, P) over the steps of the selecting phase: its checkpoints
            score and keep the averaged maps instead of the last step's. Adversarial
            training moves the maps' transfer a lot from one checkpoint to the next; the
            average smooths that (time constant ``1 / (1 - ema_decay)`` steps).
        adversarial_data: which transitions the adversarial terms and the discriminators
            see: ``"all"``, or ``"random"``, the random-action ones alone, leaving out the
            policy rollouts that rounds add (:mod:`morphtransfer.rounds`). Both robots'
            random data are made the same way, their policy data are not (the
            transferred policy is not yet the source's), so matching the distributions
            of the latter pulls G towards the source's states whatever the target does.
            The per-transition terms (cycle, effect, relabelling) and the inverse models
            see all. Without added data the two are the same.
        fused_adam: every optimiser of the fit as torch's fused Adam kernel: the same
            update, rounded differently; faster where the per-tensor update overhead
            counts (benchmarks/RESULTS.md). Off by default, so that the committed
            results rerun to the digit.
    """

    iterations: int = 3
    phase1_steps: int = 7000
    phase2_steps: int = 7000
    batch_size: int = 32
    lr_maps: float = 1e-4
    lr_discriminators: float = 1e-3
    adam_betas: list[float] = field(default_factory=lambda: [0.5, 0.999])
    adversarial_loss: str = "lsgan"
    weights: LossWeights = field(default_factory=LossWeights)
    log_every: int = 500
    select_every: int = 1000
    phase2_state_lr_scale: float = 1.0
    loss_reduction: str = "mean"
    effect_loss: str = "auto"
    threads: int = 1  # torch threads (0: torch's default); 1 measured best beside other work (benchmarks/RESULTS.md)
    fused_adam: bool = False
    ema_decay: float = 0.0
    adversarial_data: str = "all"

    def __post_init__(self) -> None:
        _check_range("train.iterations", self.iterations, 1)
        _check_range("train.ema_decay", self.ema_decay, 0, 1, high_open=True)
        _check_choice("train.adversarial_data", self.adversarial_data, ADVERSARIAL_DATA)
        _check_range("train.phase1_steps", self.phase1_steps, 0)
        _check_range("train.phase2_steps", self.phase2_steps, 0)
        _check_range("train.batch_size", self.batch_size, 1)
        _check_range("train.lr_maps", self.lr_maps, 0, low_open=True)
        _check_range("train.lr_discriminators", self.lr_discriminators, 0, low_open=True)
        if len(self.adam_betas) != 2:
            raise ValueError(f"train.adam_betas must be two numbers, got {self.adam_betas!r}")
        for beta in self.adam_betas:
            _check_range("train.adam_betas", beta, 0, 1, high_open=True)
        _check_choice("train.adversarial_loss", self.adversarial_loss, ADVERSARIAL_LOSSES)
        _check_choice("train.loss_reduction", self.loss_reduction, LOSS_REDUCTIONS)
        _check_choice("train.effect_loss", self.effect_loss, EFFECT_LOSSES)
        _check_range("train.log_every", self.log_every, 1)
        _check_range("train.select_every", self.select_every, 1)
        _check_range("train.phase2_state_lr_scale", self.phase2_state_lr_scale, 0)
        _check_range("train.threads", self.threads, 0)


@dataclass
class SelectionConfig:
    """How the final maps are chosen among the checkpoints of phase 2.

    ``criterion``: ``"unpaired"`` (held-out state cycle + effect losses, no reward
    used: the default, as the paper's claim needs); ``"realism"`` (no reward used
    either: the transferred policy is run in the target for ``realism_episodes`` and
    its translated states G(y_t) are compared with the source policy's own states in
    the source, :func:`morphtransfer.evaluation.state_realism`; lower is better;
    ``realism_drop`` lists source observation dims left out, such as the agent's
    coordinates, which drift with the distance travelled); ``"realism-nearest"`` (the same
    rollouts compared state by state: the symmetric nearest-neighbour distance,
    :func:`morphtransfer.evaluation.nearest_state_realism`, which sees how the dims move
    together and whether the source policy's states are covered); ``"effect-realism"`` (the
    same rollouts' closed-loop effect error against the same maps' error on the source
    policy's own transitions, :func:`morphtransfer.pairing.effect_realism`: a transfer that
    moves as the source policy does is read as well, or as badly, as the source policy at
    home); ``"effect-realism+realism-nearest"`` (the sum of a checkpoint's ranks among the
    fit's checkpoints under those two, chosen once every checkpoint is scored; among the
    seeds of a run, ranks among the seeds' choices); ``"closed-loop"`` (no reward
    used: on the same rollouts, how differently the source's inverse model reads the
    translated transitions T^inv_X(G(y_t), G(y_t+1)) from the actions a_t the policy chose;
    for a method with no inverse models, DCC's, its source forward model's error instead,
    :func:`morphtransfer.pairing.closed_loop_effect_error`); ``"target-return"`` (return
    of the transferred source policy in the target env: the public code's behaviour,
    an oracle that uses target rewards, reported as such); or ``"last"``.

    ``realism_reference``: which of the source policy's ``realism_episodes`` own episodes the
    translated states are compared with: ``"all"``, or ``"typical"``, those whose source
    return is not a low outlier (:func:`morphtransfer.evaluation.typical_episodes`: an
    episode where the source policy itself failed, as an ant that tipped over, is no picture
    of what a good transfer looks like). It reads the source's rewards, never the target's.

    ``record``: further criteria scored at every checkpoint beside ``criterion`` and kept
    in the fit report's history (``scores``), choosing nothing: for studying how well a
    reward-free score predicts the target return over checkpoints. Recording
    ``"target-return"`` reads target rewards, but only into the report.
    """

    criterion: str = "unpaired"
    target_return_episodes: int = 3
    realism_episodes: int = 2
    realism_drop: list[int] = field(default_factory=list)
    realism_reference: str = "all"
    record: list[str] = field(default_factory=list)

    @property
    def scored(self) -> list[str]:
        """Every criterion a checkpoint is judged by: the one that chooses, then those only recorded."""
        return [self.criterion, *(c for c in self.record if c != self.criterion)]

    @property
    def computed(self) -> list[str]:
        """Every score computed at a checkpoint: :attr:`scored` with each rank sum's parts in its place."""
        parts = [p for c in self.scored for p in RANK_SUM_CRITERIA.get(c, (c,))]
        return list(dict.fromkeys(parts))

    def __post_init__(self) -> None:
        _check_choice("selection.criterion", self.criterion, SELECTION_CRITERIA)
        for c in self.record:
            _check_choice("selection.record", c, tuple(x for x in SELECTION_CRITERIA if x != "last"))
        if len(set(self.record)) != len(self.record):
            raise ValueError(f"selection.record lists a criterion twice: {self.record}")
        _check_range("selection.target_return_episodes", self.target_return_episodes, 1)
        _check_range("selection.realism_episodes", self.realism_episodes, 1)
        for i in self.realism_drop:
            _check_range("selection.realism_drop", i, 0)
        _check_choice("selection.realism_reference", self.realism_reference, REALISM_REFERENCES)


@dataclass
class EvalConfig:
    """Evaluation of a transferred policy."""

    episodes: int = 10
    seed: int = 1000
    deterministic: bool = True
    #: episodes run side by side, one policy and one G/H call per step for all of them.
    #: Batched forward passes round differently from single ones, and the locomotion
    #: envs are chaotic, so an episode's return differs from the one-env run's like a
    #: fresh draw (the mean agrees within the episodes' spread); 1 reproduces one-env runs.
    num_envs: int = 10

    def __post_init__(self) -> None:
        _check_range("eval.episodes", self.episodes, 1)
        _check_range("eval.num_envs", self.num_envs, 1)


def _finite_rows(rows: Any) -> bool:
    """Whether ``rows`` is a list of equally long, non-empty lists of finite numbers (a weight matrix)."""
    return all(isinstance(row, list) and row and len(row) == len(rows[0]) and
               all(isinstance(w, (int, float)) and math.isfinite(w) for w in row) for row in rows)


#: what a given table's held motors do after the fit (:attr:`ActionPriorConfig.held_motors`)
HELD_MOTORS = ("hold", "blend")
#: what a derived pairing does with the motors its models leave open (:attr:`ActionPriorConfig.open_motors`)
OPEN_MOTORS = ("auto", "nearest", "discover")


@dataclass
class ActionPriorConfig:
    """A hand-made joint correspondence between the action spaces (optional prior).

    ``source_to_target[i]`` is the source actuator whose command the target's
    actuator ``i`` copies (``u_i = a_k``, rescaled between the two boxes), and
    ``target_to_source[j]`` the target actuator that source actuator ``j`` copies.
    ``*_signs`` (``+1``/``-1`` per entry; empty: all ``+1``) mirror a copy within the
    box, for a joint that turns the other way (opposite axis, negated range); ``0``
    marks an actuator with no counterpart, held at its box's centre (the index is then
    unused; for velocity control the centre is "stay still").
    ``*_weights`` is a direction's table as a matrix instead, one row per actuator it
    drives, one weight per actuator it reads: actuator ``i`` is the blend
    ``c_i + r_i * clip(sum_k w_ik (a_k - c_k) / r_k, -1, 1)`` of the other side's (``c``
    a box's centre, ``r`` its half-width). A copy is a row with one ``1`` (``-1``
    mirrored), a held actuator a row of zeros; a blend drives a joint with no
    counterpart from several (the swimmer's third joint, results/README.md). Give a
    direction's weights or its index list, not both.

    ``held_motors`` says what the target motors a given table holds still (a row of zero
    weights, or sign 0) do: ``"hold"`` keeps them at their boxes' centres; ``"blend"``
    drives each, after the fit, by the blend of source motors (weights -1 to 1 in steps of
    0.5; every blend where there are at most 125, else a beam search a motor's row at a time)
    whose transfer looks most like the source policy's own states
    (:func:`morphtransfer.pairing.search_blends`; no target reward read; needs the source
    policy and a method whose action maps are the table, as ``dcc-table``; it plays no
    part for a method that learns its action maps). ``held_blend`` gives those rows
    instead, one per held motor in order (a weight per source motor): the fit, its
    checkpoint selection and an ``ensemble.pick`` hold the motors, and the maps then drive
    them so (the swimmer's
    third joint, whose blend realism ranks first through the hand-made state map, while
    through a learned one it does not: results/README.md).
    Empty lists: no prior; a method that needs one then derives it from the robots'
    MuJoCo models (:mod:`morphtransfer.pairing`). Only methods that say so
    (``ecc-prior``) use it: it is knowledge about the morphologies the paper's method
    does not assume, taken from the public code's first phase ("copy the nearest joint").

    ``open_motors`` says what a derived pairing does with the target motors its models
    leave open (a chain's extra tip joint, a limb with no partner of its own:
    :attr:`morphtransfer.pairing.Match.open_to`): ``"nearest"`` copies the nearest motor;
    ``"discover"`` fits every copy of them, either sign, and holding them still, as members
    of one batched ``ecc-prior`` fit per seed and keeps the one the closed-loop effect error picks
    (:func:`morphtransfer.pairing.open_candidates`; needs the source policy, and at most
    ``OPEN_CANDIDATE_LIMIT`` candidates); ``"auto"`` discovers where a source policy is
    given and the candidates are at most ``AUTO_DISCOVER_LIMIT`` (a batched fit of 5
    members costs about two to three fits), else copies the nearest. It plays no part where the
    table is given.
    """

    source_to_target: list[int] = field(default_factory=list)
    target_to_source: list[int] = field(default_factory=list)
    source_to_target_signs: list[int] = field(default_factory=list)
    target_to_source_signs: list[int] = field(default_factory=list)
    source_to_target_weights: list[list[float]] = field(default_factory=list)
    target_to_source_weights: list[list[float]] = field(default_factory=list)
    open_motors: str = "auto"
    held_motors: str = "hold"
    held_blend: list[list[float]] = field(default_factory=list)

    def __post_init__(self) -> None:
        _check_choice("action_prior.open_motors", self.open_motors, OPEN_MOTORS)
        _check_choice("action_prior.held_motors", self.held_motors, HELD_MOTORS)
        for name in ("source_to_target", "target_to_source"):
            for i in getattr(self, name):
                _check_range(f"action_prior.{name}", i, 0)
            signs, weights = getattr(self, f"{name}_signs"), getattr(self, f"{name}_weights")
            if signs and len(signs) != len(getattr(self, name)):
                raise ValueError(f"action_prior.{name}_signs has {len(signs)} entries for {len(getattr(self, name))} in {name}")
            if any(s not in (1, -1, 0) for s in signs):
                raise ValueError(f"action_prior.{name}_signs: each entry is 1, -1 or 0 (no counterpart), got {signs}")
            if weights and (getattr(self, name) or signs):
                raise ValueError(f"action_prior gives {name} both as {name}_weights and as the index list {name}: give one")
            if weights and not _finite_rows(weights):
                raise ValueError(f"action_prior.{name}_weights must be a matrix of finite numbers, one row of equal length per "
                                 f"actuator, got {weights}")
        if self.held_blend and self.held_motors != "hold":
            raise ValueError(f"action_prior.held_blend gives the held motors' rows and held_motors={self.held_motors!r} searches "
                             "them: give one")
        if self.held_blend and not _finite_rows(self.held_blend):
            raise ValueError(f"action_prior.held_blend must be rows of finite numbers, one per held motor, got {self.held_blend}")
        if self.has("source_to_target") != self.has("target_to_source"):
            raise ValueError("action_prior needs both source_to_target and target_to_source (or neither)")
        if self.open_motors == "discover" and self.given:
            raise ValueError(f"action_prior.open_motors={self.open_motors!r} applies to a pairing derived from the robots' models; "
                             "this config gives the table itself")

    def signs(self, name: str) -> list[int]:
        """The signs of ``name`` (``"source_to_target"`` or ``"target_to_source"``), ``+1`` where none are given."""
        return list(getattr(self, f"{name}_signs")) or [1] * len(getattr(self, name))

    def has(self, name: str) -> bool:
        """Whether direction ``name`` is given, as an index list or as weights."""
        return bool(getattr(self, name) or getattr(self, f"{name}_weights"))

    def weights(self, name: str, reads: int) -> list[list[float]]:
        """Direction ``name`` as its ``*_weights`` matrix (rows: the actuators it drives; ``reads`` columns: those it
        reads), made from the index list and signs where those give it."""
        given = getattr(self, f"{name}_weights")
        if given:
            return [list(map(float, row)) for row in given]
        return [[float(sign) if k == index else 0.0 for k in range(reads)] for index, sign in zip(getattr(self, name), self.signs(name))]

    @property
    def blends(self) -> bool:
        """Whether either direction is given as weights (a matrix rather than a table of copies)."""
        return bool(self.source_to_target_weights or self.target_to_source_weights)

    @property
    def given(self) -> bool:
        return self.has("source_to_target") or self.has("target_to_source")


#: how :class:`SharedStateConfig` finds its entries: as given, read off the envs' root state, or that and their bodies' rows
SHARED_STATE_DERIVE = ("none", "root", "root+bodies")


@dataclass
class SharedStateConfig:
    """Observation entries the two robots share, which the state maps copy instead of learning (optional prior).

    ``target[i]`` is the target observation entry that is source entry ``source[i]``:
    G(y) gives ``x[source[i]] = y[target[i]]`` and F(x) gives ``y[target[i]] = x[source[i]]``,
    in raw units (the copy goes through both normalisers exactly); the networks learn
    every other entry. Two robots made from one another by editing a model keep a body
    whose entries read alike in both: the ant's torso (height, orientation and
    velocities), which learned state maps do not recover (results/README.md). Empty
    lists (the default): every entry is learned. Any method's F and G take it.

    ``derive: root`` reads the lists off the two MuJoCo envs instead, before any data
    is collected: the entries that read the root body's state alone
    (:func:`morphtransfer.shared_state.derive_shared_state`); ``derive: root+bodies``
    adds the entries that read one body's row of an ``MjData`` body array, paired by body
    (the ant's contact forces). The fit saves them as the lists it used. ``derive: none``
    (the default) takes the lists as given.
    """

    source: list[int] = field(default_factory=list)
    target: list[int] = field(default_factory=list)
    derive: str = "none"

    def __post_init__(self) -> None:
        _check_choice("shared_state.derive", self.derive, SHARED_STATE_DERIVE)
        if self.derive != "none" and (self.source or self.target):
            raise ValueError(f"shared_state.derive: {self.derive!r} reads the shared entries off the envs, and "
                             "shared_state.source/target give them too: give one or the other")
        if len(self.source) != len(self.target):
            raise ValueError(f"shared_state.source has {len(self.source)} entries and shared_state.target {len(self.target)}: "
                             "give one target entry per source entry")
        for name in ("source", "target"):
            index = getattr(self, name)
            for i in index:
                _check_range(f"shared_state.{name}", i, 0)
            if len(set(index)) != len(index):
                raise ValueError(f"shared_state.{name} names an entry twice: {sorted(i for i in set(index) if index.count(i) > 1)}")

    def check_dims(self, source_dim: int, target_dim: int) -> None:
        """Raise ``ValueError`` unless every entry is inside the source's and target's observations."""
        for name, dim in (("source", source_dim), ("target", target_dim)):
            bad = [i for i in getattr(self, name) if i >= dim]
            if bad:
                raise ValueError(f"shared_state.{name}: entries {bad} are outside the {name} observation's {dim} dims")


#: which transitions the adversarial terms see (:attr:`TrainConfig.adversarial_data`)
ADVERSARIAL_DATA = ("all", "random")
#: whose policy rollouts a round adds to the unpaired data (:attr:`RoundsConfig.policy_data`)
ROUND_POLICY_DATA = ("both", "source", "target", "none")


@dataclass
class RoundsConfig:
    """Rounds of policy data after the fit (:mod:`morphtransfer.rounds`; ``rounds: 0``, the default, is none).

    Each round runs the source policy in the source and the transferred policy in the
    target for ``episodes`` episodes each (actions with Gaussian noise of ``action_noise``
    times the action half-range; no target reward read), adds them to the unpaired data,
    and refines the maps from where they are: ``inverse_dynamics_steps`` steps of the
    inverse models, then ``steps`` steps of the method's last phase, selected as the fit is.
    ``policy_data`` says whose rollouts are added: ``"both"``; ``"source"`` or ``"target"``
    alone; ``"none"``, the refinement alone on the fit's data (the ablation rows).
    """

    rounds: int = 0
    episodes: int = 20
    action_noise: float = 0.1
    steps: int = 2000
    inverse_dynamics_steps: int = 2000
    policy_data: str = "both"

    def __post_init__(self) -> None:
        _check_range("rounds.rounds", self.rounds, 0)
        _check_range("rounds.episodes", self.episodes, 1)
        _check_range("rounds.action_noise", self.action_noise, 0)
        _check_range("rounds.steps", self.steps, 1)
        _check_range("rounds.inverse_dynamics_steps", self.inverse_dynamics_steps, 1)
        _check_choice("rounds.policy_data", self.policy_data, ROUND_POLICY_DATA)


#: how an ensemble's members' outputs become one (:attr:`EnsembleConfig.combine`)
ENSEMBLE_COMBINE = ("median", "mean")
#: how an ensemble may choose what acts (:attr:`EnsembleConfig.pick`)
ENSEMBLE_PICK = ("none", "realism")


@dataclass
class EnsembleConfig:
    """Several independently seeded fits whose maps act as one (:class:`morphtransfer.maps.EnsembleMaps`).

    ``members`` fits (one batched fit; ``1``, the default, is a single fit) each with what
    a fit alone has: its own data, initialisation and sampling. Run seed ``s`` has members
    of seeds ``s * members`` to ``s * members + members - 1``, so the ensembles of
    different run seeds share no member. The ensemble translates a target observation to
    the ``combine`` of the members' G(y), coordinate by coordinate in raw source units,
    and a source action to the ``combine`` of the members' H(x, a) at that x (for a method
    whose action maps are the joint table, the table). No reward is read: it is a way to
    spend K fits without having to tell a good seed from a bad one.

    ``pick``: ``"none"`` (the combine acts) or ``"realism"``: after the fit, each member
    is scored by state realism (:func:`morphtransfer.evaluation.state_realism`, the source
    policy run through it in the target for ``selection.realism_episodes`` episodes,
    ``selection.realism_drop`` left out; no reward read) and the lowest acts alone
    (:func:`morphtransfer.maps.pick_by_realism`). It needs the source policy at fit time.
    """

    members: int = 1
    combine: str = "median"
    pick: str = "none"

    def __post_init__(self) -> None:
        _check_range("ensemble.members", self.members, 1)
        _check_choice("ensemble.combine", self.combine, ENSEMBLE_COMBINE)
        _check_choice("ensemble.pick", self.pick, ENSEMBLE_PICK)
        if self.pick != "none" and self.members == 1:
            raise ValueError(f"ensemble.pick={self.pick!r} chooses among an ensemble's members; it needs ensemble.members > 1")

    def member_seeds(self, seed: int) -> list[int]:
        """The seeds of run seed ``seed``'s members."""
        return [seed * self.members + j for j in range(self.members)]


@dataclass
class TransferConfig:
    """Everything that defines one transfer run of a pair (``configs/<pair>.yaml``)."""

    pair: str = ""
    #: the public code's recipe, the best measured here (results/README.md); "ecc" is the paper's method as written
    method: str = "ecc-prior"
    seed: int = 0
    data: DataConfig = field(default_factory=DataConfig)
    nets: NetConfig = field(default_factory=NetConfig)
    inverse_dynamics: InverseDynamicsConfig = field(default_factory=InverseDynamicsConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    selection: SelectionConfig = field(default_factory=SelectionConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    action_prior: ActionPriorConfig = field(default_factory=ActionPriorConfig)
    shared_state: SharedStateConfig = field(default_factory=SharedStateConfig)
    rounds: RoundsConfig = field(default_factory=RoundsConfig)
    ensemble: EnsembleConfig = field(default_factory=EnsembleConfig)

    def __post_init__(self) -> None:
        from morphtransfer.methods import METHODS  # methods builds on this module

        _check_choice("method", self.method, tuple(METHODS))
        method = METHODS[self.method]
        reads_transitions = ("closed-loop", "effect-realism")
        reading = [c for c in reads_transitions if c in self.selection.computed]
        if reading and not (method.inverse_models or method.forward_model):
            usable = [c for c in SELECTION_CRITERIA if not set(reads_transitions) & set(RANK_SUM_CRITERIA.get(c, (c,)))]
            raise ValueError(f"selection: {reading[0]!r} reads the translated transitions with the source's inverse or forward "
                             f"model, and method {self.method!r} trains neither; choose one of {usable}")

    def resolved_effect_loss(self) -> str:
        """``train.effect_loss``, with ``"auto"`` read as the method's own (``"kl"`` or ``"l1"``)."""
        from morphtransfer.methods import METHODS

        return METHODS[self.method].effect_loss_of(self.train.effect_loss)


_NESTED.update(
    {
        ("TransferConfig", "action_prior"): ActionPriorConfig,
        ("TransferConfig", "shared_state"): SharedStateConfig,
        ("TransferConfig", "data"): DataConfig,
        ("TransferConfig", "nets"): NetConfig,
        ("TransferConfig", "inverse_dynamics"): InverseDynamicsConfig,
        ("TransferConfig", "train"): TrainConfig,
        ("TransferConfig", "selection"): SelectionConfig,
        ("TransferConfig", "eval"): EvalConfig,
        ("TransferConfig", "rounds"): RoundsConfig,
        ("TransferConfig", "ensemble"): EnsembleConfig,
        ("TrainConfig", "weights"): LossWeights,
    }
)


def ensemble_member_configs(config: TransferConfig) -> list[TransferConfig]:
    """The single-fit configs of ``config``'s ensemble members (``[config]`` for a single fit)."""
    if config.ensemble.members == 1:
        return [config]
    single = dataclasses.replace(config, ensemble=EnsembleConfig())
    return [dataclasses.replace(single, seed=m) for m in config.ensemble.member_seeds(config.seed)]


def dataset_seeds(config: TransferConfig) -> tuple[int, int]:
    """Base seeds of the source and target datasets of a run (distinct per run seed)."""
    base = config.data.seed + config.seed * 1_000_003
    return base, base + 500_000


def deep_update(base: dict[str, Any], overlay: dict[str, Any]) -> dict[str, Any]:
    """Recursively merge ``overlay`` into a copy of ``base``."""
    out = dict(base)
    for key, value in overlay.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_update(out[key], value)
        else:
            out[key] = value
    return out


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["train.phase1_steps=500", "method=ecc-nosym"]`` -> nested dict (values read as YAML)."""
    result: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"override {item!r} must look like key.sub=value")
        key, raw = item.split("=", 1)
        node = result
        parts = key.strip().split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = yaml.safe_load(raw)
    return result


def transfer_config_path(name: str) -> Path:
    return CONFIG_DIR / f"{name}.yaml"


def load_transfer_config(
    pair_or_path: str | Path | None, overlays: list[str | Path] | None = None, overrides: list[str] | None = None
) -> TransferConfig:
    """Load ``configs/<pair>.yaml`` (or a YAML path; ``None``: the defaults), then overlay files, then ``key=value``s.

    A pair's YAML holds only what differs from the defaults of :class:`TransferConfig`.
    """
    if pair_or_path is None:
        path, data = Path("defaults"), {}
    else:
        path = Path(pair_or_path)
        if path.suffix not in (".yaml", ".yml"):
            path = transfer_config_path(str(pair_or_path))
            if not path.exists():
                known = sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))
                raise FileNotFoundError(f"no transfer config for {str(pair_or_path)!r} ({path}); known: {known}")
        data = load_yaml(path)
    for overlay in overlays or []:
        overlay_path = Path(overlay)
        if not overlay_path.suffix:
            overlay_path = CONFIG_DIR / "presets" / f"{overlay}.yaml"
        data = deep_update(data, load_yaml(overlay_path))
    data = deep_update(data, parse_overrides(overrides or []))
    return from_dict(TransferConfig, data, str(path))


def transfer_config_from_dict(data: dict[str, Any]) -> TransferConfig:
    return from_dict(TransferConfig, data, "TransferConfig")
