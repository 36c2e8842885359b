"""How well does phase 1 (adversarial + state cycle) recover a known state map?

    python benchmarks/synthetic_identifiability.py [--steps 2000] [--seed 0] [--set KEY=VALUE ...]

Fits only phase 1 of ECC on the synthetic pair ``pointmass-linear`` (whose true
G*(y) = W^-1 y[2:] is known) and prints, per source state dimension, the mean absolute
error of the learned G in normalised units (0 = exact; ~1.1 = unrelated; ~1.6 = the
dimension's sign flipped). The numbers quoted in the README come from this script.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from synthetic_transfer import fit_synthetic, state_map_error  # noqa: E402

#: phase 1 only: no effect phase, no inverse-model training to speak of, the last maps
PHASE1_ONLY = ["train.iterations=1", "train.phase2_steps=0", "inverse_dynamics.steps=1", "selection.criterion=last"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    args = parser.parse_args()
    wrapper, source, target, lin = fit_synthetic("ecc", args.seed, [*PHASE1_ONLY, f"train.phase1_steps={args.steps}", *args.set])
    for name, value in zip(["px", "py", "vx", "vy"], state_map_error(wrapper, source, target, lin)):
        print(f"{name}: {value:.3f}")


if __name__ == "__main__":
    main()
