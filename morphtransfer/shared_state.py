"""Observation entries two robots share, read off their MuJoCo envs (``shared_state.derive``).

A robot made from another by editing its model keeps the body the others hang from: the
cheetah's and the ant's torso, the swimmer's head. The observation entries that read
only that body's state (its position, orientation and velocities, and the coordinates
an env prepends) mean the same in both robots, and the state maps can copy them
(:class:`~morphtransfer.config.SharedStateConfig`) rather than learn them: learned maps
read the torso worst (results/README.md).

They are found by probing each env's observation function, as a finite difference:

1. **Root state.** The joints of the bodies attached to the world (a free joint, or the
   planar robots' slide and hinge joints) are the *root*; their ``qpos`` and ``qvel``
   entries are the root state, every other ``qpos`` and ``qvel`` entry the limbs' state.
2. **Reads.** Each state entry is moved by a small step at a reset state and the
   observation recomputed (the base env's ``_get_obs()`` after ``mj_forward``, through
   the env's observation wrappers). An observation entry is a *root entry* when it
   moves with some root state entry and with no limb state entry; its *signature* is
   how much it moves with each root state entry.
3. **Pairs.** Both robots' roots must have the same joints (types, in order); a source
   root entry copies the target root entry of the same signature (the first unpaired
   one, in order). Entries of a signature only one robot has stay learned.

Contact forces move with the limbs as well and are not root entries: ``derive: root``
learns them. ``derive: root+bodies`` adds the entries that read one body's row of an
``MjData`` body array (:data:`BODY_ARRAYS`: the ant's contact forces ``cfrc_ext``) and
nothing else, found the same way (the array's entry moved, the observation read again
without a forward pass, which would recompute it), and pairs each with the other robot's
entry that reads the same component of the same body. A body is known by its name, or an
unnamed one by its parent's and its place among the parent's children (the ant's feet),
so an edit that keeps the stock bodies' names keeps them paired; the bodies an edit adds
(the ant's fifth leg) have no counterpart and stay learned.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from morphtransfer.config import SharedStateConfig

PROBE_STEP = 1e-4  #: the step each state entry is moved by
READ_TOLERANCE = 1e-7  #: an observation entry moving less than this (per unit of the step) does not read the entry
SIGNATURE_TOLERANCE = 1e-3  #: two root entries read the root alike when their signatures differ by less than this

#: the ``MjData`` arrays with a row per body that observations read (Gymnasium's Ant reads
#: ``cfrc_ext``, its Humanoid all four)
BODY_ARRAYS = ("cfrc_ext", "cfrc_int", "cvel", "cinert")

_QPOS_SIZE = {mujoco.mjtJoint.mjJNT_FREE: 7, mujoco.mjtJoint.mjJNT_BALL: 4,
              mujoco.mjtJoint.mjJNT_SLIDE: 1, mujoco.mjtJoint.mjJNT_HINGE: 1}
_QVEL_SIZE = {mujoco.mjtJoint.mjJNT_FREE: 6, mujoco.mjtJoint.mjJNT_BALL: 3,
              mujoco.mjtJoint.mjJNT_SLIDE: 1, mujoco.mjtJoint.mjJNT_HINGE: 1}


@dataclass
class RootReads:
    """The observation entries of one env that read only its root's state."""

    joints: list[str]  #: the root's joints, ``name (type)``, in model order
    joint_types: list[str]  #: their types (``free``, ``ball``, ``slide``, ``hinge``)
    state: list[str]  #: the root state entries, its ``qpos`` then its ``qvel``, e.g. ``qpos[1] (rootz)``
    entries: list[int]  #: observation entries that read the root alone
    signatures: np.ndarray  #: ``[len(entries), len(state)]``: how much each moves per unit of each root state entry


@dataclass
class BodyReads:
    """The observation entries of one env that read one component of one body's row of a body array."""

    entries: list[int]  #: observation entries, in order
    reads: list[tuple[str, str, int]]  #: what each reads: ``(array, body, component)``, e.g. ``("cfrc_ext", "torso", 0)``


@dataclass
class DerivedSharedState:
    """The shared entries read off two envs, and what each reads."""

    prior: SharedStateConfig
    lines: list[str] = field(default_factory=list)

    bodies: bool = False  #: whether the body arrays' entries were paired too (``derive: root+bodies``)
    roots: int = 0  #: how many of the entries, the first ones, read the root (all of them with ``bodies=False``)

    def report(self) -> str:
        what = "the root state, or a body's row of a body array" if self.bodies else "the root state"
        return "\n".join([f"source entry <- target entry (what it reads of {what}):", *self.lines])

    def as_dict(self) -> dict[str, Any]:
        """The entries and the reasons, for results files."""
        what = "the entries that read the root alone" + (" or one body's row of a body array" if self.bodies else "")
        return {"found_by": f"derived from the MuJoCo envs: {what} (morphtransfer.shared_state)",
                "source": self.prior.source, "target": self.prior.target, "report": self.report().splitlines()}


def _observe(env: gym.Env, forward: bool = True) -> np.ndarray:
    """The env's observation of its simulator's current state, through its observation wrappers.

    ``forward=False`` reads ``MjData`` as it is, without recomputing what ``mj_forward`` derives.
    """
    base = env.unwrapped
    if forward:
        mujoco.mj_forward(base.model, base.data)
        mujoco.mj_rnePostConstraint(base.model, base.data)  # contact forces, which some observations read
    obs = np.asarray(base._get_obs(), dtype=np.float64)
    wrappers = []
    while isinstance(env, gym.Wrapper):
        wrappers.append(env)
        env = env.env
    for w in reversed(wrappers):  # innermost first, as a step passes them
        if isinstance(w, gym.ObservationWrapper):
            obs = np.asarray(w.observation(obs), dtype=np.float64)
    return obs


def _mujoco(env: gym.Env) -> tuple[mujoco.MjModel, mujoco.MjData]:
    base = env.unwrapped
    model, data = getattr(base, "model", None), getattr(base, "data", None)
    if not isinstance(model, mujoco.MjModel) or not callable(getattr(base, "_get_obs", None)):
        raise ValueError(f"{type(base).__name__} is not a MuJoCo env with an observation function of its state (_get_obs): "
                         "its shared entries cannot be read off it; give shared_state.source and shared_state.target")
    return model, data


def root_reads(env: gym.Env, seed: int = 0) -> RootReads:
    """Which of ``env``'s observation entries read its root's state alone (steps 1 and 2 of the module's docstring).

    Raises ``ValueError`` for an env that is not a MuJoCo env with ``_get_obs`` (a
    Gymnasium MuJoCo env), or whose model has no root joint.
    """
    model, data = _mujoco(env)
    root = [j for j in range(model.njnt) if model.body_parentid[model.jnt_bodyid[j]] == 0]
    if not root:
        raise ValueError(f"{type(env.unwrapped).__name__}'s model has no joint on a body attached to the world: no root state to share")
    name = lambda j: mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or str(j)  # noqa: E731
    types = [mujoco.mjtJoint(model.jnt_type[j]).name.removeprefix("mjJNT_").lower() for j in root]
    qpos_of = {j: range(model.jnt_qposadr[j], model.jnt_qposadr[j] + _QPOS_SIZE[model.jnt_type[j]]) for j in root}
    qvel_of = {j: range(model.jnt_dofadr[j], model.jnt_dofadr[j] + _QVEL_SIZE[model.jnt_type[j]]) for j in root}
    qpos_root = [a for j in root for a in qpos_of[j]]
    qvel_root = [a for j in root for a in qvel_of[j]]
    env.reset(seed=seed)
    qpos0, qvel0 = data.qpos.copy(), data.qvel.copy()
    obs0 = _observe(env)

    def moved(vector: np.ndarray, i: int) -> np.ndarray:
        vector[i] += PROBE_STEP
        out = (_observe(env) - obs0) / PROBE_STEP
        vector[i] -= PROBE_STEP
        return out

    try:
        reads_qpos = np.stack([moved(data.qpos, i) for i in range(model.nq)], axis=1)
        reads_qvel = np.stack([moved(data.qvel, i) for i in range(model.nv)], axis=1)
    finally:
        data.qpos[:], data.qvel[:] = qpos0, qvel0
        mujoco.mj_forward(model, data)
    on_root = np.concatenate([reads_qpos[:, qpos_root], reads_qvel[:, qvel_root]], axis=1)
    limbs = np.concatenate([np.delete(reads_qpos, qpos_root, axis=1), np.delete(reads_qvel, qvel_root, axis=1)], axis=1)
    reads_root = np.abs(on_root).max(axis=1) > READ_TOLERANCE
    reads_limbs = np.abs(limbs).max(axis=1, initial=0.0) > READ_TOLERANCE
    entries = [int(k) for k in np.flatnonzero(reads_root & ~reads_limbs)]
    state = [f"qpos[{a}] ({name(j)})" for j in root for a in qpos_of[j]] + [f"qvel[{a}] ({name(j)})" for j in root for a in qvel_of[j]]
    return RootReads([f"{name(j)} ({t})" for j, t in zip(root, types)], types, state, entries, on_root[entries])


def body_label(model: mujoco.MjModel, body: int) -> str:
    """A body's name; for an unnamed body, its parent's label and its place among the parent's children (``aux_1/0``)."""
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body)
    if name:
        return name
    parent = int(model.body_parentid[body])
    siblings = [b for b in range(1, model.nbody) if model.body_parentid[b] == parent]
    return f"{body_label(model, parent)}/{siblings.index(body)}"


def body_reads(env: gym.Env, seed: int = 0) -> BodyReads:
    """Which of ``env``'s observation entries read one component of one body's row of a body array alone.

    Each entry of each array of :data:`BODY_ARRAYS` (bodies 1 on; the world's row is never
    observed) is moved by :data:`PROBE_STEP` at a reset state and the observation read again
    as the data stands. Raises ``ValueError`` as :func:`root_reads`.
    """
    model, data = _mujoco(env)
    env.reset(seed=seed)
    obs0 = _observe(env, forward=False)
    entries: dict[int, list[tuple[str, str, int]]] = {}
    for array in BODY_ARRAYS:
        values = getattr(data, array)
        for body in range(1, model.nbody):
            for k in range(values.shape[1]):
                values[body, k] += PROBE_STEP
                moved = np.abs(_observe(env, forward=False) - obs0) / PROBE_STEP > READ_TOLERANCE
                values[body, k] -= PROBE_STEP
                for i in np.flatnonzero(moved):
                    entries.setdefault(int(i), []).append((array, body_label(model, body), k))
    alone = sorted(i for i, reads in entries.items() if len(reads) == 1)
    return BodyReads(alone, [entries[i][0] for i in alone])


def derive_shared_state(source: gym.Env, target: gym.Env, bodies: bool = False) -> DerivedSharedState:
    """The observation entries two robots share: those that read the same of the same root (the module's docstring).

    ``bodies=True`` (``derive: root+bodies``) pairs too the entries that read the same
    component of the same body's row of a body array. Raises ``ValueError`` where an env
    cannot be probed or the two roots differ.
    """
    mine, theirs = root_reads(source), root_reads(target)
    if mine.joint_types != theirs.joint_types:
        raise ValueError(f"the robots' roots differ (source {mine.joints}, target {theirs.joints}): no entries read alike")
    pairs, free = [], list(range(len(theirs.entries)))
    for i, signature in enumerate(mine.signatures):
        match = next((j for j in free if np.abs(theirs.signatures[j] - signature).max() < SIGNATURE_TOLERANCE), None)
        if match is not None:
            free.remove(match)
            pairs.append((mine.entries[i], theirs.entries[match], signature))
    lines = [f"  {s} <- {t} ({' + '.join(_term(w, mine.state[k]) for k, w in enumerate(sig) if abs(w) > READ_TOLERANCE)})"
             for s, t, sig in pairs]
    roots = len(pairs)
    if bodies:
        mine_b, theirs_b = body_reads(source), body_reads(target)
        taken = {s for s, _, _ in pairs}, {t for _, t, _ in pairs}
        of_target = {read: t for t, read in zip(theirs_b.entries, theirs_b.reads) if t not in taken[1]}
        for s, read in zip(mine_b.entries, mine_b.reads):
            if s not in taken[0] and read in of_target:
                pairs.append((s, of_target.pop(read), None))
                array, body, k = read
                lines.append(f"  {s} <- {pairs[-1][1]} ({array}[{body}][{k}])")
    prior = SharedStateConfig(source=[s for s, _, _ in pairs], target=[t for _, t, _ in pairs])
    return DerivedSharedState(prior, [f"  root joints: {', '.join(mine.joints)}", *lines], bodies, roots)


def _term(weight: float, name: str) -> str:
    return name if abs(weight - 1.0) < SIGNATURE_TOLERANCE else f"{weight:.3g} {name}"


__all__ = ["BODY_ARRAYS", "BodyReads", "DerivedSharedState", "RootReads", "body_label", "body_reads", "derive_shared_state",
           "root_reads"]
