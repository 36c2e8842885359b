"""A side-by-side filmstrip: the source policy in the source robot, the transferred policy in the target.

    MUJOCO_GL=osmesa python benchmarks/filmstrip.py --pair halfcheetah-3leg \
        --model results/halfcheetah-3leg-ecc-prior-l1-seed0/model.pt --out results/bench/filmstrip-halfcheetah-3leg.png

Headless rendering needs an OpenGL: ``MUJOCO_GL=osmesa`` with Debian's ``libosmesa6``
(~8 frames/s at 480x480 on 2 cores; EGL does not work on this machine). Both episodes
start from the same seed; a frame every ``--every`` steps, ``--frames`` of them. The PNG
is what notebooks/bench.ipynb shows.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import morphtransfer_envs
from morphtransfer.wrapper import CrossDomainTransferWrapper
from morphtransfer.zoo import load_policy


def frames(env: gym.Env, policy, seed: int, every: int, count: int) -> list[np.ndarray]:
    """``count`` rendered frames, one every ``every`` steps, of ``policy`` acting in ``env``."""
    obs, _ = env.reset(seed=seed)
    out = [env.render()]
    step = 0
    while len(out) < count:
        obs, _, terminated, truncated, _ = env.step(policy.predict(obs, deterministic=True)[0])
        step += 1
        if step % every == 0:
            out.append(env.render())
        if terminated or truncated:
            break
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pair", required=True)
    parser.add_argument("--model", required=True, help="a TransferMaps checkpoint of the pair")
    parser.add_argument("--out", required=True)
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--every", type=int, default=25)
    parser.add_argument("--frames", type=int, default=8)
    parser.add_argument("--size", type=int, default=240)
    parser.add_argument("--camera", default="track", help="a camera both models have (the built-in robots' follows the body)")
    args = parser.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pair = morphtransfer_envs.get_pair(args.pair)
    policy = load_policy(pair.source_id)
    render = {"render_mode": "rgb_array", "width": args.size, "height": args.size, "camera_name": args.camera}
    source = gym.make(pair.source_id, **render)
    target = CrossDomainTransferWrapper.load(args.model, gym.make(pair.target_id, **render))
    rows = [("source robot", frames(source, policy, args.seed, args.every, args.frames)),
            ("target robot,\ntransferred", frames(target, policy, args.seed, args.every, args.frames))]
    fig, axes = plt.subplots(2, args.frames, figsize=(1.6 * args.frames, 3.6), squeeze=False)
    for r, (label, images) in enumerate(rows):
        for c in range(args.frames):
            ax = axes[r][c]
            ax.set_axis_off()
            if c < len(images):
                ax.imshow(images[c])
                if r == 0:
                    ax.set_title(f"step {c * args.every}", fontsize=8)
        axes[r][0].text(-0.1, 0.5, label, transform=axes[r][0].transAxes, rotation=90, va="center", ha="right", fontsize=8)
    fig.suptitle(f"{pair.name}: {Path(args.model).parent.name} (seed {args.seed})", fontsize=9)
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
