"""Ant with five legs, evenly spaced around the torso."""

from __future__ import annotations

import mujoco

from morphtransfer_envs.morphologies._spec import load_stock, stock_donor, z_rotation

#: Direction (deg about z) of leg 4 (``right_back_leg``), which stays where it is.
LEG4_DIRECTION = -45.0
LEG_SPACING = 360.0 / 5
#: Stock leg bodies and the directions they point in, in the stock model.
STOCK_LEGS = {"front_left_leg": 45.0, "front_right_leg": 135.0, "back_leg": 225.0}


def five_leg_ant() -> mujoco.MjSpec:
    """Ant with a fifth leg; legs 1-3 are turned about the torso to make room.

    Leg 4 keeps its place at -45 deg; legs 1, 2, 3 and the new leg 5 follow it at
    72 deg steps (27, 99, 171 and 243 deg). Leg 5 is a copy of leg 4 (hip +-30 deg,
    ankle 30-70 deg, motors of gear 150) turned by -72 deg, so its joints are
    ``hip_5``/``ankle_5`` and its motors come last in the action vector.
    """
    spec = load_stock("ant.xml")
    spec.modelname = "ant_5leg"
    # The stock keyframe-like numeric lists 15 qpos values; with 17 it would mislead.
    spec.delete(spec.numeric("init_qpos"))
    for index, (body, direction) in enumerate(STOCK_LEGS.items(), start=1):
        wanted = LEG4_DIRECTION + index * LEG_SPACING
        spec.body(body).quat = z_rotation(wanted - direction)
    frame = spec.body("torso").add_frame(quat=z_rotation(-LEG_SPACING))
    frame.attach_body(stock_donor("ant.xml").body("right_back_leg"), "", "_5")
    # attach_body suffixes every name; give the new leg the stock naming scheme.
    renames = {"hip_4_5": "hip_5", "ankle_4_5": "ankle_5", "aux_4_5": "aux_5"}
    for joint in spec.joints:
        if joint.name in renames:
            joint.name = renames[joint.name]
    for body in spec.bodies:
        if body.name in renames:
            body.name = renames[body.name]
    for actuator in spec.actuators:
        if actuator.target in renames:
            actuator.target = renames[actuator.target]
            actuator.name = actuator.target
    return spec
