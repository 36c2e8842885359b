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
   motors by depth), and the motors of matched limbs one to one in the same way.
   A motor left without a partner (a robot with more limbs, or a longer limb) copies
   the cheapest motor of the other robot (within its matched limb if it has one).
   Exact ties go to the nearer actuator index, then the lower.

The result is an :class:`~morphtransfer.config.ActionPriorConfig` and, per motor, the
reason for its match (:meth:`DerivedPairing.report`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from morphtransfer.config import ActionPriorConfig

DEPTH_WEIGHT = 10.0  #: a hip never pairs with an ankle while any hip is free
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
    sign: int
    cost: float
    why: str


@dataclass
class DerivedPairing:
    """An action pairing read from two models: the prior and the reason for each entry."""

    prior: ActionPriorConfig
    target_matches: list[Match] = field(default_factory=list)  #: per target motor: the source motor it copies
    source_matches: list[Match] = field(default_factory=list)  #: per source motor: the target motor it copies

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
    sign = "" if m.sign > 0 else "mirrored, "
    return f"  {m.motor.index}: {m.motor.name} <- {m.copies.index}: {m.copies.name} ({sign}cost {m.cost:.2f}; {m.why})"


# ---------------------------------------------------------------------------- models
def mujoco_model(robot: Any) -> mujoco.MjModel | None:
    """The MuJoCo model of an env (``env.unwrapped.model``) or a model itself; ``None`` otherwise."""
    if isinstance(robot, mujoco.MjModel):
        return robot
    model = getattr(getattr(robot, "unwrapped", robot), "model", None)
    return model if isinstance(model, mujoco.MjModel) else None


def motors(model: mujoco.MjModel) -> list[Motor]:
    """The joint motors of ``model``, in action order, in its root's frame at the reference pose."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    joints = []
    for a in range(model.nu):
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ValueError(f"actuator {a} of {model_name(model)} does not drive a joint; only joint motors can be paired")
        j = int(model.actuator_trnid[a, 0])
        if model.jnt_type[j] not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            raise ValueError(f"actuator {a} of {model_name(model)} drives a ball or free joint; only hinge/slide motors can be paired")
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
    for a, (j, chain, anchor) in enumerate(zip(joints, chains, anchors)):
        below_root = chain[: chain.index(root)]  # the joint's body up to the root's child
        depth = sum(1 for b in below_root if b in actuated_bodies)
        gear = float(model.actuator_gear[a, 0])
        axis = rotation.T @ data.xaxis[j] * (1.0 if gear >= 0 else -1.0)
        limited = bool(model.jnt_limited[j]) if model.jnt_limited is not None else True
        low, high = (float(x) for x in model.jnt_range[j]) if limited else (-math.pi, math.pi)
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"actuator{a}"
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


def _copies(mine: Sequence[Motor], theirs: Sequence[Motor], partner: dict[str, str], one_to_one: set[str],
            paired: dict[int, int]) -> list[Match]:
    """For each of ``mine``: the motor of ``theirs`` it copies, within its limb's partner."""
    their_limbs = _limbs(theirs)
    out = []
    for a in mine:
        limb = (f"limb {a.limb} matched to limb {partner[a.limb]}" if a.limb in one_to_one
                else f"limb {a.limb} has no partner of its own, copies the nearest limb {partner[a.limb]}")
        if a.index in paired:
            b, how = theirs[paired[a.index]], "paired one to one"
        else:
            b = min(their_limbs[partner[a.limb]], key=lambda m: motor_cost(a, m)[0] + _tie(a.index, m.index))
            how = "more motors than its partner limb: copies the nearest"
        cost, sign = motor_cost(a, b)
        out.append(Match(a, b, sign, cost, f"{limb}; {how}"))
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
        a_ms, b_ms = my_limbs[p], their_limbs[q]
        cost = np.array([[motor_cost(a, b)[0] + _tie(a.index, b.index) for b in b_ms] for a in a_ms])
        for r, c in assign(cost):
            paired[a_ms[r].index] = theirs.index(b_ms[c])
    return _copies(mine, theirs, partner, one_to_one, paired)


def derive_action_prior(source: Any, target: Any) -> DerivedPairing:
    """The action prior of two MuJoCo robots (envs or ``MjModel`` s), and why each motor got its match.

    Raises ``TypeError`` where either is not a MuJoCo robot.
    """
    models = []
    for role, robot in (("source", source), ("target", target)):
        model = mujoco_model(robot)
        if model is None:
            raise TypeError(f"the {role} robot is not a MuJoCo model (no env.unwrapped.model): its action pairing "
                            "cannot be derived; give action_prior in the config")
        models.append(model)
    src, tgt = motors(models[0]), motors(models[1])
    to_target, to_source = _one_way(tgt, src), _one_way(src, tgt)
    prior = ActionPriorConfig(source_to_target=[m.copies.index for m in to_target], target_to_source=[m.copies.index for m in to_source],
                              source_to_target_signs=[m.sign for m in to_target], target_to_source_signs=[m.sign for m in to_source])
    return DerivedPairing(prior, to_target, to_source)


__all__ = ["DerivedPairing", "Match", "Motor", "derive_action_prior", "motor_cost", "motors", "mujoco_model"]
