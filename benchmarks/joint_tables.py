"""Which joint table should the hand-made maps use? Return and state realism of each.

    python benchmarks/joint_tables.py [PAIR ...] [--episodes 10] [--seed 1000]
    python benchmarks/joint_tables.py swimmer-4link --screen --episodes 2

For each pair (default: halfcheetah-3leg, swimmer-4link and ant-5leg), a few joint tables, each made
into a hand-made map: G0 reads the target observation entries that stand for the
source's, H0 copies each source motor to its target motors, and a motor with no
counterpart is held at the centre of its box (sign 0). For each: the return of the
shipped source policy through the maps (``--episodes`` episodes, target reward read only
to report it) and the state realism of its translated states
(:func:`morphtransfer.maps.realism_scorer`, the pair config's ``selection``; no reward
read), so that it can be seen whether the reward-free score would have chosen the table.
Writes ``results/pairing/<pair>-handmade-tables.json``.

On the cheetah and the swimmer G0 is the pair's ``handmade_state_index`` for every table
(the swimmer's reads target joints 1 and 2 as the source's two joints). On the ant,
the 5-leg ant's legs sit at 72-degree steps (leg 4 at -45 degrees as in the stock ant,
legs 1-3 turned by 18, 36 and 54 degrees, leg 5 at -117), so no target leg is where the
stock ant's leg 3 (-135) is, and the fifth leg has no counterpart: G0 reads the four
target legs that stand for the source's four (their joint angles, velocities and contact
forces; a leg built mirrored has its ankle angle and velocity negated).
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

import morphtransfer_envs
from morphtransfer import load_transfer_config
from morphtransfer.data import library_versions
from morphtransfer.evaluation import evaluate_in_env
from morphtransfer.maps import realism_scorer
from morphtransfer.zoo import load_policy

sys.path.insert(0, str(Path(__file__).resolve().parent))
from handmade_maps import STATE_INDEX, index_maps, mapped_env  # noqa: E402  (G0 and H0 index as there)
from selection_study import spearman  # noqa: E402  (the one rank correlation of the studies)

OUT = Path(__file__).resolve().parent.parent / "results" / "pairing"

#: halfcheetah-3leg: name -> (source_to_target, its signs). Target actuators: the back leg (0-2), the added
#: second back leg (3-5), the front leg (6-8); source actuators: back (0-2), front (3-5).
CHEETAH_TABLES = {
    "the second back leg copies the back leg (the config's)": ([0, 1, 2, 0, 1, 2, 3, 4, 5], [1] * 9),
    "the second back leg held": ([0, 1, 2, 0, 1, 2, 3, 4, 5], [1, 1, 1, 0, 0, 0, 1, 1, 1]),
    "the second back leg copies the front leg": ([0, 1, 2, 3, 4, 5, 3, 4, 5], [1] * 9),
}

#: swimmer-4link: name -> (source_to_target, its signs). Target actuators: joints 1-3 from the head; source: joints 1-2.
#: The last three are the best three of ``--screen`` (every table: each target joint copies either source joint,
#: either sign, or is held; 125 on the swimmer).
SWIMMER_TABLES = {
    "joint 3 copies joint 1 (the config's before 2026-12-22, the public code's)": ([0, 1, 0], [1, 1, 1]),
    "joint 3 copies joint 2 (the nearest, as derived from the models)": ([0, 1, 1], [1, 1, 1]),
    "joint 3 held": ([0, 1, 0], [1, 1, 0]),
    "joint 3 mirrors joint 1": ([0, 1, 0], [1, 1, -1]),
    "joint 3 mirrors joint 2": ([0, 1, 1], [1, 1, -1]),
}

#: ant-5leg: name -> (the target leg, 1-5, that stands for the source's leg 3; whether its ankle is mirrored;
#: source_to_target; its signs). Target actuators: legs 4, 1, 2, 3 (pairs 0-1 ... 6-7), then leg 5 (8-9).
ANT_TABLES = {
    "legs 1-4 copy themselves, leg 5 held": (3, False, [0, 1, 2, 3, 4, 5, 6, 7, 0, 0], [1] * 8 + [0, 0]),
    "legs 1-4 copy themselves, leg 5 copies leg 3 (Table I's)": (3, False, [0, 1, 2, 3, 4, 5, 6, 7, 6, 7], [1] * 10),
    "leg 3 drives leg 5 (mirrored ankle), leg 3 held": (5, True, [0, 1, 2, 3, 4, 5, 0, 0, 6, 7], [1] * 6 + [0, 0, 1, -1]),
    "leg 3 drives leg 5 (mirrored ankle), leg 3 copies leg 2 (derived from the models)": (
        5, True, [0, 1, 2, 3, 4, 5, 4, 5, 6, 7], [1] * 9 + [-1]),
}


def ant_state_map(leg3_from: int, mirrored: bool):
    """G0: the target observation entries of the torso and of legs 1, 2, ``leg3_from`` and 4, in the source's layout
    (2 coordinates, qpos[2:], qvel, 6 contact forces a body: 107 entries of the target's 129)."""
    leg = leg3_from - 1
    qpos = [*range(0, 7), 7, 8, 9, 10, 7 + 2 * leg, 8 + 2 * leg, 13, 14]
    qvel = [*range(17, 23), 23, 24, 25, 26, 23 + 2 * leg, 24 + 2 * leg, 29, 30]
    bodies = [*range(0, 7), *(1 + 3 * leg + k for k in range(3)), 10, 11, 12]  # the torso, then three a leg
    index = np.array(qpos + qvel + [33 + 6 * b + k for b in bodies for k in range(6)])
    sign = np.ones(len(index), dtype=np.float32)
    if mirrored:
        sign[[12, 26]] = -1  # the source's ankle_3 angle and velocity
    return lambda y: y[..., index] * sign


def tables(pair: str) -> dict[str, tuple[Callable, list[int], list[int]]]:
    """name -> (G0, source_to_target, its signs) of each table measured on ``pair``."""
    if pair == "halfcheetah-3leg":
        g0 = index_maps(STATE_INDEX[pair], [])[0]
        return {name: (g0, copies, signs) for name, (copies, signs) in CHEETAH_TABLES.items()}
    if pair == "swimmer-4link":
        g0 = index_maps(STATE_INDEX[pair], [])[0]
        return {name: (g0, copies, signs) for name, (copies, signs) in SWIMMER_TABLES.items()}
    if pair == "ant-5leg":
        return {name: (ant_state_map(leg3_from, mirrored), copies, signs)
                for name, (leg3_from, mirrored, copies, signs) in ANT_TABLES.items()}
    raise SystemExit(f"no joint tables for pair {pair!r}: choose from halfcheetah-3leg, swimmer-4link, ant-5leg")


def study(pair_name: str, episodes: int, seed: int) -> dict:
    """Return and realism of each of ``pair_name``'s tables, and the Spearman correlation of the two."""
    pair = morphtransfer_envs.get_pair(pair_name)
    policy = load_policy(pair.source_id)
    source, target = gym.make(pair.source_id), gym.make(pair.target_id)
    score = realism_scorer(load_transfer_config(pair_name), policy, source, target)
    rows = {}
    for name, (g0, copies, signs) in tables(pair_name).items():
        env = mapped_env(target, source, g0, index_maps([], copies, signs)[1])
        result = evaluate_in_env(env, policy, episodes, seed)
        rows[name] = {"source_to_target": copies, "source_to_target_signs": signs,
                      "returns": result["returns"], "return_mean": result["return_mean"], "return_std": result["return_std"],
                      "realism": score(env.maps)}
        print(f"{pair_name}, {name}: {result['return_mean']:.1f} +- {result['return_std']:.1f}, "
              f"realism {rows[name]['realism']:.3f}", flush=True)
    rho = spearman([r["realism"] for r in rows.values()], [r["return_mean"] for r in rows.values()])
    print(f"{pair_name}: Spearman (realism, return) over the tables: {rho:+.2f}", flush=True)
    return {"pair": pair_name, "episodes": episodes, "seeds": [seed, seed + episodes - 1], "versions": library_versions(),
            "tables": rows, "spearman_realism_return": rho}


def screen(pair_name: str, episodes: int, seed: int, limit: int = 1000) -> dict:
    """The return of every joint table on ``pair_name`` (each target motor copies any source motor, either sign, or is
    held), G0 the pair's ``handmade_state_index``; best first. Fails if there are more than ``limit`` tables."""
    pair = morphtransfer_envs.get_pair(pair_name)
    source, target = gym.make(pair.source_id), gym.make(pair.target_id)
    n_source, n_target = source.action_space.shape[0], target.action_space.shape[0]
    options = [(j, s) for j in range(n_source) for s in (1, -1)] + [(0, 0)]
    if len(options) ** n_target > limit:
        raise SystemExit(f"{pair_name}: {len(options) ** n_target} joint tables, over the screen's limit of {limit}")
    if pair.handmade_state_index is None:
        raise SystemExit(f"{pair_name} has no handmade_state_index for G0")
    policy = load_policy(pair.source_id)
    g0 = index_maps(STATE_INDEX[pair_name], [])[0]
    rows = []
    for choice in itertools.product(options, repeat=n_target):
        copies, signs = [j for j, _ in choice], [s for _, s in choice]
        result = evaluate_in_env(mapped_env(target, source, g0, index_maps([], copies, signs)[1]), policy, episodes, seed)
        rows.append({"source_to_target": copies, "source_to_target_signs": signs, "return_mean": result["return_mean"]})
        print(f"{pair_name} {copies} {signs}: {result['return_mean']:.1f}", flush=True)
    rows.sort(key=lambda r: -r["return_mean"])
    return {"pair": pair_name, "episodes": episodes, "seeds": [seed, seed + episodes - 1], "versions": library_versions(),
            "tables": rows}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pairs", nargs="*", default=["halfcheetah-3leg", "swimmer-4link", "ant-5leg"])
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--screen", action="store_true",
                        help="instead: the return of every joint table (small action spaces only), to <pair>-table-screen.json")
    args = parser.parse_args()
    if args.screen:
        for pair in args.pairs:
            out = OUT / f"{pair}-table-screen.json"
            out.write_text(json.dumps(screen(pair, args.episodes, args.seed), indent=2) + "\n")
            print(f"wrote {out}")
        return
    for pair in args.pairs:
        tables(pair)  # an unknown pair fails before any episode is run
    for pair in args.pairs:
        out = OUT / f"{pair}-handmade-tables.json"
        OUT.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(study(pair, args.episodes, args.seed), indent=2) + "\n")
        print(f"wrote {out}")


if __name__ == "__main__":
    main()
