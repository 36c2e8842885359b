"""HalfCheetah with three legs: a second back leg beside the first."""

from __future__ import annotations

import mujoco

from morphtransfer_envs.morphologies._spec import load_stock, move_actuators_to_end, stock_donor

#: Sideways offset (m) of the two back legs from the torso's mid-plane.
BACK_LEG_SPLAY = 0.1


def three_leg_cheetah() -> mujoco.MjSpec:
    """HalfCheetah with a second back leg (``bthigh2``, ``bshin2``, ``bfoot2``).

    The new leg is an exact copy of the back leg (same joint ranges, stiffness,
    damping and motor gears 120/90/60); the two back legs are splayed to
    +-``BACK_LEG_SPLAY`` in y. The copy is attached at a frame placed at the back hip,
    and ``attach_body`` keeps the copied body's own offset from the torso (-0.5, 0, 0)
    on top of it, so its hip sits at x = -1.0 from the torso's centre: 0.5 m behind the
    back hip and past the torso's end, where the public code hangs it at the back hip
    itself. The registered v0 env is this body (every committed result ran on it).
    The stock model's ``settotalmass="14"`` keeps the total mass at 14. Actuator order:
    bthigh, bshin, bfoot, bthigh2, bshin2, bfoot2, fthigh, fshin, ffoot.
    """
    spec = load_stock("half_cheetah.xml")
    spec.modelname = "cheetah_3leg"
    back = spec.body("bthigh")
    hip = back.pos.copy()
    back.pos = [hip[0], BACK_LEG_SPLAY, hip[2]]
    frame = spec.body("torso").add_frame(pos=[hip[0], -BACK_LEG_SPLAY, hip[2]])
    # attach_body copies the subtree and the motors that drive it, names + "2".
    frame.attach_body(stock_donor("half_cheetah.xml").body("bthigh"), "", "2")
    move_actuators_to_end(spec, ["fthigh", "fshin", "ffoot"])
    return spec
