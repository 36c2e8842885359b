"""Policy-data rounds on the synthetic pair, scored against its known answer: what each ablation row is worth.

    python benchmarks/synthetic_rounds.py [--seeds 0 1 2 3 4] [--rounds 3] [--out results/synthetic/rounds.json]

For each seed: the pair's own ``ecc-prior`` fit (``pointmass-linear.yaml``: 200 random
episodes a robot, the exact joint pairing as ``action_prior``), then, from those same maps,
``--rounds`` rounds of :func:`morphtransfer.rounds.refine` for each row:

- ``both``: the point-mass controller's rollouts in both robots added each round (10
  episodes a robot, noise 0.1), then 1000 inverse-model + 1000 joint steps;
- ``none``: the same refinement without any added data (is it the data or the steps?);
- ``adversarial on random data``: ``both`` with ``train.adversarial_data: random``;
- ``relabel``: ``both`` with method ``ecc-prior-relabel`` (effect relabelling on target data).

After the fit and after each round: G's mean error against the true state map (normalised
units; ~1.1 = unrelated), H's mean error against the true action map (share of |S|; ~0.5 =
unrelated), and the transferred controller's mean return over 10 episodes (oracle ~ -5.7,
random actions ~ -23.4). The rounds read no target reward; the evaluation does, as every table.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import morphtransfer_envs  # noqa: F401
from morphtransfer import CrossDomainTransferWrapper, collect, evaluate_transfer, fit, load_transfer_config
from morphtransfer.config import RoundsConfig
from morphtransfer.rounds import refine
from morphtransfer_envs.synthetic import PointMassController, find_linear_env

SOURCE, TARGET = "MorphTransfer/PointMass-v0", "MorphTransfer/PointMassLinear-v0"
#: row -> (method, rounds.policy_data, train.adversarial_data)
ROWS = {"both": ("ecc-prior", "both", "all"), "none": ("ecc-prior", "none", "all"),
        "adversarial on random data": ("ecc-prior", "both", "random"), "relabel": ("ecc-prior-relabel", "both", "all")}


def scores(maps, source, target, lin) -> dict:
    rng = np.random.default_rng(0)
    x, a = source.obs[rng.choice(len(source), 500)], rng.uniform(-1, 1, size=(500, 2)).astype(np.float32)
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET), maps)
    return {"g_error": float(lin.state_map_error(maps.translate_observation, target.obs[:5000], source.normalizer.std).mean()),
            "h_error": float(lin.action_map_error(maps.translate_action, x, a).mean()),
            "return": evaluate_transfer(wrapper, PointMassController(), episodes=10, seed=1000, progress=False)["return_mean"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    torch.set_num_threads(1)
    lin = find_linear_env(gym.make(TARGET))
    runs, start = [], time.time()
    for seed in args.seeds:
        config = load_transfer_config("pointmass-linear", overrides=[f"seed={seed}", "method=ecc-prior"])
        source = collect(SOURCE, config.data.episodes, seed=0, progress=False)
        target = collect(TARGET, config.data.episodes, seed=99, progress=False)
        fitted, _ = fit(source, target, config=config, progress=False)
        before = scores(fitted, source, target, lin)
        print(f"seed {seed}: fit {before}", flush=True)
        for row, (method, policy_data, adversarial_data) in ROWS.items():
            rounds = RoundsConfig(rounds=args.rounds, episodes=10, action_noise=0.1, steps=1000, inverse_dynamics_steps=1000,
                                  policy_data=policy_data)
            run_config = dataclasses.replace(config, method=method, rounds=rounds,
                                             train=dataclasses.replace(config.train, adversarial_data=adversarial_data))
            _, history = refine(fitted, SOURCE, TARGET, source, target, PointMassController(), run_config, progress=False,
                                after_round=lambda k, maps, s=source, t=target: scores(maps, s, t, lin))
            after = [{k: h[k] for k in ("g_error", "h_error", "return")} for h in history]
            print(f"seed {seed}: {row}: " + " | ".join(f"G {r['g_error']:.3f} H {r['h_error']:.3f} R {r['return']:.1f}" for r in after),
                  flush=True)
            runs.append({"seed": seed, "row": row, "method": method, "policy_data": policy_data, "adversarial_data": adversarial_data,
                         "fit": before, "rounds": after})
            if args.out:  # after every row: an interrupted study keeps what it measured
                args.out.write_text(json.dumps({"command": f"python benchmarks/synthetic_rounds.py --seeds "
                                                           f"{' '.join(map(str, args.seeds))} --rounds {args.rounds} --out {args.out}",
                                                "machine": platform.node(), "seconds": round(time.time() - start, 1), "runs": runs},
                                               indent=2))


if __name__ == "__main__":
    main()
