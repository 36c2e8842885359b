"""The action pairing of two robots, derived from their MuJoCo models.

Method ``ecc-prior`` starts from a joint correspondence: each target motor copies a
source motor (and each source motor a target motor), possibly mirrored. This module
reads it off the two models instead of asking for a hand-made table:

1. **Motors.** Every actuator that drives a hinge or slide joint, described in the
   frame of the robot's root (the body above the lowest common ancestor of all
   actuated joints, at the model's reference pose): its *limb* (the root's child
   subtree it sits in), its *depth* (actuated joints from the root down to it, itself
   included), where its joint sits (in metres: the pairs here share a scale; a robot
   with more limbs must not move the others by rescaling), its axis (times the sign of the gear), its range and gear.
2. **Motor cost.** ``10 |depth difference| + |position difference| + (1 - s cos(axes))
   + |range difference| / pi + |log gear ratio|``, with the sign ``s = +-1`` that makes
   it smallest: ``s = -1`` pairs a joint with a mirrored one (opposite axis and a
   negated range, as a leg on the other side of the body), whose copy is the command
   flipped within the action box.
3. **Limbs, then motors.** Limbs are matched one to one where both robots have one
   (an exact assignment of least total cost, a limb's cost being that of pairing its
   motors by depth). The motors of two matched limbs are *aligned in chain order*
   (root to tip; :func:`align`), as two sequences are: a pair costs how far apart the
   axes are (``1 - |cos|``, with the anchors' distance as a tie-break), leaving a motor
   out costs :data:`GAP_COST`, so two joints pair when their axes are within about 60
   degrees and the order of the chain is kept. A motor left out *between* two paired
   motors of its chain is a joint the other robot's chain lacks (a redundant roll joint
   of a 7-joint arm against a 6-joint one): it is **held still** (sign 0, the centre of
   its box). A motor left out at a chain's end, or in a limb with no partner of its own
   (a robot with more limbs), extends the other robot's motion instead: it copies the
   cheapest motor of the other robot (within its matched limb if it has one).
   Exact ties go to the nearer actuator index, then the lower.

The result is an :class:`~morphtransfer.config.ActionPriorConfig` and, per motor, the
reason for its match (:meth:`DerivedPairing.report`).

Against the hand-written tables of the built-in pairs (tests/test_pairing.py): the same
on halfcheetah-3leg. On swimmer-4link the new last joint copies its neighbour, motor 2
(the hand-written table: motor 1; over 5 seeds the hand-written table transfers better,
results/README.md). On ant-5leg the turned back leg copies the stock leg 2, the nearer,
and the fifth leg the stock leg 3 with its ankle mirrored (the hand-written table: legs
3 and 5 copy leg 3, unmirrored, though leg 5's ankle turns the other way); over 5 seeds
the two transfer alike (738.9 +- 73.6 derived, 722.3 +- 32.9 hand-written).

Robots whose actions reach their joints through a controller (robosuite's arms) name
the joint of each action dim themselves, and the gripper as a *command* paired with the
other gripper (:func:`motor_model`). On jaco-kinova3 that gives the hand-written table
exactly (joint k copies joint k, the elbow mirrored). So does ur5e-panda: the chain
alignment pairs the UR5e's three parallel pitch joints with the Panda's shoulder, elbow
and wrist pitch (the elbow and wrist mirrored), its tool roll with the flange roll, and
holds still the joints between them that the other arm lacks (the Panda's arm and
forearm rolls, the UR5e's wrist 2). Pairing those by depth instead (elbow -> arm roll,
and so on down the chain) would make every Panda joint from the third on copy a joint
with a crossed axis.

Robots without models (any Gymnasium env) get theirs by discovery
(:func:`discover_action_prior`): every signed pairing is fitted as a member of one
batched fit, and the one whose transfer the source's inverse model reads as the
policy's own actions (:func:`closed_loop_effect_error`, from rollouts that read no
target reward) is kept.

The two meet where the models leave a copy *open* (:attr:`Match.open_to`): a joint past
the paired joints of its chain, or in a limb with no partner of its own, copies the
nearest motor by rule, not because the models say it moves alike. With
``action_prior.open_motors: discover`` each open motor's copies (every motor of the limb
it copies from, either sign, or held still; :func:`open_candidates`) are discovered, the
rest kept as derived; the default ``auto`` does so where the source policy is given and
there are at most :data:`AUTO_DISCOVER_LIMIT` candidates (the swimmer's 5, not the ant's 25
or the cheetah's 343). The swimmer's extra tip joint is such a motor: which copy transfers best
changes from seed to seed, and over 5 seeds the copy discovered among the four transfers
as well as the public code's (a copy of joint 1) and better than the derived one; holding
it still, the fifth candidate, transfers far better than any copy (results/README.md).
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from morphtransfer.config import ActionPriorConfig, RoundsConfig

DEPTH_WEIGHT = 10.0  #: a hip never pairs with an ankle while any hip is free
GAP_COST = 0.5  #: leaving a motor out of a chain's alignment: a pair is kept when 1 - |cos(axes)| is below twice this
POSITION_TIE = 1e-3  #: weight of the anchors' distance (m) in the chain alignment: breaks ties of parallel axes
OPEN_CANDIDATE_LIMIT = 25  #: most candidate pairings :func:`open_candidates` gives (each a member of one batched fit)
AUTO_DISCOVER_LIMIT = 5  #: ``action_prior.open_motors: auto`` discovers the open motors up to this many candidates
_MAX_EXACT = 12  # exact assignment up to this many items (bitmask DP); greedy above


@dataclass(frozen=True)
class Motor:
    """One joint motor of a robot, as its MuJoCo model describes it (root frame, reference pose)."""

    index: int  #: position in the action vector
    name: str
    limb: str  #: the root's child body whose subtree holds the joint
    depth: int  #: actuated joints from the root down to this one, itself included
    position: np.ndarray  #: joint anchor (m)
    axis: np.ndarray  #: joint axis times the gear's sign: the direction a positive command turns
    range: tuple[float, float]
    gear: float

    def describe(self) -> str:
        return f"{self.name} (limb {self.limb}, depth {self.depth})"


@dataclass(frozen=True)
class Match:
    """Which motor of the other robot one motor copies, with what sign, and why."""

    motor: Motor
    copies: Motor
    sign: int  #: -1 mirrored, 0 held still (``copies`` is then a placeholder, as in a hand-written table)
    cost: float  #: :func:`chain_cost` for motors paired in chain order, :func:`motor_cost` for a copy of the nearest
    why: str
    #: the other robot's motors this one could copy as well, where the models do not decide (a chain's extra tip joint,
    #: a limb with no partner of its own): its *open* options (:func:`open_candidates`); empty where they decide
    open_to: tuple[int, ...] = ()

    @property
    def open(self) -> bool:
        return bool(self.open_to)


@dataclass
class DerivedPairing:
    """An action pairing read from two models: the prior and the reason for each entry."""

    prior: ActionPriorConfig
    target_matches: list[Match] = field(default_factory=list)  #: per target motor: the source motor it copies
    source_matches: list[Match] = field(default_factory=list)  #: per source motor: the target motor it copies

    @property
    def open_motors(self) -> list[int]:
        """The target motors whose copy the models leave open (:attr:`Match.open_to`)."""
        return [m.motor.index for m in self.target_matches if m.open]

    def report(self) -> str:
        """One line per motor: what it copies and why."""
        lines = ["target motor <- source motor it copies:"]
        lines += [_line(m) for m in self.target_matches]
        lines += ["source motor <- target motor it copies:"]
        lines += [_line(m) for m in self.source_matches]
        return "\n".join(lines)

    def as_dict(self) -> dict[str, Any]:
        """The prior and the reasons, for results files."""
        return {"found_by": "derived from the MuJoCo models (morphtransfer.pairing)",
                "source_to_target": self.prior.source_to_target, "source_to_target_signs": self.prior.source_to_target_signs,
                "target_to_source": self.prior.target_to_source, "target_to_source_signs": self.prior.target_to_source_signs,
                "report": self.report().splitlines()}


def _line(m: Match) -> str:
    sign = {1: "", -1: "mirrored, ", 0: "held still, "}[m.sign]
    open_to = f"; open: could copy {list(m.open_to)}" if m.open else ""
    return f"  {m.motor.index}: {m.motor.name} <- {m.copies.index}: {m.copies.name} ({sign}cost {m.cost:.2f}; {m.why}{open_to})"


# ---------------------------------------------------------------------------- models
def mujoco_model(robot: Any) -> mujoco.MjModel | None:
    """The MuJoCo model of an env (``env.unwrapped.model``, or its :func:`motor_model`) or a model itself; ``None`` otherwise.

    ``None`` too where a wrapper may change the actions on their way to the model
    (:func:`action_changing_wrapper`): its actuators are then not the env's motors.
    """
    found = motor_model(robot)
    return None if found is None else found[0]


def motor_model(robot: Any) -> tuple[mujoco.MjModel, list[int | None] | None, np.ndarray | None] | None:
    """The model the pairing reads, the joint each action dim drives and the pose to read it at.

    ``None`` for the joints: action k is actuator k; for the pose: the model's reference
    pose (``qpos0``). An env whose actions reach its joints through a controller rather
    than as the model's actuators (robosuite's arms) says so with
    ``env.unwrapped.motor_model()``, returning the model, the joint id of each action
    dim and the robot's start pose (``qpos``). A joint id ``None`` marks a *command*: an
    action dim whose meaning the env defines alike on every robot rather than through one
    joint (robosuite's gripper: -1 opens, +1 closes, whatever the fingers); commands pair
    with the other robot's commands in order, unmirrored. Other envs are read as
    ``env.unwrapped.model``. ``None`` where there is no model, or a wrapper may change
    the actions on their way to it.
    """
    if isinstance(robot, mujoco.MjModel):
        return robot, None, None
    if action_changing_wrapper(robot) is not None:
        return None
    unwrapped = getattr(robot, "unwrapped", robot)
    if callable(getattr(unwrapped, "motor_model", None)):
        model, joints, qpos = unwrapped.motor_model()
        return model, [None if j is None else int(j) for j in joints], np.asarray(qpos, dtype=float)
    model = getattr(unwrapped, "model", None)
    return (model, None, None) if isinstance(model, mujoco.MjModel) else None


#: Wrappers that pass each motor's command through in order and with its sign.
_ORDER_KEEPING_ACTION_WRAPPERS = (gym.wrappers.ClipAction, gym.wrappers.RescaleAction)
_PASS_THROUGH_STEPS = (gym.Wrapper.step, gym.ObservationWrapper.step, gym.RewardWrapper.step)


def action_changing_wrapper(env: Any) -> str | None:
    """The name of the first wrapper of ``env`` that may change its actions before the model sees them, if any.

    An ``ActionWrapper`` other than clipping or rescaling, or a wrapper outside
    Gymnasium that overrides ``step``, may permute, mix or flip the commands (a robot
    made by wrapping a stock env), so the model's actuator order says nothing about
    the env's action. Gymnasium's own bookkeeping wrappers (time limit, order
    enforcing, the env checker, episode statistics) pass actions through.
    """
    while isinstance(env, gym.Wrapper):
        cls = type(env)
        if isinstance(env, gym.ActionWrapper):
            if not isinstance(env, _ORDER_KEEPING_ACTION_WRAPPERS):
                return cls.__name__
        elif cls.step not in _PASS_THROUGH_STEPS and not cls.__module__.startswith("gymnasium."):
            return cls.__name__
        env = env.env
    return None


def motors(model: mujoco.MjModel, action_joints: Sequence[int | None] | None = None, qpos: np.ndarray | None = None) -> list[Motor]:
    """The joint motors of ``model``, in action order, in its root's frame at pose ``qpos`` (``None``: the reference pose).

    ``action_joints``: the joint each action dim drives through a controller (:func:`motor_model`),
    each with gear 1, commands (``None``) left out; ``None``: action k is the model's actuator k, with its gear.
    """
    data = mujoco.MjData(model)
    if qpos is not None:
        if qpos.shape != (model.nq,):
            raise ValueError(f"the pose of {model_name(model)} has {qpos.shape} values for its {model.nq} qpos")
        data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    joints, gears, names, indices = [], [], [], []
    for a in range(model.nu if action_joints is None else len(action_joints)):
        if action_joints is not None and action_joints[a] is None:
            continue  # a command: paired apart (derive_action_prior)
        indices.append(a)
        if action_joints is None:
            if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
                raise ValueError(f"actuator {a} of {model_name(model)} does not drive a joint; only joint motors can be paired")
            j = int(model.actuator_trnid[a, 0])
            gears.append(float(model.actuator_gear[a, 0]))
            names.append(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a))
        else:
            j = int(action_joints[a])  # type: ignore[arg-type]
            if not 0 <= j < model.njnt:
                raise ValueError(f"action {a} of {model_name(model)}: joint {j} is not one of its {model.njnt} joints")
            gears.append(1.0)
            names.append(None)
        if model.jnt_type[j] not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            raise ValueError(f"action {a} of {model_name(model)} drives a ball or free joint; only hinge/slide motors can be paired")
        joints.append(j)
    if not joints:
        raise ValueError(f"{model_name(model)} has no actuators")
    chains = [_ancestors(model, int(model.jnt_bodyid[j])) for j in joints]  # body, parent, ..., world
    common = [b for b in chains[0] if all(b in c for c in chains)]
    actuated_bodies = {int(model.jnt_bodyid[j]) for j in joints}
    root = common[0] if common[0] not in actuated_bodies else int(model.body_parentid[common[0]])
    rotation = data.xmat[root].reshape(3, 3)
    anchors = [rotation.T @ (data.xanchor[j] - data.xpos[root]) for j in joints]
    out = []
    for i, (a, j, chain, anchor) in enumerate(zip(indices, joints, chains, anchors)):
        below_root = chain[: chain.index(root)]  # the joint's body up to the root's child
        depth = sum(1 for b in below_root if b in actuated_bodies)
        gear = gears[i]
        axis = rotation.T @ data.xaxis[j] * (1.0 if gear >= 0 else -1.0)
        limited = bool(model.jnt_limited[j]) if model.jnt_limited is not None else True
        low, high = (float(x) for x in model.jnt_range[j]) if limited else (-math.pi, math.pi)
        name = names[i] or mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"actuator{a}"
        limb = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, below_root[-1]) or f"body{below_root[-1]}"
        out.append(Motor(a, name, limb, depth, anchor, axis / (np.linalg.norm(axis) or 1.0), (low, high), abs(gear)))
    return out


def model_name(model: mujoco.MjModel) -> str:
    """The model's name (the first entry of MuJoCo's name buffer)."""
    return bytes(model.names).split(b"\0", 1)[0].decode() or "the model"


def _ancestors(model: mujoco.MjModel, body: int) -> list[int]:
    chain = [body]
    while chain[-1] != 0:
        chain.append(int(model.body_parentid[chain[-1]]))
    return chain


# ---------------------------------------------------------------------------- costs
def motor_cost(a: Motor, b: Motor) -> tuple[float, int]:
    """Cost of motor ``a`` copying motor ``b``, and the sign (``-1``: mirrored) that gives it."""
    best = (math.inf, 1)
    for sign in (1, -1):
        low, high = b.range if sign > 0 else (-b.range[1], -b.range[0])
        cost = (DEPTH_WEIGHT * abs(a.depth - b.depth) + float(np.linalg.norm(a.position - b.position))
                + 1.0 - sign * float(a.axis @ b.axis) + (abs(a.range[0] - low) + abs(a.range[1] - high)) / math.pi
                + abs(math.log(max(a.gear, 1e-9) / max(b.gear, 1e-9))))
        if cost < best[0] - 1e-12:
            best = (cost, sign)
    return best


def _tie(i: int, j: int) -> float:
    """Exact ties go to the nearer index, then the lower: far below any real cost difference."""
    return 1e-9 * abs(i - j) + 1e-12 * j


def assign(cost: np.ndarray) -> list[tuple[int, int]]:
    """Pairs (row, column) of a one-to-one assignment of least total cost (min(rows, cols) pairs)."""
    rows, cols = cost.shape
    if rows > cols:
        return [(r, c) for c, r in assign(cost.T)]
    if rows == 0:
        return []
    if cols > _MAX_EXACT:  # greedy: cheapest remaining pair first
        pairs, used_r, used_c = [], set(), set()
        for r, c in sorted(itertools.product(range(rows), range(cols)), key=lambda rc: cost[rc]):
            if r not in used_r and c not in used_c:
                pairs.append((r, c))
                used_r.add(r)
                used_c.add(c)
        return sorted(pairs)
    # best[mask]: least cost of giving rows 0..popcount(mask)-1 the columns in mask
    best = {0: (0.0, ())}
    for r in range(rows):
        nxt: dict[int, tuple[float, tuple[int, ...]]] = {}
        for mask, (total, chosen) in best.items():
            for c in range(cols):
                if not mask >> c & 1:
                    cand = (total + cost[r, c], chosen + (c,))
                    key = mask | 1 << c
                    if key not in nxt or cand[0] < nxt[key][0]:
                        nxt[key] = cand
        best = nxt
    _, chosen = min(best.values(), key=lambda v: v[0])
    return list(enumerate(chosen))


def align(cost: np.ndarray, gap: float) -> list[tuple[int, int]]:
    """Pairs (row, column) of the order-keeping alignment of least cost: rows and columns in sequence, each left out at ``gap``.

    The alignment of two sequences (as of two strings under an edit distance): pairs
    never cross, and a row or column may stay unpaired. Exact ties pair from the start,
    leaving the ends unpaired.
    """
    rows, cols = cost.shape
    rest = np.zeros((rows + 1, cols + 1))  # rest[r, c]: least cost of aligning rows r.. with columns c..
    rest[:, cols] = gap * np.arange(rows, -1, -1)
    rest[rows, :] = gap * np.arange(cols, -1, -1)
    for r in range(rows - 1, -1, -1):
        for c in range(cols - 1, -1, -1):
            rest[r, c] = min(rest[r + 1, c + 1] + cost[r, c], rest[r + 1, c] + gap, rest[r, c + 1] + gap)
    pairs, r, c = [], 0, 0
    while r < rows and c < cols:
        if rest[r, c] == rest[r + 1, c + 1] + cost[r, c]:
            pairs.append((r, c))
            r, c = r + 1, c + 1
        elif rest[r, c] == rest[r + 1, c] + gap:
            r += 1
        else:
            c += 1
    return pairs


def chain_cost(a: Motor, b: Motor) -> float:
    """Cost of pairing two motors in a chain alignment: how far apart their axes are, either way round."""
    return 1.0 - abs(float(a.axis @ b.axis)) + POSITION_TIE * float(np.linalg.norm(a.position - b.position)) + _tie(a.index, b.index)


def _chain(ms: Sequence[Motor]) -> list[Motor]:
    """A limb's motors from its root to its tip."""
    return sorted(ms, key=lambda m: (m.depth, m.index))


def _pair_motors(mine: Sequence[Motor], theirs: Sequence[Motor]) -> float:
    """A limb's cost: its motors paired one to one by least cost, unpaired ones by their cheapest."""
    cost = np.array([[motor_cost(a, b)[0] for b in theirs] for a in mine])
    pairs = assign(cost)
    total = sum(cost[r, c] for r, c in pairs)
    paired = {r for r, _ in pairs}
    total += sum(cost[r].min() for r in range(len(mine)) if r not in paired)
    return float(total)


def _limbs(ms: Sequence[Motor]) -> dict[str, list[Motor]]:
    out: dict[str, list[Motor]] = {}
    for m in ms:
        out.setdefault(m.limb, []).append(m)
    return out


def _between_pairs(a: Motor, chain: Sequence[Motor], paired: dict[int, int]) -> bool:
    """Whether ``a`` sits between two paired motors of its chain."""
    at = chain.index(a)
    return any(m.index in paired for m in chain[:at]) and any(m.index in paired for m in chain[at + 1:])


def _matches(mine: Sequence[Motor], theirs: Sequence[Motor], partner: dict[str, str], one_to_one: set[str],
            paired: dict[int, int]) -> list[Match]:
    """For each of ``mine``: the motor of ``theirs`` it copies (or is held still), within its limb's partner."""
    my_limbs, their_limbs = _limbs(mine), _limbs(theirs)
    out = []
    for a in mine:
        limb = (f"limb {a.limb} matched to limb {partner[a.limb]}" if a.limb in one_to_one
                else f"limb {a.limb} has no partner of its own, copies the nearest limb {partner[a.limb]}")
        # the models decide a copy within two matched limbs; a limb of no partner's, or a joint past the other chain's tip, is open
        options = tuple(sorted(m.index for m in their_limbs[partner[a.limb]]))
        if a.index in paired:
            b = theirs[paired[a.index]]
            out.append(Match(a, b, motor_cost(a, b)[1], chain_cost(a, b), f"{limb}; paired in chain order (cost: 1 - |cos(axes)|)",
                             () if a.limb in one_to_one else options))
            continue
        if a.limb in one_to_one and _between_pairs(a, _chain(my_limbs[a.limb]), paired):
            out.append(Match(a, theirs[0], 0, 0.0, f"{limb}; between two paired joints, no counterpart in the other chain: held still"))
            continue
        b = min(their_limbs[partner[a.limb]], key=lambda m: motor_cost(a, m)[0] + _tie(a.index, m.index))
        how = ("beyond the paired joints of its chain: copies the nearest" if a.limb in one_to_one
               else "left out of the chain alignment: copies the nearest")
        cost, sign = motor_cost(a, b)
        out.append(Match(a, b, sign, cost, f"{limb}; {how}", options))
    return out


def _one_way(mine: list[Motor], theirs: list[Motor]) -> list[Match]:
    """Each motor of ``mine`` matched to one of ``theirs``: limbs first, then motors within them."""
    my_limbs, their_limbs = _limbs(mine), _limbs(theirs)
    mine_names, their_names = list(my_limbs), list(their_limbs)
    limb_cost = np.array([[_pair_motors(my_limbs[p], their_limbs[q]) + _tie(mine_names.index(p), their_names.index(q))
                           for q in their_names] for p in mine_names])
    partner = {mine_names[r]: their_names[c] for r, c in assign(limb_cost)}
    one_to_one = set(partner)
    for r, p in enumerate(mine_names):  # a limb left over copies the cheapest limb of the other robot
        if p not in partner:
            partner[p] = their_names[int(np.argmin(limb_cost[r]))]
    paired: dict[int, int] = {}
    for p, q in partner.items():
        a_ms, b_ms = _chain(my_limbs[p]), _chain(their_limbs[q])
        cost = np.array([[chain_cost(a, b) for b in b_ms] for a in a_ms])
        for r, c in align(cost, GAP_COST):
            paired[a_ms[r].index] = theirs.index(b_ms[c])
    return _matches(mine, theirs, partner, one_to_one, paired)


def _commands(action_joints: Sequence[int | None] | None) -> list[Motor]:
    """The action dims that are commands (``None`` in :func:`motor_model`'s joints), as motors of no joint."""
    return [Motor(a, f"command {a}", "commands", 0, np.zeros(3), np.zeros(3), (-1.0, 1.0), 1.0)
            for a, j in enumerate(action_joints or []) if j is None]


def _paired_commands(mine: list[Motor], theirs: list[Motor]) -> list[Match]:
    return [Match(a, b, 1, 0.0, "a command the env defines alike on both robots: paired in order, unmirrored") for a, b in zip(mine, theirs)]


def derive_action_prior(source: Any, target: Any) -> DerivedPairing:
    """The action prior of two MuJoCo robots (envs or ``MjModel`` s), and why each motor got its match.

    Raises ``TypeError`` where either is not a MuJoCo robot.
    """
    models = []
    for role, robot in (("source", source), ("target", target)):
        found = motor_model(robot)
        if found is None:
            wrapper = action_changing_wrapper(robot)
            what = (f"is wrapped by {wrapper}, which may change its actions before its MuJoCo model sees them" if wrapper
                    else "is not a MuJoCo model (no env.unwrapped.model or motor_model())")
            raise TypeError(f"the {role} robot {what}: its action pairing cannot be derived; give action_prior in the config")
        models.append(found)
    src, tgt = motors(*models[0]), motors(*models[1])
    src_commands, tgt_commands = (_commands(joints) for _, joints, _ in models)
    if len(src_commands) != len(tgt_commands):
        raise ValueError(f"the source robot has {len(src_commands)} commands (actions of no one joint, motor_model) and the target "
                         f"{len(tgt_commands)}: they pair one to one")
    to_target = sorted(_one_way(tgt, src) + _paired_commands(tgt_commands, src_commands), key=lambda m: m.motor.index)
    to_source = sorted(_one_way(src, tgt) + _paired_commands(src_commands, tgt_commands), key=lambda m: m.motor.index)
    prior = ActionPriorConfig(source_to_target=[m.copies.index for m in to_target], target_to_source=[m.copies.index for m in to_source],
                              source_to_target_signs=[m.sign for m in to_target], target_to_source_signs=[m.sign for m in to_source])
    return DerivedPairing(prior, to_target, to_source)




# ---------------------------------------------------------------------------- discovery (any Gymnasium env)
@dataclass
class DiscoveredPairing:
    """An action pairing chosen among candidates by a reward-free score of the transfer each gives."""

    prior: ActionPriorConfig
    candidates: list[ActionPriorConfig]
    scores: list[float]  #: closed-loop effect error per candidate (lower: the transfer reads as the policy's own actions)
    chosen: int
    seconds: float

    def as_dict(self) -> dict[str, Any]:
        return {"found_by": "discovered: candidates fitted side by side, chosen by the closed-loop effect error "
                            "(morphtransfer.pairing.discover_action_prior)",
                "source_to_target": self.prior.source_to_target, "source_to_target_signs": self.prior.source_to_target_signs,
                "target_to_source": self.prior.target_to_source, "target_to_source_signs": self.prior.target_to_source_signs,
                "candidates": len(self.candidates), "scores": self.scores, "chosen": self.chosen, "seconds": round(self.seconds, 1)}


def candidate_pairings(source_dim: int, target_dim: int, limit: int = 64) -> list[ActionPriorConfig]:
    """Every signed pairing: each target motor copies a source motor with a sign, every source motor copied.

    Each source motor copies the first target motor that copies it (with its sign).
    Raises ``ValueError`` if there are more than ``limit`` (give the candidates instead).
    """
    count = sum(1 for _ in _surjections(target_dim, source_dim)) * 2**target_dim if target_dim <= 8 else math.inf
    if count > limit:
        raise ValueError(f"{count} signed pairings of {target_dim} target and {source_dim} source motors exceed the limit of "
                         f"{limit}: give the candidates (or an action_prior)")
    out = []
    for copies in _surjections(target_dim, source_dim):
        for signs in itertools.product((1, -1), repeat=target_dim):
            first = [copies.index(j) for j in range(source_dim)]
            out.append(ActionPriorConfig(source_to_target=list(copies), target_to_source=first,
                                         source_to_target_signs=list(signs), target_to_source_signs=[signs[i] for i in first]))
    return out


def open_candidate_count(derived: DerivedPairing) -> int:
    """How many candidates :func:`open_candidates` gives: 2 x the options + 1 (held) of each open motor, multiplied (1: none open)."""
    return math.prod(2 * len(m.open_to) + 1 for m in derived.target_matches if m.open)


def open_candidates(derived: DerivedPairing, limit: int = OPEN_CANDIDATE_LIMIT) -> list[ActionPriorConfig]:
    """The derived pairing with each open target motor (:attr:`Match.open_to`) copying each of its options, either sign,
    or held still.

    Holding a motor (sign 0, the centre of its box) is an option because a joint with no
    counterpart can transfer better unused than copying one: the swimmer's third joint and
    the ant's fifth leg do (``benchmarks/joint_tables.py``). Every settled entry, and the
    source-to-target direction, stay as derived. The order: the open motors' options in
    turn (the first open motor slowest), each option's source motor ascending and then
    ``+1`` before ``-1``, holding last. Empty where no motor is open. Raises
    ``ValueError`` if there are more than ``limit`` (each is a member of one batched fit).
    """
    open_matches = [m for m in derived.target_matches if m.open]
    if not open_matches:
        return []
    count = open_candidate_count(derived)
    if count > limit:
        raise ValueError(f"{len(open_matches)} open target motors ({[m.motor.index for m in open_matches]}) give {count} candidate "
                         f"pairings, over the limit of {limit}: give action_prior, or action_prior.open_motors: nearest")
    prior = derived.prior
    out = []
    held = [(prior.source_to_target[m.motor.index], 0) for m in open_matches]  # the index is a placeholder where held
    for choice in itertools.product(*[[(j, s) for j in m.open_to for s in (1, -1)] + [h] for m, h in zip(open_matches, held)]):
        copies, signs = list(prior.source_to_target), prior.signs("source_to_target")
        for m, (j, s) in zip(open_matches, choice):
            copies[m.motor.index], signs[m.motor.index] = j, s
        out.append(ActionPriorConfig(source_to_target=copies, target_to_source=list(prior.target_to_source),
                                     source_to_target_signs=signs, target_to_source_signs=prior.signs("target_to_source")))
    return out


def _surjections(n: int, m: int):
    """Tuples of length ``n`` over ``range(m)`` that use every value."""
    for t in itertools.product(range(m), repeat=n):
        if len(set(t)) == m:
            yield t


def closed_loop_effect_error(maps: Any, target_env: Any, policy: Any, episodes: int = 5, seed: int = 0,
                             num_envs: int = 1, make_env: Any = None) -> float:
    """How differently the source's dynamics read the transferred policy's transitions from the actions it chose.

    The source policy acts in the target through ``maps`` (no reward is read); for each
    step, T^inv_X(G(y_t), G(y_t+1)) is compared with the action a_t the policy chose:
    the mean absolute difference as a share of the source action box (0: the target
    does what the policy asked, as the source would have). Maps of a method with no
    inverse models but the source's forward model (DCC) are read by it instead: the mean
    absolute difference between T_X(G(y_t), a_t) and G(y_t+1), in normalised source
    states (0: the translated transition is the one the source would have made). Scores
    of the two kinds are on different scales: compare them within a method.
    """
    from morphtransfer.evaluation import env_copies, predict_batch, run_episodes

    envs = env_copies(target_env, min(num_envs, episodes), make_env)
    obs_dtype = maps.observation_space.dtype

    def act(y: np.ndarray, ks: list[int], _: list[Any]) -> tuple[np.ndarray, list[Any]]:
        x = maps.translate_observation(y).astype(obs_dtype)
        a = predict_batch(policy, x, True)
        return maps.translate_action(x, a), list(zip(x, a))

    records = run_episodes(envs, act, episodes, seed)
    x_t, x_next, a_t = [], [], []
    for r in records:
        xs, acts = [s[0] for s in r["steps"]], [s[1] for s in r["steps"]]
        x_t += xs[:-1]
        x_next += xs[1:]
        a_t += acts[:-1]
    if not x_t:
        raise ValueError("the transferred episodes were too short to read any transition")
    return transition_effect_error(maps, np.asarray(x_t), np.asarray(x_next), np.asarray(a_t))


def transition_effect_error(maps: Any, x_t: np.ndarray, x_next: np.ndarray, a_t: np.ndarray) -> float:
    """:func:`closed_loop_effect_error` of given translated transitions ``(G(y_t), a_t, G(y_t+1))``, each ``[n, dim]``."""
    import torch

    norm = maps.source_normalizer
    as_t = lambda v: torch.as_tensor((np.asarray(v, np.float32) - norm.mean) / norm.std)[None]  # noqa: E731
    method = getattr(maps, "method", None)
    with torch.no_grad():
        if method is None or method.inverse_models:
            read, _ = maps.model.inv_X(as_t(x_t), as_t(x_next))
            box = maps.action_space.high - maps.action_space.low
            return float(np.mean(np.abs(read[0].numpy() - np.asarray(a_t)) / box))
        if maps.model.T_X is not None:  # the inverse models were never trained: the forward model reads the transitions
            predicted = maps.model.T_X(as_t(x_t), torch.as_tensor(np.asarray(a_t, np.float32))[None])
            return float(torch.mean(torch.abs(predicted - as_t(x_next))))
    raise ValueError(f"maps of method {method.name!r} have neither trained inverse models nor a forward model of the source: "
                     "the closed-loop effect error cannot read their transitions")


def episodes_effect_error(maps: Any, policy: Any, episodes: Sequence[np.ndarray]) -> float:
    """:func:`transition_effect_error` of every within-episode transition of source-side ``episodes`` (each ``[steps,
    dim]``: translated states G(y_t), or the source policy's own), with the actions the source ``policy`` takes on them."""
    from morphtransfer.evaluation import predict_batch

    x_t = np.concatenate([e[:-1] for e in episodes]).astype(np.float32)
    x_next = np.concatenate([e[1:] for e in episodes]).astype(np.float32)
    if not len(x_t):
        raise ValueError("the episodes were too short to read any transition")
    return transition_effect_error(maps, x_t, x_next, predict_batch(policy, x_t, True))


def effect_realism(maps: Any, policy: Any, translated: Sequence[np.ndarray], home: Sequence[np.ndarray]) -> float:
    """``|log(e_translated / e_home)|``: how far the effect error of the transferred policy's translated episodes is from
    the same maps' error on the source policy's own episodes in the source (lower is better; no reward is read).

    Both are :func:`episodes_effect_error`. The models are fitted on random-action data and read a running robot's
    transitions worse than random ones, so a low error alone favours translations that move unlike the source
    policy; measured against home, a transfer that moves as the source policy does scores best
    (results/README.md, "Which score ranks the swimmer's checkpoints").
    """
    return abs(float(np.log(episodes_effect_error(maps, policy, translated) / episodes_effect_error(maps, policy, home))))


def discover_action_prior(source: Any, target: Any, policy: Any, config: Any = None, seed: int | None = None,
                          candidates: Sequence[ActionPriorConfig] | None = None, episodes: int = 5,
                          progress: bool = True, device: str = "cpu", method: str = "ecc-prior") -> tuple[DiscoveredPairing, list[Any]]:
    """Choose the action pairing of two robots of any kind: fit every candidate, keep the one that transfers most consistently.

    The candidates (default: every signed pairing, :func:`candidate_pairings`) are members
    of one batched fit of ``method`` (one that uses the table: ``ecc-prior``, the default,
    ``ecc-prior-relabel``, ``dcc`` or ``dcc-table``) with the same seed (the same data,
    initialisation and sampling), and each is scored by :func:`closed_loop_effect_error` on ``episodes``
    rollouts of the source ``policy`` in the target (no target reward is read). Returns
    the choice and every candidate's ``(TransferMaps, FitReport)``: the chosen one's is
    the fit of ``config`` with that pairing (``fit`` returns it rather than fitting again).

    The score is measured for ``ecc-prior`` members (the swimmer's open joint,
    results/README.md). For ``dcc-table`` members it ranks the swimmer's candidates
    backwards: the copy that transfers worst reads as the most consistent
    (``benchmarks/discover_swimmer_motor3.py --preset dcc-table-minutes``).
    """
    import dataclasses
    import time

    from morphtransfer.domains import as_domain
    from morphtransfer.maps import fit_members, resolve_config
    from morphtransfer.methods import get_method

    if not get_method(method).needs_action_prior:
        raise ValueError(f"discovery fits its candidates with a method that uses the table; {method!r} does not")
    # the candidates are fitted without policy-data rounds: those follow the choice
    base = dataclasses.replace(resolve_config(config, method, seed), rounds=RoundsConfig())
    src, tgt = as_domain(source, "source"), as_domain(target, "target")
    if candidates is None:
        candidates = candidate_pairings(src.action_space.shape[0], tgt.action_space.shape[0])
    candidates = list(candidates)
    start = time.time()
    members = fit_members(src, tgt, [dataclasses.replace(base, action_prior=c) for c in candidates], policy=policy,
                          progress=progress, device=device)
    env, make_env = tgt.make_env("target"), tgt.env_factory()
    scores = [closed_loop_effect_error(maps, env, policy, episodes, seed=base.eval.seed + 104_729,
                                       num_envs=base.eval.num_envs if make_env else 1, make_env=make_env) for maps, _ in members]
    chosen = int(np.argmin(scores))
    return DiscoveredPairing(candidates[chosen], candidates, scores, chosen, time.time() - start), members


#: the weights a searched blend row tries for each source motor (:func:`search_blends`)
BLEND_VALUES = (-1.0, -0.5, 0.0, 0.5, 1.0)
#: most blends :func:`search_blends` scores (each a few episodes of realism rollouts) when it scores every blend; where
#: there are more, a beam search changes a row at a time, each sweep at most BLEND_SWEEP_LIMIT blends
BLEND_CANDIDATE_LIMIT = 125
BLEND_SWEEP_LIMIT = 512
BLEND_BEAM = 3  #: blends the beam search keeps and widens each sweep
BLEND_SWEEPS = 3  #: most sweeps of the beam search (it stops earlier where a sweep changes no kept blend)
BLEND_STRATEGIES = ("auto", "exhaustive", "beam")


@dataclass
class BlendSearch:
    """What :func:`search_blends` tried and kept: for each candidate scored, the searched motors' rows and its realism."""

    motors: list[int]
    rows: list[list[list[float]]]
    scores: list[float]
    chosen: int
    prior: ActionPriorConfig  #: the table with the chosen rows
    strategy: str = "exhaustive"  #: "exhaustive" (every blend) or "beam" (a beam search from the held table)

    def as_dict(self) -> dict[str, Any]:
        """The search, for results files."""
        return {"found_by": "state realism of the transferred policy's rollouts, one candidate blend of the held motors each "
                            "(morphtransfer.pairing.search_blends; no target reward read)",
                "strategy": self.strategy, "motors": self.motors, "chosen": self.chosen, "chosen_rows": self.rows[self.chosen],
                "candidates": self.rows, "scores": self.scores, "source_to_target_weights": self.prior.source_to_target_weights}


def held_motors(prior: ActionPriorConfig, reads: int) -> list[int]:
    """The target motors ``prior`` holds at their boxes' centres (a row of zero weights: sign 0 in a table)."""
    return [i for i, row in enumerate(prior.weights("source_to_target", reads)) if not any(row)]


def blend_strategy(motors: Sequence[int], reads: int, values: Sequence[float] = BLEND_VALUES, strategy: str = "auto",
                   limit: int = BLEND_CANDIDATE_LIMIT, sweep_limit: int = BLEND_SWEEP_LIMIT) -> str:
    """How :func:`search_blends` searches the rows of ``motors`` over ``reads`` source motors: ``"exhaustive"`` scores all
    ``len(values) ** (len(motors) * reads)`` blends, ``"beam"`` changes one row at a time (:func:`search_rows`), at most
    ``BLEND_BEAM * len(motors) * reads * (len(values) - 1 + non-zero values)`` blends a sweep; ``"auto"`` is exhaustive
    where that is at most ``limit``.
    Raises ``ValueError`` where there is nothing to search, or more blends than ``limit`` (all) or ``sweep_limit`` (a sweep)."""
    if strategy not in BLEND_STRATEGIES:
        raise ValueError(f"blend search strategy {strategy!r} is not one of {BLEND_STRATEGIES}")
    if not motors:
        raise ValueError("a blend search needs motors to search: the joint table holds none still (a sign 0, or a row of zero weights)")
    nonzero = sum(1 for v in values if v)
    every, sweep = len(values) ** (len(motors) * reads), BLEND_BEAM * len(motors) * reads * (len(values) - 1 + nonzero)
    if strategy == "auto":
        strategy = "exhaustive" if every <= limit else "beam"
    count, most = (every, limit) if strategy == "exhaustive" else (sweep, sweep_limit)
    if count > most:
        raise ValueError(f"a blend search of target motors {list(motors)} over {reads} source motors with {len(values)} weights "
                         f"each is {count} candidates {'in all' if strategy == 'exhaustive' else 'a sweep'}; the limit is {most}")
    return strategy


def blend_candidates(prior: ActionPriorConfig, motors: Sequence[int], reads: int, values: Sequence[float] = BLEND_VALUES,
                     limit: int = BLEND_CANDIDATE_LIMIT) -> list[ActionPriorConfig]:
    """``prior`` with the rows of ``motors`` (target motors) set to every blend of the ``reads`` source motors whose
    weights are in ``values``: ``len(values) ** (len(motors) * reads)`` candidates, at most ``limit``."""
    blend_strategy(motors, reads, values, "exhaustive", limit)
    return [blended(prior, motors, _rows(flat, reads), reads) for flat in itertools.product(values, repeat=len(motors) * reads)]


def _rows(flat: Sequence[float], reads: int) -> list[list[float]]:
    """The searched motors' rows (``reads`` weights each) of a flattened blend."""
    return [list(flat[i:i + reads]) for i in range(0, len(flat), reads)]


def _row_moves(flat: tuple, n: int, reads: int, values: Sequence[float]) -> list[tuple]:
    """The blends one step of :func:`search_rows`' beam search may take from ``flat`` (the rows, flattened) by changing row
    ``n``: ``flat`` itself first, then the row with one weight changed, then every row of a single non-zero weight (a copy,
    a mirror or a share of one source motor), so that a step can jump to another copy without passing through blends."""
    row = flat[n * reads:(n + 1) * reads]
    changed = [row[:k] + (float(v),) + row[k + 1:] for k in range(reads) for v in values if v != row[k]]
    single = [tuple(float(v) if i == k else 0.0 for i in range(reads)) for k in range(reads) for v in values if v]
    rows = list(dict.fromkeys([row, *changed, *single]))
    return [flat[:n * reads] + r + flat[(n + 1) * reads:] for r in rows]


def search_rows(prior: ActionPriorConfig, motors: Sequence[int], reads: int, score: Callable[[ActionPriorConfig], float],
                values: Sequence[float] = BLEND_VALUES, strategy: str = "auto", progress: bool = False) -> BlendSearch:
    """The rows of ``motors`` that ``score`` (a table -> lower is better) ranks first, searched as :func:`blend_strategy` says.

    The beam search starts from the motors held (every weight 0). Each sweep widens each of the
    :data:`BLEND_BEAM` lowest-scoring blends found so far by every step of one motor's row (the row with one weight
    changed to another of ``values``, and every row of one non-zero weight: a copy, a mirror or a share of one source
    motor), and keeps the lowest again; at most :data:`BLEND_SWEEPS` sweeps, stopping when one changes no kept blend.
    Several blends are kept because the best may be two steps from the held table with each step alone scoring worse
    (the swimmer's third joint through the hand-made state map: results/README.md). A blend is scored once;
    non-finite scores are never kept.
    """
    from tqdm.auto import tqdm

    strategy = blend_strategy(motors, reads, values, strategy)
    tried: dict[tuple, float] = {}
    bar = tqdm(desc=f"blend search ({strategy})", disable=not progress)

    def scored(flat: tuple) -> float:
        if flat not in tried:
            tried[flat] = float(score(blended(prior, motors, _rows(flat, reads), reads)))
            bar.update()
        return tried[flat] if np.isfinite(tried[flat]) else np.inf  # a blend whose rollouts went non-finite is never kept

    if strategy == "exhaustive":
        for flat in itertools.product(values, repeat=len(motors) * reads):
            scored(tuple(float(v) for v in flat))
    else:
        beam = [(0.0,) * (len(motors) * reads)]
        scored(beam[0])
        for _ in range(BLEND_SWEEPS):
            for flat in beam:
                for n in range(len(motors)):
                    for step in _row_moves(flat, n, reads, values):
                        scored(step)
            kept, beam = beam, sorted(tried, key=scored)[:BLEND_BEAM]  # a stable sort: a tie keeps the blend scored first
            if beam == kept:
                break
    bar.close()
    flats = list(tried)
    scores = [tried[f] for f in flats]
    if not np.isfinite(scores).any():
        raise ValueError(f"search_blends: no candidate's realism score is finite ({scores[:5]}...)")
    chosen = int(np.argmin(np.where(np.isfinite(scores), scores, np.inf)))
    rows = [_rows(f, reads) for f in flats]
    return BlendSearch(list(motors), rows, scores, chosen, blended(prior, motors, rows[chosen], reads), strategy)


def blended(prior: ActionPriorConfig, motors: Sequence[int], rows: Sequence[Sequence[float]], reads: int) -> ActionPriorConfig:
    """``prior`` as weights, with target motors ``motors`` driven by ``rows`` (a weight per source motor each)."""
    if len(rows) != len(motors) or any(len(row) != reads for row in rows):
        raise ValueError(f"{len(rows)} blend rows of {[len(r) for r in rows]} weights for the held target motors {list(motors)}, "
                         f"{reads} source motors: one row a held motor, a weight per source motor")
    weights = prior.weights("source_to_target", reads)
    for motor, row in zip(motors, rows):
        weights[motor] = [float(w) for w in row]
    return dataclasses.replace(prior, source_to_target=[], source_to_target_signs=[], source_to_target_weights=weights, held_blend=[])


def with_action_prior(maps: Any, prior: ActionPriorConfig) -> Any:
    """A copy of ``maps`` (one :class:`~morphtransfer.maps.TransferMaps`) whose joint table is ``prior``."""
    from morphtransfer.maps import TransferMaps

    model = copy.deepcopy(maps.model)
    model.set_action_prior(prior)
    return TransferMaps(model, dataclasses.replace(maps.config, action_prior=prior), (maps.observation_space, maps.action_space),
                        (maps.target_observation_space, maps.target_action_space), maps.source_normalizer, maps.target_normalizer,
                        maps.selection, (maps.source_name, maps.target_name))


def given_blend(prior: ActionPriorConfig, reads: int) -> ActionPriorConfig:
    """``prior`` with its held motors driven by its ``held_blend`` rows (``ValueError`` where they do not fit them)."""
    return blended(prior, held_motors(prior, reads), prior.held_blend, reads)


def check_held_blend(prior: ActionPriorConfig, reads: int) -> None:
    """Raise ``ValueError`` where ``prior``'s held motors cannot be blended as it asks (``held_blend`` rows that do not fit
    them, or a ``held_motors: blend`` search with nothing held or too many blends)."""
    if prior.held_blend:
        given_blend(prior, reads)
    elif prior.held_motors == "blend":
        blend_strategy(held_motors(prior, reads), reads)


def blend_held(maps: Any, policy: Any = None, envs: tuple[Any, Any] | None = None, progress: bool = False) -> tuple[Any, dict[str, Any]]:
    """``maps`` with its table's held motors blended as its config asks: the ``held_blend`` rows, or else the blend
    :func:`search_blends` finds (``policy`` and ``envs``, the source and target envs, needed then); and the record of it."""
    prior, reads = maps.config.action_prior, maps.action_space.shape[0]
    if prior.held_blend:
        return with_action_prior(maps, given_blend(prior, reads)), {
            "found_by": "given in the config (action_prior.held_blend), applied after the fit and its checkpoint selection",
            "motors": held_motors(prior, reads), "chosen_rows": prior.held_blend}
    found, search = search_blends(maps, policy, *envs, progress=progress)
    return found, search.as_dict()


def search_blends(maps: Any, policy: Any, source_env: Any, target_env: Any, motors: Sequence[int] | None = None,
                  values: Sequence[float] = BLEND_VALUES, strategy: str = "auto", progress: bool = False) -> tuple[Any, BlendSearch]:
    """Drive the motors a joint table holds still by the blend of source motors whose transfer looks most like the
    source policy's own states; no target reward is read.

    ``maps``: fitted maps whose action maps are their table (``Method.table_actions``, as
    ``dcc-table``; the state map it trained reads the table's other direction alone, so
    changing these rows leaves it as fitted). The rows of ``motors`` (default the held
    ones) are searched by :func:`search_rows` (every blend, or a beam search where
    there are more than :data:`BLEND_CANDIDATE_LIMIT`), each blend scored by
    :func:`~morphtransfer.maps.realism_scorer` with the maps' own config (the same episodes
    for each); the held table itself is among them (every weight 0). Returns the maps with
    the kept table and the search.
    """
    from morphtransfer.maps import realism_scorer

    if not maps.method.table_actions:
        raise ValueError(f"search_blends changes the joint table the action maps copy, and method {maps.config.method!r} learns "
                         "its own action maps; fit with a method whose action maps are the table (dcc-table)")
    reads = maps.action_space.shape[0]
    prior = maps.config.action_prior
    motors = held_motors(prior, reads) if motors is None else list(motors)
    blend_strategy(motors, reads, values, strategy)  # before the source policy's rollouts
    realism = realism_scorer(maps.config, policy, source_env, target_env)
    search = search_rows(prior, motors, reads, lambda table: realism(with_action_prior(maps, table)), values, strategy, progress)
    return with_action_prior(maps, search.prior), search


__all__ = ["BLEND_BEAM", "BLEND_CANDIDATE_LIMIT", "BLEND_STRATEGIES", "BLEND_SWEEP_LIMIT", "BLEND_SWEEPS", "BLEND_VALUES", "BlendSearch", "DerivedPairing", "DiscoveredPairing", "Match", "Motor", "align", "candidate_pairings", "chain_cost", "closed_loop_effect_error", "transition_effect_error",
           "blend_candidates", "blend_held", "blend_strategy", "blended", "check_held_blend", "derive_action_prior", "discover_action_prior", "given_blend", "held_motors",
           "motor_cost", "motor_model", "motors", "mujoco_model", "open_candidate_count", "open_candidates",
           "search_blends", "search_rows", "with_action_prior"]
