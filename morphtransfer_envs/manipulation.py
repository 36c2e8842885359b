"""Robot-arm reaching (the paper's manipulation task) as Gymnasium envs, on robosuite.

The task is the ECC authors' copy of robosuite's Lift: a red cube of half-size
U[0.020, 0.022] m on a 0.8 x 0.8 m table at (0, 0, 0.8), placed uniformly within
+-0.03 m in x and y; 200 steps at 20 Hz. The reward is 100 when the gripper is within
5 cm of the cube and 1 - tanh(10 d) otherwise, both divided by 2.25 (a success pays
44.4); the episode ends on success.

Control is each arm's joint-velocity controller with kp = 0.03, as robosuite 1.4 (the
authors' version) builds it, plus one gripper command: the action has the arm's joint
count + 1 dims. The observation is, in this order (Table II of the paper):

======================  =========  =========  =========  =========
key                     Jaco       Kinova3    UR5e       Panda
======================  =========  =========  =========  =========
joint_pos_cos/sin/vel   3 x 7      3 x 7      3 x 6      3 x 7
eef_pos, eef_quat       3 + 4      3 + 4      3 + 4      3 + 4
gripper_qpos, _qvel     6 + 6      6 + 6      6 + 6      2 + 2
cube_pos, cube_quat     3 + 4      3 + 4      3 + 4      3 + 4
gripper_to_cube_pos     3          3          3          3
total (Table II)        50         50         47         42
action                  8          8          7          8
======================  =========  =========  =========  =========

``gripper_to_cube_pos`` is eef - cube, as in robosuite 1.4 (1.5 flips its sign).
``obs[EEF_POS]`` is the end-effector position, the pairs' alignment coordinates: every
arm's base sits at (-0.56, 0, 0.912), so the four world frames agree.

Importing this module does not import robosuite; making an env does, quietly.
"""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

#: robosuite robot name of each arm.
ARMS = ("Jaco", "Kinova3", "UR5e", "Panda")
#: Observation keys in order (robosuite names without the ``robot0_`` prefix for the robot's).
ROBOT_KEYS = ("joint_pos_cos", "joint_pos_sin", "joint_vel", "eef_pos", "eef_quat", "gripper_qpos", "gripper_qvel")
OBJECT_KEYS = ("cube_pos", "cube_quat", "gripper_to_cube_pos")
HORIZON = 200
CONTROL_FREQ = 20
SUCCESS_DISTANCE = 0.05
SUCCESS_REWARD = 100.0
REWARD_SCALE = 1.0 / 2.25
#: Joint-velocity gain: robosuite 1.4's default; 1.5's default is 3.0.
JOINT_VELOCITY_KP = 0.03
#: Gain of the scripted reach (:meth:`ReachEnv.expert_action`), per second of distance.
EXPERT_GAIN = 5.0
#: robosuite task class name (robosuite registers every task class by name, globally).
TASK_NAME = "MorphTransferReach"

_ROBOSUITE: dict[str, Any] = {}


def _quiet_import_robosuite() -> types.ModuleType:
    """Import robosuite without its import-time warnings (private macros, robosuite_models, mink).

    A stand-in ``robosuite.macros_private`` with console logging at ERROR is installed
    only where the user has no macros file of their own.
    """
    if "robosuite" in sys.modules:
        return sys.modules["robosuite"]
    spec = importlib.util.find_spec("robosuite")
    if spec is None:
        raise ImportError("the robot-arm envs need robosuite: python3 -m pip install robosuite==1.5.2")
    locations = list(spec.submodule_search_locations or [])
    has_private = any((Path(p) / "macros_private.py").exists() for p in locations)
    if not has_private and "robosuite.macros_private" not in sys.modules:
        stand_in = types.ModuleType("robosuite.macros_private")
        stand_in.CONSOLE_LOGGING_LEVEL = "ERROR"
        sys.modules["robosuite.macros_private"] = stand_in
    import robosuite

    return robosuite


def _robosuite() -> dict[str, Any]:
    """robosuite, with the joint-velocity fix installed and the task class defined (once)."""
    if _ROBOSUITE:
        return _ROBOSUITE
    robosuite = _quiet_import_robosuite()
    from robosuite.controllers.parts import generic
    from robosuite.controllers.parts.generic.joint_vel import JointVelocityController
    from robosuite.environments.manipulation.lift import Lift

    class FixedJointVelocityController(JointVelocityController):
        """robosuite 1.5.2's joint-velocity controller with its gravity-compensation flag repaired.

        1.5.2 stores the flag by assigning to ``torque_compensation``, a read-only property
        (the gravity torques) of the base class, so building the controller raises. Here the
        flag lives in ``use_torque_compensation`` (the later upstream name) and
        ``run_controller`` reads it; the torques are computed as in 1.5.2 otherwise.
        """

        def update(self, force: bool = False) -> None:
            """Read the joint positions and velocities, all that joint-velocity control uses.

            The base class also computes the end effector's pose, Jacobians and the mass
            matrix at every substep, which this controller never reads; skipping them makes
            the arm step ~30% faster and leaves every trajectory bit for bit the same (tested).
            """
            if self.new_update or force:
                if force or not self.lite_physics:
                    self.sim.forward()
                self.joint_pos = np.array(self.sim.data.qpos[self.qpos_index])
                self.joint_vel = np.array(self.sim.data.qvel[self.qvel_index])
                self.new_update = False

        @property
        def torque_compensation(self) -> np.ndarray:
            return self.sim.data.qfrc_bias[self.qvel_index]

        @torque_compensation.setter
        def torque_compensation(self, flag: bool) -> None:
            self.use_torque_compensation = bool(flag)

        def run_controller(self) -> np.ndarray:
            if self.goal_vel is None:
                self.set_goal(np.zeros(self.joint_dim))
            self.update()
            if self.interpolator is not None and self.interpolator.order == 1:
                self.current_vel = self.interpolator.get_interpolated_goal()
            elif self.interpolator is None:
                self.current_vel = np.array(self.goal_vel)
            err = self.current_vel - self.joint_vel
            derr = err - self.last_err
            self.last_err = err
            self.derr_buf.push(derr)
            if not self.saturated:  # anti-windup
                self.summed_err += err
            torques = self.kp * err + self.ki * self.summed_err + self.kd * self.derr_buf.average
            if self.use_torque_compensation:
                torques = torques + self.torque_compensation
            self.torques = self.clip_torques(torques)
            self.saturated = bool(np.sum(np.abs(self.torques - torques)) != 0)
            # the grandparent's bookkeeping (new_update flag), skipping 1.5.2's broken body
            super(JointVelocityController, self).run_controller()
            return self.torques

    # The part-controller factory looks the class up in this module at every build.
    generic.JointVelocityController = FixedJointVelocityController

    class MorphTransferReach(Lift):
        """Lift's scene with the ECC authors' reaching reward and success rule."""

        def gripper_distance(self) -> float:
            return float(
                self._gripper_to_target(gripper=self.robots[0].gripper, target=self.cube.root_body, target_type="body", return_distance=True)
            )

        def reward(self, action=None) -> float:
            d = self.gripper_distance()
            return (SUCCESS_REWARD if d < SUCCESS_DISTANCE else 1.0 - np.tanh(10.0 * d)) * REWARD_SCALE

        def _check_success(self) -> bool:
            return self.gripper_distance() < SUCCESS_DISTANCE

    MorphTransferReach.__name__ = MorphTransferReach.__qualname__ = TASK_NAME
    _ROBOSUITE.update(robosuite=robosuite, task=MorphTransferReach, controller=FixedJointVelocityController)
    return _ROBOSUITE


def joint_velocity_config(robot: str, kp: float = JOINT_VELOCITY_KP) -> dict:
    """robosuite composite-controller config: the arm on joint velocities with gain ``kp``."""
    from robosuite.controllers import load_part_controller_config
    from robosuite.controllers.composite.composite_controller_factory import refactor_composite_controller_config

    part = load_part_controller_config(default_controller="JOINT_VELOCITY")
    part["kp"] = kp
    return refactor_composite_controller_config(part, robot, ["right"])


class ReachEnv(gym.Env):
    """Reach the cube with one robosuite arm, as a Gymnasium env.

    Args:
        robot: one of :data:`ARMS`.
        render_mode: ``None`` or ``"rgb_array"`` (offscreen; headless needs ``MUJOCO_GL=osmesa``).
        seed: seeds construction, where robosuite draws the cube's size once, so that two
            instances (or processes) made with the same seed are the same task.
        kp: joint-velocity gain.
        width, height: rendered image size.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": CONTROL_FREQ}

    def __init__(
        self,
        robot: str,
        render_mode: str | None = None,
        seed: int = 0,
        kp: float = JOINT_VELOCITY_KP,
        width: int = 480,
        height: int = 480,
    ):
        if robot not in ARMS:
            raise ValueError(f"unknown arm {robot!r}; known: {', '.join(ARMS)}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.robot = robot
        self.render_mode = render_mode
        self._size = (width, height)
        task = _robosuite()["task"]
        self.sim_env = task(
            robots=robot,
            controller_configs=joint_velocity_config(robot, kp),
            use_camera_obs=False,
            use_object_obs=True,
            has_renderer=False,
            has_offscreen_renderer=render_mode == "rgb_array",
            control_freq=CONTROL_FREQ,
            horizon=HORIZON,
            ignore_done=True,  # Gymnasium's TimeLimit ends the episode; success terminates it here
            hard_reset=False,
            lite_physics=True,
            seed=seed,
        )
        prefix = self.sim_env.robots[0].robot_model.naming_prefix
        self._keys = [prefix + k for k in ROBOT_KEYS] + list(OBJECT_KEYS)
        obs = self.sim_env.reset()
        self._dims = {k: int(np.asarray(obs[k]).size) for k in self._keys}
        offsets = np.cumsum([0] + [self._dims[k] for k in self._keys])
        #: key -> slice of the flat observation.
        self.layout = {k.removeprefix(prefix): slice(int(a), int(b)) for k, a, b in zip(self._keys, offsets[:-1], offsets[1:])}
        low, high = self.sim_env.action_spec
        self.action_space = gym.spaces.Box(np.asarray(low, np.float32), np.asarray(high, np.float32), dtype=np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(int(offsets[-1]),), dtype=np.float32)
        self._arm_dofs: list[int] | None = None

    def _flatten(self, obs: dict) -> np.ndarray:
        parts = []
        for key in self._keys:
            value = np.asarray(obs[key], dtype=np.float64).ravel()
            if key == "gripper_to_cube_pos":
                value = -value  # robosuite 1.4's sign: eef - cube
            parts.append(value)
        return np.concatenate(parts).astype(np.float32)

    def _info(self) -> dict[str, Any]:
        d = self.sim_env.gripper_distance()
        eef = np.array(self.sim_env.sim.data.site_xpos[self.sim_env.robots[0].eef_site_id["right"]])
        return {"is_success": bool(d < SUCCESS_DISTANCE), "distance": d, "eef_pos": eef}

    def expert_action(self, gain: float = EXPERT_GAIN) -> np.ndarray:
        """A scripted reach from the simulator's state: resolved-rate control of the grip site.

        The arm joints' velocities are the pseudo-inverse of the grip site's position
        Jacobian times ``gain`` x (cube - grip site), clipped to the action box; the gripper
        command is 0. It reaches the cube on every arm (``benchmarks/arm_reachability.py``).
        It reads the Jacobian, which no policy sees: it serves as a check of the task and
        as demonstrations (``SourceConfig.demonstrations``).
        """
        import mujoco

        model, data = self.sim_env.sim.model._model, self.sim_env.sim.data._data
        robot = self.sim_env.robots[0]
        if self._arm_dofs is None:
            self._arm_dofs = [int(model.jnt_dofadr[model.joint(name).id]) for name in robot.robot_joints]
        jacp = np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jacp, None, robot.eef_site_id["right"])
        to_cube = np.asarray(self.sim_env.sim.data.body_xpos[self.sim_env.cube_body_id]) - data.site_xpos[robot.eef_site_id["right"]]
        action = np.zeros(self.action_space.shape, dtype=np.float32)
        velocities = np.linalg.pinv(jacp[:, self._arm_dofs]) @ (gain * to_cube)
        action[: len(self._arm_dofs)] = np.clip(velocities, self.action_space.low[: len(self._arm_dofs)],
                                                  self.action_space.high[: len(self._arm_dofs)])
        return action

    def motor_model(self) -> tuple[Any, list[int | None], np.ndarray]:
        """The arm's MuJoCo model as the action pairing reads it (:func:`morphtransfer.pairing.motor_model`).

        The actions reach the joints through robosuite's controller, not as the model's
        actuators: action k (k < arm joints) moves arm joint k; the last one is the
        gripper's command (``None``), which robosuite defines alike on every gripper (-1
        opens, +1 closes) whatever its fingers' joints. The pose is the arm's start pose
        (robosuite's ``init_qpos``, without the reset noise), where the joint axes are
        those the policy starts from.
        """
        robot = self.sim_env.robots[0]
        model = self.sim_env.sim.model._model
        arm = [model.joint(name).id for name in robot.robot_joints]
        qpos = model.qpos0.copy()
        for j, q in zip(arm, robot.init_qpos):
            qpos[model.jnt_qposadr[j]] = q
        joints: list[int | None] = [*arm, None]
        if len(joints) != self.action_space.shape[0]:
            raise ValueError(f"{self.robot}: {len(joints)} joints for an action of {self.action_space.shape[0]} dims")
        return model, joints, qpos

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        # robosuite draws the arm's initial noise and the cube's placement from env.rng
        self.sim_env.rng = self.np_random
        self.sim_env.placement_initializer.rng = self.np_random
        obs = self.sim_env.reset()
        return self._flatten(obs), self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(f"{self.robot}: action must have shape {self.action_space.shape}, got {action.shape}")
        obs, reward, _, _ = self.sim_env.step(np.clip(action, self.action_space.low, self.action_space.high))
        info = self._info()
        return self._flatten(obs), float(reward), info["is_success"], False, info

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        width, height = self._size
        image = self.sim_env.sim.render(camera_name="frontview", width=width, height=height)
        return np.ascontiguousarray(image[::-1])

    def close(self) -> None:
        self.sim_env.close()


def make_reach_env(robot: str, **kwargs: Any) -> ReachEnv:
    """Gymnasium entry point of the ``MorphTransfer/Reach<Arm>-v0`` IDs."""
    return ReachEnv(robot, **kwargs)
