"""Do the reward-free scores pick a good checkpoint, and a good seed? A study over checkpoints.

    python benchmarks/checkpoint_study.py FOLDER [FOLDER ...] [--json OUT.json] > OUT.md

Each FOLDER holds ``PAIR-seedS/results.json`` folders (one pair or several), as
``benchmarks/checkpoint_study.sh`` writes them: fits chosen by state realism, with the held-out score (``unpaired``) and the
target return (3 episodes of the transferred policy, read into the report and nothing
else) recorded at every checkpoint beside it. For each score it reports:

- over the checkpoints of each seed, and over all checkpoints of all seeds together,
  Spearman's rank correlation of the score with the recorded target return (a lower
  score should mean a higher return: the wanted sign is negative);
- per seed, the recorded return of the checkpoint the score picks against the best
  checkpoint's (the regret of choosing by it);
- per seed, the share of the pairs of checkpoints whose recorded returns differ by more
  than ``--margin`` of the random-to-oracle gap (default 5%) that the score orders the
  right way (concordance; 0.5 is chance): whether a weak Spearman is the score missing
  what moves the return, or only its order among checkpoints that return alike;
- over seeds (seeds as an ensemble): the seed whose chosen checkpoint has the lowest
  score, and its evaluated return (10 episodes) against the seeds' mean and best.

The recorded returns are 3-episode estimates on episodes the evaluation never uses; the
evaluated return of the chosen checkpoint is the run's own 10-episode evaluation, and that of
each recorded criterion's pick the run's ``recorded_picks`` where ``morphtransfer transfer``
made them.

    python benchmarks/checkpoint_study.py --bench results/bench/table3 [--json OUT.json] > OUT.md

reads a bench's runs instead (``morphtransfer bench`` with both criteria records every
checkpoint's held-out score and target return, ``checkpoints`` in each ``run.json``, and
the realism score too where ``realism`` is one of the bench's criteria): one study per
pair, method and variant, over the runs that recorded them; each criterion's pick is
evaluated by the run of that criterion that shared the fit.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from selection_study import spearman  # noqa: E402  (the one rank correlation of the studies)

SCORES = ("realism", "realism-nearest", "unpaired")  #: those a fit recorded are studied
MARGIN = 0.05  #: of the random-to-oracle gap: the return difference past which a pair of checkpoints counts (concordance)


def load_seeds(folder: Path) -> list[dict]:
    """Each seed's record: its checkpoints (step, scores, recorded return) and its evaluated return."""
    seeds = []
    for path in sorted(folder.glob("*seed*/results.json")):
        r = json.loads(path.read_text())
        checkpoints = [c for c in r.get("checkpoints", []) if "scores" in c]
        if not checkpoints or "target-return" not in checkpoints[0]["scores"]:
            raise SystemExit(f"{path}: no checkpoints with a recorded target return (run checkpoint_study.sh)")
        seeds.append({"pair": r["pair"], "seed": r["seed"], "folder": str(path.parent),
                      "criterion": r["selection"]["criterion"],
                      # the chosen maps' evaluation, and that of each recorded criterion's pick where the run made one
                      "evaluated": {r["selection"]["criterion"]: r["transfer"]["return_mean"],
                                    **{c: pick["return_mean"] for c, pick in r.get("recorded_picks", {}).items()}},
                      "fit_seconds": r.get("fit_seconds"),
                      "oracle": r["oracle_in_source"]["return_mean"], "random": r["random_policy_in_target"]["return_mean"],
                      "steps": [c["step"] for c in checkpoints],
                      "returns": [-c["scores"]["target-return"] for c in checkpoints],
                      **{name: [c["scores"][name] for c in checkpoints] for name in SCORES if name in checkpoints[0]["scores"]}})
    if not seeds:
        raise SystemExit(f"{folder}: no */results.json")
    return seeds


def load_bench_seeds(folder: Path) -> list[dict]:
    """Each fit of a bench that recorded its checkpoints (its reward-free run's record), as :func:`load_seeds` gives them."""
    baselines = {}  # per pair: the source policy in the source, random actions in the target (per-episode returns)
    for path in sorted((folder / "baselines").glob("*.json")):
        b = json.loads(path.read_text())
        baselines[b["pair"]] = b
    records = {path.parent.name: json.loads(path.read_text()) for path in sorted((folder / "runs").glob("*/run.json"))}
    seeds = []
    for key, r in records.items():
        run, checkpoints = r["run"], r.get("checkpoints", [])
        if run["criterion"] != "unpaired" or not checkpoints or "target-return" not in checkpoints[0]["scores"]:
            continue
        base = baselines[run["pair"]]
        # the evaluated return of each criterion's pick: this run's, and those of the runs that shared its fit
        evaluated = {"unpaired": float(np.mean(r["returns"]))}
        for other in r.get("fit_shared_with", []):
            if other in records:
                evaluated[records[other]["run"]["criterion"]] = float(np.mean(records[other]["returns"]))
        seeds.append({"pair": " / ".join([run["pair"], run["method"], *([run["variant"]] if run["variant"] else [])]),
                      "seed": run["seed"], "folder": str(folder / "runs" / key),
                      "criterion": "unpaired", "evaluated": evaluated, "fit_seconds": r.get("fit_seconds"),
                      "oracle": float(np.mean(base["oracle"])), "random": float(np.mean(base["random"])),
                      "steps": [c["step"] for c in checkpoints], "returns": [-c["scores"]["target-return"] for c in checkpoints],
                      **{name: [c["scores"][name] for c in checkpoints] for name in SCORES if name in checkpoints[0]["scores"]}})
    if not seeds:
        raise SystemExit(f"{folder}: no reward-free runs with recorded checkpoints (a bench with both criteria records them)")
    return sorted(seeds, key=lambda s: (s["pair"], s["seed"]))


def by_pair(seeds: list[dict]) -> list[list[dict]]:
    """The seeds of each pair, pairs in name order."""
    return [[s for s in seeds if s["pair"] == pair] for pair in sorted({s["pair"] for s in seeds})]


def concordance(scores: list[float], returns: list[float], margin: float) -> tuple[float | None, int]:
    """The share of the pairs whose returns differ by more than ``margin`` in which the lower score has the higher
    return (a tie in score counts half), and how many such pairs there are (``None`` where there are none)."""
    right = pairs = 0.0
    for (s1, r1), (s2, r2) in itertools.combinations(zip(scores, returns), 2):
        if abs(r1 - r2) > margin:
            pairs += 1
            right += 0.5 if s1 == s2 else float((s1 - s2) * (r1 - r2) < 0)
    return (right / pairs if pairs else None), int(pairs)


def study(seeds: list[dict], groups: int = 0, margin: float = MARGIN) -> dict:
    """The study of one pair's seeds; with ``groups`` K, also the seeds 0..K-1, K..2K-1, ... as ensembles (the
    members of ``--seeds`` runs 0, 1, ... with ``ensemble.members=K``), the lowest-scoring seed of each acting;
    ``margin``: of the random-to-oracle gap, the return difference past which :func:`concordance` counts a pair."""
    names = [name for name in SCORES if all(name in s for s in seeds)]  # the scores every seed recorded
    margin_return = margin * (seeds[0]["oracle"] - seeds[0]["random"])
    chosen_by = seeds[0]["criterion"]  # the criterion the runs' maps were chosen by: its pick's evaluated return is known
    per_seed, pooled = [], {name: ([], []) for name in names}
    for s in seeds:
        returns = np.asarray(s["returns"])
        row = {"seed": s["seed"], "checkpoints": len(returns), "best_recorded": float(returns.max()),
               "last_recorded": float(returns[-1]), "evaluated_return": s["evaluated"][chosen_by], "evaluated": s["evaluated"]}
        for name in names:
            scores = np.asarray(s[name])
            pick = int(np.argmin(scores))
            concordant, pairs = concordance(list(scores), list(returns), margin_return)
            row[name] = {"spearman": spearman(list(scores), list(returns)), "picked_step": s["steps"][pick],
                         "picked_recorded": float(returns[pick]), "regret": float(returns.max() - returns[pick]),
                         "best_score": float(scores[pick]), "concordant": concordant, "pairs_past_margin": pairs}
            pooled[name][0].extend(scores)
            pooled[name][1].extend(returns)
        per_seed.append(row)
    evaluated = [s["evaluated"][chosen_by] for s in seeds]
    # criteria whose pick every seed evaluated: the reward-free scores, then the target-return oracle
    evaluated_by = [c for c in (*names, "target-return") if all(c in s["evaluated"] for s in seeds)]
    ensemble = {}
    for name in names:
        k = int(np.argmin([row[name]["best_score"] for row in per_seed]))
        ensemble[name] = {"picked_seed": per_seed[k]["seed"], "picked_recorded": per_seed[k][name]["picked_recorded"]}
        if name in evaluated_by:
            ensemble[name]["picked_evaluated"] = per_seed[k]["evaluated"][name]
            if len(per_seed) > 3:  # every three of the seeds as an ensemble: the lowest best score of the three acts
                triples = list(itertools.combinations(per_seed, 3))
                picks = [min(t, key=lambda row: row[name]["best_score"])["evaluated"][name] for t in triples]
                best = [max(row["evaluated"][name] for row in t) for t in triples]
                ensemble[name]["triples"] = {"count": len(triples), "pick_mean": float(np.mean(picks)),
                                             "members_mean": float(np.mean([row["evaluated"][name] for row in per_seed])),
                                             "best_mean": float(np.mean(best)),
                                             "pick_is_best": int(sum(p == b for p, b in zip(picks, best)))}
            if groups:
                by_seed = {row["seed"]: row for row in per_seed}
                rows = []
                for first in range(0, max(by_seed) + 1, groups):
                    group = [by_seed[m] for m in range(first, first + groups) if m in by_seed]
                    if len(group) < groups:
                        continue  # an ensemble with a member missing is left out
                    chosen = min(group, key=lambda row: row[name]["best_score"])
                    rows.append({"members": [row["seed"] for row in group], "picked_seed": chosen["seed"],
                                 "picked_evaluated": chosen["evaluated"][name],
                                 "members_evaluated": [row["evaluated"][name] for row in group]})
                picked = [r["picked_evaluated"] for r in rows]
                ensemble[name]["groups"] = {"size": groups, "ensembles": rows,
                                            "pick_mean": float(np.mean(picked)) if rows else None,
                                            "pick_std": float(np.std(picked)) if rows else None}
    return {"pair": seeds[0]["pair"], "oracle": seeds[0]["oracle"], "random": seeds[0]["random"], "scores": names,
            "chosen_by": chosen_by, "per_seed": per_seed, "margin": margin, "margin_return": margin_return,
            "pooled_spearman": {name: spearman(*pooled[name]) for name in names},
            "mean_spearman_within_seeds": {name: float(np.mean([r[name]["spearman"] for r in per_seed])) for name in names},
            "evaluated_mean": float(np.mean(evaluated)), "evaluated_std": float(np.std(evaluated)),
            "evaluated_best": float(max(evaluated)), "ensemble": ensemble,
            "evaluated_by": {c: {"mean": float(np.mean([s["evaluated"][c] for s in seeds])),
                                 "std": float(np.std([s["evaluated"][c] for s in seeds]))} for c in evaluated_by},
            "fit_seconds": [s["fit_seconds"] for s in seeds]}


def markdown(result: dict) -> str:
    o, r, names = result["oracle"], result["random"], result["scores"]
    evaluated_by = list(result["evaluated_by"])
    lines = [f"### {result['pair']} (oracle {o:.1f}, random actions {r:.1f})", "",
             "| seed | checkpoints | best recorded | last | "
             + " | ".join(f"{n}: Spearman / picks step / its return / concordant" for n in names)
             + "".join(f" | evaluated ({c} pick, 10 episodes)" for c in evaluated_by) + " |",
             "|---|---|---|---|" + "---|" * (len(names) + len(evaluated_by))]
    for row in result["per_seed"]:
        cells = [f"{row[n]['spearman']:+.2f} / {row[n]['picked_step']} / {row[n]['picked_recorded']:.1f} / "
                 + ("–" if row[n]["concordant"] is None else f"{row[n]['concordant']:.2f} of {row[n]['pairs_past_margin']}") for n in names]
        lines.append(f"| {row['seed']} | {row['checkpoints']} | {row['best_recorded']:.1f} | {row['last_recorded']:.1f} | "
                     + " | ".join(cells) + "".join(f" | {row['evaluated'][c]:.1f}" for c in evaluated_by) + " |")
    p, w, e = result["pooled_spearman"], result["mean_spearman_within_seeds"], result["ensemble"]
    picks = [f"{n} picks seed {e[n]['picked_seed']} (" + (f"evaluated {e[n]['picked_evaluated']:.1f}" if "picked_evaluated" in e[n]
             else f"recorded {e[n]['picked_recorded']:.1f}") + ")" for n in names]
    over = [f"{c} selection {v['mean']:.1f} ± {v['std']:.1f} (gap {(v['mean'] - r) / (o - r):.0%})"
            for c, v in result["evaluated_by"].items()]
    lines += ["", f"Concordant: the share of the pairs of a seed's checkpoints whose recorded returns differ by more than "
              f"{result['margin']:.0%} of the random-to-oracle gap ({result['margin_return']:.1f}) that the score orders "
              "the right way (0.5 is chance).",
              "Spearman with the recorded return, all checkpoints of all seeds together: "
              + ", ".join(f"{n} {p[n]:+.2f}" for n in names) + "; mean within a seed: " + ", ".join(f"{n} {w[n]:+.2f}" for n in names) + ".",
              "Evaluated over seeds: " + "; ".join(over) + f"; the best seed of the {result['chosen_by']} selection "
              f"{result['evaluated_best']:.1f}.",
              "Seeds as an ensemble: " + ", ".join(picks) + "."]
    for n in names:
        t = e[n].get("triples")
        if t:
            lines.append(f"Every three seeds as an ensemble ({t['count']} triples), {n} picking the seed with the lowest score "
                         f"at its {n}-chosen checkpoint: {t['pick_mean']:.1f} evaluated on average, against the seeds' "
                         f"{t['members_mean']:.1f} and the best of each three {t['best_mean']:.1f}; the best of its three "
                         f"in {t['pick_is_best']} of {t['count']}.")
        g = e[n].get("groups")
        if g and g["ensembles"]:
            cells = "; ".join(f"seeds {', '.join(map(str, r['members']))}: seed {r['picked_seed']}, {r['picked_evaluated']:.1f} "
                              f"(members {' / '.join(f'{v:.1f}' for v in r['members_evaluated'])})" for r in g["ensembles"])
            lines.append(f"Seeds in consecutive groups of {g['size']} as ensembles, {n} picking: {cells}. "
                         f"Over the {len(g['ensembles'])} ensembles {g['pick_mean']:.1f} ± {g['pick_std']:.1f}.")
    lines.append("")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="+", type=Path, help="folders of PAIR-seedS/ run folders (one pair or several), or "
                                                                 "with --bench a bench's --out folder")
    parser.add_argument("--bench", action="store_true", help="the folders are benches' output folders (runs/*/run.json)")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    parser.add_argument("--margin", type=float, default=MARGIN, help="of the random-to-oracle gap: the return difference past "
                                                                   "which a pair of checkpoints counts for the concordance")
    parser.add_argument("--groups", type=int, default=0, metavar="K",
                        help="also the seeds 0..K-1, K..2K-1, ... as ensembles of K, each score picking one seed of each")
    args = parser.parse_args()
    load = load_bench_seeds if args.bench else load_seeds
    if not 0 <= args.margin < 1:
        parser.error(f"--margin is a share of the random-to-oracle gap, in [0, 1); got {args.margin}")
    results = [study(seeds, args.groups, args.margin) for f in args.folders for seeds in by_pair(load(f))]
    for result in results:
        print(markdown(result))
    print("command: python benchmarks/checkpoint_study.py " + ("--bench " if args.bench else "")
          + (f"--groups {args.groups} " if args.groups else "") + (f"--margin {args.margin} " if args.margin != MARGIN else "")
          + " ".join(map(str, args.folders)))
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
