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
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
from pathlib import Path

import gymnasium as gym
import torch

import morphtransfer_envs
from morphtransfer import CrossDomainTransferWrapper, EnsembleMaps, TransferMaps, load_maps
from morphtransfer.evaluation import evaluate_transfer
from morphtransfer.zoo import load_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pair")
    parser.add_argument("runs", nargs="+", help="folders with a model.pt each")
    parser.add_argument("--sizes", default="1,3,5", help="ensemble sizes of the pool's subsets, e.g. 1,3,5")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--out", help="write the returns to this JSON file")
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

    ensembles = []
    for path, ensemble in zip(args.runs, loaded):
        if isinstance(ensemble, EnsembleMaps):
            row = {"run": path, "seed": ensemble.config.seed, "members": [m.config.seed for m in ensemble.members]}
            for combine in ("median", "mean"):
                row[combine] = run(EnsembleMaps(ensemble.members, ensemble.config, combine))
            row["alone"] = [run(m) for m in ensemble.members]
            ensembles.append(row)
            print(json.dumps(row), flush=True)
    rows = []
    for size in (int(s) for s in args.sizes.split(",")):
        if size > len(members):
            continue
        for subset in itertools.combinations(range(len(members)), size):
            row = {"seeds": [seeds[i] for i in subset]}
            for combine in ("median", "mean") if size > 1 else ("median",):
                row[combine if size > 1 else "alone"] = run(EnsembleMaps([members[i] for i in subset], members[subset[0]].config, combine))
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
    if args.out:
        Path(args.out).write_text(json.dumps({"pair": pair.name, "runs": args.runs, "episodes": args.episodes, "eval_seed": eval_seed,
                                              "ensembles": ensembles, "subsets": rows, "summary": summary}, indent=2))


if __name__ == "__main__":
    main()
