"""Where do learned maps go wrong? Compare them with the hand-made correspondence.

    python benchmarks/diagnose_maps.py PAIR MODEL.pt --data DATA_DIR [--episodes 2] [--signs 1,1,...,0]

For a fitted model of a pair of ``benchmarks/handmade_maps.py`` (H0 is the joint table the
model was fitted with, else the pair config's), prints

* per source dimension, on 5000 states of the target's random-action dataset
  (``DATA_DIR/target.npz``): the mean |G(y) - G0(y)| and the mean of G(y), both in the
  source's normalised units (0 = the dataset's mean; 1 = one std), and the correlation
  of G(y) with G0(y);
* the transferred return with each of the four combinations of learned / hand-made
  state map and action map, and how often the target's actions sit at their bounds;
* where the pair has a root body (:data:`PARTS`), the errors by part of the body and
  the return of the learned G with the torso's entries taken from G0.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import morphtransfer_envs
from morphtransfer import CrossDomainTransferWrapper, load_transfer_config
from morphtransfer.data import Transitions
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer.zoo import load_policy

sys.path.insert(0, str(Path(__file__).resolve().parent))
from handmade_maps import STATE_INDEX, index_maps, mapped_env  # noqa: E402

#: source observation entries by part of the body, where the pair has a root body ("torso": its coordinates, height,
#: orientation and velocities; "joints": the actuated joints' angles and velocities)
PARTS = {"halfcheetah-3leg": {"torso": [0, 1, 2, 3, 10, 11, 12], "joints": [*range(4, 10), *range(13, 19)]},
         "ant-5leg": {"torso": [*range(0, 7), *range(15, 21)], "joints": [*range(7, 15), *range(21, 29)],
                      "contact forces": list(range(29, 107))}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pair", choices=sorted(STATE_INDEX))
    parser.add_argument("model")
    parser.add_argument("--data", required=True, help="folder with target.npz (written by 'collect')")
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--signs", help="H0's signs instead of the table's, comma-separated (0 holds a motor): "
                                        "e.g. 1,1,1,1,1,1,1,1,0,0 holds the 5-leg ant's fifth leg")
    args = parser.parse_args()
    torch.set_num_threads(1)
    pair = morphtransfer_envs.get_pair(args.pair)
    env = gym.make(pair.target_id)
    wrapper = CrossDomainTransferWrapper.load(args.model, env)
    policy = load_policy(pair.source_id)
    prior = wrapper.maps.config.action_prior  # the model's own table (and signs), which may differ from the pair config's
    if not prior.source_to_target:
        prior = load_transfer_config(args.pair).action_prior
    if prior.blends:
        raise SystemExit("diagnose_maps compares a model with a table of copies; this one's action prior is given as weights")
    signs = [int(v) for v in args.signs.split(",")] if args.signs else prior.signs("source_to_target")
    G0, H0 = index_maps(STATE_INDEX[args.pair], prior.source_to_target, signs)

    target = Transitions.load(Path(args.data) / "target.npz")
    y = target.obs[np.random.default_rng(0).choice(len(target), min(5000, len(target)), replace=False)]
    mean, std = wrapper.maps.source_normalizer.mean, wrapper.maps.source_normalizer.std
    learned, handmade = wrapper.maps.translate_observation(y), G0(y)
    error = np.abs((learned - handmade) / std).mean(axis=0)
    offset = ((learned - mean) / std).mean(axis=0)
    corr = [np.corrcoef(learned[:, i], handmade[:, i])[0, 1] for i in range(learned.shape[1])]
    print("dim  |G-G0|  mean G  corr(G, G0)")
    for i, (e, m, c) in enumerate(zip(error, offset, corr)):
        print(f"{i:3d}  {e:6.2f}  {m:6.2f}  {c:6.2f}")

    parts = PARTS.get(args.pair, {})
    for part, index in parts.items():  # the same numbers, by part of the body (constant entries have no correlation)
        print(f"{part}: mean |G-G0| {error[index].mean():.2f}, mean corr(G, G0) {np.nanmean(np.asarray(corr)[index]):.2f}")
    torso = parts.get("torso")

    def learned_G(obs: np.ndarray) -> np.ndarray:
        return wrapper.maps.translate_observation(obs[None])[0]

    def torso_from_G0(obs: np.ndarray) -> np.ndarray:
        x = learned_G(obs)
        x[torso] = G0(obs)[torso]
        return x

    maps = {"G0": G0, "G": learned_G, "G, torso from G0": torso_from_G0, "H0": H0,
            "H": lambda x, a: wrapper.maps.translate_action(x[None], a[None])[0]}
    source = gym.make(pair.source_id)
    rows = [("G0", "H0"), ("G", "H0"), ("G0", "H"), ("G", "H")]
    if torso is not None:
        rows += [("G, torso from G0", "H0"), ("G, torso from G0", "H")]
    for s_name, a_name in rows:
        result = evaluate_in_env(mapped_env(env, source, maps[s_name], maps[a_name]), policy, args.episodes, args.seed)
        print(f"{s_name} + {a_name}: return {result['return_mean']:8.1f}, actions at their bounds {result['target_actions_at_bounds']:.0%}")


if __name__ == "__main__":
    main()
