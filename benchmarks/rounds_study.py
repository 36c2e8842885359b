"""What policy-data rounds are worth: committed maps refined round by round, evaluated after each.

    python benchmarks/rounds_study.py RUN_FOLDER [RUN_FOLDER ...] --rounds 3 [--episodes 1000] [--policy-data both]
        [--method ecc-prior-relabel] [--set train.adversarial_data=random] [--out OUT.json]

Each RUN_FOLDER holds a fitted ``model.pt`` and its ``results.json`` (the committed runs of
``results/``). The random-action data is regenerated from the run's config and seed (or
``--episodes`` episodes of it), then ``--rounds`` rounds of :func:`morphtransfer.rounds.refine`
(the run's config with ``rounds.*`` as given, and ``--method``'s loss terms if given) run
one after another; after each, the
transferred policy is evaluated on the run's evaluation episodes, and scored reward-free
(state realism and the closed-loop effect error, on the selection's rollout episodes). The refinements read no
target reward; the evaluation reads it to report the return, as every results table does.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import torch

import morphtransfer_envs
from morphtransfer import zoo
from morphtransfer.config import (
    ROUND_POLICY_DATA,
    RoundsConfig,
    dataset_seeds,
    deep_update,
    load_transfer_config,
    parse_overrides,
    to_dict,
    transfer_config_from_dict,
)
from morphtransfer.data import collect
from morphtransfer.evaluation import evaluate_transfer
from morphtransfer.methods import METHODS
from morphtransfer.rounds import refine
from morphtransfer.wrapper import CrossDomainTransferWrapper


def evaluated(pair, maps, policy, config) -> float:
    e = config.eval
    import gymnasium as gym

    wrapper = CrossDomainTransferWrapper(gym.make(pair.target_id), maps)
    return evaluate_transfer(wrapper, policy, episodes=e.episodes, seed=e.seed, num_envs=e.num_envs,
                             make_env=lambda: gym.make(pair.target_id), progress=False)["return_mean"]


def reward_free_scores(pair, maps, policy, config, source_states) -> dict:
    """The reward-free scores of the maps on rollouts the evaluation never runs: realism and the closed-loop effect error."""
    import gymnasium as gym

    from morphtransfer.evaluation import state_realism, visited_states
    from morphtransfer.pairing import closed_loop_effect_error

    # the pair's current selection settings (its realism_drop), whatever the committed run's config said
    sel, seed = load_transfer_config(pair.config).selection, config.eval.seed + 7919  # the selection's rollout episodes
    wrapped = CrossDomainTransferWrapper(gym.make(pair.target_id), maps)
    translated = visited_states(wrapped, policy, episodes=sel.realism_episodes, seed=seed)
    return {"realism": state_realism(translated, source_states, drop=sel.realism_drop or None),
            "closed_loop_effect_error": closed_loop_effect_error(maps, gym.make(pair.target_id), policy, sel.realism_episodes, seed)}


def study(folder: Path, rounds: RoundsConfig, episodes: int | None, method: str | None = None, overrides: list[str] | None = None
          ) -> dict:
    import gymnasium as gym

    record = json.loads((folder / "results.json").read_text())
    pair = morphtransfer_envs.get_pair(record["pair"])
    wrapper = CrossDomainTransferWrapper.load(folder / "model.pt", gym.make(pair.target_id))
    config = dataclasses.replace(wrapper.config, rounds=rounds, method=method or wrapper.config.method)
    if overrides:  # --set KEY=VALUE on the run's config, validated as a config file's values are
        config = transfer_config_from_dict(deep_update(to_dict(config), parse_overrides(overrides)))
    maps = wrapper.maps
    policy = zoo.load_policy(pair.source_id)
    n = episodes or config.data.episodes
    source_seed, target_seed = dataset_seeds(config)
    start = time.time()
    source = collect(pair.source_id, n, seed=source_seed, workers=config.data.workers, progress=False)
    target = collect(pair.target_id, n, seed=target_seed, workers=config.data.workers, progress=False)
    before = evaluated(pair, maps, policy, config)
    from morphtransfer.evaluation import visited_states

    source_states = visited_states(gym.make(pair.source_id), policy, episodes=config.selection.realism_episodes,
                                   seed=config.eval.seed + 7919)
    scores_before = reward_free_scores(pair, maps, policy, config, source_states)
    clock = [time.time()]

    def after_round(k: int, refined) -> dict:
        value = evaluated(pair, refined, policy, config)  # the study's evaluation: the refinement read no reward
        scores = reward_free_scores(pair, refined, policy, config, source_states)
        print(f"{folder.name}: round {k}: return {value:.1f} (before the rounds {before:.1f}); {scores}", flush=True)
        seconds, clock[0] = time.time() - clock[0], time.time()
        return {"return_mean": value, **scores, "seconds": round(seconds, 1)}

    _, per_round = refine(maps, pair.source_id, pair.target_id, source, target, policy, config, progress=False, after_round=after_round)
    parts = folder.resolve().parts
    folder_name = str(Path(*parts[parts.index("results"):])) if "results" in parts else str(folder)  # as committed
    return {"folder": folder_name, "pair": pair.name, "seed": config.seed, "method": config.method,
            "overrides": list(overrides or []), "random_episodes": n,
            "rounds": dataclasses.asdict(rounds),
            "committed_return": record["transfer"]["return_mean"], "return_before": before, "scores_before": scores_before,
            "returns": [r["return_mean"] for r in per_round], "per_round": per_round, "seconds": round(time.time() - start, 1)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="+", type=Path)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--round-episodes", type=int, default=20, help="rollouts of each robot per round")
    parser.add_argument("--steps", type=int, default=2000, help="refinement steps of the method's last phase per round")
    parser.add_argument("--inverse-steps", type=int, default=2000, help="inverse-model steps per round")
    parser.add_argument("--noise", type=float, default=0.1, help="action noise, a share of the half-range")
    parser.add_argument("--episodes", type=int, help="random-action episodes regenerated (default: the run's)")
    parser.add_argument("--policy-data", choices=ROUND_POLICY_DATA, default="both", help="whose rollouts a round adds")
    parser.add_argument("--method", choices=sorted(METHODS), help="refine with this method's terms (default: the run's)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override the run's config (repeatable)")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    torch.set_num_threads(1)
    rounds = RoundsConfig(rounds=args.rounds, episodes=args.round_episodes, action_noise=args.noise, steps=args.steps,
                          inverse_dynamics_steps=args.inverse_steps, policy_data=args.policy_data)
    results = [study(f, rounds, args.episodes, args.method, args.set) for f in args.folders]
    if args.out:
        args.out.write_text(json.dumps({"command": "python benchmarks/rounds_study.py " + " ".join(map(str, args.folders))
                                        + f" --rounds {args.rounds} --round-episodes {args.round_episodes} --steps {args.steps}"
                                        f" --inverse-steps {args.inverse_steps} --noise {args.noise} --policy-data {args.policy_data}"
                                        + (f" --episodes {args.episodes}" if args.episodes else "")
                                        + (f" --method {args.method}" if args.method else "")
                                        + "".join(f" --set {o}" for o in args.set), "runs": results}, indent=2))


if __name__ == "__main__":
    main()
