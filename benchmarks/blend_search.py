"""Drive a held motor by a blend of source motors, chosen by state realism: the search, and what every blend returns.

    python benchmarks/blend_search.py RUN_FOLDER [--episodes 10] [--study-episodes 2] [--out results/pairing/NAME]
    python benchmarks/blend_search.py --handmade swimmer-4link [--study-episodes 2] [--strategy beam]
    python benchmarks/blend_search.py RUN_FOLDER --rows "[[-0.5, 0.5]]" --out ...

RUN_FOLDER is a ``morphtransfer transfer PAIR --seeds ...`` output whose maps keep their joint
table as the action maps (``dcc-table``): for each ``seed<S>/model.pt`` the held motors' rows
are searched (:func:`morphtransfer.pairing.search_rows`, as ``search_blends`` searches: every
blend with weights in ``BLEND_VALUES``, or a beam search over them where there are more
than ``BLEND_CANDIDATE_LIMIT`` or ``--strategy beam`` asks, each scored by the state
realism of its rollouts; no target reward read),
the chosen table is evaluated with the run's own evaluation settings, and, for the study
alone, every candidate's return is measured (``--study-episodes`` episodes, the target
reward read only to report it), so that it can be seen how well realism ranks the blends:
the Spearman correlation of realism with return, and the chosen blend's regret against the
best in hindsight. ``--handmade PAIR`` does the same with the pair's hand-made G0 instead of
a learned state map. ``--rows`` instead evaluates the run's maps (each seed's chosen
checkpoint) with the held motors driven by those rows, no search. Writes ``results.json`` to
``--out``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import morphtransfer_envs
from morphtransfer import load_transfer_config
from morphtransfer.bench import _evaluation, handmade_maps
from morphtransfer.data import library_versions, machine
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer.maps import load_maps, realism_scorer
from morphtransfer.pairing import BLEND_STRATEGIES, BLEND_VALUES, blended, held_motors, search_rows, with_action_prior
from morphtransfer.wrapper import CrossDomainTransferWrapper
from morphtransfer.zoo import load_policy

sys.path.insert(0, str(Path(__file__).resolve().parent))
from selection_study import spearman  # noqa: E402  (the one rank correlation of the studies)

STUDY_SEED = 1000  #: the study's episodes: seeds 1000.. (the evaluation's own seeds are the run config's)


def search(config, retable, pair_name: str, policy, study_episodes: int, strategy: str = "auto") -> dict:
    """The realism search over the held motors of ``config``'s table, each candidate's return, and the pick's evaluation.

    ``retable(prior)``: the maps with their joint table ``prior``.
    """
    pair = morphtransfer_envs.get_pair(pair_name)
    source, target = gym.make(pair.source_id), gym.make(pair.target_id)
    reads = source.action_space.shape[0]
    motors = held_motors(config.action_prior, reads)
    realism_of = realism_scorer(config, policy, source, target)
    returns: list[float] = []  # in the order the search scores its candidates

    def score(candidate) -> float:
        maps = retable(candidate)
        realism = float(realism_of(maps))
        returns.append(evaluate_in_env(CrossDomainTransferWrapper(target, maps), policy, study_episodes, STUDY_SEED)["return_mean"])
        print(f"  {[candidate.source_to_target_weights[m] for m in motors]}: realism {realism:.4f}, return {returns[-1]:.1f}", flush=True)
        return realism

    found = search_rows(config.action_prior, motors, reads, score, strategy=strategy)
    rows = [{"rows": r, "realism": s, "study_return": ret} for r, s, ret in zip(found.rows, found.scores, returns)]
    chosen = found.chosen
    out = {"motors": motors, "values": list(BLEND_VALUES), "strategy": found.strategy, "candidates": rows, "chosen": chosen, "chosen_rows": rows[chosen]["rows"],
           "spearman_realism_return": spearman(found.scores, returns), "regret": max(returns) - returns[chosen],
           "best_rows": rows[int(np.argmax(returns))]["rows"],
           "evaluation": {"chosen": _evaluation(pair_name, config.eval, retable(found.prior), policy),
                          "held": _evaluation(pair_name, config.eval, retable(blended(config.action_prior, motors, [[0.0] * reads] * len(motors), reads)),
                                              policy)}}  # held as a row of zeros, as the search scored it
    print(f"  chosen {out['chosen_rows']}: {np.mean(out['evaluation']['chosen']['returns']):.1f} (held: "
          f"{np.mean(out['evaluation']['held']['returns']):.1f}); Spearman {out['spearman_realism_return']:+.2f}, "
          f"regret {out['regret']:.1f}", flush=True)
    return out


def given_rows(maps, rows: list[list[float]], pair_name: str, policy) -> dict:
    """``maps`` with its held motors driven by ``rows``, and held, each evaluated with the run's own settings."""
    reads = maps.action_space.shape[0]
    prior = maps.config.action_prior
    motors = held_motors(prior, reads)
    blend = blended(prior, motors, rows, reads)  # rows that do not fit the held motors fail here
    out = {"motors": motors, "chosen_rows": rows,
           "evaluation": {k: _evaluation(pair_name, maps.config.eval, with_action_prior(maps, p), policy) for k, p in (("chosen", blend), ("held", prior))}}
    print(f"  rows {rows}: {np.mean(out['evaluation']['chosen']['returns']):.1f} (held: {np.mean(out['evaluation']['held']['returns']):.1f})",
          flush=True)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", nargs="?", help="a 'morphtransfer transfer --seeds' output folder of dcc-table maps")
    parser.add_argument("--handmade", metavar="PAIR", help="instead: the pair's hand-made G0 as the state map")
    parser.add_argument("--study-episodes", type=int, default=2)
    parser.add_argument("--strategy", choices=BLEND_STRATEGIES, default="auto",
                        help="every blend, or a beam search (auto: every blend where there are at most BLEND_CANDIDATE_LIMIT)")
    parser.add_argument("--rows", type=json.loads, help="instead of the search: the held motors' rows to evaluate, as JSON")
    parser.add_argument("--out", required=True, help="folder for results.json")
    args = parser.parse_args()
    if bool(args.folder) == bool(args.handmade) or (args.rows and not args.folder):
        raise SystemExit("give a run folder or --handmade PAIR (--rows: with a run folder)")
    torch.set_num_threads(1)
    start, results = time.time(), {"command": " ".join(sys.argv), "versions": library_versions(), "machine": machine(),
                                    "study_episodes": args.study_episodes, "study_seeds": [STUDY_SEED, STUDY_SEED + args.study_episodes - 1]}
    if args.handmade:
        config = load_transfer_config(args.handmade)
        pair = morphtransfer_envs.get_pair(args.handmade)
        policy = load_policy(pair.source_id)
        retable = lambda prior: handmade_maps(args.handmade, dataclasses.replace(config, action_prior=prior))  # noqa: E731
        results.update(pair=args.handmade, handmade=search(config, retable, args.handmade, policy, args.study_episodes, args.strategy))
    else:
        folder = Path(args.folder)
        summary = json.loads((folder / "results.json").read_text())
        seeds = sorted(int(p.name[4:]) for p in folder.glob("seed*") if (p / "model.pt").exists())
        if not seeds:
            raise SystemExit(f"{folder}: no seed*/model.pt")
        pair_name = json.loads((folder / f"seed{seeds[0]}" / "results.json").read_text())["pair"]
        pair = morphtransfer_envs.get_pair(pair_name)
        policy = load_policy(pair.source_id)
        results.update(pair=pair_name, folder=str(folder), seeds={})
        for seed in seeds:
            print(f"seed {seed}", flush=True)
            maps = load_maps(folder / f"seed{seed}" / "model.pt", gym.make(pair.target_id))
            if args.rows:
                results["seeds"][seed] = given_rows(maps, args.rows, pair_name, policy)
                continue
            results["seeds"][seed] = search(maps.config, lambda prior, m=maps: with_action_prior(m, prior), pair_name, policy,
                                            args.study_episodes, args.strategy)
        chosen = [float(np.mean(r["evaluation"]["chosen"]["returns"])) for r in results["seeds"].values()]
        held = [float(np.mean(r["evaluation"]["held"]["returns"])) for r in results["seeds"].values()]
        results["over_seeds"] = {"chosen": chosen, "chosen_mean": statistics.mean(chosen), "chosen_std": statistics.pstdev(chosen),
                                 "held": held, "held_mean": statistics.mean(held), "held_std": statistics.pstdev(held)}
        results["fit_summary"] = {k: summary.get(k) for k in ("config", "oracle") if k in summary}
        print(f"chosen blends: {' / '.join(f'{c:.1f}' for c in chosen)}, {statistics.mean(chosen):.1f} +- {statistics.pstdev(chosen):.1f} "
              f"(held: {statistics.mean(held):.1f} +- {statistics.pstdev(held):.1f})", flush=True)
    results["seconds"] = round(time.time() - start, 1)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out / 'results.json'}")


if __name__ == "__main__":
    main()
