"""Do the reward-free scores tell a good seed from a bad one? A study on committed models.

    python benchmarks/selection_study.py FOLDER [FOLDER ...] [--episodes 3] [--drop 0 1] > OUT.md

Each FOLDER holds one pair's seeds, ``seed*/model.pt`` and ``seed*/results.json`` (as
``benchmarks/arm_transfers.sh`` writes them), or ``*seed*/`` folders side by side given as
a glob. For every seed it reads the committed transferred return (10 evaluation
episodes) and the held-out score its fit was selected by (``unpaired``), and computes the
state-realism score of its chosen maps afresh (:func:`morphtransfer.evaluation.state_realism`:
the transferred policy's translated states against the source policy's own, ``--episodes``
episodes of each on seeds the evaluation never used; no target reward is read), and the
closed-loop effect error on the same episodes (:func:`morphtransfer.pairing.closed_loop_effect_error`:
how differently the source's inverse model reads the translated transitions from the actions
the policy chose). It then
asks of each score what a user with one score and no rewards would get:

- Spearman's rank correlation of score with return over the seeds (lower score should mean
  higher return, so the wanted sign is negative);
- the seed the score picks (its lowest) and its regret: best return minus the picked
  seed's, also as a share of the spread between the best and worst seed.

Both scores are computed on the final chosen maps of each seed, so this is a study over
seeds, not over the checkpoints of one fit.
"""

from __future__ import annotations

import argparse
import glob
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import morphtransfer_envs
from morphtransfer import zoo
from morphtransfer.evaluation import state_realism, visited_states
from morphtransfer.pairing import closed_loop_effect_error
from morphtransfer.wrapper import CrossDomainTransferWrapper

#: The episodes' first seed: apart from evaluation (1000-) and the realism criterion's own (eval seed + 7919).
ROLLOUT_SEED = 30_000


def ranks(x: np.ndarray) -> np.ndarray:
    """Ranks 0..n-1, ties sharing their mean rank."""
    order = np.argsort(x, kind="stable")
    r = np.empty(len(x))
    r[order] = np.arange(len(x))
    for v in np.unique(x):
        tied = x == v
        r[tied] = r[tied].mean()
    return r


def spearman(a: list[float], b: list[float]) -> float:
    ra, rb = ranks(np.asarray(a, float)), ranks(np.asarray(b, float))
    return float(np.corrcoef(ra, rb)[0, 1])


def seed_folders(arg: str) -> list[Path]:
    folder = Path(arg)
    if folder.is_dir() and list(folder.glob("seed*/model.pt")):
        return sorted(p.parent for p in folder.glob("seed*/model.pt"))
    return sorted(Path(p) for p in glob.glob(arg) if (Path(p) / "model.pt").exists())


def study(folders: list[Path], episodes: int, drop: list[int]) -> dict:
    records = [json.loads((f / "results.json").read_text()) for f in folders]
    pair = morphtransfer_envs.get_pair(records[0]["pair"])
    policy = zoo.load_policy(pair.source_id)
    source_states = visited_states(gym.make(pair.source_id), policy, episodes=episodes, seed=ROLLOUT_SEED)
    rows = []
    for folder, record in zip(folders, records):
        if record["pair"] != pair.name:
            raise ValueError(f"{folder}: pair {record['pair']!r}, the others' is {pair.name!r}")
        wrapper = CrossDomainTransferWrapper.load(folder / "model.pt", gym.make(pair.target_id))
        translated = visited_states(wrapper, policy, episodes=episodes, seed=ROLLOUT_SEED)
        rows.append({"folder": str(folder), "seed": record["seed"], "return": record["transfer"]["return_mean"],
                     "success_rate": record["transfer"].get("success_rate"),
                     # the held-out score, where the fit chose by it (a fit that kept its last maps has none)
                     "unpaired": record["selection"].get("best_score") if record["selection"].get("criterion") == "unpaired" else None,
                     "realism": state_realism(translated, source_states, drop=drop or None),
                     "closed_loop": closed_loop_effect_error(wrapper.maps, gym.make(pair.target_id), policy, episodes, ROLLOUT_SEED)})
    returns = [r["return"] for r in rows]
    best, worst = max(returns), min(returns)
    criteria = {}
    for name in ("unpaired", "realism", "closed_loop"):
        scores = [r[name] for r in rows]
        if any(s is None for s in scores):
            continue
        picked = rows[int(np.argmin(scores))]
        criteria[name] = {"spearman": spearman(scores, returns), "picked_seed": picked["seed"], "picked_return": picked["return"],
                          "regret": best - picked["return"],
                          "regret_share": (best - picked["return"]) / (best - worst) if best > worst else 0.0}
    return {"pair": pair.name, "rows": rows, "criteria": criteria, "best_return": best, "worst_return": worst,
            "mean_return": float(np.mean(returns)), "episodes": episodes, "drop": drop, "rollout_seed": ROLLOUT_SEED}


def markdown(result: dict, name: str) -> str:
    lines = [f"### {result['pair']} ({name})", "",
             "| seed | return | success | unpaired (held-out) | realism | closed-loop effect error |", "|---|---|---|---|---|---|"]
    for r in result["rows"]:
        success = "–" if r["success_rate"] is None else f"{r['success_rate']:.0%}"
        unpaired = "–" if r["unpaired"] is None else f"{r['unpaired']:.4f}"
        closed = "–" if r.get("closed_loop") is None else f"{r['closed_loop']:.4f}"
        lines.append(f"| {r['seed']} | {r['return']:.1f} | {success} | {unpaired} | {r['realism']:.3f} | {closed} |")
    lines += ["", "| criterion | Spearman (score, return) | picks seed | its return | regret (share of best - worst) |", "|---|---|---|---|---|"]
    for c, v in result["criteria"].items():
        lines.append(f"| {c} | {v['spearman']:+.2f} | {v['picked_seed']} | {v['picked_return']:.1f} | "
                     f"{v['regret']:.1f} ({v['regret_share']:.0%}) |")
    lines.append(f"\nBest seed {result['best_return']:.1f}, worst {result['worst_return']:.1f}, mean {result['mean_return']:.1f}.\n")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="+", help="a folder of seed*/ (or a quoted glob of seed folders)")
    parser.add_argument("--episodes", type=int, default=3, help="episodes of each policy for the realism score")
    parser.add_argument("--drop", type=int, nargs="*", default=None,
                        help="source observation dims the realism score leaves out (default: 0 1, the coordinates, "
                             "on the locomotion pairs; none on the arms)")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    args = parser.parse_args()
    torch.set_num_threads(1)
    start = time.time()
    results = []
    for arg in args.folders:
        folders = seed_folders(arg)
        if len(folders) < 2:
            raise SystemExit(f"{arg}: fewer than two seed folders with a model.pt")
        arm = json.loads((folders[0] / "results.json").read_text())["pair"] in ("jaco-kinova3", "ur5e-panda")
        drop = args.drop if args.drop is not None else ([] if arm else [0, 1])
        result = study(folders, args.episodes, drop)
        result["source"] = arg
        results.append(result)
        print(markdown(result, arg), flush=True)
    print(f"{args.episodes} episodes per policy from seed {ROLLOUT_SEED}; {time.time() - start:.0f} s on one thread; "
          f"command: python benchmarks/selection_study.py {' '.join(args.folders)} --episodes {args.episodes}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
