"""Small MjSpec helpers shared by the morphology generators."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium
import mujoco
import numpy as np

STOCK_ASSETS = Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets"


def load_stock(name: str) -> mujoco.MjSpec:
    """Parse one of Gymnasium's stock MuJoCo assets (e.g. ``"ant.xml"``)."""
    return mujoco.MjSpec.from_file(str(STOCK_ASSETS / name))


def stock_donor(name: str) -> mujoco.MjSpec:
    """A second copy of a stock asset to copy limbs from.

    Its textures, materials and custom numerics are removed first: ``attach_body``
    would otherwise duplicate every one of them into the edited model.
    """
    donor = load_stock(name)
    for element in list(donor.textures) + list(donor.materials) + list(donor.numerics):
        donor.delete(element)
    return donor


def z_rotation(degrees: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation about the z axis."""
    # Imported here: gymnasium_robotics registers its own envs (and logs) on import.
    from gymnasium_robotics.utils.rotations import euler2quat

    return euler2quat(np.array([0.0, 0.0, math.radians(degrees)]))


def move_actuators_to_end(spec: mujoco.MjSpec, names: list[str]) -> None:
    """Re-create joint motors so that they come last, in the given order.

    MjSpec appends new actuators at the end; the paper's action layouts interleave
    new limbs with old ones, so the old ones that must follow are moved behind them.
    """
    for name in names:
        old = spec.actuator(name)
        target, gear, ctrlrange = old.target, old.gear.copy(), old.ctrlrange.copy()
        spec.delete(old)
        spec.add_actuator(
            name=name,
            target=target,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gear=gear,
            ctrlrange=ctrlrange,
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
