"""Poses and overlay vectors from recorded states, through MuJoCo's own kinematics.

Nothing here steps the physics: each recorded state (qpos, qvel, act, time) is written
into an ``MjData`` and evaluated with ``mj_kinematics`` (poses) or ``mj_forward`` plus
``mj_subtreeVel`` (velocities and momenta for vectors), so the view shows exactly the
frames MuJoCo computed (``geom_xpos``, ``geom_xmat``, ``site_xpos``).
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
    """Geom and site frames for each row of ``qpos`` (n, nq), by ``mj_kinematics``."""
    data = mujoco.MjData(model)
    qpos = np.atleast_2d(np.asarray(qpos, dtype=float))
    n = qpos.shape[0]
    xpos = np.empty((n, model.nbody, 3))
    xmat = np.empty((n, model.nbody, 3, 3))
    geom_xpos = np.empty((n, model.ngeom, 3))
    geom_xmat = np.empty((n, model.ngeom, 3, 3))
    site_xpos = np.empty((n, model.nsite, 3))
    for k in range(n):
        data.qpos[:] = qpos[k]
        mujoco.mj_kinematics(model, data)
        xpos[k] = data.xpos
        xmat[k] = data.xmat.reshape(-1, 3, 3)
        geom_xpos[k] = data.geom_xpos
        geom_xmat[k] = data.geom_xmat.reshape(-1, 3, 3)
        site_xpos[k] = data.site_xpos
    return Poses(xpos, xmat, geom_xpos, geom_xmat, site_xpos)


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
    the others from ``mj_forward`` at each state.
    """
    data = mujoco.MjData(model)
    out = {v.name: (np.empty((len(time), 3)), np.empty((len(time), 3))) for v in vectors}
    for k in range(len(time)):
        data.time = time[k]
        data.qpos[:] = qpos[k]
        data.qvel[:] = qvel[k]
        if model.na:
            data.act[:] = act[k]
        mujoco.mj_forward(model, data)
        if model.nsensordata:
            data.sensordata[:] = sensordata[k]
        for v in vectors:
            origins, values = out[v.name]
            origins[k] = anchor_position(model, data, v.at)
            values[k] = vector_value(model, data, v)
    return out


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
