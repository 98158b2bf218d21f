"""Energy and angular momentum along a recorded trajectory, where the model conserves them.

Nothing here is per system: whether a quantity is conserved is derived from the model and
the recorded states, and the values are recomputed by MuJoCo itself at each sampled state
(``mj_forward``, then ``mj_energyPos`` + ``mj_energyVel`` for the energy, ``mj_subtreeVel``
for the momentum), so the report needs no code from the lab.

Energy (Housner & Hudson 3.6, 6.3) ``E = T + V`` (J), with V gravity's and the springs'
potential, is conserved when no force does net work: no constraint is active (MuJoCo's
contacts, joint limits and equality constraints are soft and exchange energy), no
non-conservative passive force (``qfrc_passive - qfrc_spring``: damping, fluid, gravity
compensation), no actuator, applied force or open-loop input.

Angular momentum (6.4, 7.12) ``L_P = L_c + (c - P) x M v_c`` (kg m^2/s) about a fixed point
P, along a fixed unit axis n, is conserved when the external torque along n vanishes for
every configuration: gravity's torque M (c - P) x g has no n component for all c only when
n is parallel to g (or g = 0); the world's reaction on a body jointed to it has no n
component only when that joint is free, a ball joint on the line (P, n), or a hinge whose
axis is n and lies on that line; no constraint is active and no actuator, spring, damper,
applied or fluid force acts on a joint to the world. P is the common anchor of the joints
to the world, else the origin; a hinge's armature (a rotor MuJoCo keeps outside the bodies)
adds a qdot along its axis. An ``mjcb_passive`` force that the engine installs only for
its own rollout is not seen here; such a lab's drift plot shows it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from labs.engine.simulate import Trajectory

#: states sampled along a trajectory for the invariants: the figures draw a line through
#: the smallest and largest of each of 500 buckets (labs/report/plots.py), so 1000
#: samples draw the line that more would
MAX_SAMPLES = 1000


@dataclass
class Invariant:
    """A conserved quantity over time: ``drift = (value - value[0]) / scale``."""

    name: str
    unit: str
    time: np.ndarray
    value: np.ndarray
    scale: float
    scale_meaning: str
    why: str
    #: what it is a component of ("energy", "angular momentum"): one figure each
    family: str = ""

    @property
    def drift(self) -> np.ndarray:
        return (self.value - self.value[0]) / self.scale

    @property
    def max_drift(self) -> float:
        return float(np.max(np.abs(self.drift)))


@dataclass
class Invariants:
    """The conserved quantities found on one trajectory and why the others are not."""

    conserved: list[Invariant]
    not_conserved: list[str]


def _samples(n: int) -> np.ndarray:
    if n <= MAX_SAMPLES:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, MAX_SAMPLES).round().astype(int))


@dataclass
class _States:
    """What the conservation tests need from the sampled states, one row a state."""

    energy: np.ndarray
    kinetic: np.ndarray
    angmom_com: np.ndarray  # (n, 3)
    com: np.ndarray  # (n, 3)
    linmom: np.ndarray  # (n, 3)
    nefc: int  # the most constraint rows active at once
    nonconservative: float  # max |generalized force| that may do work
    world_joint_force: float  # max |force| on the dofs of joints to the world


def _world_joints(model: mujoco.MjModel) -> list[list[int]]:
    """The joints of each body whose parent is the world (bodies that move)."""
    groups = []
    for body in range(1, model.nbody):
        if model.body_parentid[body] == 0 and model.body_jntnum[body] > 0:
            start = model.body_jntadr[body]
            groups.append(list(range(start, start + model.body_jntnum[body])))
    return groups


def _dof_count(model: mujoco.MjModel, joint: int) -> int:
    width = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}
    return width.get(int(model.jnt_type[joint]), 1)


def _dofs(model: mujoco.MjModel, joints: list[int]) -> list[int]:
    dofs: list[int] = []
    for joint in joints:
        start = model.jnt_dofadr[joint]
        dofs += range(start, start + _dof_count(model, joint))
    return dofs


def _evaluate(
    trajectory: Trajectory, index: np.ndarray, data: mujoco.MjData, world_dofs: list[int]
) -> _States:
    """MuJoCo's values at the sampled states: each state's arrays copied into one row
    (one ``np.concatenate`` of views of ``data`` taken once), the sums and maxima taken
    over the rows afterwards. A numpy call per state and value made this 40 times as
    slow as MuJoCo's own work; a copy per value (20 a state) still 4 times."""
    model = trajectory.model
    n = index.size
    hinges = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE)
    armature = model.dof_armature[model.jnt_dofadr[hinges]]
    rotors = np.any(armature)
    spin = np.zeros((n, 3))
    dofs = np.asarray(world_dofs, dtype=int)
    # views into data's own arrays (the bindings' arrays alias MjData's memory): each
    # state's values are read through them without a lookup per value
    columns = {
        "energy": data.energy,
        "angmom": data.subtree_angmom[0],
        "com": data.subtree_com[0],
        "linvel": data.subtree_linvel[0],
        "passive": data.qfrc_passive,
        "spring": data.qfrc_spring,
        "actuator": data.qfrc_actuator,
        "applied": data.qfrc_applied,
        "xapplied": data.xfrc_applied.reshape(-1),
        "fluid": data.qfrc_fluid,
        "gravcomp": data.qfrc_gravcomp,
    }
    views = list(columns.values())
    where, at = {}, 0
    for key, view in columns.items():
        where[key] = slice(at, at + view.size)
        at += view.size
    rows = np.empty((n, at))
    nefc = np.empty(n, dtype=int)
    qpos, qvel, act = data.qpos, data.qvel, data.act
    times, qpos_rec, qvel_rec, act_rec = (
        trajectory.time,
        trajectory.qpos,
        trajectory.qvel,
        trajectory.act,
    )
    for row, k in enumerate(index.tolist()):
        data.time = times[k]
        qpos[:] = qpos_rec[k]
        qvel[:] = qvel_rec[k]
        if model.na:
            act[:] = act_rec[k]
        mujoco.mj_forward(model, data)
        mujoco.mj_energyPos(model, data)
        mujoco.mj_energyVel(model, data)
        mujoco.mj_subtreeVel(model, data)
        np.concatenate(views, out=rows[row])
        nefc[row] = data.nefc
        if rotors:
            spin[row] = _armature_momentum(model, data, hinges, armature)

    def part(key: str) -> np.ndarray:
        return rows[:, where[key]]

    energy = part("energy")
    passive = part("passive")
    nonconservative = np.hstack(
        [passive - part("spring"), part("actuator"), part("applied"), part("xapplied")]
    )
    world = np.hstack(
        [
            passive[:, dofs],
            part("actuator")[:, dofs],
            part("applied")[:, dofs],
            part("fluid"),
            part("gravcomp"),
        ]
    )
    mass = float(model.body_subtreemass[0])
    return _States(
        energy=energy[:, 0] + energy[:, 1],
        kinetic=energy[:, 1].copy(),
        angmom_com=part("angmom") + spin,
        com=part("com").copy(),
        linmom=mass * part("linvel"),
        nefc=int(nefc.max(initial=0)),
        nonconservative=float(np.max(np.abs(nonconservative), initial=0.0)),
        world_joint_force=float(np.max(np.abs(world), initial=0.0)),
    )


def _armature_momentum(
    model: mujoco.MjModel, data: mujoco.MjData, hinges: np.ndarray, armature: np.ndarray
) -> np.ndarray:
    """The angular momentum of the hinges' armatures, a qdot along each world axis (kg m^2/s).

    MuJoCo adds a dof's armature to the mass matrix (kinetic energy a qdot^2 / 2) but to no
    body, so ``subtree_angmom`` leaves it out: a rotor of inertia a turning at qdot about
    the hinge's axis (a spin hinge with a huge armature that holds a rate) carries it.
    """
    return (armature * data.qvel[model.jnt_dofadr[hinges]]) @ data.xaxis[hinges]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _angular_momentum_axes(
    model: mujoco.MjModel, data: mujoco.MjData
) -> tuple[np.ndarray, list[np.ndarray], str]:
    """(P, axes n along which L_P is conserved, why or why not) from the model's joints."""
    groups = _world_joints(model)
    for joint in range(model.njnt):
        if model.jnt_type[joint] != mujoco.mjtJoint.mjJNT_HINGE:
            dof, width = model.jnt_dofadr[joint], _dof_count(model, joint)
            if np.any(model.dof_armature[dof : dof + width] > 0):
                return (
                    np.zeros(3),
                    [],
                    ("armature on a ball, free or slide joint: its momentum is not derived"),
                )
    anchors = []
    for joints in groups:
        if len(joints) > 1:
            return np.zeros(3), [], "a body has several joints to the world (not derived)"
        kind = model.jnt_type[joints[0]]
        if kind == mujoco.mjtJoint.mjJNT_SLIDE:
            return np.zeros(3), [], "a slide joint to the world takes torque on every axis"
        if kind != mujoco.mjtJoint.mjJNT_FREE:
            anchors.append(data.xanchor[joints[0]].copy())
    point = np.zeros(3)
    if anchors and all(np.allclose(a, anchors[0], atol=1e-12) for a in anchors):
        point = anchors[0]
    candidates = [np.eye(3)[i] for i in range(3)]
    for joints in groups:
        if model.jnt_type[joints[0]] == mujoco.mjtJoint.mjJNT_HINGE:
            candidates.append(_unit(data.xaxis[joints[0]].copy()))
    gravity = np.asarray(model.opt.gravity, dtype=float)
    if model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_GRAVITY:
        gravity = np.zeros(3)
    axes: list[np.ndarray] = []
    for n in candidates:
        if np.linalg.norm(np.cross(gravity, n)) > 1e-12 * max(1.0, np.linalg.norm(gravity)):
            continue
        ok = True
        for joints in groups:
            joint = joints[0]
            kind = model.jnt_type[joint]
            if kind == mujoco.mjtJoint.mjJNT_FREE:
                continue
            arm = data.xanchor[joint] - point
            if np.linalg.norm(np.cross(n, arm)) > 1e-12:
                ok = False
            if (
                kind == mujoco.mjtJoint.mjJNT_HINGE
                and np.linalg.norm(np.cross(n, _unit(data.xaxis[joint].copy()))) > 1e-12
            ):
                ok = False
        if ok and not any(abs(float(n @ a)) > 1 - 1e-12 for a in axes):
            axes.append(n)
    why = (
        "gravity has no torque about these axes and the joints to the world transmit none"
        if axes
        else "gravity or a joint to the world exerts torque about every axis"
    )
    return point, axes, why


def _axis_name(n: np.ndarray) -> str:
    for i, label in enumerate("xyz"):
        if abs(abs(n[i]) - 1) < 1e-12:
            return label
    return "(" + ", ".join(f"{c:.3g}" for c in n) + ")"


#: recorded steps replayed to check that the model alone reproduces the run
REPLAYED_STEPS = 5


def _replays(trajectory: Trajectory, data: mujoco.MjData) -> bool:
    """Whether ``mj_step`` of the model alone turns recorded states into the next ones.

    With no input and no active constraint, a step is a deterministic function of the
    state, the one the engine's rollout took: any difference beyond a few roundoffs means a
    force from outside the model (e.g. ``mjcb_passive``) acted during the run.
    """
    model = trajectory.model
    n = trajectory.time.size
    for k in np.unique(np.linspace(0, n - 2, REPLAYED_STEPS).round().astype(int)):
        mujoco.mj_resetData(model, data)
        data.time = trajectory.time[k]
        data.qpos[:] = trajectory.qpos[k]
        data.qvel[:] = trajectory.qvel[k]
        if model.na:
            data.act[:] = trajectory.act[k]
        mujoco.mj_step(model, data)
        for recorded, stepped in (
            (trajectory.qpos[k + 1], data.qpos),
            (trajectory.qvel[k + 1], data.qvel),
        ):
            scale = max(1.0, float(np.max(np.abs(recorded), initial=0.0)))
            if np.max(np.abs(stepped - recorded), initial=0.0) > 1e-12 * scale:
                return False
    return True


def invariants(trajectory: Trajectory) -> Invariants:
    """Energy and angular momentum of ``trajectory`` where the model conserves them."""
    model = trajectory.model
    data = mujoco.MjData(model)
    groups = _world_joints(model)
    world_dofs = _dofs(model, [j for joints in groups for j in joints])
    index = _samples(trajectory.time.size)
    states = _evaluate(trajectory, index, data, world_dofs)
    time = trajectory.time[index]
    has_inputs = bool(np.any(trajectory.ctrl != 0))
    active = states.nefc
    conserved, not_conserved = [], []
    if not has_inputs and not active and not _replays(trajectory, data):
        # a force the compiled model does not hold (a passive-force callback installed for
        # the run, a moving mocap body) acted: nothing here can say what it conserves
        return Invariants(
            [],
            [
                "energy and angular momentum: the recorded steps are not "
                "reproduced by the model alone (forces from outside it, "
                "such as a callback, act): not derived"
            ],
        )

    energy_reasons = []
    if has_inputs:
        energy_reasons.append("open-loop inputs do work")
    if active:
        energy_reasons.append(
            f"up to {active} constraint rows active (contacts, limits or "
            "equality constraints: soft, they exchange energy)"
        )
    if states.nonconservative > 0:
        energy_reasons.append("damping, fluid, actuator or applied forces act")
    if energy_reasons:
        not_conserved.append("energy: " + "; ".join(energy_reasons))
    else:
        kinetic = float(np.max(states.kinetic))
        energy = states.energy
        scale, meaning = (
            (kinetic, "the largest kinetic energy")
            if kinetic > 0
            else (max(abs(energy[0]), 1.0), "|E0| (or 1 J)")
        )
        conserved.append(
            Invariant(
                "energy",
                "J",
                time,
                energy,
                scale,
                meaning,
                "no active constraint, no damping, actuator, applied or fluid force, no input",
                "energy",
            )
        )

    # the reference point and axes come from the first state (joint anchors to the world
    # are fixed in space)
    data.qpos[:] = trajectory.qpos[0]
    data.qvel[:] = trajectory.qvel[0]
    mujoco.mj_forward(model, data)
    point, axes, why = _angular_momentum_axes(model, data)
    momentum_reasons = []
    if has_inputs:
        momentum_reasons.append("open-loop inputs act")
    if active:
        momentum_reasons.append("constraints are active (not derived)")
    if states.world_joint_force > 0:
        momentum_reasons.append("forces act on the joints to the world or the fluid")
    if not axes:
        momentum_reasons.append(why)
    if momentum_reasons:
        not_conserved.append("angular momentum: " + "; ".join(momentum_reasons))
    else:
        vectors = states.angmom_com + np.cross(states.com - point, states.linmom)
        magnitude = float(np.max(np.linalg.norm(vectors, axis=1)))
        where = "(" + ", ".join(f"{c:.3g}" for c in point) + ") m"
        for n in axes:
            if magnitude == 0:
                not_conserved.append(f"angular momentum {_axis_name(n)}: zero throughout")
                continue
            conserved.append(
                Invariant(
                    f"angular momentum {_axis_name(n)} about {where}",
                    "kg m^2/s",
                    time,
                    vectors @ n,
                    magnitude,
                    "the largest |L|",
                    why,
                    f"angular momentum about {where}",
                )
            )
    return Invariants(conserved, not_conserved)
