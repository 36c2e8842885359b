"""Paired source/target robot morphologies for cross-domain policy transfer.

Importing this package registers the Gymnasium IDs below and the built-in pairs::

    import gymnasium as gym
    import morphtransfer_envs

    env = gym.make("MorphTransfer/HalfCheetah3Leg-v0")
    pair = morphtransfer_envs.get_pair("halfcheetah-3leg")

Every locomotion observation starts with the agent's 2D coordinates (``obs[0:2]``);
pass ``coordinates=False`` to ``gym.make`` to drop them. The robot arms
(``Reach<Arm>-v0``, robosuite) carry their end-effector position instead
(:mod:`morphtransfer_envs.manipulation`).
"""

from __future__ import annotations

import gymnasium as gym

from morphtransfer_envs.pairs import (
    ENTRY_POINT_GROUP,
    Pair,
    get_pair,
    list_pairs,
    plugin_errors,
    register_pair,
    reload_plugins,
)

__version__ = "0.1.0"

NAMESPACE = "MorphTransfer"
EPISODE_STEPS = 1000

#: Gymnasium ID -> keyword arguments of :func:`morphtransfer_envs.locomotion.make_locomotion_env`.
LOCOMOTION_ENVS: dict[str, dict] = {
    f"{NAMESPACE}/HalfCheetah-v0": {"base": "HalfCheetah", "coordinate_axes": (0, 2)},
    f"{NAMESPACE}/HalfCheetah3Leg-v0": {"base": "HalfCheetah", "xml": "half_cheetah_3leg.xml", "coordinate_axes": (0, 2)},
    f"{NAMESPACE}/Swimmer-v0": {"base": "Swimmer", "coordinate_axes": (0, 1)},
    f"{NAMESPACE}/Swimmer4Link-v0": {"base": "Swimmer", "xml": "swimmer_4link.xml", "coordinate_axes": (0, 1)},
    f"{NAMESPACE}/Ant-v0": {"base": "Ant", "coordinate_axes": (0, 1)},
    f"{NAMESPACE}/Ant5Leg-v0": {"base": "Ant", "xml": "ant_5leg.xml", "coordinate_axes": (0, 1)},
}

#: A synthetic pair with a known ground-truth correspondence (tests, sanity checks).
SYNTHETIC_ENVS: dict[str, dict] = {
    f"{NAMESPACE}/PointMass-v0": {"entry_point": "morphtransfer_envs.synthetic:PointMassEnv"},
    f"{NAMESPACE}/PointMassLinear-v0": {"entry_point": "morphtransfer_envs.synthetic:make_point_mass_linear"},
}
SYNTHETIC_EPISODE_STEPS = 50

#: Robot-arm reaching on robosuite (:mod:`morphtransfer_envs.manipulation`); making one imports robosuite.
MANIPULATION_ENVS: dict[str, str] = {f"{NAMESPACE}/Reach{arm}-v0": arm for arm in ("Jaco", "Kinova3", "UR5e", "Panda")}
MANIPULATION_EPISODE_STEPS = 200

BUILTIN_PAIRS = [
    # handmade_state_index: layouts are 2 coordinates, qpos[1:] or qpos[2:], qvel; joints in MJCF body order,
    # the added limb's last. The 3-leg cheetah: qpos rootz rooty bthigh bshin bfoot fthigh fshin ffoot bthigh2
    # bshin2 bfoot2 (2-12), qvel rootx rootz rooty + the same nine joints (13-24): the second back leg dropped.
    Pair("halfcheetah-3leg", f"{NAMESPACE}/HalfCheetah-v0", f"{NAMESPACE}/HalfCheetah3Leg-v0",
         config="halfcheetah-3leg", description="HalfCheetah -> HalfCheetah with a second back leg",
         handmade_state_index=(0, 1, *range(2, 10), *range(13, 22))),
    # The 4-link swimmer: qpos rot m1 m2 m3 (2-5), qvel vx vy vrot v1 v2 v3 (6-11): the last joint dropped.
    Pair("swimmer-4link", f"{NAMESPACE}/Swimmer-v0", f"{NAMESPACE}/Swimmer4Link-v0",
         config="swimmer-4link", description="3-link Swimmer -> 4-link Swimmer",
         handmade_state_index=(0, 1, 2, 3, 4, *range(6, 11))),
    # The 5-leg ant: qpos z, quaternion, legs 1-5 (2-16), qvel (17-32), contact forces of the torso and legs
    # 1-5, 6 a body (33-128): the fifth leg's joints, velocities and three bodies dropped.
    Pair("ant-5leg", f"{NAMESPACE}/Ant-v0", f"{NAMESPACE}/Ant5Leg-v0",
         config="ant-5leg", description="4-legged Ant -> 5-legged Ant",
         handmade_state_index=(*range(0, 15), *range(17, 31), *range(33, 111))),
    # The arms' alignment coordinates are the end-effector position, obs[layout["eef_pos"]]
    # (manipulation.ReachEnv.layout): after 3 x joints cos/sin/vel.
    Pair("jaco-kinova3", f"{NAMESPACE}/ReachJaco-v0", f"{NAMESPACE}/ReachKinova3-v0",
         source_coords=slice(21, 24), target_coords=slice(21, 24),
         config="jaco-kinova3", description="reach a cube: Kinova Jaco (7 joints) -> Kinova Gen3 (7 joints)"),
    Pair("ur5e-panda", f"{NAMESPACE}/ReachUR5e-v0", f"{NAMESPACE}/ReachPanda-v0",
         source_coords=slice(18, 21), target_coords=slice(21, 24),
         config="ur5e-panda", description="reach a cube: UR5e (6 joints) -> Franka Panda (7 joints)"),
    Pair("pointmass-linear", f"{NAMESPACE}/PointMass-v0", f"{NAMESPACE}/PointMassLinear-v0",
         config="pointmass-linear", description="synthetic: point mass -> linearly mixed point mass (known answer)"),
]


def _register() -> None:
    for env_id, kwargs in LOCOMOTION_ENVS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="morphtransfer_envs.locomotion:make_locomotion_env",
                kwargs=dict(kwargs),
                max_episode_steps=EPISODE_STEPS,
            )
    for env_id, spec in SYNTHETIC_ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=spec["entry_point"], max_episode_steps=SYNTHETIC_EPISODE_STEPS)
    for env_id, arm in MANIPULATION_ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="morphtransfer_envs.manipulation:make_reach_env", kwargs={"robot": arm},
                         max_episode_steps=MANIPULATION_EPISODE_STEPS)
    for pair in BUILTIN_PAIRS:
        register_pair(pair)


_register()

__all__ = [
    "ENTRY_POINT_GROUP",
    "LOCOMOTION_ENVS",
    "MANIPULATION_ENVS",
    "Pair",
    "get_pair",
    "list_pairs",
    "plugin_errors",
    "register_pair",
    "reload_plugins",
]
