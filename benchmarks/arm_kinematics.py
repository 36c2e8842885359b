"""Joint axes of the four arms at their start pose, for the arm pairs' ``action_prior``.

    python benchmarks/arm_kinematics.py > results/arms/kinematics.txt

For each joint: its world axis and the end effector's linear velocity per unit joint
velocity (the site Jacobian's column). Joints that drive the end effector alike (parallel
axes, velocity columns pointing the same way) are paired; opposite ones are mirrored.
"""

from __future__ import annotations

import mujoco
import numpy as np

from morphtransfer_envs.manipulation import ARMS, ReachEnv


def main() -> None:
    for arm in ARMS:
        env = ReachEnv(arm)
        env.reset(seed=0)
        sim, robot = env.sim_env.sim, env.sim_env.robots[0]
        model, data = sim.model._model, sim.data._data
        jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jacp, jacr, robot.eef_site_id["right"])
        print(f"{arm} (start pose, seed 0)")
        print(f"  {'joint':28s} {'world axis':>22s} {'d eef / d q':>22s}")
        for k, name in enumerate(robot.robot_joints):
            jid = model.joint(name).id
            axis, column = data.xaxis[jid], jacp[:, model.jnt_dofadr[jid]]
            print(f"  {k + 1} {name:26s} {np.array2string(axis, precision=2, suppress_small=True):>22s} "
                  f"{np.array2string(column, precision=2, suppress_small=True):>22s}")
        env.close()


if __name__ == "__main__":
    main()
