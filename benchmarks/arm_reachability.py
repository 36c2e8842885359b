"""Can each arm reach the cube with its joint-velocity actions? A scripted check, no learning.

    python benchmarks/arm_reachability.py > results/arms/reachability.txt

A resolved-rate controller: the arm joints' velocity command is the pseudo-inverse of the
grip site's position Jacobian times ``GAIN`` x (cube - grip site), clipped to the action
box; the gripper action is 0. Run on each arm's env as the policies see it (same reward,
success rule and 200-step limit), 5 seeds. It tells a task an arm cannot do apart from a
policy that has not learned it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from morphtransfer_envs.manipulation import ARMS, ReachEnv

GAIN = 5.0
SEEDS = range(5)


def reach(env: ReachEnv, seed: int) -> dict[str, float]:
    """One scripted episode: steps taken, success, the closest distance and the return."""
    obs, _ = env.reset(seed=seed)
    robot = env.sim_env.robots[0]
    model, data = env.sim_env.sim.model._model, env.sim_env.sim.data._data
    dofs = [model.jnt_dofadr[model.joint(name).id] for name in robot.robot_joints]
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    closest, ret, steps, info = np.inf, 0.0, 0, {}
    while True:
        mujoco.mj_jacSite(model, data, jacp, jacr, robot.eef_site_id["right"])
        to_cube = -obs[env.layout["gripper_to_cube_pos"]]  # the observation holds eef - cube
        action = np.zeros(env.action_space.shape, dtype=np.float32)
        action[: len(dofs)] = np.clip(np.linalg.pinv(jacp[:, dofs]) @ (GAIN * to_cube), -1.0, 1.0)
        obs, reward, terminated, truncated, info = env.step(action)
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
