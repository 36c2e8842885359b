"""Procedural generators for the target morphologies.

Each generator starts from a stock Gymnasium MuJoCo asset, edits it with
:class:`mujoco.MjSpec` and returns the edited spec. ``GENERATORS`` maps the file
name written under ``xml/`` to its generator, so adding a body is one function here.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco

from morphtransfer_envs.morphologies._spec import STOCK_ASSETS
from morphtransfer_envs.morphologies.ant import five_leg_ant
from morphtransfer_envs.morphologies.cheetah import three_leg_cheetah
from morphtransfer_envs.morphologies.swimmer import four_link_swimmer

GENERATORS: dict[str, Callable[[], mujoco.MjSpec]] = {
    "half_cheetah_3leg.xml": three_leg_cheetah,
    "swimmer_4link.xml": four_link_swimmer,
    "ant_5leg.xml": five_leg_ant,
}

__all__ = ["GENERATORS", "STOCK_ASSETS", "three_leg_cheetah", "four_link_swimmer", "five_leg_ant"]
