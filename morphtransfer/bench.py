"""Benchmarks by one command: methods x pairs x seeds from a YAML bench file.

A bench file (``benchmarks/smoke.yaml``, ``table1.yaml``, ``table3.yaml``) names the
pairs, the methods, the seeds and the selection criteria, and what to set on every run
(presets, ``--set``-style overrides, per method, and a sweep over one config value)::

    name: table1
    pairs: [halfcheetah-3leg, swimmer-4link, ant-5leg]
    methods: [ecc, ecc-nosym, ecc-prior, cyclegan, dcc, random, handmade]
    seeds: 0-4
    criteria: [unpaired, target-return]   # reward-free, and the paper's oracle
    presets: []
    set: []                               # e.g. [eval.episodes=10]
    method_set: {ecc-prior: [train.effect_loss=l1]}
    pair_set: {ant-5leg: [data.episodes=500]}  # and per pair
    sweep: {data.episodes: [1000, 2000]}  # Table III: one run per value

Each run is one fit and one evaluation (the transferred policy, plus the source policy
in its own robot and random actions in the target, computed once per pair); runs that
differ in their criterion alone share one fit (:func:`shares_fit`), which scores every
checkpoint by each of their criteria, so a second criterion costs its scoring and its
evaluation, not a second fit. A run is
identified by the hash of everything that decides its result (pair, method, the full
resolved config, criterion): a finished run's ``run.json`` is read back, never
recomputed, so an interrupted bench resumes where it stopped; a run that raises is
reported with its cell after the others have finished and been saved. Runs go to local
worker processes (``workers``) or, with ``ray_address``, to a Ray cluster (optional
extra ``[ray]``), one task per run with its CPU request. ``handmade`` is a reference
row, not a method: the pair's hand-made maps (:func:`handmade_maps`), run once per pair.
A fit made outside the bench with a run's config (``morphtransfer transfer``, which saves
its maps) is taken in as that run by :func:`adopt_fit` (``morphtransfer bench FILE
--adopt DIR``): its maps are evaluated again as the run's, and the fit is not repeated.

The bench writes ``results.json`` (runs and cells), ``results.csv`` (one row per run)
and ``TABLE.md`` (Table I's layout, one table per criterion): per cell the mean +- std
over seeds (the paper's statistic), the interquartile mean with a 95% bootstrap
interval over seeds (:func:`iqm_interval`; the ``rliable`` statistic), and the share
of the random-to-oracle gap closed.
"""

from __future__ import annotations

import concurrent.futures as futures
import csv
import dataclasses
import hashlib
import json
import math
import multiprocessing
import os
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml
from tqdm.auto import tqdm

if TYPE_CHECKING:
    from morphtransfer.domains import Domain

from morphtransfer.config import (
    REALISM_CRITERIA,
    SELECTION_CRITERIA,
    DataConfig,
    EvalConfig,
    TransferConfig,
    dataset_seeds,
    load_transfer_config,
    to_dict,
)
from morphtransfer.data import machine, strict_json

#: The paper's Table I (5 seeds x 10 episodes, mean +- std, target-return selection), for the ratio column.
#: ``ecc-prior`` is compared with the paper's ECC too: the paper's numbers come from its public code, which
#: trains ECC that way.
PAPER_TABLE1: dict[str, dict[str, tuple[float, float | None]]] = {
    "halfcheetah-3leg": {"oracle": (6773, 44), "random": (-266, None), "cyclegan": (-66, None), "dcc": (1362, 176),
                         "ecc": (1981, 73), "ecc-prior": (1981, 73), "ecc-nosym": (1427, 102)},
    "swimmer-4link": {"oracle": (302, 6), "random": (-5, None), "cyclegan": (8, None), "dcc": (54, 18),
                      "ecc": (207, 22), "ecc-prior": (207, 22), "ecc-nosym": (55, 33)},
    "ant-5leg": {"oracle": (4320, 49), "random": (-214, None), "cyclegan": (29, None), "dcc": (671, 190),
                 "ecc": (872, 78), "ecc-prior": (872, 78), "ecc-nosym": (720, 159)},
    "jaco-kinova3": {"oracle": (45.3, 3.7), "random": (0.57, None), "cyclegan": (1.57, None), "dcc": (8.53, 7.25),
                     "ecc": (11.25, 6.35), "ecc-prior": (11.25, 6.35), "ecc-nosym": (7.12, 5.13)},
    "ur5e-panda": {"oracle": (46.0, 1.4), "random": (1.12, None), "cyclegan": (1.87, None), "dcc": (6.89, 5.36),
                   "ecc": (7.34, 5.15), "ecc-prior": (7.34, 5.15), "ecc-nosym": (7.01, 5.82)},
}

#: Run-identity version: bump when what a run computes changes, so cached runs are not reused.
RUN_FORMAT = 1

#: A reference row that is not a method of the loop: the pair's hand-made maps (``Pair.handmade_state_index``
#: and the config's ``action_prior``), evaluated through the same wrapper. Nothing is learned, so it runs once
#: per pair, with no seed or criterion of its own, and shows in every criterion's table.
HANDMADE = "handmade"


# ---------------------------------------------------------------------------- the bench file
@dataclass(frozen=True)
class Run:
    """One cell's one seed: a fit and its evaluation."""

    pair: str
    method: str
    seed: int
    criterion: str
    overrides: tuple[str, ...]
    presets: tuple[str, ...]
    variant: str = ""  #: the sweep value, as ``key=value`` ("" without a sweep)
    threads: int = 1

    def config(self) -> TransferConfig:
        """The run's full config: the pair's YAML, the presets, the overrides, then method, seed and criterion."""
        import morphtransfer_envs

        pair = morphtransfer_envs.get_pair(self.pair)
        overrides = [*self.overrides, f"seed={self.seed}", f"train.threads={self.threads}"]
        if self.method != HANDMADE:
            overrides += [f"method={self.method}", f"selection.criterion={self.criterion}"]
        if not pair.config:
            overrides.insert(0, f"pair={pair.name}")
        return load_transfer_config(pair.config or None, overlays=list(self.presets), overrides=overrides)

    def key(self) -> str:
        """The hash of everything that decides the run's result."""
        import morphtransfer_envs

        pair = morphtransfer_envs.get_pair(self.pair)
        config = _identity(self.config())
        ident = {"format": RUN_FORMAT, "pair": [pair.name, pair.source_id, pair.target_id], "config": config,
                 "criterion": self.criterion}  # the config holds the method
        if self.method == HANDMADE:  # only the maps and the evaluation decide it
            config = self.config()
            ident = {"format": RUN_FORMAT, "pair": ident["pair"], "method": HANDMADE, "state_index": list(pair.handmade_state_index or ()),
                     "action_prior": _prior_identity(to_dict(config.action_prior)), "eval": to_dict(config.eval)}
        return hashlib.sha256(json.dumps(ident, sort_keys=True, default=str).encode()).hexdigest()[:16]

    @property
    def cell(self) -> str:
        return f"{self.pair} / {self.method}" + (f" / {self.variant}" if self.variant else "") + f" / {self.criterion}"


def _identity(full: TransferConfig) -> dict[str, Any]:
    """The config as it identifies a run: settings that change nothing in it left out, in JSON's types."""
    config = json.loads(json.dumps(to_dict(full), default=str))
    if not {*REALISM_CRITERIA, "closed-loop"} & set(full.selection.computed):  # settings only the rollout criteria read
        config["selection"] = {k: v for k, v in config["selection"].items() if not k.startswith("realism_")}
    elif full.selection.realism_reference == "all":  # the source's every episode: the key of runs made before the option
        del config["selection"]["realism_reference"]
    if not full.selection.record:  # nothing recorded: the key of runs made before the option existed
        del config["selection"]["record"]
    if not full.rounds.rounds:  # no policy-data rounds: likewise
        del config["rounds"]
    if not full.train.ema_decay:  # no weight averaging: likewise
        del config["train"]["ema_decay"]
    if full.ensemble.members == 1:  # a single fit: likewise
        del config["ensemble"]
    if not full.shared_state.source and full.shared_state.derive == "none":  # every state entry learned: likewise
        del config["shared_state"]
    elif full.shared_state.derive == "none":  # the entries given: the key of runs made before they could be derived
        del config["shared_state"]["derive"]
    if full.train.adversarial_data == "all":  # the loop's behaviour before the option
        del config["train"]["adversarial_data"]
    config["train"]["effect_loss"] = full.resolved_effect_loss()  # "auto" and the value it gives are the same run
    config["action_prior"] = _prior_identity(config["action_prior"])
    return config


def _prior_identity(prior: dict[str, Any]) -> dict[str, Any]:
    """An action prior as it identifies a run: ``open_motors`` left out where it plays no part (a given table) or copies
    the nearest motor (the runs made before it existed)."""
    given = any(prior.get(k) for k in ("source_to_target", "target_to_source", "source_to_target_weights", "target_to_source_weights"))
    return {k: v for k, v in prior.items() if not (k == "open_motors" and (given or v == "nearest"))
            and not (k.endswith("_weights") and not v)  # no weights: the key of runs made before they could be given
            and not (k == "held_motors" and v == "hold") and not (k == "held_blend" and not v)}  # likewise


@dataclass
class BenchSpec:
    """A bench file, validated: which runs to make.

    Attributes:
        name: the bench's name (the default output folder is ``runs/bench/<name>``).
        pairs: registered pair names (``morphtransfer pairs``).
        methods: keys of :data:`morphtransfer.methods.METHODS`.
        seeds: run seeds.
        criteria: selection criteria, each a run of its own (``unpaired``: reward-free;
            ``target-return``: the oracle the paper's numbers come from).
        presets: config overlays applied to every run.
        set: ``key=value`` overrides for every run.
        method_set: more overrides for the runs of one method.
        pair_set: more overrides for the runs of one pair (applied before ``method_set``), e.g. to keep a
            bench's runs of a pair on the settings they were made with after that pair's config changed.
        sweep: at most one config key and its values, one run per value (Table III).
        cpus_per_run: the CPU request of each run (Ray) and its torch threads.
    """

    name: str
    pairs: list[str]
    methods: list[str]
    seeds: list[int]
    criteria: list[str] = field(default_factory=lambda: ["unpaired"])
    presets: list[str] = field(default_factory=list)
    set: list[str] = field(default_factory=list)
    method_set: dict[str, list[str]] = field(default_factory=dict)
    pair_set: dict[str, list[str]] = field(default_factory=dict)
    sweep: dict[str, list[Any]] = field(default_factory=dict)
    cpus_per_run: int = 1

    def __post_init__(self) -> None:
        import morphtransfer_envs
        from morphtransfer.methods import METHODS

        known_pairs = set(morphtransfer_envs.list_pairs())
        for kind, given, known in (("pair", self.pairs, known_pairs), ("method", self.methods, {*METHODS, HANDMADE}),
                                   ("criterion", self.criteria, set(SELECTION_CRITERIA) - {"last"})):
            if not given:
                raise ValueError(f"bench {self.name!r}: no {kind} given")
            bad = [g for g in given if g not in known]
            if bad:
                raise ValueError(f"bench {self.name!r}: unknown {kind}(s) {bad}; known: {', '.join(sorted(known))}")
        unknown = sorted(set(self.method_set) - set(self.methods))
        if unknown:
            raise ValueError(f"bench {self.name!r}: method_set names methods the bench does not run: {unknown}")
        unknown = sorted(set(self.pair_set) - set(self.pairs))
        if unknown:
            raise ValueError(f"bench {self.name!r}: pair_set names pairs the bench does not run: {unknown}")
        if len(self.sweep) > 1:
            raise ValueError(f"bench {self.name!r}: sweep takes one config key, got {sorted(self.sweep)}")
        if any(not isinstance(v, list) or not v for v in self.sweep.values()):
            raise ValueError(f"bench {self.name!r}: sweep values must be a non-empty list")
        if not self.seeds:
            raise ValueError(f"bench {self.name!r}: no seeds given")
        if self.cpus_per_run < 1:
            raise ValueError(f"bench {self.name!r}: cpus_per_run must be >= 1, got {self.cpus_per_run}")
        for run in self.runs():  # every config is built (and so checked) before any work starts
            members = run.config().ensemble.members
            if members > 1:  # a bench cell is one fit's seeds; an ensemble is K fits a seed
                raise ValueError(f"bench {self.name!r}: run {run.cell} sets ensemble.members={members}; "
                                 f"the bench runs single fits (run an ensemble with 'morphtransfer transfer --seeds')")

    def runs(self) -> list[Run]:
        """Every run: pair by pair and sweep value, then seed by seed (so that a bench cut short has every method
        on its first seeds), method and criterion."""
        import morphtransfer_envs

        key, values = next(iter(self.sweep.items()), (None, [None]))
        out = []
        for pair in self.pairs:
            for value in values:
                variant = f"{key}={value}" if key else ""
                for seed in self.seeds:
                    for method in self.methods:
                        overrides = (*self.set, *self.pair_set.get(pair, []), *self.method_set.get(method, []),
                                     *([variant] if variant else []))
                        if method == HANDMADE:  # nothing learned: once, with the first seed
                            if seed == self.seeds[0] and morphtransfer_envs.get_pair(pair).handmade_state_index is not None:
                                out.append(Run(pair, method, seed, "none", overrides, tuple(self.presets), variant, self.cpus_per_run))
                            continue
                        for criterion in self.criteria:
                            out.append(Run(pair, method, seed, criterion, overrides, tuple(self.presets), variant, self.cpus_per_run))
        return out

def load_bench(path: str | Path) -> BenchSpec:
    """Read and validate a bench file; unknown keys, pairs, methods and bad config values fail here."""
    from morphtransfer.cli import parse_seeds

    raw = yaml.safe_load(Path(path).read_text()) or {}
    if not isinstance(raw, dict):
        raise ValueError(f"{path}: a bench file is a mapping")
    names = {f.name for f in dataclasses.fields(BenchSpec)}
    unknown = sorted(set(raw) - names)
    if unknown:
        raise ValueError(f"{path}: unknown keys {unknown}; known: {', '.join(sorted(names))}")
    raw.setdefault("name", Path(path).stem)
    seeds = raw.get("seeds", [0])
    raw["seeds"] = parse_seeds(str(seeds)) if isinstance(seeds, (str, int)) else [int(s) for s in seeds]
    return BenchSpec(**raw)




# ---------------------------------------------------------------------------- one run
BASELINE_ROWS = {"oracle": "oracle_in_source", "random": "random_policy_in_target", "still": "still_in_target"}


def baselines(pair_name: str, config: TransferConfig, names: Sequence[str] = tuple(BASELINE_ROWS)) -> dict[str, Any]:
    """The returns of the source policy in its own robot (the oracle), of random actions in the target and of the target
    holding still (its action box's centre at every step); ``names``: which of them."""
    import morphtransfer_envs
    from morphtransfer import zoo
    from morphtransfer.evaluation import reference_returns

    pair = morphtransfer_envs.get_pair(pair_name)
    rows = reference_returns(pair.source_id, pair.target_id, zoo.load_policy(pair.source_id), config.eval,
                             only=[BASELINE_ROWS[n] for n in names])
    return {n: rows[BASELINE_ROWS[n]]["returns"] for n in names}


def handmade_maps(pair_name: str, config: TransferConfig):
    """The pair's hand-made maps: G0(y) = y[handmade_state_index], H0 copies motors as ``config.action_prior`` says.

    A reference that needs a person who knows both robots, not a method.
    """
    from types import SimpleNamespace

    import gymnasium as gym
    import torch

    import morphtransfer_envs
    from morphtransfer.maps import FunctionMaps
    from morphtransfer.methods import blend_actuators

    pair = morphtransfer_envs.get_pair(pair_name)
    if pair.handmade_state_index is None:
        raise ValueError(f"pair {pair.name!r} defines no hand-made maps (Pair.handmade_state_index)")
    prior = config.action_prior
    if not prior.given:
        raise ValueError(f"pair {pair.name!r}: the hand-made maps copy motors as action_prior says, and its config has none")
    source, target = gym.make(pair.source_id), gym.make(pair.target_id)
    state = np.asarray(pair.handmade_state_index)
    reads = source.action_space.shape[0]
    if prior.held_blend:  # the held motors driven as the config's rows say, as a fit's maps are after it
        from morphtransfer.pairing import given_blend

        prior = given_blend(prior, reads)
    weights = torch.as_tensor(prior.weights("source_to_target", reads), dtype=torch.float32)[None]
    boxes = [SimpleNamespace(low=torch.as_tensor(env.action_space.low), high=torch.as_tensor(env.action_space.high))
             for env in (source, target)]

    def copy_motors(x: np.ndarray, a: np.ndarray) -> np.ndarray:
        return blend_actuators(torch.as_tensor(a, dtype=torch.float32), weights, *boxes).numpy()

    return FunctionMaps((source.observation_space, source.action_space), (target.observation_space, target.action_space),
                        lambda y: y[..., state], copy_motors)


#: Dataset-cache version: bump when what collection writes changes.
DATA_FORMAT = 1


def cached_domain(env_id: str, role: str, seed: int, data: DataConfig, folder: str | Path | None) -> Domain:
    """The env ``env_id`` as a domain whose random-action dataset comes from ``folder`` when there.

    Runs of a bench that differ only in method share their data (same pair, data config and
    seed), so a dataset is collected once and read back by the others (``<hash>.npz``,
    written atomically). ``folder=None`` or one that cannot be written: collected as in a
    plain fit.
    """
    from morphtransfer.data import Transitions
    from morphtransfer.domains import as_domain

    domain = as_domain(env_id, role)
    if folder is None:
        return domain
    ident = {"format": DATA_FORMAT, "env": env_id, "episodes": data.episodes, "seed": seed,
             "max_episode_steps": data.max_episode_steps, "std_floor": data.std_floor}
    path = Path(folder) / f"{hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:16]}.npz"
    if path.exists():
        try:
            transitions = Transitions.load(path)  # read now, so that a damaged file is collected again
        except Exception as exc:  # noqa: BLE001 - a damaged cache file is collected again
            print(f"warning: cached dataset {path} could not be read ({type(exc).__name__}: {exc}); collecting it again")
        else:
            del transitions  # the fit reads it again: nothing holds the arrays outside the fit
            return dataclasses.replace(domain, data_file=path)
    transitions = domain.transitions(data.episodes, seed, workers=data.workers, max_episode_steps=data.max_episode_steps,
                                     std_floor=data.std_floor, progress=False)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"tmp-{os.getpid()}-{path.name}")
        transitions.save(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        print(f"warning: dataset cache {path.parent} not writable ({exc}); the dataset is not kept")
        return dataclasses.replace(domain, data=transitions)
    return dataclasses.replace(domain, data_file=path)


def shares_fit(run: Run) -> Run | None:
    """The key under which ``run`` shares one fit with the runs that differ from it in their criterion alone; ``None``
    where it cannot.

    A fit scores its checkpoints by every criterion it records and keeps each one's best
    (:func:`morphtransfer.maps.recorded_choice`), and no criterion changes what is trained
    unless scoring draws from the training noise streams
    (:meth:`~morphtransfer.methods.Method.selection_draws_noise`) or policy-data rounds or a
    blend (``action_prior.held_motors: blend``, ``held_blend``) follow the fit. Then one fit makes the runs of every criterion, each the run a fit of
    its own would make.
    """
    from morphtransfer.methods import get_method

    if run.method == HANDMADE:
        return None
    config = run.config()
    if config.rounds.rounds or get_method(run.method).selection_draws_noise(config.train.effect_loss):
        return None
    if (config.action_prior.held_motors == "blend" or config.action_prior.held_blend) and get_method(run.method).table_actions:
        # blended after the criterion's pick
        return None
    return dataclasses.replace(run, criterion="")


def run_one(run: Run, data_dir: str | None = None) -> dict[str, Any]:
    """Fit and evaluate one run (a worker's job): the transferred policy's returns and alignment error.

    ``data_dir``: where the random-action datasets are cached (:func:`cached_domain`).
    """
    return run_group([run], data_dir)[0]


def run_group(runs: Sequence[Run], data_dir: str | None = None) -> list[dict[str, Any]]:
    """Fit once and evaluate each of ``runs``, which differ in their criterion alone (:func:`shares_fit`): one record each.

    The fit chooses by the first run's criterion and records the others'; each run is
    evaluated with the checkpoint its own criterion chose. One run is a fit of its own.
    """
    import torch

    import morphtransfer_envs
    from morphtransfer import zoo
    from morphtransfer.maps import fit, recorded_choice

    first = runs[0]
    if len(runs) > 1 and (None in (shared := {shares_fit(r) for r in runs}) or len(shared) > 1):
        raise ValueError(f"runs {[r.cell for r in runs]} cannot share one fit")
    torch.set_num_threads(first.threads)
    pair, config = morphtransfer_envs.get_pair(first.pair), first.config()
    policy = zoo.load_policy(pair.source_id)
    start = time.time()
    if first.method == HANDMADE:
        chosen = {first.criterion: (handmade_maps(first.pair, config), {})}
        checkpoints: list[dict[str, Any]] = []
        action_prior: dict[str, Any] = {"found_by": "the pair config's action_prior"}
        shared_state: dict[str, Any] = {}
    else:
        others = [r.criterion for r in runs[1:] if r.criterion not in config.selection.scored]
        if others:
            config = dataclasses.replace(config, selection=dataclasses.replace(config.selection, record=[*config.selection.record, *others]))
        source_seed, target_seed = dataset_seeds(config)
        source = cached_domain(pair.source_id, "source", source_seed, config.data, data_dir)
        target_data = cached_domain(pair.target_id, "target", target_seed, config.data, data_dir)
        maps, report = fit(source, target_data, config=config, policy=policy, progress=False)
        chosen = {first.criterion: (maps, report.selection)}
        for r in runs[1:]:
            chosen[r.criterion] = (recorded_choice(maps, report, r.criterion), report.selection["recorded_best"][r.criterion])
        action_prior, shared_state = report.action_prior, report.shared_state
        # every scored checkpoint's score under each criterion: how well a reward-free score ranks a fit's checkpoints
        checkpoints = [{k: h[k] for k in ("step", "where", "scores")} for h in report.history if "scores" in h]
    fit_seconds = time.time() - start
    keys = [r.key() for r in runs]
    records = []
    for r, key in zip(runs, keys):
        maps, selection = chosen[r.criterion]
        selection = {k: v for k, v in selection.items() if k not in ("recorded", "recorded_best")}  # what a fit of its own reports
        record = {"run": dataclasses.asdict(r), "key": key, **_evaluation(r.pair, r.config().eval, maps, policy), "selection": selection,
                  "action_prior": action_prior, "fit_seconds": round(fit_seconds, 1), "seconds": round(time.time() - start, 1),
                  "machine": machine()}
        if shared_state:
            record["shared_state"] = shared_state
        if len(runs) > 1:
            record["fit_shared_with"] = [k for k in keys if k != key]
        if checkpoints:
            record["checkpoints"] = checkpoints
        records.append(record)
    return records


def _evaluation(pair_name: str, e: EvalConfig, maps, policy) -> dict[str, Any]:
    """The evaluation of ``maps`` with the settings ``e``: the transferred policy's returns and alignment error."""
    import morphtransfer_envs
    from morphtransfer.domains import as_domain
    from morphtransfer.evaluation import evaluate_transfer
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    pair = morphtransfer_envs.get_pair(pair_name)
    target = as_domain(pair.target_id, "target")
    result = evaluate_transfer(CrossDomainTransferWrapper(target.make_env("target"), maps), policy, episodes=e.episodes, seed=e.seed,
                               deterministic=e.deterministic, source_coords=pair.source_coords, target_coords=pair.target_coords,
                               num_envs=e.num_envs, make_env=target.env_factory())
    return {"returns": result["returns"], "success_rate": result.get("success_rate"),
            "alignment_l2_per_step": result.get("alignment_l2_per_step"), "alignment_l2_mean": result.get("alignment_l2_mean")}


def _fit_settings(config: TransferConfig) -> dict[str, Any]:
    """Everything in ``config`` that decides a fit, flattened (``train.phase1_steps``: value): all but ``eval``."""
    data = _identity(config)
    data.pop("eval")

    def flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in d.items():
            out.update(flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
        return out

    return flat(data)


def adopt_fit(spec: BenchSpec, folder: str | Path, out: str | Path | None = None) -> tuple[Run, Path, bool]:
    """Take a fit made outside the bench (a ``morphtransfer transfer`` run folder) in as the bench run it is.

    The folder's ``config.json`` must equal one of ``spec``'s runs' configs in everything that
    decides the fit (:func:`_fit_settings`; settings the folder predates read as their
    defaults, which keep the behaviour from before each existed). Its maps (``model.pt``, whose
    own config must be the same) are evaluated again with the run's ``eval`` settings, so the
    record is what the bench itself would write; the fit's selection and wall time come from its
    ``results.json``, and ``adopted_from`` names the folder. A fit is deterministic given its
    config and data, so this is the run the bench would make, without its fit's hours. Returns
    the run, its ``run.json`` and whether it was added (a run already in ``out`` is left as it is).
    """
    import torch

    import morphtransfer_envs
    from morphtransfer import zoo
    from morphtransfer.config import transfer_config_from_dict
    from morphtransfer.domains import as_domain
    from morphtransfer.maps import TransferMaps

    folder = Path(folder)
    for name in ("config.json", "results.json", "model.pt"):
        if not (folder / name).exists():
            raise FileNotFoundError(f"{folder}: no {name}; a fit to adopt is a 'morphtransfer transfer' run folder "
                                    "(config.json, results.json and model.pt)")
    fitted = json.loads((folder / "results.json").read_text())
    if fitted.get("seeds_fitted_together", 1) > 1:  # batched kernels round differently: another draw, not this run
        raise ValueError(f"{folder}: fitted as one of {fitted['seeds_fitted_together']} batched seeds (--seeds); the bench "
                         "fits each seed alone, and a batched member's maps are not the same")
    settings = _fit_settings(transfer_config_from_dict(json.loads((folder / "config.json").read_text())))
    own_settings = {r: _fit_settings(r.config()) for r in spec.runs() if r.method != HANDMADE}
    differences = {r: sorted(k for k in settings.keys() | own.keys() if settings.get(k) != own.get(k)) for r, own in own_settings.items()}
    if not differences:
        raise ValueError(f"bench {spec.name!r} fits nothing (only reference rows): there is no run to adopt {folder} as")
    run = min(differences, key=lambda r: len(differences[r]))
    if differences[run]:
        own = own_settings[run]
        listed = "; ".join(f"{k}: {own.get(k)!r} in the bench, {settings.get(k)!r} in the folder" for k in differences[run])
        raise ValueError(f"{folder}: no run of bench {spec.name!r} has this fit's config; the closest ({run.cell}, "
                         f"seed {run.seed}) differs in {listed}")
    path = Path(out or f"runs/bench/{spec.name}") / "runs" / run.key() / "run.json"
    if path.exists():
        return run, path, False
    pair = morphtransfer_envs.get_pair(run.pair)
    maps = TransferMaps.load(folder / "model.pt", as_domain(pair.target_id, "target").make_env("target"))
    if _fit_settings(maps.config) != settings:
        raise ValueError(f"{folder}: model.pt was not fitted with the folder's config.json")
    torch.set_num_threads(run.threads)
    start = time.time()
    record = {"run": dataclasses.asdict(run), "key": run.key(), **_evaluation(run.pair, run.config().eval, maps, zoo.load_policy(pair.source_id)),
              "selection": fitted["selection"], "action_prior": fitted.get("action_prior", {"found_by": "given in the config"}),
              "fit_seconds": fitted.get("fit_seconds"), "seconds": round(time.time() - start, 1), "machine": machine(),
              "adopted_from": {"folder": str(folder), "evaluated_again": True}}
    _write_atomic(path, record)
    return run, path, True


# ---------------------------------------------------------------------------- statistics
def iqm(scores: Sequence[float]) -> float:
    """The interquartile mean: the mean of the middle 50% (``scipy.stats.trim_mean(x, 0.25)``, as ``rliable``)."""
    x = np.sort(np.asarray(scores, dtype=float))
    n = len(x)
    cut = int(0.25 * n)
    return float(x[cut : n - cut].mean())


def iqm_interval(scores: Sequence[float], reps: int = 2000, confidence: float = 0.95, seed: int = 0) -> tuple[float, float]:
    """A percentile-bootstrap interval of the IQM over seeds (``rliable``'s interval for one task).

    Seeds are resampled with replacement ``reps`` times; with one task the stratified
    bootstrap of ``rliable`` is this plain one. ``(nan, nan)`` for fewer than 2 seeds.
    """
    x = np.asarray(scores, dtype=float)
    if len(x) < 2:
        return (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    stats = np.array([iqm(x[rng.integers(0, len(x), len(x))]) for _ in range(reps)])
    alpha = (1 - confidence) / 2
    return float(np.quantile(stats, alpha)), float(np.quantile(stats, 1 - alpha))


def cell_summary(seed_means: Sequence[float], oracle: float, random: float) -> dict[str, Any]:
    """A cell's statistics over seeds (each value one seed's mean return)."""
    x = np.asarray(seed_means, dtype=float)
    lo, hi = iqm_interval(x)
    gap = oracle - random
    return {"n_seeds": len(x), "mean": float(x.mean()), "std": float(x.std()), "iqm": iqm(x), "iqm_ci95": [lo, hi],
            "share_of_oracle": float(x.mean() / oracle) if oracle else math.nan,
            "share_of_random_to_oracle_gap": float((x.mean() - random) / gap) if gap else math.nan}


# ---------------------------------------------------------------------------- the bench
@dataclass
class BenchResult:
    """What :func:`run_bench` did: the folder, every run's record, and how many were computed (not read back)."""

    out: Path
    runs: list[dict[str, Any]]
    computed: int


def _dumps(data: Any) -> str:
    return json.dumps(strict_json(data), indent=2, allow_nan=False)


def _write_atomic(path: Path, data: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(_dumps(data))
    tmp.replace(path)  # a run interrupted while writing leaves no half file behind


Outcome = tuple[tuple[Run, ...], "list[dict[str, Any]] | Exception"]


def _executor(workers: int, ray_address: str | None, cpus: int, data_dir: str | None
              ) -> Callable[[Sequence[tuple[Run, ...]]], Iterable[Outcome]]:
    """A function that makes the jobs (runs that share a fit, :func:`run_group`) and yields each with its records (or the
    exception it raised) as it finishes."""
    if ray_address:
        try:
            import ray
        except ImportError as exc:
            raise ImportError("--ray needs Ray: pip install -e '.[ray]'") from exc

        def on_ray(jobs: Sequence[tuple[Run, ...]]) -> Iterable[Outcome]:
            if not ray.is_initialized():
                ray.init(address=ray_address)
            task = ray.remote(num_cpus=cpus)(run_group)
            of = {task.remote(job, data_dir): job for job in jobs}
            pending = list(of)
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                try:
                    yield of[done[0]], ray.get(done[0])
                except Exception as exc:  # noqa: BLE001 - reported with its runs at the end
                    yield of[done[0]], exc

        return on_ray

    def in_process(jobs: Sequence[tuple[Run, ...]]) -> Iterable[Outcome]:
        for job in jobs:
            try:
                yield job, run_group(job, data_dir)
            except Exception as exc:  # noqa: BLE001 - reported with its runs at the end
                yield job, exc

    if workers <= 1:
        return in_process

    def on_processes(jobs: Sequence[tuple[Run, ...]]) -> Iterable[Outcome]:
        # spawn: torch and MuJoCo in a forked child of a process that used them are not safe
        with futures.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            of = {pool.submit(run_group, job, data_dir): job for job in jobs}
            for done in futures.as_completed(of):
                exc = done.exception()
                yield of[done], exc if exc is not None else done.result()

    return on_processes


class BenchRunsFailed(RuntimeError):
    """Some runs raised; the others were saved and the tables written from them. ``failed``: (cell, seed, error)."""

    def __init__(self, failed: list[tuple[str, int, str]]):
        self.failed = failed
        lines = "\n".join(f"  {cell}, seed {seed}: {error}" for cell, seed, error in failed)
        super().__init__(f"{len(failed)} run(s) failed; the finished ones are saved and rerunning the bench retries only these:\n{lines}")


def _read_run(path: Path) -> dict[str, Any] | None:
    """A finished run's record; ``None`` (and the file kept aside as ``run.json.corrupt``) if it cannot be read."""
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        path.replace(path.with_suffix(".json.corrupt"))
        print(f"warning: {path} could not be read ({exc}); kept as {path.name}.corrupt and the run is made again")
        return None


#: Where benches keep the random-action datasets their runs share (large; outside the results folder).
DATA_CACHE = Path("runs/bench-data")


def run_bench(spec: BenchSpec, out: str | Path | None = None, workers: int = 1, ray_address: str | None = None,
              progress: bool = True, make_missing: bool = True, data_cache: str | Path | None = DATA_CACHE) -> BenchResult:
    """Make every run of ``spec`` not already in ``out`` and write results.json, results.csv and TABLE.md.

    ``make_missing=False`` writes the tables from the runs already there (a bench still
    under way, or cut short), the missing ones left out of their cells. ``data_cache``: the
    folder of shared datasets (:func:`cached_domain`; ``None``: every run collects its own).
    """
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    out = Path(out or f"runs/bench/{spec.name}")
    runs = spec.runs()
    keys = {run: run.key() for run in runs}  # each key loads the run's config: once per run
    records: dict[str, dict[str, Any]] = {}
    todo = []
    for run in runs:
        path = out / "runs" / keys[run] / "run.json"
        record = _read_run(path) if path.exists() else None
        if record is None:
            todo.append(run)
        else:
            records[keys[run]] = record
    # the oracle and random rows: once per pair and evaluation setting
    references: dict[str, dict[str, Any]] = {}
    reference_of: dict[str, str] = {}
    for run in runs:
        config = run.config()
        ref = hashlib.sha256(json.dumps([run.pair, to_dict(config.eval)], sort_keys=True).encode()).hexdigest()[:16]
        path = out / "baselines" / f"{run.pair}-{ref}.json"
        if ref not in references:
            if not path.exists():
                _write_atomic(path, {"pair": run.pair, "eval": to_dict(config.eval), **baselines(run.pair, config)})
            cached = json.loads(path.read_text())
            if "still" not in cached:  # written before the row existed: add it, keep the rest as it was
                _write_atomic(path, {**cached, **baselines(run.pair, config, ["still"])})
            references[ref] = json.loads(path.read_text())
        reference_of[keys[run]] = ref
    if not make_missing:
        todo = []
    jobs: dict[Run | tuple[Run, ...], list[Run]] = {}  # the runs still to make that differ in criterion alone: one fit
    for run in todo:
        jobs.setdefault(shares_fit(run) or (run,), []).append(run)
    bar = tqdm(total=len(runs), initial=len(runs) - len(todo), desc=f"bench {spec.name}", disable=not progress, dynamic_ncols=True)
    failed: list[tuple[str, int, str]] = []
    executor = _executor(workers, ray_address, spec.cpus_per_run, None if data_cache is None else str(data_cache))
    for job, outcome in executor([tuple(job) for job in jobs.values()]):
        bar.update(len(job))
        if isinstance(outcome, Exception):
            failed += [(run.cell, run.seed, f"{type(outcome).__name__}: {outcome}") for run in job]
            bar.set_postfix_str(f"{job[0].cell}, seed {job[0].seed}: failed")
            continue
        for run, record in zip(job, outcome):
            _write_atomic(out / "runs" / record["key"] / "run.json", record)
            records[record["key"]] = record
            bar.set_postfix_str(f"{run.cell}: {np.mean(record['returns']):.1f}")
    bar.close()
    # a run made by another bench file with the same key (Table I's run is Table III's 1000-episode one) is named as this bench names it
    ordered = [dict(records[keys[r]], run=dataclasses.asdict(r), reference=references[reference_of[keys[r]]]) for r in runs if keys[r] in records]
    write_tables(spec, out, ordered)
    if failed:
        raise BenchRunsFailed(failed)
    return BenchResult(out, ordered, len(todo))


def _cells(records: list[dict[str, Any]]) -> dict[tuple[str, str, str, str], list[dict[str, Any]]]:
    cells: dict[tuple[str, str, str, str], list[dict[str, Any]]] = {}
    for r in records:
        run = r["run"]
        cells.setdefault((run["pair"], run["variant"], run["criterion"], run["method"]), []).append(r)
    return cells


def _fmt(x: float, digits: int = 1) -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def write_tables(spec: BenchSpec, out: Path, records: list[dict[str, Any]]) -> None:
    """results.json, results.csv and TABLE.md from the runs' records."""
    cells = []
    for (pair, variant, criterion, method), rs in _cells(records).items():
        ref = rs[0]["reference"]
        oracle, random, still = float(np.mean(ref["oracle"])), float(np.mean(ref["random"])), float(np.mean(ref["still"]))
        seed_means = [float(np.mean(r["returns"])) for r in sorted(rs, key=lambda r: r["run"]["seed"])]
        paper = PAPER_TABLE1.get(pair, {}).get(method, (None, None))[0] if not variant else None
        summary = cell_summary(seed_means, oracle, random)
        successes = [r["success_rate"] for r in rs if r.get("success_rate") is not None]  # tasks that report success
        summary["success_rate"] = float(np.mean(successes)) if successes and len(successes) == len(rs) else None
        cells.append({"pair": pair, "variant": variant, "criterion": criterion, "method": method,
                      "seeds": sorted(r["run"]["seed"] for r in rs), "per_seed": seed_means, **summary,
                      "oracle": oracle, "random": random, "holding_still": still, "paper": paper,
                      "ours_over_paper": summary["mean"] / paper if paper else None,
                      "fit_seconds": sum(r["fit_seconds"] for r in rs), "adopted": sum(1 for r in rs if r.get("adopted_from"))})
    (out / "results.json").write_text(_dumps({"bench": dataclasses.asdict(spec), "cells": cells,
                                              "runs": [{k: v for k, v in r.items() if k != "reference"} for r in records]}))
    with open(out / "results.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["pair", "variant", "method", "criterion", "seed", "return_mean", "return_std", "episodes", "alignment_l2_mean",
                    "fit_seconds", "key"])
        for r in records:
            run = r["run"]
            w.writerow([run["pair"], run["variant"], run["method"], run["criterion"], run["seed"], f"{np.mean(r['returns']):.3f}",
                        f"{np.std(r['returns']):.3f}", len(r["returns"]), r.get("alignment_l2_mean"), r["fit_seconds"], r["key"]])
    (out / "TABLE.md").write_text(table_markdown(spec, cells))


def table_markdown(spec: BenchSpec, cells: list[dict[str, Any]]) -> str:
    """Table I's layout, one table per selection criterion: a row per pair (and sweep value), a column per method."""
    names = {"unpaired": "reward-free selection (held-out cycle terms; no target reward read)",
             "realism": "realism selection (translated states of target rollouts against the source policy's; no target reward read)",
             "realism-nearest": "nearest-state realism selection (translated states of target rollouts against the source "
                                "policy's, state by state; no target reward read)",
             "effect-realism": "effect-realism selection (the closed-loop effect error of target rollouts against the source "
                               "policy's own; no target reward read)",
             "effect-realism+realism-nearest": "rank-sum selection (effect realism and nearest-state realism; no target "
                                               "reward read)",
             "closed-loop": "closed-loop selection (the source inverse model's reading of translated target rollouts against "
                            "the policy's actions; no target reward read)",
             "target-return": "target-return selection (an oracle that reads target rewards, as the paper's numbers)"}
    lines = [f"# Bench `{spec.name}`", "",
             f"Seeds {', '.join(map(str, spec.seeds))}. Each cell: mean ± std over seeds of the per-seed mean return "
             "(the paper's statistic); IQM [95% bootstrap interval over seeds]; the share of the random-to-oracle gap "
             "closed (and of the oracle's return, where it is positive); and, where the paper has the cell, its number "
             "and ours / paper. Oracle: the source policy in the source robot; random actions: in the target robot; "
             "holding still: the target sent its action box's centre at every step (a robot paid for staying alive "
             "scores there with no transfer at all)."
             + (" \"k adopted\": k of the cell's fits were made outside the bench with the run's config and evaluated "
                "here as the run (`morphtransfer bench --adopt`)." if any(c.get("adopted") for c in cells) else ""), ""]
    for criterion in spec.criteria:
        lines += [f"## {names[criterion]}", "", "| pair | oracle | random actions | holding still | " + " | ".join(spec.methods) + " |",
                  "|---|---|---|---|" + "---|" * len(spec.methods)]
        rows: dict[tuple[str, str], dict[str, dict[str, Any]]] = {}
        for c in cells:
            if c["criterion"] in (criterion, "none"):  # "none": the hand-made reference, in every table
                rows.setdefault((c["pair"], c["variant"]), {})[c["method"]] = c
        for (pair, variant), by_method in rows.items():
            any_cell = next(iter(by_method.values()))
            row = [f"{pair}" + (f" ({variant})" if variant else ""), _fmt(any_cell["oracle"]), _fmt(any_cell["random"]),
                   _fmt(any_cell["holding_still"])]
            for method in spec.methods:
                c = by_method.get(method)
                if c is None:
                    row.append("–")
                    continue
                lo, hi = c["iqm_ci95"]
                text = f"{_fmt(c['mean'])} ± {_fmt(c['std'])}<br>IQM {_fmt(c['iqm'])} [{_fmt(lo)}, {_fmt(hi)}]"
                text += f"<br>gap {c['share_of_random_to_oracle_gap']:.0%}"
                if c["oracle"] > 0:
                    text += f", oracle {c['share_of_oracle']:.0%}"
                if c.get("success_rate") is not None:
                    text += f"<br>success {c['success_rate']:.0%}"
                if method != HANDMADE and len(c["per_seed"]) < len(spec.seeds):
                    text += f"<br>{len(c['per_seed'])} of {len(spec.seeds)} seeds"
                if c.get("adopted"):
                    text += f"<br>{c['adopted']} adopted"
                if c["ours_over_paper"] is not None:
                    text += f"<br>paper {c['paper']:g}: ×{c['ours_over_paper']:.2f}"
                row.append(text)
            lines.append("| " + " | ".join(row) + " |")
        lines.append("")
    return "\n".join(lines)
