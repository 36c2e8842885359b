"""How high can a score's Spearman with the recorded return be? The label's own noise, per seed.

    python benchmarks/label_ceiling.py FOLDER [FOLDER ...] [--json OUT.json] > OUT.md

A checkpoint's recorded target return (``selection.record: [target-return]``) is the mean of
``selection.target_return_episodes`` episodes, so it is noisy, and a score that ranked the
checkpoints by their true return perfectly would still correlate with it below 1: the less
the checkpoints' returns differ, against the noise of their means, the lower. For each seed of
each FOLDER (``seed*/results.json`` of a recorded ``morphtransfer transfer`` run, as
``checkpoint_study.py`` reads them) this estimates that ceiling:

- the episode noise: the pooled standard deviation of the episode returns of the run's
  evaluated picks (its chosen checkpoint and each recorded criterion's, 10 episodes each);
- the checkpoints' true returns: the recorded ones with their spread shrunk by the part the
  noise explains (variance minus noise variance / episodes);
- the ceiling: Spearman of the true returns with a freshly drawn recorded return (true plus
  Gaussian noise of the mean), over ``--draws`` draws: its mean and 5-95% range.

The picks are among a fit's better checkpoints, where the episode noise may differ from that
of the early ones; the estimate says what the label allows, not what a score reached.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from selection_study import spearman  # noqa: E402  (the one rank correlation of the studies)


def seed_noise(record: dict) -> tuple[float, int]:
    """The pooled episode standard deviation of a run's evaluated picks, and how many episodes it pools."""
    picks = [record["transfer"], *record.get("recorded_picks", {}).values()]
    episodes = record["transfer"]["episodes"]
    return float(np.sqrt(np.mean([p["return_std"] ** 2 for p in picks]))), episodes * len(picks)


def ceiling(returns: np.ndarray, noise_of_mean: float, draws: int, rng: np.random.Generator) -> dict:
    """The Spearman of a perfect ranking with the recorded label: mean and 5-95% range over ``draws``."""
    spread = returns.var()
    shrink = np.sqrt(max(0.0, 1.0 - noise_of_mean**2 / spread)) if spread > 0 else 0.0
    if shrink == 0.0:  # the noise explains all the spread: no true order left for a score to find
        return {"mean": 0.0, "p5": 0.0, "p95": 0.0, "shrink": 0.0}
    true = returns.mean() + (returns - returns.mean()) * shrink
    rhos = np.array([spearman(list(true), list(true + rng.normal(0.0, noise_of_mean, len(true)))) for _ in range(draws)])
    return {"mean": float(rhos.mean()), "p5": float(np.percentile(rhos, 5)), "p95": float(np.percentile(rhos, 95)),
            "shrink": float(shrink)}


def study(folder: Path, draws: int, seed: int) -> list[dict]:
    rows = []
    rng = np.random.default_rng(seed)
    for path in sorted(folder.glob("seed*/results.json")):
        r = json.loads(path.read_text())
        checkpoints = [c for c in r.get("checkpoints", []) if "target-return" in c.get("scores", {})]
        if not checkpoints:
            raise SystemExit(f"{path}: no checkpoints with a recorded target return")
        config = json.loads((path.parent / "config.json").read_text())
        episodes = config["selection"]["target_return_episodes"]
        returns = np.array([-c["scores"]["target-return"] for c in checkpoints])
        sigma, pooled = seed_noise(r)
        rows.append({"pair": r["pair"], "seed": r["seed"], "checkpoints": len(returns), "label_episodes": episodes,
                     "episode_std": sigma, "episodes_pooled": pooled, "noise_of_mean": sigma / np.sqrt(episodes),
                     "spread": float(returns.std()), "best_recorded": float(returns.max()),
                     "ceiling": ceiling(returns, sigma / np.sqrt(episodes), draws, rng)})
    if not rows:
        raise SystemExit(f"{folder}: no seed*/results.json")
    return rows


def markdown(folder: Path, rows: list[dict]) -> str:
    lines = [f"### {rows[0]['pair']}: `{folder.name}`", "",
             "| seed | checkpoints | label episodes | episode std (episodes pooled) | noise of the label | "
             "spread of recorded returns | ceiling: mean Spearman (5-95%) |", "|---|---|---|---|---|---|---|"]
    for w in rows:
        c = w["ceiling"]
        lines.append(f"| {w['seed']} | {w['checkpoints']} | {w['label_episodes']} | {w['episode_std']:.1f} ({w['episodes_pooled']}) | "
                     f"{w['noise_of_mean']:.1f} | {w['spread']:.1f} | {c['mean']:.2f} ({c['p5']:.2f}-{c['p95']:.2f}) |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folders", nargs="+", type=Path)
    parser.add_argument("--draws", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    studies = {str(f): study(f, args.draws, args.seed) for f in args.folders}
    print("\n".join(markdown(Path(f), rows) for f, rows in studies.items()))
    print("command: python benchmarks/label_ceiling.py " + " ".join(str(f) for f in args.folders))
    if args.json:
        args.json.write_text(json.dumps(studies, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
