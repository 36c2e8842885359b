"""The reference rows of every built-in pair: the oracle, random actions and holding still.

    python benchmarks/reference_rows.py [PAIR ...] --out results/reference-rows.json

Each pair's own evaluation settings (``eval.*`` of its config: 10 episodes from seed 1000
on the locomotion pairs). Holding still is the target robot sent the centre of its action
box at every step (:class:`morphtransfer.evaluation.CentreActions`): what a transfer that
learned nothing but to stay put would score. It matters on ant-5leg, whose healthy reward
pays a motionless ant about 1 a step.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import torch

import morphtransfer_envs
from morphtransfer import zoo
from morphtransfer.config import load_transfer_config
from morphtransfer.evaluation import reference_returns

PAIRS = ("halfcheetah-3leg", "swimmer-4link", "ant-5leg", "jaco-kinova3", "ur5e-panda")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pairs", nargs="*", default=list(PAIRS))
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = {}
    for name in args.pairs:
        start = time.time()
        pair = morphtransfer_envs.get_pair(name)
        config = load_transfer_config(pair.config)
        found = reference_returns(pair.source_id, pair.target_id, zoo.load_policy(pair.source_id), config.eval)
        rows[name] = {k: {f: v[f] for f in ("return_mean", "return_std", "returns", "success_rate") if f in v} for k, v in found.items()}
        rows[name]["eval"] = {"episodes": config.eval.episodes, "seed": config.eval.seed}
        rows[name]["seconds"] = round(time.time() - start, 1)
        print(name, {k: round(v["return_mean"], 1) for k, v in found.items()}, f"{rows[name]['seconds']} s", flush=True)
    if args.out:
        args.out.write_text(json.dumps({"command": "python benchmarks/reference_rows.py " + " ".join(args.pairs) + f" --out {args.out}",
                                        "machine": platform.node(), "pairs": rows}, indent=2))


if __name__ == "__main__":
    main()
