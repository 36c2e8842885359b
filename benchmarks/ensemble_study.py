"""Fitted maps of several seeds as ensembles: every subset of a size, median and mean.

    python benchmarks/ensemble_study.py PAIR RUN_DIR [RUN_DIR ...] [--sizes 1,3,5] [--episodes 5] [--out FILE.json]

Each RUN_DIR holds a ``model.pt``. One of one seed (``morphtransfer transfer --seed S`` or
a seed's folder of ``--seeds``) joins a pool: for each subset of the pool of the given
sizes, the members' maps act as one :class:`morphtransfer.EnsembleMaps` (the
coordinate-wise median, and the mean, of their translations); a size of 1 is each seed
alone. One of an ensemble (``--set ensemble.members=K``) is evaluated as it is, with the
other combine, and member by member. The pair's shipped source policy runs through each
in the target for ``--episodes`` episodes from the config's evaluation seed. No reward is
read in making the ensembles; the returns are the evaluation.

With ``--realism EPISODES`` every candidate (a member alone, the median, the mean) also
gets the state-realism score of its translations, as ``ensemble.pick: realism`` computes
it (:func:`morphtransfer.maps.realism_scorer`: that many episodes of each policy from the
config's rollout seed, ``selection.realism_drop`` left out, or ``--drop``'s dims), and each saved ensemble's
pick is printed against its members' mean and best: the member ``ensemble.pick:
realism`` lets act (the lowest-scoring member), and for comparison the lowest of the
members and the median, and of all candidates with the mean among them (the JSON keeps
the scores; ``summarize.py`` derives the picks from them).
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import statistics
from pathlib import Path

import gymnasium as gym
import torch
from selection_study import spearman

import morphtransfer_envs
from morphtransfer import CrossDomainTransferWrapper, EnsembleMaps, TransferMaps, load_maps
from morphtransfer.cli import parse_seeds
from morphtransfer.evaluation import evaluate_transfer
from morphtransfer.maps import realism_scorer, rollout_seed_of
from morphtransfer.zoo import load_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pair")
    parser.add_argument("runs", nargs="+", help="folders with a model.pt each")
    parser.add_argument("--sizes", default="1,3,5", help="ensemble sizes of the pool's subsets, e.g. 1,3,5")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--out", help="write the returns to this JSON file")
    parser.add_argument("--realism", type=int, default=0, metavar="EPISODES",
                        help="also score every candidate by state realism on this many episodes, and pick by it")
    parser.add_argument("--drop", metavar="DIMS",
                        help="source observation dims the realism score leaves out instead of the config's "
                             "selection.realism_drop, e.g. 0,1,29-106 ('' for none)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    pair = morphtransfer_envs.get_pair(args.pair)
    env = gym.make(pair.target_id)
    policy = load_policy(pair.source_id)
    loaded = [load_maps(Path(r) / "model.pt", env) for r in args.runs]
    members = [m for m in loaded if isinstance(m, TransferMaps)]
    seeds = [m.config.seed for m in members]
    eval_seed = loaded[0].config.eval.seed

    def run(maps) -> float:
        return evaluate_transfer(CrossDomainTransferWrapper(env, maps), policy, episodes=args.episodes, seed=eval_seed,
                                 progress=False)["return_mean"]

    config = loaded[0].config
    drop = config.selection.realism_drop if args.drop is None else (parse_seeds(args.drop) if args.drop else [])
    config = dataclasses.replace(config, selection=dataclasses.replace(config.selection, realism_episodes=max(args.realism, 1),
                                                                       realism_drop=drop))
    realism = realism_scorer(config, policy, gym.make(pair.source_id), env) if args.realism else None

    ensembles = []
    for path, ensemble in zip(args.runs, loaded):
        if isinstance(ensemble, EnsembleMaps):
            row = {"run": path, "seed": ensemble.config.seed, "members": [m.config.seed for m in ensemble.members]}
            for combine in ("median", "mean"):
                row[combine] = run(EnsembleMaps(ensemble.members, ensemble.config, combine))
            row["alone"] = [run(m) for m in ensemble.members]
            if args.realism:
                row["realism"] = {combine: realism(EnsembleMaps(ensemble.members, ensemble.config, combine)) for combine in ("median", "mean")}
                row["realism"]["alone"] = [realism(m) for m in ensemble.members]
            ensembles.append(row)
            print(json.dumps(row), flush=True)
    rows = []
    for size in (int(s) for s in args.sizes.split(",")):
        if not 1 <= size <= len(members):  # a pool of single fits only (0: none)
            continue
        for subset in itertools.combinations(range(len(members)), size):
            row = {"seeds": [seeds[i] for i in subset]}
            for combine in ("median", "mean") if size > 1 else ("median",):
                maps = EnsembleMaps([members[i] for i in subset], members[subset[0]].config, combine)
                key = combine if size > 1 else "alone"
                row[key] = run(maps)
                if args.realism:
                    row[f"realism {key}"] = realism(maps)
            rows.append(row)
            print(json.dumps(row), flush=True)
    summary = {}
    for size in sorted({len(r["seeds"]) for r in rows}):
        for key in ("alone", "median", "mean"):
            values = [r[key] for r in rows if len(r["seeds"]) == size and key in r]
            if values:
                summary[f"{size} {key}"] = {"mean": statistics.mean(values), "min": min(values), "max": max(values), "subsets": len(values)}
                print(f"size {size} {key:6s}: mean {statistics.mean(values):8.1f}, min {min(values):8.1f}, max {max(values):8.1f} "
                      f"over {len(values)} subsets")
    for key in ("median", "mean"):
        if ensembles:
            values = [e[key] for e in ensembles]
            print(f"the {len(values)} ensembles by their {key:6s}: " + " / ".join(f"{v:.1f}" for v in values)
                  + f"; mean {statistics.mean(values):.1f} +- {statistics.pstdev(values):.1f}")
    if ensembles:
        alone = [v for e in ensembles for v in e["alone"]]
        print(f"their {len(alone)} members alone: mean {statistics.mean(alone):.1f} +- {statistics.pstdev(alone):.1f}")
    if args.realism and ensembles:
        def lowest(e: dict, keys: tuple[str, ...]) -> float:
            """The return of the candidate with the lowest realism score among the members and ``keys``."""
            scored = [*zip(e["realism"]["alone"], e["alone"]), *((e["realism"][k], e[k]) for k in keys)]
            return min(scored)[1]

        for keys, label in (((), "ensemble.pick, the pick of the members"), (("median",), "the pick of the members and the median"),
                            (("median", "mean"), "the pick of members, median and mean")):
            values = [lowest(e, keys) for e in ensembles]
            print(f"by realism, {label}: " + " / ".join(f"{v:.1f}" for v in values)
                  + f"; mean {statistics.mean(values):.1f} +- {statistics.pstdev(values):.1f}")
        best = [max(e["alone"]) for e in ensembles]
        print(f"the best member (hindsight): mean {statistics.mean(best):.1f}")
    if args.realism and rows:
        scored = [(r[f"realism {k}"], r[k]) for r in rows for k in ("alone", "median", "mean") if k in r]
        picked = min(scored)
        print(f"over all {len(scored)} subset candidates: Spearman {spearman(*map(list, zip(*scored))):+.2f}, "
              f"the pick returns {picked[1]:.1f} (best {max(v for _, v in scored):.1f})")
    if args.out:
        Path(args.out).write_text(json.dumps({"pair": pair.name, "runs": args.runs, "episodes": args.episodes, "eval_seed": eval_seed,
                                              "ensembles": ensembles, "subsets": rows, "summary": summary,
                                              "realism": {"episodes": args.realism, "drop": config.selection.realism_drop,
                                                          "rollout_seed": rollout_seed_of(config)} if args.realism else None},
                                             indent=2))


if __name__ == "__main__":
    main()
