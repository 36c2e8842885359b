"""The ``morphtransfer`` command line: the whole pipeline for a named pair.

    morphtransfer pairs
    morphtransfer collect  halfcheetah-3leg --out runs/data
    morphtransfer fit      halfcheetah-3leg --data runs/data --out runs/ecc.pt
    morphtransfer evaluate halfcheetah-3leg --model runs/ecc.pt --out runs/eval
    morphtransfer transfer halfcheetah-3leg --preset quick          # all of it
    morphtransfer transfer --source Pendulum-v1 --target my_robots:make_env --policy pendulum.zip
    morphtransfer train-source MorphTransfer/Swimmer-v0

Config values come from ``configs/<pair>.yaml``; ``--preset NAME`` overlays
``configs/presets/NAME.yaml`` and ``--set key.sub=value`` overrides single values.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym

import morphtransfer_envs
from morphtransfer.config import (
    RANK_SUM_CRITERIA,
    ROLLOUT_CRITERIA,
    TransferConfig,
    dataset_seeds,
    ensemble_member_configs,
    load_source_config,
    load_transfer_config,
    to_dict,
)
from morphtransfer.data import strict_json
from morphtransfer.methods import METHODS

DOMAIN_HELP = ("{role} robot instead of the pair's: a registered env ID, 'package.module:factory', a .npz "
               "dataset or a Minari dataset (folder or local ID)")


def _pair(args: argparse.Namespace) -> morphtransfer_envs.Pair:
    """The registered pair, with ``--source``/``--target`` in place of its envs; or a pair of those two alone."""
    source, target = getattr(args, "source", None), getattr(args, "target", None)
    if args.pair:
        pair = morphtransfer_envs.get_pair(args.pair)
        return dataclasses.replace(pair, source_id=source or pair.source_id, target_id=target or pair.target_id)
    if not (source and target):
        raise ValueError("give a pair name, or both --source and --target")
    return morphtransfer_envs.Pair("custom", source, target, description="given on the command line")


def _config(args: argparse.Namespace, pair: morphtransfer_envs.Pair) -> TransferConfig:
    overrides = list(args.set or [])
    if getattr(args, "method", None):
        overrides.append(f"method={args.method}")
    if getattr(args, "seed", None) is not None:
        overrides.append(f"seed={args.seed}")
    if not args.config and not pair.config:
        overrides.insert(0, f"pair={pair.name}")  # a pair with no YAML of its own runs on the defaults
    return load_transfer_config(args.config or pair.config or None, overlays=args.preset or [], overrides=overrides)


def _write_json(path: Path, data: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(strict_json(data), indent=2, allow_nan=False))  # NaN, inf: null, as JSON has neither
    print(f"wrote {path}")


def _write_alignment_csv(path: Path, result: dict[str, Any]) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["step", "alignment_l1", "alignment_l2", "episodes_alive"])
        for t, row in enumerate(zip(result["alignment_l1_per_step"], result["alignment_l2_per_step"], result["episodes_alive_per_step"])):
            writer.writerow([t, *row])
    print(f"wrote {path}")


def cmd_pairs(args: argparse.Namespace) -> int:
    for name in morphtransfer_envs.list_pairs():
        pair = morphtransfer_envs.get_pair(name)
        dims = []
        for env_id in (pair.source_id, pair.target_id):
            env = gym.make(env_id)
            dims.append(f"{env.observation_space.shape[0]}/{env.action_space.shape[0]}")
            env.close()
        print(f"{name:20s} {pair.source_id} ({dims[0]}) -> {pair.target_id} ({dims[1]})  {pair.description}")
    for plugin, error in morphtransfer_envs.plugin_errors().items():
        print(f"plugin {plugin!r} failed to load: {error}", file=sys.stderr)
    return 0


def cmd_pairing(args: argparse.Namespace) -> int:
    """Print the action prior derived from the two robots' MuJoCo models and the state entries they share, why, and as YAML."""
    from morphtransfer.domains import as_domain
    from morphtransfer.pairing import derive_action_prior
    from morphtransfer.shared_state import derive_shared_state

    pair = _pair(args)
    robots = [as_domain(env_id, role).make_env(role) for role, env_id in (("source", pair.source_id), ("target", pair.target_id))]
    derived = derive_action_prior(*robots)
    print(derived.report())
    prior = dataclasses.asdict(derived.prior)
    yaml_lines = "action_prior:\n" + "".join(f"  {k}: {v}\n" for k, v in prior.items() if v)
    try:
        shared = derive_shared_state(*robots, bodies=True)
    except ValueError as exc:  # robots without a probeable root (robosuite's arms) share no derived entries
        print(f"shared state entries: none derived ({exc})")
    else:
        print(shared.report())
        derive = "root" if shared.roots == len(shared.prior.source) else f"root+bodies (derive: root gives the first {shared.roots})"
        yaml_lines += f"shared_state:  # or shared_state.derive: {derive}\n  source: {shared.prior.source}\n  target: {shared.prior.target}\n"
    print("\n# for the pair's config:\n" + yaml_lines, end="")
    return 0


def _minari_id(pair: morphtransfer_envs.Pair, role: str) -> str:
    return f"morphtransfer/{pair.name}-{role}-v0"


def _stored(folder: Path, pair: morphtransfer_envs.Pair, role: str):
    """The dataset of ``role`` in ``folder`` (``<role>.npz`` or a Minari dataset), or ``None``."""
    from morphtransfer.data import Transitions
    from morphtransfer.minari_data import dataset_path, from_minari

    npz = folder / f"{role}.npz"
    if npz.exists():
        return Transitions.load(npz), npz
    if (folder / "morphtransfer").is_dir():
        path = dataset_path(_minari_id(pair, role), folder)
        if path.exists():
            return from_minari(path), path
    return None, None


def _collect(pair: morphtransfer_envs.Pair, config: TransferConfig, folder: Path, fmt: str = "npz", progress: bool = True):
    """Both domains' datasets in ``folder``: reused when there, collected and written otherwise."""
    from morphtransfer.domains import as_domain
    from morphtransfer.minari_data import to_minari

    d = config.data
    out = []
    for role, spec, seed in (("source", pair.source_id, dataset_seeds(config)[0]), ("target", pair.target_id, dataset_seeds(config)[1])):
        domain = as_domain(spec, role)
        if domain.data is not None:  # given as a dataset: nothing to collect
            out.append(domain.data)
            continue
        data, path = _stored(folder, pair, role)
        if data is not None:
            if (data.meta.get("env_id") or data.meta.get("env")) != domain.name or data.meta.get("episodes") != d.episodes or data.meta.get("seed") != seed:
                raise ValueError(f"{path} holds other data ({data.source_name}, {data.meta.get('episodes')} episodes, "
                                 f"seed {data.meta.get('seed')}); remove it or choose another folder")
            print(f"reusing {path} ({len(data)} transitions)")
        else:
            data = domain.transitions(d.episodes, seed, workers=d.workers, max_episode_steps=d.max_episode_steps,
                                      std_floor=d.std_floor, progress=progress)
            if fmt == "minari":
                to_minari(data, _minari_id(pair, role), root=folder, env=spec if spec in gym.registry else None)
                path = folder / _minari_id(pair, role)
            else:
                path = data.save(folder / f"{role}.npz")
            print(f"wrote {path} ({len(data)} transitions, {data.n_episodes} episodes)")
        out.append(data)
    return out


def cmd_collect(args: argparse.Namespace) -> int:
    pair = _pair(args)
    config = _config(args, pair)
    seeds = _seeds(args, config)
    for c in _member_configs(config, seeds):  # with --seeds, each seed's data in <out>/seed<S> (an ensemble's members': member<S>)
        _run_data(pair, c, Path(args.out) if seeds is None else Path(args.out) / f"seed{c.seed}", args.format)
    return 0


def parse_seeds(text: str) -> list[int]:
    """``"0-4"`` -> [0, 1, 2, 3, 4]; ``"0,2,5-6"`` -> [0, 2, 5, 6]."""
    seeds: list[int] = []
    try:
        for part in text.split(","):
            low, _, high = part.strip().partition("-")
            seeds += list(range(int(low), int(high) + 1)) if high else [int(low)]
    except ValueError:
        raise ValueError(f"--seeds {text!r}: expected seeds like 0-4 or 0,2,5") from None
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"--seeds {text!r}: seeds must be distinct")
    return seeds


def _seeds(args: argparse.Namespace, config: TransferConfig) -> list[int] | None:
    """The seeds of a K-seed run (``--seeds``), or ``None`` for one run with the config's seed."""
    if not getattr(args, "seeds", None):
        return None
    if getattr(args, "seed", None) is not None:
        raise ValueError("give --seed or --seeds, not both")
    return parse_seeds(args.seeds)


def _policy(pair: morphtransfer_envs.Pair, args: argparse.Namespace):
    from morphtransfer import zoo

    if getattr(args, "policy", None):
        return zoo.load_policy_file(args.policy, algo=args.algo)
    return zoo.load_policy(pair.source_id)


def _member_configs(config: TransferConfig, seeds: list[int] | None) -> list[TransferConfig]:
    return [config] if seeds is None else [dataclasses.replace(config, seed=s) for s in seeds]


def _run_data(pair: morphtransfer_envs.Pair, config: TransferConfig, folder: Path, fmt: str = "npz") -> list:
    """A run's (source, target) datasets in ``folder``: one pair, or for an ensemble one per member in ``folder/member<S>``."""
    if config.ensemble.members == 1:
        return [_collect(pair, config, folder, fmt)]
    return [_collect(pair, c, folder / f"member{c.seed}", fmt) for c in ensemble_member_configs(config)]


def cmd_fit(args: argparse.Namespace) -> int:
    pair = _pair(args)
    config = _config(args, pair)
    seeds = _seeds(args, config)
    configs = _member_configs(config, seeds)
    out = Path(args.out)
    outs = [out] if seeds is None else [out.with_name(f"{out.stem}-seed{c.seed}{out.suffix}") for c in configs]
    if args.data:
        def stored(folder: Path) -> tuple:
            source, target = (_stored(folder, pair, role)[0] for role in ("source", "target"))
            if source is None or target is None:
                raise FileNotFoundError(f"{folder} has no source and target datasets (.npz or Minari); write them with 'collect'")
            return source, target

        folder = Path(args.data)
        member_folders = [[folder / f"member{m.seed}" for m in ensemble_member_configs(c)] for c in configs]
        if config.ensemble.members > 1 and all(f.is_dir() for fs in member_folders for f in fs):
            data = [stored(f) for fs in member_folders for f in fs]  # 'collect' with the ensemble: each member's own data
        else:
            data = [stored(folder)] * len(configs)  # one dataset, every seed's (and member's) own initialisation and sampling
    else:
        data = [d for c in configs for d in _run_data(pair, c, out.parent / ("data" if seeds is None else f"data-seed{c.seed}"))]
    policy = _policy(pair, args) if _rolls_out(config) else None
    _fit_members(pair, configs, data, outs, policy)
    return 0


def _rolls_out(config: TransferConfig) -> bool:
    """Whether the fit runs the source policy (a selection criterion, chosen or recorded, or an ensemble's pick rolls it out)."""
    return any(c in ROLLOUT_CRITERIA for c in config.selection.scored) or config.ensemble.pick != "none"


def _fit_members(pair: morphtransfer_envs.Pair, configs: list[TransferConfig], data: list, outs: list[Path], policy=None):
    """Fit one member per config (their seeds) on its (source, target) data; save each model to its path."""
    from morphtransfer.domains import as_domain, with_env
    from morphtransfer.maps import EnsembleMaps, fit_seeds

    envs = {role: as_domain(env_id, role).env for role, env_id in (("source", pair.source_id), ("target", pair.target_id))}
    sources = [with_env(as_domain(s, "source"), envs["source"]) for s, _ in data]  # the envs: for evaluation and a derived action prior
    targets = [with_env(as_domain(t, "target"), envs["target"]) for _, t in data]
    start = time.time()
    members = fit_seeds(sources, targets, [c.seed for c in configs], config=configs[0], policy=policy)
    seconds = time.time() - start
    # every single fit, an ensemble's members in its place
    fits = [(m, r) for maps, report in members for m, r in (zip(maps.members, report.members) if report.members else [(maps, report)])]
    reports = [r for _, r in fits]
    found = reports[0].action_prior
    if found.get("report"):
        print("action prior derived from the robots' models:\n" + "\n".join(found["report"]))
    if "scores" in found:  # discovered per seed
        for maps, report in fits:
            print(f"seed {maps.config.seed}: pairing {report.action_prior['chosen']} of {report.action_prior['candidates']} "
                  f"candidates (closed-loop effect errors {[round(x, 4) for x in report.action_prior['scores']]}): "
                  f"source_to_target {maps.config.action_prior.source_to_target}, signs {maps.config.action_prior.source_to_target_signs}")
    for maps, report in fits:
        if "blend" in report.action_prior:  # action_prior.held_motors: blend
            b = report.action_prior["blend"]
            how = (f"state realism {b['scores'][b['chosen']]:.4f}, the lowest of {len(b['scores'])} blends" if "scores" in b
                   else "action_prior.held_blend")
            print(f"seed {maps.config.seed}: held target motors {b['motors']} driven by the blend {b['chosen_rows']} of the source "
                  f"motors ({how})")
    for (maps, _), out in zip(members, outs):
        maps.save(out)
        if isinstance(maps, EnsembleMaps):
            member_seeds = maps.selection["ensemble"]["seeds"]
            chosen = [m.selection.get("chosen", {}).get("step") for m in maps.members]
            print(f"wrote {out} (seed {maps.config.seed}: the {maps.combine} of {len(member_seeds)} members, seeds "
                  f"{member_seeds[0]}-{member_seeds[-1]}, by {maps.config.selection.criterion} at steps {chosen})")
            pick = maps.selection["ensemble"].get("pick")
            if pick:
                print(f"  picked by {pick['by']}: {pick['chosen']} acts alone (the members scored "
                      f"{', '.join(f'{x:.3f}' for x in pick['member_scores'])}, their {maps.combine} {pick['combine_score']:.3f}; "
                      "no reward read)")
        else:
            print(f"wrote {out} (seed {maps.config.seed}; selection: {maps.selection})")
    print(f"fit of {len(members)} seed(s) in {seconds:.0f} s" + (f" ({len(reports)} members)" if len(reports) > len(members) else ""))
    return members, seconds


#: The reward-free criteria that score every seed's maps on rollouts from the same episode seeds, so that
#: their scores rank the seeds of a ``--seeds`` run (the held-out losses differ in data from seed to seed).
PICKING_CRITERIA = tuple(c for c in ROLLOUT_CRITERIA if c != "target-return")


def _share_of_oracle(value: float, baselines: dict[str, Any]) -> float | None:
    """``value`` as a share of the oracle's return (None where the oracle's return is not positive)."""
    oracle = baselines["oracle_in_source"]["return_mean"]
    return value / oracle if oracle > 0 else None


def _baselines(pair: morphtransfer_envs.Pair, policy, config: TransferConfig) -> dict[str, Any]:
    """The source policy in its own robot (the oracle), random actions in the target and the target holding still."""
    from morphtransfer.evaluation import reference_returns

    return reference_returns(pair.source_id, pair.target_id, policy, config.eval)


def _evaluate(pair: morphtransfer_envs.Pair, wrapper, policy, config: TransferConfig, out_dir: Path,
              baselines: dict[str, Any] | None = None, extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """Roll out the transferred policy; write results.json (with ``extra``) and alignment.csv."""
    from morphtransfer.domains import as_domain
    from morphtransfer.evaluation import evaluate_transfer

    e = config.eval
    result = evaluate_transfer(wrapper, policy, episodes=e.episodes, seed=e.seed, deterministic=e.deterministic,
                               source_coords=pair.source_coords, target_coords=pair.target_coords,
                               num_envs=e.num_envs, make_env=as_domain(pair.target_id, "target").env_factory())
    summary: dict[str, Any] = {"pair": pair.name, "method": config.method, "seed": config.seed, "transfer": result,
                               "selection": wrapper.selection}
    success = f", success {result['success_rate']:.0%}" if "success_rate" in result else ""
    print(f"{pair.name} [{config.method}, seed {config.seed}] transferred return {result['return_mean']:.1f} +- "
          f"{result['return_std']:.1f}{success}; alignment error (L2) {result['alignment_l2_mean']:.3f}")
    if baselines:
        summary.update(baselines)
        oracle, random = baselines["oracle_in_source"]["return_mean"], baselines["random_policy_in_target"]["return_mean"]
        share = (result["return_mean"] - random) / (oracle - random) if oracle != random else float("nan")
        summary["share_of_random_to_oracle_gap"] = share
        of_oracle = _share_of_oracle(result["return_mean"], baselines)
        of_oracle = "" if of_oracle is None else f" ({of_oracle:.0%} of the oracle's return)"
        still = f"; holding still in target {baselines['still_in_target']['return_mean']:.1f}" if "still_in_target" in baselines else ""
        print(f"  oracle (source policy in source) {oracle:.1f}; random policy in target {random:.1f}{still}; "
              f"transfer closes {share:.0%} of the random-to-oracle gap{of_oracle}")
    summary.update(extra or {})
    _write_json(out_dir / "results.json", summary)
    _write_alignment_csv(out_dir / "alignment.csv", result)
    return summary


def _recorded_picks(pair: morphtransfer_envs.Pair, maps, report, policy, folder: Path,
                    baselines: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Save and evaluate the checkpoint each recorded criterion (``selection.record``) would have chosen.

    Each goes to ``folder/recorded/<criterion>/`` (model.pt, results.json, alignment.csv), evaluated
    on the same episodes as the chosen maps, so that one fit answers for every criterion it scored:
    each pick is the checkpoint a fit choosing by that criterion keeps, where scoring draws no
    training noise (:func:`morphtransfer.maps.recorded_choice`), and otherwise its pick among this
    fit's checkpoints.
    Returns ``{criterion: {return_mean, return_std, chosen, folder}}``; empty where the recorded
    checkpoints are not what a fit of their own would keep (an ensemble, policy-data rounds or a
    blend refine the maps after the choice).
    """
    from morphtransfer.domains import as_domain
    from morphtransfer.maps import recorded_choice
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    if not report.recorded_states or report.members or report.rounds or "blend" in report.action_prior:
        return {}
    picks = {}
    for criterion in report.recorded_states:
        chosen = recorded_choice(maps, report, criterion)
        out = folder / "recorded" / criterion
        out.mkdir(parents=True, exist_ok=True)
        chosen.save(out / "model.pt")
        print(f"  the checkpoint {criterion} chose (recorded), {out}:")
        wrapper = CrossDomainTransferWrapper(as_domain(pair.target_id, "target").make_env("target"), chosen)
        result = _evaluate(pair, wrapper, policy, chosen.config, out, baselines)["transfer"]
        picks[criterion] = {"return_mean": result["return_mean"], "return_std": result["return_std"],
                            "chosen": chosen.selection.get("chosen"), "folder": str(out.relative_to(folder))}
    return picks


def cmd_evaluate(args: argparse.Namespace) -> int:
    from morphtransfer.domains import as_domain
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    pair = _pair(args)
    wrapper = CrossDomainTransferWrapper.load(args.model, as_domain(pair.target_id, "target").make_env("target"))
    config = wrapper.config
    if args.episodes:
        config = dataclasses.replace(config, eval=dataclasses.replace(config.eval, episodes=args.episodes))
    policy = _policy(pair, args)
    _evaluate(pair, wrapper, policy, config, Path(args.out), None if args.no_baselines else _baselines(pair, policy, config))
    return 0


def cmd_transfer(args: argparse.Namespace) -> int:
    import statistics

    from morphtransfer.domains import as_domain
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    pair = _pair(args)
    config = _config(args, pair)
    seeds = _seeds(args, config)
    configs = _member_configs(config, seeds)
    presets = "".join(f"-{Path(p).stem}" for p in args.preset or [])  # quick runs never share a folder with full ones
    run = f"seed{config.seed}" if seeds is None else f"seeds{args.seeds.replace(',', '_')}"
    out = Path(args.out or f"runs/{pair.name}-{config.method}-{run}{presets}")
    folders = [out] if seeds is None else [out / f"seed{c.seed}" for c in configs]
    for folder, c in zip(folders, configs):
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "config.json").write_text(json.dumps(to_dict(c), indent=2))
    policy = _policy(pair, args)
    data = [d for c, folder in zip(configs, folders) for d in _run_data(pair, c, folder / "data")]
    members, fit_seconds = _fit_members(pair, configs, data, [f / "model.pt" for f in folders],
                                        policy if _rolls_out(config) else None)
    baselines = _baselines(pair, policy, config)
    summaries = []
    for (maps, report), folder in zip(members, folders):
        wrapper = CrossDomainTransferWrapper(as_domain(pair.target_id, "target").make_env("target"), maps)
        extra = {"fit_seconds": round(fit_seconds, 1), "seeds_fitted_together": len(members), "throughput": report.throughput,
                 "checkpoints": [h for h in report.history if "selection_score" in h]}
        if report.members:
            extra["ensemble"] = {**maps.selection["ensemble"],
                                 "member_checkpoints": [[h for h in r.history if "selection_score" in h] for r in report.members]}
        if report.action_prior:
            extra["action_prior"] = report.action_prior
        if report.shared_state:
            extra["shared_state"] = report.shared_state
        if report.members and report.members[0].action_prior:  # each member's pairing (a discovered one is its own)
            extra["ensemble"]["action_priors"] = [r.action_prior for r in report.members]
        if report.rounds:
            extra["rounds"] = report.rounds
        picks = _recorded_picks(pair, maps, report, policy, folder, baselines)
        if picks:
            extra["recorded_picks"] = picks
        summaries.append(_evaluate(pair, wrapper, policy, maps.config, folder, baselines, extra))
    if seeds is not None:
        returns = [s["transfer"]["return_mean"] for s in summaries]
        shares = [s["share_of_random_to_oracle_gap"] for s in summaries]
        over = {"return_mean": statistics.mean(returns), "return_std": statistics.pstdev(returns),
                "share_of_random_to_oracle_gap_mean": statistics.mean(shares)}
        criterion = config.selection.criterion
        if criterion in PICKING_CRITERIA and all(s["selection"].get("best_score") is not None for s in summaries):
            # the rollout scores run every seed's maps from the same episode seeds: one reward-free pick over them
            # (a rank sum ranks within its fit: over the seeds, the ranks of its parts' scores among the seeds)
            from morphtransfer.training import rank_sum

            score = ([s["selection"]["best_score"] for s in summaries] if criterion not in RANK_SUM_CRITERIA else
                     rank_sum(*([s["selection"]["parts"][p] for s in summaries] for p in RANK_SUM_CRITERIA[criterion])).tolist())
            k = min(range(len(summaries)), key=lambda i: score[i])
            over["picked"] = {"by": criterion, "seed": summaries[k]["seed"], "score": score[k],
                              "return_mean": returns[k], "share_of_random_to_oracle_gap": shares[k],
                              "share_of_oracle": _share_of_oracle(returns[k], baselines)}
        for criterion in summaries[0].get("recorded_picks", {}):
            picked = [s["recorded_picks"][criterion]["return_mean"] for s in summaries]
            over.setdefault("recorded_picks", {})[criterion] = {"per_seed": picked, "return_mean": statistics.mean(picked),
                                                                "return_std": statistics.pstdev(picked)}
        _write_json(out / "results.json", {
            "pair": pair.name, "method": config.method, "seeds": seeds, "fit_seconds": round(fit_seconds, 1), **baselines,
            "per_seed": [{"seed": s["seed"], "return_mean": s["transfer"]["return_mean"], "return_std": s["transfer"]["return_std"],
                          "share_of_random_to_oracle_gap": s["share_of_random_to_oracle_gap"], "selection": s["selection"],
                          **({"recorded_picks": s["recorded_picks"]} if "recorded_picks" in s else {})}
                         for s in summaries],
            "over_seeds": over,
        })
        print(f"{pair.name} [{config.method}] seeds {args.seeds}: per seed " + " / ".join(f"{r:.1f}" for r in returns)
              + f"; over seeds {over['return_mean']:.1f} +- {over['return_std']:.1f} "
              f"({over['share_of_random_to_oracle_gap_mean']:.0%} of the random-to-oracle gap on average)")
        for criterion, picked in over.get("recorded_picks", {}).items():
            print(f"  had {criterion} chosen (recorded): per seed " + " / ".join(f"{r:.1f}" for r in picked["per_seed"])
                  + f"; over seeds {picked['return_mean']:.1f} +- {picked['return_std']:.1f}")
        if "picked" in over:
            pick = over["picked"]
            oracle = "" if pick["share_of_oracle"] is None else f", {pick['share_of_oracle']:.0%} of the oracle"
            print(f"  the seed the {pick['by']} score picks (no target reward read): seed {pick['seed']}, "
                  f"return {pick['return_mean']:.1f} ({pick['share_of_random_to_oracle_gap']:.0%} of the gap{oracle}); "
                  f"its maps: {out / ('seed' + str(pick['seed'])) / 'model.pt'}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from morphtransfer.bench import adopt_fit, load_bench, run_bench

    spec = load_bench(args.file)
    for folder in args.adopt or []:
        run, path, added = adopt_fit(spec, folder, args.out)
        returns = json.loads(path.read_text())["returns"]
        mean = sum(returns) / len(returns)
        print(f"{folder}: {'adopted as' if added else 'already in the bench as'} {run.cell}, seed {run.seed}: {mean:.1f} ({path.parent})")
    cache = {} if args.data_cache is None else {"data_cache": None if args.data_cache == "none" else args.data_cache}
    result = run_bench(spec, out=args.out, workers=args.workers, ray_address=args.ray,
                       make_missing=not (args.tables_only or args.adopt), **cache)
    missing = len(spec.runs()) - len(result.runs)
    print(f"bench {spec.name}: {len(result.runs)} runs ({result.computed} computed, {len(result.runs) - result.computed} read back"
          + (f", {missing} missing" if missing else "") + f"); wrote {result.out / 'TABLE.md'}, results.json, results.csv")
    return 0


def cmd_train_source(args: argparse.Namespace) -> int:
    from morphtransfer.sources import train_source

    config = load_source_config(args.config or args.env_id, total_steps=args.steps, seed=args.seed)
    run_dir = Path(args.run_dir or f"runs/sources/{config.env_id.split('/')[-1]}-seed{config.seed}")
    results = train_source(config, run_dir, progress=not args.no_progress)
    success = f", success {results['success_rate']:.0%}" if "success_rate" in results else ""
    print(f"{config.env_id}: return {results['return_mean']:.1f} +- {results['return_std']:.1f}{success} over "
          f"{results['eval_episodes']} episodes after {results['steps']} steps ({results['wall_time_s']:.0f} s); {run_dir}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="morphtransfer", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    def pair_command(name: str, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text)
        p.add_argument("pair", nargs="?", help="pair name (see 'morphtransfer pairs'); leave out to give --source and --target")
        p.add_argument("--source", metavar="DOMAIN", help=DOMAIN_HELP.format(role="source"))
        p.add_argument("--target", metavar="DOMAIN", help=DOMAIN_HELP.format(role="target"))
        p.add_argument("--config", help="a config YAML instead of configs/<pair>.yaml")
        p.add_argument("--preset", action="append", help="overlay configs/presets/NAME.yaml (e.g. quick)")
        p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override one config value, e.g. train.phase1_steps=500")
        p.add_argument("--seed", type=int, help="run seed (default: the config's)")
        p.add_argument("--seeds", metavar="SEEDS", help="several seeds in one batched fit, e.g. 0-4 or 0,2,5 (one model and results per seed)")
        return p

    sub.add_parser("pairs", help="list the registered pairs and their dims").set_defaults(func=cmd_pairs)

    p = sub.add_parser("pairing", help="derive the action prior (which motor copies which) from the robots' MuJoCo models")
    p.add_argument("pair", nargs="?", help="pair name; leave out to give --source and --target")
    p.add_argument("--source", metavar="DOMAIN", help="source env (ID or module:factory)")
    p.add_argument("--target", metavar="DOMAIN", help="target env (ID or module:factory)")
    p.set_defaults(func=cmd_pairing)

    p = pair_command("collect", "collect the unpaired random-action datasets of a pair")
    p.add_argument("--out", required=True, help="folder for source.npz and target.npz (or the Minari datasets)")
    p.add_argument("--format", choices=["npz", "minari"], default="npz",
                   help="npz (default) or minari: Minari datasets morphtransfer/<pair>-{source,target}-v0 under --out")
    p.set_defaults(func=cmd_collect)

    p = pair_command("fit", "learn the maps of a pair and save them")
    p.add_argument("--method", choices=sorted(METHODS), help="see morphtransfer.methods (default: the config's)")
    p.add_argument("--data", help="folder written by 'collect', .npz or Minari (default: collect next to --out)")
    p.add_argument("--out", required=True, help="checkpoint file to write (e.g. runs/ecc.pt)")
    p.add_argument("--policy", help="source policy zip (only for selection.criterion=target-return)")
    p.add_argument("--algo", default="td3", help="SB3 algorithm of --policy")
    p.set_defaults(func=cmd_fit)

    p = sub.add_parser("evaluate", help="return and alignment error of a transferred policy")
    p.add_argument("pair", nargs="?", help="pair name; leave out to give --source and --target")
    p.add_argument("--source", metavar="DOMAIN", help="source env (ID or module:factory) for the oracle rollouts")
    p.add_argument("--target", metavar="DOMAIN", help="target env (ID or module:factory)")
    p.add_argument("--model", required=True, help="checkpoint written by 'fit'")
    p.add_argument("--policy", help="source policy zip (default: the shipped policy of the source env)")
    p.add_argument("--algo", default="td3")
    p.add_argument("--episodes", type=int, help="episodes (default: the model's config)")
    p.add_argument("--no-baselines", action="store_true", help="skip the oracle and random-policy rollouts")
    p.add_argument("--out", required=True, help="folder for results.json and alignment.csv")
    p.set_defaults(func=cmd_evaluate)

    p = pair_command("transfer", "collect, fit and evaluate a pair in one go")
    p.add_argument("--method", choices=sorted(METHODS), help="see morphtransfer.methods (default: the config's)")
    p.add_argument("--policy", help="source policy zip (default: the shipped policy)")
    p.add_argument("--algo", default="td3")
    p.add_argument("--out", help="run folder (default: runs/<pair>-<method>-seed<seed>[-<preset>])")
    p.set_defaults(func=cmd_transfer)

    p = sub.add_parser("train-source", help="train a source policy with SB3 (resumes from checkpoints)")
    p.add_argument("env_id", help="e.g. MorphTransfer/Swimmer-v0")
    p.add_argument("--config", help="a YAML instead of configs/sources/<Name>-v0.yaml")
    p.add_argument("--steps", type=int, help="total environment steps (default: the config's)")
    p.add_argument("--seed", type=int, help="seed (default: the config's)")
    p.add_argument("--run-dir", help="checkpoint/results folder (default: runs/sources/<Name>-v0-seed<seed>)")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=cmd_train_source)

    p = sub.add_parser("bench", help="methods x pairs x seeds from a bench file: results.json, results.csv, TABLE.md")
    p.add_argument("file", help="a bench YAML, e.g. benchmarks/smoke.yaml (see morphtransfer.bench)")
    p.add_argument("--out", help="output folder (default: runs/bench/<name>); finished runs there are read back, not rerun")
    p.add_argument("--data-cache", metavar="DIR", help="folder of the random-action datasets that runs share "
                   "(default: runs/bench-data; 'none': every run collects its own)")
    p.add_argument("--workers", type=int, default=1, help="local worker processes, one run each (default 1)")
    p.add_argument("--ray", metavar="ADDRESS", help="send each run to this Ray cluster as a task (optional extra [ray])")
    p.add_argument("--tables-only", action="store_true", help="write the tables from the runs already made; make none")
    p.add_argument("--adopt", nargs="+", metavar="DIR", help="take these 'morphtransfer transfer' run folders in as the bench runs "
                   "whose config they have (their maps evaluated again), then write the tables; makes no other run")
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    from morphtransfer.training import TrainingDivergedError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (KeyError, ValueError, FileNotFoundError, TypeError, ImportError, gym.error.Error, TrainingDivergedError) as exc:
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"morphtransfer {args.command}: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
