"""Poses and overlay vectors from recorded states, through MuJoCo's own kinematics.

Nothing here steps the physics: each recorded state (qpos, qvel, act, time) is written
into an ``MjData`` and evaluated with ``mj_kinematics`` (poses), or for vectors with the
stages of ``mj_forward`` they read (``mj_kinematics``, ``mj_comPos``, ``mj_comVel``) plus
``mj_subtreeVel`` (velocities and momenta; :func:`vector_value` after a whole
``mj_forward`` for one state), so the view shows exactly the frames MuJoCo computed
(``geom_xpos``, ``geom_xmat``, ``site_xpos``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from labs.engine.overlays import Vector


@dataclass
class Poses:
    """World poses at n samples: bodies (n, nbody, 3) and (n, nbody, 3, 3), geoms likewise,
    sites (n, nsite, 3)."""

    xpos: np.ndarray
    xmat: np.ndarray
    geom_xpos: np.ndarray
    geom_xmat: np.ndarray
    site_xpos: np.ndarray


def poses(model: mujoco.MjModel, qpos: np.ndarray) -> Poses:
    """Geom and site frames for each row of ``qpos`` (n, nq), by ``mj_kinematics``.

    The loop does only the C call and five row copies: ``data.xpos`` and the others are
    views of the MjData's own buffers, taken once (each attribute access builds a new
    array object, and reshaping the matrices a second one: a pendulum's 276 samples cost
    3.2 ms so, 1.3 ms now, four times a slider move's recording)."""
    data = mujoco.MjData(model)
    qpos = np.atleast_2d(np.asarray(qpos, dtype=float))
    n = qpos.shape[0]
    xpos = np.empty((n, model.nbody, 3))
    xmat = np.empty((n, model.nbody, 9))
    geom_xpos = np.empty((n, model.ngeom, 3))
    geom_xmat = np.empty((n, model.ngeom, 9))
    site_xpos = np.empty((n, model.nsite, 3))
    sources = (data.xpos, data.xmat, data.geom_xpos, data.geom_xmat, data.site_xpos)
    targets = (xpos, xmat, geom_xpos, geom_xmat, site_xpos)
    pairs = [(target, source) for target, source in zip(targets, sources, strict=True)]
    state, kinematics = data.qpos, mujoco.mj_kinematics
    for k in range(n):
        state[:] = qpos[k]
        kinematics(model, data)
        for target, source in pairs:
            target[k] = source
    return Poses(
        xpos,
        xmat.reshape(n, model.nbody, 3, 3),
        geom_xpos,
        geom_xmat.reshape(n, model.ngeom, 3, 3),
        site_xpos,
    )


def welded_root(model: mujoco.MjModel, body: int) -> int:
    """The nearest ancestor-or-self of ``body`` that has a joint or is mocap (0: the world):
    two bodies with the same welded root never move relative to each other."""
    while body > 0:
        if model.body_jntnum[body] > 0 or model.body_mocapid[body] >= 0:
            return body
        body = int(model.body_parentid[body])
    return 0


def body_moves(model: mujoco.MjModel, body: int, frame: int = 0) -> bool:
    """True if the body can move relative to body ``frame`` (0, the world: a joint in its
    chain to the world, or mocap)."""
    return welded_root(model, body) != welded_root(model, frame)


def moving_geoms(model: mujoco.MjModel, frame: int = 0) -> list[int]:
    """Geoms on bodies that can move (relative to body ``frame``; 0: the world)."""
    return [g for g in range(model.ngeom) if body_moves(model, int(model.geom_bodyid[g]), frame)]


def in_subtree(model: mujoco.MjModel, body: int, root: int) -> bool:
    """True if ``body`` is ``root`` or one of its descendants."""
    while body > root:
        body = int(model.body_parentid[body])
    return body == root


def frame_body(model: mujoco.MjModel, name: str | None, system: str = "") -> int:
    """The body id of a system's ``view_frame`` (0, the world, for None)."""
    if name is None:
        return 0
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body < 0:
        raise ValueError(f"{system}: view_frame {name!r} is not a body of the model")
    return body


def relative_poses(world: Poses, frame: int, reference: Poses | None = None) -> Poses:
    """The poses of ``world`` expressed in body ``frame``'s frame at each sample:
    x_F = R_F^T (x - p_F), X_F = R_F^T X, with (p_F, R_F) the frame body's world pose
    (xpos, xmat) at that sample of ``reference`` (default ``world`` itself: a ghost is
    drawn relative to the simulated frame, as everything else). Frame 0 (the world)
    returns ``world`` itself.

    Done in float64 here, before the page's float32: a station 8e5 m from the Earth's axis
    keeps its compass's millimetres (float32 there would round to 0.06 m).
    """
    if frame == 0:
        return world
    reference = world if reference is None else reference
    origin, axes = reference.xpos[:, frame], reference.xmat[:, frame]
    return Poses(
        points_in_frame(world.xpos, origin, axes),
        frames_in_frame(world.xmat, axes),
        points_in_frame(world.geom_xpos, origin, axes),
        frames_in_frame(world.geom_xmat, axes),
        points_in_frame(world.site_xpos, origin, axes),
    )


def points_in_frame(points: np.ndarray, origin: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """R^T (x - p) for points (n, m, 3) or (n, 3), frame origins (n, 3), axes (n, 3, 3)."""
    if points.ndim == 2:
        return np.einsum("nji,nj->ni", axes, points - origin)
    return np.einsum("nji,nmj->nmi", axes, points - origin[:, None])


def vectors_in_frame(vectors: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """R^T v for vectors (n, 3) and frame axes (n, 3, 3): the same vectors, frame axes."""
    return np.einsum("nji,nj->ni", axes, vectors)


def frames_in_frame(frames: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """R^T X for orientations (n, m, 3, 3) and frame axes (n, 3, 3)."""
    return np.einsum("nji,nmjk->nmik", axes, frames)


def geom_local_pose(model: mujoco.MjModel, geom: int) -> np.ndarray:
    """The geom's fixed 4x4 pose in its body's frame (compiled geom_pos, geom_quat):
    MuJoCo's geom_xpos = xpos + xmat geom_pos, geom_xmat = xmat R(geom_quat)."""
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, model.geom_quat[geom])
    matrix = np.eye(4)
    matrix[:3, :3] = rotation.reshape(3, 3)
    matrix[:3, 3] = model.geom_pos[geom]
    return matrix


def anchor_position(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> np.ndarray:
    """World position of site ``name``, else of body ``name`` (its frame's origin).

    Looked up with ``mj_name2id``: the named accessor's KeyError for a body anchor
    cost 0.5 ms a call (a pendulum's 215 keyframes: 0.2 s of a 0.4 s recording).
    """
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
    if site >= 0:
        return np.array(data.site_xpos[site])
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body >= 0:
        return np.array(data.xpos[body])
    raise KeyError(
        f"overlay anchor {name!r} is neither a site nor a body of the model {model.names[:40]!r}"
    )


def anchor_body(model: mujoco.MjModel, name: str) -> int:
    """The body of site ``name``, else body ``name`` itself (an overlay's anchor)."""
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
    if site >= 0:
        return int(model.site_bodyid[site])
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body >= 0:
        return body
    raise KeyError(f"overlay anchor {name!r} is neither a site nor a body of the model")


def vector_value(model: mujoco.MjModel, data: mujoco.MjData, vector: Vector) -> np.ndarray:
    """The vector of ``vector`` at the state in ``data`` (after mj_forward), world frame.

    angular_velocity: w of the body (mj_objectVelocity, world axes);
    angular_momentum: H_P = H_G + (r_G - r_P) x m v_G of the body's subtree about the
    anchor P (mj_subtreeVel gives H_G about the subtree's centre of mass G and v_G);
    gravity_torque: (r_G - r_P) x m g about P.
    """
    if vector.kind == "sensor":
        sensor = model.sensor(vector.sensor)
        adr, dim = int(sensor.adr[0]), int(sensor.dim[0])
        if dim != 3:
            raise ValueError(
                f"vector {vector.name!r}: sensor {vector.sensor!r} has {dim} values, not 3"
            )
        return np.array(data.sensordata[adr : adr + 3])
    body = model.body(vector.body).id
    if vector.kind == "angular_velocity":
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, velocity, 0)
        return velocity[:3]
    point = anchor_position(model, data, vector.at)
    arm = data.subtree_com[body] - point
    mass = float(model.body_subtreemass[body])
    if vector.kind == "angular_momentum":
        mujoco.mj_subtreeVel(model, data)
        return data.subtree_angmom[body] + _cross(arm, mass * data.subtree_linvel[body])
    if vector.kind == "gravity_torque":
        return _cross(arm, mass * model.opt.gravity)
    raise ValueError(f"vector {vector.name!r}: unknown kind {vector.kind!r}")


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors, written out: ``np.cross`` costs about 10 us a call in
    moveaxis and broadcasting, a fifth of recording a pendulum's run with one a keyframe."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def vectors_over_time(
    model: mujoco.MjModel,
    time: np.ndarray,
    qpos: np.ndarray,
    qvel: np.ndarray,
    act: np.ndarray,
    sensordata: np.ndarray,
    vectors: tuple[Vector, ...],
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """For each vector: (origins (n, 3), values (n, 3)) at the n recorded states.

    Sensor vectors are read from the recorded ``sensordata`` (evaluated with the run);
    the others from MuJoCo's kinematics at each state, with :func:`vector_value`'s formulas:
    the loop over the states makes only MuJoCo's calls and copies the rows they give (the
    anchor's position, the subtree's centre of mass, momentum and velocity, the body's
    velocity), and the cross products are then taken over all states at once, by the
    same arithmetic element by element (a pendulum's 276 keyframes: 12.5 ms of a slider
    move's recording went to one vector's per-state Python, 1.5 ms now).
    """
    n = len(time)
    data = mujoco.MjData(model)
    readers = [_VectorReader(model, data, v, n) for v in vectors]
    momentum = any(r.kind == "angular_momentum" for r in readers)
    velocity = momentum or any(r.kind == "angular_velocity" for r in readers)
    data_qpos, data_qvel, data_act = data.qpos, data.qvel, data.act
    for k in range(n):
        data.time = time[k]
        data_qpos[:] = qpos[k]
        data_qvel[:] = qvel[k]
        if model.na:
            data_act[:] = act[k]
        # the stages of mj_forward these vectors read, and only those: the frames and
        # sites (mj_kinematics), the subtrees' centres of mass and the motion axes
        # (mj_comPos), the bodies' velocities (mj_comVel), each the very function
        # mj_forward calls, on the same inputs (the same numbers; a contact model's
        # collision and constraint solve are skipped)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        if velocity:
            mujoco.mj_comVel(model, data)
        if momentum:
            mujoco.mj_subtreeVel(model, data)
        for reader in readers:
            reader.read(k)
    return {r.vector.name: r.result(sensordata) for r in readers}


class _VectorReader:
    """The rows one vector's value is made of, copied at each state (see
    :func:`vectors_over_time`), and the value computed from them over all states."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, vector: Vector, n: int):
        self.vector, self.kind, self.model, self.data = vector, vector.kind, model, data
        self.origins = np.empty((n, 3))
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, vector.at)
        anchor_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, vector.at)
        if site >= 0:
            self._anchor = data.site_xpos[site]
        elif anchor_body >= 0:
            self._anchor = data.xpos[anchor_body]
        else:
            anchor_position(model, data, vector.at)  # raises its KeyError
        self._rows: list[tuple[np.ndarray, np.ndarray]] = [(self.origins, self._anchor)]
        if self.kind == "sensor":
            sensor = model.sensor(vector.sensor)
            self._adr, dim = int(sensor.adr[0]), int(sensor.dim[0])
            if dim != 3:
                raise ValueError(
                    f"vector {vector.name!r}: sensor {vector.sensor!r} has {dim} values, not 3"
                )
            return
        if self.kind not in ("angular_velocity", "angular_momentum", "gravity_torque"):
            raise ValueError(f"vector {vector.name!r}: unknown kind {vector.kind!r}")
        self.body = model.body(vector.body).id
        self.mass = float(model.body_subtreemass[self.body])
        if self.kind == "angular_velocity":
            self._velocity = np.zeros(6)
            self.spins = np.empty((n, 3))
            return
        self.centres = np.empty((n, 3))
        self._rows.append((self.centres, data.subtree_com[self.body]))
        if self.kind == "angular_momentum":
            self.angmom, self.linvel = np.empty((n, 3)), np.empty((n, 3))
            self._rows.append((self.angmom, data.subtree_angmom[self.body]))
            self._rows.append((self.linvel, data.subtree_linvel[self.body]))

    def read(self, k: int) -> None:
        for target, source in self._rows:
            target[k] = source
        if self.kind == "angular_velocity":
            mujoco.mj_objectVelocity(
                self.model,
                self.data,
                mujoco.mjtObj.mjOBJ_BODY,
                self.body,
                self._velocity,
                0,
            )
            self.spins[k] = self._velocity[:3]

    def result(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.kind == "sensor":
            values = np.array(sensordata[:, self._adr : self._adr + 3], dtype=float)
        elif self.kind == "angular_velocity":
            values = self.spins
        else:
            arm = self.centres - self.origins
            if self.kind == "angular_momentum":
                values = self.angmom + _cross_rows(arm, self.mass * self.linvel)
            else:
                values = _cross_rows(arm, self.mass * np.asarray(self.model.opt.gravity)[None, :])
        return self.origins, values


def _cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`_cross` of each row of ``a`` (n, 3) with ``b`` (n or 1, 3), element by
    element in the same order of operations (the same numbers)."""
    b = np.broadcast_to(b, a.shape)
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )


def rotation_angles(xmat: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) between successive frames: (n, m, 3, 3) -> (n - 1, m)."""
    relative = np.einsum("kgji,kgjl->kgil", xmat[:-1], xmat[1:])
    cos = (np.trace(relative, axis1=-2, axis2=-1) - 1) / 2
    return np.arccos(np.clip(cos, -1.0, 1.0))


def rotation_z_to(direction: np.ndarray) -> np.ndarray:
    """A rotation matrix taking +z to the unit vector along ``direction`` (identity at 0)."""
    length = float(np.linalg.norm(direction))
    if length == 0:
        return np.eye(3)
    z = direction / length
    axis = np.cross([0.0, 0.0, 1.0], z)
    s, c = float(np.linalg.norm(axis)), float(z[2])
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    axis /= s
    skew = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    angle = np.arctan2(s, c)
    return np.eye(3) + np.sin(angle) * skew + (1 - np.cos(angle)) * skew @ skew


def inertia_ellipsoid(model: mujoco.MjModel, body: str) -> tuple[np.ndarray, np.ndarray]:
    """(the ellipsoid's 4x4 pose in the body's frame, its three semi-axes (m)): centred on
    the body's centre of mass (``body_ipos``), its axes the principal axes
    (``body_iquat``, columns in the body frame), semi-axes in proportion to
    1/sqrt(I_i) (``body_inertia``, the ellipsoid of inertia x^T I x = const), the longest
    equal to the body's extent from its centre of mass: the largest over its geoms of
    |geom_pos - ipos| + geom_rbound."""
    b = model.body(body)
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, b.iquat)
    local = np.eye(4)
    local[:3, :3] = rotation.reshape(3, 3)
    local[:3, 3] = b.ipos
    moments = np.asarray(b.inertia, dtype=float)
    if not np.all(moments > 0):
        raise ValueError(f"body {body!r} has a zero principal moment: no ellipsoid of inertia")
    geoms = [g for g in range(model.ngeom) if int(model.geom_bodyid[g]) == b.id]
    extent = max(
        (
            float(np.linalg.norm(model.geom_pos[g] - b.ipos)) + float(model.geom_rbound[g])
            for g in geoms
        ),
        default=float(np.sqrt(np.sum(moments) / (2 * max(float(b.mass[0]), 1e-300)))),
    )
    axes = 1.0 / np.sqrt(moments)
    return local, extent * axes / np.max(axes)
