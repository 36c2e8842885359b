"""Swimmer with four links: one more capsule behind the last."""

from __future__ import annotations

import mujoco

from morphtransfer_envs.morphologies._spec import load_stock

LINK_LENGTH = 1.0
LINK_RADIUS = 0.1
LINK_DENSITY = 1000.0
JOINT_RANGE_DEG = 100.0
MOTOR_GEAR = 150.0


def four_link_swimmer() -> mujoco.MjSpec:
    """Swimmer with a fourth link ``back2`` (length 1, radius 0.1) behind ``back``.

    The new hinge ``motor3_rot`` turns about z within +-100 degrees and is driven by a
    motor of gear 150 with control range +-1, like the stock links.
    """
    spec = load_stock("swimmer.xml")
    spec.modelname = "swimmer_4link"
    link = spec.body("back").add_body(name="back2", pos=[-LINK_LENGTH, 0.0, 0.0])
    link.add_geom(
        name="back2",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0.0, 0.0, 0.0, -LINK_LENGTH, 0.0, 0.0],
        size=[LINK_RADIUS, 0.0, 0.0],
        density=LINK_DENSITY,
        material="geom",
        rgba=[0.8, 0.6, 0.4, 1.0],
        contype=0,
        conaffinity=0,
        condim=1,
    )
    link.add_joint(
        name="motor3_rot",
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[0.0, 0.0, 1.0],
        range=[-JOINT_RANGE_DEG, JOINT_RANGE_DEG],  # the stock compiler reads degrees
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        armature=0.1,
    )
    spec.add_actuator(
        name="motor3_rot",
        target="motor3_rot",
        trntype=mujoco.mjtTrn.mjTRN_JOINT,
        gear=[MOTOR_GEAR, 0, 0, 0, 0, 0],
        ctrlrange=[-1.0, 1.0],
        ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
    )
    return spec
