"""Can each arm reach the cube with its joint-velocity actions? A scripted check, no learning.

    python benchmarks/arm_reachability.py > results/arms/reachability.txt

A resolved-rate controller (``ReachEnv.expert_action``): the arm joints' velocity command
is the pseudo-inverse of the grip site's position Jacobian times ``GAIN`` x (cube - grip
site), clipped to the action box; the gripper action is 0. Run on each arm's env as the policies see it (same reward,
success rule and 200-step limit), 5 seeds. It tells a task an arm cannot do apart from a
policy that has not learned it.
"""

from __future__ import annotations

from morphtransfer_envs.manipulation import ARMS, EXPERT_GAIN, ReachEnv

GAIN = EXPERT_GAIN
SEEDS = range(5)


def reach(env: ReachEnv, seed: int) -> dict[str, float]:
    """One scripted episode: steps taken, success, the closest distance and the return."""
    env.reset(seed=seed)
    closest, ret, steps = float("inf"), 0.0, 0
    while True:
        _, reward, terminated, truncated, info = env.step(env.expert_action(GAIN))
        ret, steps, closest = ret + reward, steps + 1, min(closest, info["distance"])
        if terminated or truncated or steps >= 200:
            return {"steps": steps, "success": bool(info["is_success"]), "closest": closest, "return": ret}


def main() -> None:
    print(f"resolved-rate reach, gain {GAIN}, seeds {list(SEEDS)} (steps to success or 200; closest distance, m; return)")
    for arm in ARMS:
        env = ReachEnv(arm)
        rows = [reach(env, seed) for seed in SEEDS]
        env.close()
        per_seed = ", ".join(f"{r['steps']} / {r['closest']:.3f} / {r['return']:.1f}" for r in rows)
        print(f"{arm:8s} successes {sum(r['success'] for r in rows)}/{len(rows)}; per seed {per_seed}")


if __name__ == "__main__":
    main()
