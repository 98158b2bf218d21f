"""A recorded run as a meshcat scene and animation: every geom, the overlays, the caption.

Reads ``RunResult.trajectories`` (from ``labs.engine.compare.run``) and the system's
declarations; never steps the physics. The animation's clock is the simulated time:
keyframe j is recorded sample ``j * stride`` and meshcat's keyframe time is j / fps, so
with fps = 1 / (stride dt) the page's time is the simulated time. The page plays it at a
default speed (``presentation.default_time_scale``: true speed for runs of 4 s and more,
slow motion for shorter ones, a 15 ms impact at x0.002) through three.js's mixer time
scale, which the playback bar changes. The stride is the largest that keeps every geom's
turn between keyframes under :data:`MAX_TURN` (three.js slerps between keyframes: a
spinning top needs more frames than a pendulum), the frame rate at least :data:`MIN_FPS`
of wall time at the default speed, and at least :data:`MIN_FRAMES` keyframes over the
run (an impact shorter than a frame still animates); a long run is thinned further to at
most :data:`MAX_FRAMES`.

A spatial tendon that runs between sites (a spring from an anchor to a mass) is drawn
as MuJoCo's viewer draws it, a rod of its width and colour from site to site, one
animated segment per pair of sites (``<system>/tendons/<tendon>/<k>``); tendons that
wrap geoms or joints are not drawn.

Overlays are drawn in distinct colours (``presentation.PALETTE``, one per overlay, in
declaration order) and the scene's clock node carries one JSON property, ``view``: the
default speed, the framing points of the whole run (bodies, trails, arrows, ghosts), the
legend and the plot, which the page's script reads (``labs.view.page``).

A system that declares ``view_frame`` (a body) is seen from that body: every pose, trail
point, vector and ghost is drawn relative to the body's simulated world pose at the same
sample (x -> R_F^T (x - p_F)), the bodies that move relative to it are animated, and the
camera frames the motion in its subtree (the gyrocompass's station, which turns with the
Earth 27 m to 8e5 m from its axis). The caption says "seen from the <body> frame".
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from labs.engine.overlays import Ghost, InertiaEllipsoid, Trail, Vector
from labs.engine.system import System
from labs.view import kinematics, polyline, presentation
from labs.view._meshcat import Animation, AnimationTrack
from labs.view._meshcat import geometry as mg
from labs.view.scene import (
    VISIBLE_GROUPS,
    Y_TO_Z,
    SceneRecorder,
    Shape,
    color_of,
    drawn_geoms,
    geom_name,
    geom_parts,
    geom_rgba,
    material,
    pose,
    set_camera,
    set_floor,
)

#: keyframes per second of wall time at the default speed, at least (and at most MAX_FPS)
MIN_FPS = 30.0
MAX_FPS = 240.0
#: keyframes over the whole run, at least (where the run has that many samples)
MIN_FRAMES = 120
#: largest rotation of a geom between keyframes (rad): slerp then follows the motion
MAX_TURN = 0.35
#: keyframes per animation, at most (about 100 kB per moving geom in the offline page)
MAX_FRAMES = 1500
#: points of a trail, at most
MAX_TRAIL_POINTS = 2000
#: a trail is drawn through the fewest of its points that keep every sample within this
#: fraction of the trail's extent of the line (labs.view.polyline): 5e-4 is a third of a
#: pixel when the trail spans the canvas's 600 px; a trail of 41285 points over the
#: registry became 9864 (the double pendulum's chaotic ones keep 1446 and 1541 of 1905)
TRAIL_TOLERANCE = 5e-4
#: samples examined when choosing the stride (a longer run is examined thinned)
MAX_EXAMINED = 20000


@dataclass
class Caption:
    """What the page's caption shows: system, parameters, time."""

    system: str
    title: str
    section: str
    parameters: list[tuple[str, float, str]]
    start_time: float = 0.0
    note: str = ""

    def parameter_text(self) -> str:
        return ", ".join(
            f"{name} = {value:.4g}{(' ' + unit) if unit and unit != '1' else ''}"
            for name, value, unit in self.parameters
        )


@dataclass
class Recording:
    """What was recorded: the paths (for tests and the server), timing and the caption."""

    caption: Caption
    system_path: str
    geoms: dict[str, str] = field(default_factory=dict)  # geom name -> path
    bodies: dict[str, str] = field(default_factory=dict)  # body name -> path
    overlays: dict[str, str] = field(default_factory=dict)  # overlay name -> path
    sample_of_frame: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    fps: float = 30.0
    duration: float = 0.0
    time_scale: float = 1.0  # the page's default playback speed (1: true speed)
    view: dict = field(default_factory=dict)  # the clock's ``view`` property, decoded
    framed: list[str] = field(default_factory=list)  # paths of the bodies the camera frames
    animated: bool = False  # whether any body moves (a lab of compiled inertias: none)


def system_path(system: System) -> str:
    return f"/meshcat/{system.name}"


def caption_of(
    system: System, parameters: dict[str, float], start_time: float = 0.0, note: str = ""
) -> Caption:
    units = {p.name: p.unit for p in system.parameters()}
    return Caption(
        system.name,
        system.title,
        system.section,
        [(k, float(v), units.get(k, "")) for k, v in parameters.items()],
        start_time,
        note,
    )


def resolve_case(system: System, result: Any, case: int | None) -> int:
    """The case the view shows: ``case``, or the system's ``view_case``; checked."""
    case = system.view_case if case is None else int(case)
    count = len(result.trajectories)
    if not 0 <= case < count:
        raise ValueError(f"{system.name}: case {case} does not exist; the run has {count}")
    return case


def offered_cases(system: System, result: Any) -> list[str]:
    """The labels of the cases the offline page offers (``system.view_cases``), or none
    if the system declares none or the run has a single case; checked against the run."""
    labels = list(system.view_cases)
    count = len(result.trajectories)
    if not labels or count < 2:
        return []
    if len(labels) != count:
        raise ValueError(f"{system.name}.view_cases names {len(labels)} cases; the run has {count}")
    return labels


def choose_stride(
    dt: float, xmat: np.ndarray, examined_stride: int, nsample: int, time_scale: float = 1.0
) -> int:
    """Samples per keyframe (see the module docstring); ``xmat`` (n, m, 3, 3) are the
    moving geoms' frames at every ``examined_stride``-th sample; ``time_scale`` the page's
    default speed (frame rates are of wall time: slow motion needs more frames)."""
    per_sample = 0.0
    if xmat.shape[0] > 1 and xmat.shape[1] > 0:
        per_sample = float(np.max(kinematics.rotation_angles(xmat))) / examined_stride
    low, high = MIN_FPS / time_scale, MAX_FPS / time_scale
    fps = low if per_sample == 0 else min(max(low, per_sample / dt / MAX_TURN), high)
    duration = (nsample - 1) * dt
    if duration > 0:
        fps = max(fps, (MIN_FRAMES - 1) / duration)
    stride = max(1, int(math.floor(1.0 / (fps * dt) + 1e-9)))
    while (nsample - 1) // stride + 1 > MAX_FRAMES:
        stride *= 2
    return stride


def role_rgba(model: mujoco.MjModel, role: str | None, default: np.ndarray) -> np.ndarray:
    if role is None:
        return default
    try:
        return np.array(model.material(role).rgba)
    except KeyError:
        return default


def record_run(
    system: System,
    result: Any,
    recorder: SceneRecorder,
    *,
    case: int | None = None,
    play: bool = True,
) -> Recording:
    """Record the scene, animation and overlays of ``result`` (a RunResult) into ``recorder``:
    case ``case`` of the run (None: the system's ``view_case``)."""
    case = resolve_case(system, result, case)
    traj = result.trajectories[case]
    model = traj.model
    p = system.params(result.parameters)
    dt = traj.timestep
    nsample = traj.time.size
    root = system_path(system)
    # a declared view frame: everything is drawn relative to that body's pose at each frame
    view_body = kinematics.frame_body(model, system.view_frame, system.name)
    note = f"seen from the {system.view_frame} frame" if view_body else ""
    if len(result.trajectories) > 1:
        shown = f"case {case + 1} of {len(result.trajectories)}"
        note = f"{shown}; {note}" if note else shown
    recording = Recording(caption_of(system, result.parameters, float(traj.time[0]), note), root)

    drawn = drawn_geoms(model)
    moving = [g for g in kinematics.moving_geoms(model, view_body) if g in drawn]
    moving_bodies = sorted({int(model.geom_bodyid[g]) for g in moving})
    examined = max(1, -(-nsample // MAX_EXAMINED))
    every: dict[int, kinematics.Poses] = {}

    def poses_every(step: int) -> kinematics.Poses:
        """The world poses at every ``step``-th sample, computed once per step (the
        examined samples, the keyframes and a trail are often all of them)."""
        if step not in every:
            every[step] = kinematics.poses(model, traj.qpos[::step])
        return every[step]

    sampled = kinematics.relative_poses(poses_every(examined), view_body)
    time_scale = presentation.default_time_scale(
        float(traj.time[-1] - traj.time[0]), system.view_time_scale
    )
    stride = choose_stride(dt, sampled.xmat[:, moving_bodies], examined, nsample, time_scale)
    samples = np.arange(0, nsample, stride)
    fps = 1.0 / (stride * dt)
    world = poses_every(stride)  # the rows of traj.qpos[samples]
    frames = kinematics.relative_poses(world, view_body)
    recording.sample_of_frame, recording.fps = samples, fps
    recording.duration = float(traj.time[samples[-1]] - traj.time[0])
    recording.time_scale = time_scale
    anim = Animation(default_framerate=fps)
    in_view = view_focus(model, view_body, moving)
    framed = [g for g in moving if in_view(int(model.geom_bodyid[g]))]
    if not moving:  # nothing moves (a lab of compiled inertias): the camera frames the bodies
        framed = [g for g in drawn if int(model.geom_type[g]) != mujoco.mjtGeom.mjGEOM_PLANE]
    recording.animated = bool(moving_bodies)
    points = focus_points(model, frames.geom_xpos, drawn, framed)
    chosen = presentation.instants(len(samples))
    # what the page's camera takes in: the moving geoms' boxes at many instants, and below
    # every trail, arrow and ghost (the static geoms if nothing moves)
    framing = [
        presentation.geom_box_corners(
            model,
            [g for g in (framed or drawn) if int(model.geom_type[g]) != 0],
            frames.geom_xpos[chosen],
            frames.geom_xmat[chosen],
        )
    ]
    legend: list[presentation.LegendEntry] = []

    # ---- bodies (animated) and their geoms (fixed in the body frame)
    recording.geoms = draw_bodies(
        recorder, f"{root}/bodies", model, drawn, lambda g: material(geom_rgba(model, g))
    )
    for body in sorted({int(model.geom_bodyid[g]) for g in drawn}):
        path = f"{root}/bodies/{body_name(model, body)}"
        recording.bodies[body_name(model, body)] = path
        recorder[path].set_transform(pose(frames.xpos[0, body], frames.xmat[0, body]))
        if body in moving_bodies:
            _animate(anim, recorder, path, frames.xpos[:, body], frames.xmat[:, body])
        if any(int(model.geom_bodyid[g]) == body for g in framed):
            recording.framed.append(path)

    # ---- spatial tendons between sites (the springs), each segment a stretched cylinder
    for tendon, segments in spatial_tendons(model):
        rgba = tendon_rgba(model, tendon)
        for k, (a, b) in enumerate(segments):
            path = f"{root}/tendons/{tendon_name(model, tendon)}/{k}"
            _draw_segment(recorder, path, rgba, float(model.tendon_width[tendon]))
            starts, ends = frames.site_xpos[:, a], frames.site_xpos[:, b]
            clip = anim.at_frame(recorder, 0)[path[len("/meshcat/") :]].get_clip()
            matrices, lengths = arrow_poses(starts, ends - starts)
            _keyframe_poses(clip, matrices[:, :3, 3], matrices[:, :3, :3])
            _keyframe_scales(clip, lengths)
            matrix, length = arrow_pose(starts[0], ends[0] - starts[0])
            recorder[path].set_transform(matrix)
            recorder[path].set_property("scale", [1.0, 1.0, length])

    # ---- overlays
    scale = _bounds(points)[1]
    for index, overlay in enumerate(system.overlays):
        path = f"{root}/overlays/{overlay.name}"
        colour = presentation.hex_colour(index)
        rgba = presentation.rgba_of_hex(colour)
        if isinstance(overlay, Trail):
            site = model.site(overlay.site).id
            step = max(1, -(-nsample // MAX_TRAIL_POINTS))
            trail = kinematics.relative_poses(poses_every(step), view_body).site_xpos[:, site]
            _draw_trail(recorder, path, trail, rgba)
            if in_view(int(model.site_bodyid[site])):
                points.append((trail, 0.0))
                framing.append(trail)
        elif isinstance(overlay, Vector):
            vectors = kinematics.vectors_over_time(
                model,
                traj.time[samples],
                traj.qpos[samples],
                traj.qvel[samples],
                traj.act[samples],
                traj.sensordata[samples],
                (overlay,),
            )
            origins, values = vectors[overlay.name]
            if view_body:
                origin, axes = world.xpos[:, view_body], world.xmat[:, view_body]
                origins = kinematics.points_in_frame(origins, origin, axes)
                values = kinematics.vectors_in_frame(values, axes)
            _draw_arrow(recorder, path, rgba, scale)
            arrows = values * overlay.scale_at(p)
            clip = anim.at_frame(recorder, 0)[path[len("/meshcat/") :]].get_clip()
            matrices, lengths = arrow_poses(origins, arrows)
            _keyframe_poses(clip, matrices[:, :3, 3], matrices[:, :3, :3])
            _keyframe_scales(clip, lengths)
            matrix, length = arrow_pose(origins[0], arrows[0])
            recorder[path].set_transform(matrix)
            recorder[path].set_property("scale", [1.0, 1.0, length])
            if in_view(kinematics.anchor_body(model, overlay.at)):
                points.append((origins + arrows, 0.0))
                framing += [origins, origins + arrows]
        elif isinstance(overlay, Ghost):
            qpos = getattr(system, overlay.qpos)(p, traj.time[samples])
            if qpos is None:
                continue
            qpos = np.asarray(qpos, dtype=float)
            if qpos.shape != (len(samples), model.nq):
                raise ValueError(
                    f"{system.name}.{overlay.qpos}(p, t) returned shape "
                    f"{qpos.shape} for {len(samples)} times; expected "
                    f"({len(samples)}, nq = {model.nq})"
                )
            ghost = kinematics.relative_poses(kinematics.poses(model, qpos), view_body, world)
            draw_bodies(
                recorder,
                path,
                model,
                moving,
                lambda g, o=overlay, c=rgba: material(c, o.opacity),
            )
            for body in moving_bodies:
                bpath = f"{path}/{body_name(model, body)}"
                recorder[bpath].set_transform(pose(ghost.xpos[0, body], ghost.xmat[0, body]))
                _animate(anim, recorder, bpath, ghost.xpos[:, body], ghost.xmat[:, body])
            points += [
                (ghost.geom_xpos[:, g], float(model.geom_rbound[g]))
                for g in moving
                if in_view(int(model.geom_bodyid[g]))
            ]
            framing.append(
                presentation.geom_box_corners(
                    model,
                    [g for g in framed if int(model.geom_type[g]) != 0],
                    ghost.geom_xpos[chosen],
                    ghost.geom_xmat[chosen],
                )
            )
        elif isinstance(overlay, InertiaEllipsoid):
            body = model.body(overlay.body).id
            local, semi_axes = kinematics.inertia_ellipsoid(model, overlay.body)
            _draw_ellipsoid(recorder, path, semi_axes, rgba, overlay.opacity)
            centres = frames.xpos[:, body] + np.einsum(
                "nij,j->ni", frames.xmat[:, body], local[:3, 3]
            )
            turns = np.einsum("nij,jk->nik", frames.xmat[:, body], local[:3, :3])
            recorder[path].set_transform(pose(centres[0], turns[0]))
            if body in moving_bodies:
                _animate(anim, recorder, path, centres, turns)
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
            box = centres[:, None, :] + np.einsum("nij,cj->nci", turns, corners * semi_axes)
            if in_view(body):
                points.append((box.reshape(-1, 3), 0.0))
                framing.append(box.reshape(-1, 3))
        else:
            raise TypeError(f"{system.name}: unknown overlay {overlay!r}")
        recording.overlays[overlay.name] = path
        kind, text = presentation.legend_text(
            overlay, overlay.scale_at(p) if isinstance(overlay, Vector) else None
        )
        legend.append(presentation.LegendEntry(overlay.name, kind, colour, text, path))

    # ---- floor, camera, animation
    centre, radius = _bounds(points)
    has_plane = any(int(model.geom_type[g]) == 0 for g in drawn)
    if not has_plane:
        low = min((float(np.min(pts[:, 2])) - r for pts, r in points), default=0.0)
        set_floor(recorder, root, model, low - max(0.05, 0.15 * radius), centre, radius)
    else:
        recorder["/Axes"].set_property("visible", False)
    set_camera(recorder, centre, radius)
    clock = recorder[f"{root}/clock"]
    clock.set_property("parameters", recording.caption.parameter_text())
    clock.set_property("start_time", recording.caption.start_time)
    recording.view = {
        "time_scale": time_scale,
        "speed_text": presentation.speed_text(time_scale),
        "fps": fps,
        "duration": recording.duration,
        "frame_points": presentation.frame_points(framing),
        "legend": [entry.to_json() for entry in legend],
        "plot": presentation.plot_data(system, result.trajectories, case, p, samples),
    }
    clock.set_property("view", json.dumps(recording.view, separators=(",", ":")))
    if anim.clips:
        recorder.set_animation(anim, play=play)
    return recording


def focus_points(
    model: mujoco.MjModel, geom_xpos: np.ndarray, drawn: list[int], moving: list[int]
) -> list[tuple[np.ndarray, float]]:
    """(points, radius around them) the camera and the floor must take in: the moving geoms
    over the run (the static ones only if nothing moves). A model's far-away static parts
    (the gyrocompass's Earth axis, 27 m from the compass) then do not shrink the motion."""
    chosen = [g for g in (moving or drawn) if int(model.geom_type[g]) != 0]
    return [(geom_xpos[:, g], float(model.geom_rbound[g])) for g in chosen]


def view_focus(model: mujoco.MjModel, frame: int, moving: list[int]) -> Any:
    """Which bodies the camera frames, as a predicate on body ids: with a view frame, the
    frame body's own subtree (the gyrocompass's station and what it carries; the scaled
    models' other copies turn with their own Earths, far away), if a moving geom is there;
    otherwise (and without a view frame) every body."""
    if frame and any(
        kinematics.in_subtree(model, int(model.geom_bodyid[g]), frame) for g in moving
    ):
        return lambda body: kinematics.in_subtree(model, body, frame)
    return lambda body: True


def body_name(model: mujoco.MjModel, body: int) -> str:
    return "world" if body == 0 else (model.body(body).name or f"body{body}")


def draw_bodies(
    recorder: SceneRecorder, path: str, model: mujoco.MjModel, geoms: list[int], material_of: Any
) -> dict[str, str]:
    """Each geom's shape at ``path/<body>/<geom>``, the geom fixed in its body's frame;
    returns geom name -> its path. The body paths' poses are the caller's to set."""
    paths = {}
    for geom in geoms:
        body = int(model.geom_bodyid[geom])
        gpath = f"{path}/{body_name(model, body)}/{geom_name(model, geom)}"
        paths[geom_name(model, geom)] = gpath
        recorder[gpath].set_transform(kinematics.geom_local_pose(model, geom))
        for child, shape in geom_parts(model, geom, material_of(geom)).items():
            recorder[f"{gpath}/{child}"].set_object(shape)
    return paths


def _animate(
    anim: Animation, recorder: SceneRecorder, path: str, xpos: np.ndarray, xmat: np.ndarray
) -> None:
    """Keyframe j of ``path`` (under /meshcat) at pose (xpos[j], xmat[j]).

    The keyframes go straight into meshcat's clip (position, then quaternion x, y, z, w,
    as its ``set_transform`` writes them), with the quaternion from MuJoCo's
    ``mju_mat2Quat``, w made >= 0 as meshcat's own ``quaternion_from_matrix`` gives it:
    that one solves a 4x4 eigenproblem a frame (0.2 ms; a third of a slider move's new
    view on the server was there)."""
    clip = anim.at_frame(recorder, 0)[path[len("/meshcat/") :]].get_clip()
    _keyframe_poses(clip, xpos, xmat)


def _keyframe_poses(clip: Any, positions: np.ndarray, rotations: np.ndarray) -> None:
    """meshcat's ``set_transform`` keyframes 0, 1, ... (position; quaternion x, y, z, w with
    w >= 0), the quaternions by MuJoCo's mju_mat2Quat (see :func:`_animate`).

    Each track is handed to meshcat whole (its ``AnimationTrack`` of frames and values,
    what ``set_property`` builds), not a keyframe at a time: ``set_property`` bisects and
    inserts into two lists per call, and with the float conversions that was a third of
    recording a pendulum's run (3 tracks of 276 frames). The keyframes are the same."""
    count = len(positions)
    flat = np.ascontiguousarray(rotations, dtype=float).reshape(count, 9)
    quats = np.empty((count, 4))
    for j in range(count):
        mujoco.mju_mat2Quat(quats[j], flat[j])
    quats[quats[:, 0] < 0] *= -1
    _set_track(clip, "position", "vector3", np.asarray(positions, dtype=float).tolist())
    _set_track(clip, "quaternion", "quaternion", quats[:, [1, 2, 3, 0]].tolist())


def _keyframe_scales(clip: Any, lengths: np.ndarray) -> None:
    """Keyframes 0, 1, ... of the z-scale ``lengths`` (an arrow's or a spring's length)."""
    _set_track(clip, "scale", "vector3", [[1.0, 1.0, float(z)] for z in lengths])


def _set_track(clip: Any, name: str, kind: str, values: list) -> None:
    """Keyframe j of property ``name`` is ``values[j]``: a new track, or (on a clip that
    has this track already) one keyframe at a time, as ``set_property`` merges them."""
    if name in clip.tracks:
        for frame, value in enumerate(values):
            clip.set_property(frame, name, kind, value)
        return
    clip.tracks[name] = AnimationTrack(name, kind, list(range(len(values))), values)


def arrow_pose(origin: np.ndarray, vector: np.ndarray) -> tuple[np.ndarray, float]:
    """The arrow group's pose (at ``origin``, +z along ``vector``) and its length (m)."""
    length = float(np.linalg.norm(vector))
    return pose(origin, kinematics.rotation_z_to(vector)), max(length, 1e-6)


def arrow_poses(origins: np.ndarray, vectors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`arrow_pose` of each row: poses (n, 4, 4) and lengths (n,), the rotation
    taking +z to each vector by :func:`kinematics.rotation_z_to`'s formula (Rodrigues:
    axis z x d, angle atan2(|z x d|, z . d); the identity at 0, a half turn about x
    pointing down), for all rows at once."""
    vectors = np.asarray(vectors, dtype=float)
    count = len(vectors)
    norms = np.linalg.norm(vectors, axis=1)
    unit = vectors / np.where(norms > 0, norms, 1.0)[:, None]
    axis = np.stack([-unit[:, 1], unit[:, 0], np.zeros(count)], axis=1)  # +z x unit
    s, c = np.linalg.norm(axis, axis=1), unit[:, 2]
    turned = (norms > 0) & (s >= 1e-12)
    axis = axis / np.where(turned, s, 1.0)[:, None]
    skew = np.zeros((count, 3, 3))
    skew[:, 0, 1], skew[:, 0, 2] = -axis[:, 2], axis[:, 1]
    skew[:, 1, 0], skew[:, 1, 2] = axis[:, 2], -axis[:, 0]
    skew[:, 2, 0], skew[:, 2, 1] = -axis[:, 1], axis[:, 0]
    angle = np.arctan2(s, c)
    rotations = (
        np.eye(3)
        + np.sin(angle)[:, None, None] * skew
        + (1 - np.cos(angle))[:, None, None] * (skew @ skew)
    )
    rotations[~turned] = np.eye(3)
    rotations[(norms > 0) & ~turned & (c <= 0)] = np.diag([1.0, -1.0, -1.0])
    matrices = np.tile(np.eye(4), (count, 1, 1))
    matrices[:, :3, :3] = rotations
    matrices[:, :3, 3] = origins
    return matrices, np.maximum(norms, 1e-6)


def _draw_arrow(recorder: SceneRecorder, path: str, rgba: np.ndarray, scale: float) -> None:
    """A unit arrow along +z: shaft 0..0.8, head 0.8..1; the group's z-scale sets its length."""
    mat = material(rgba)
    radius = 0.012 * scale
    shaft = Y_TO_Z.copy()
    shaft[2, 3] = 0.4
    head = Y_TO_Z.copy()
    head[2, 3] = 0.9
    recorder[f"{path}/shaft"].set_object(Shape(mg.Cylinder(0.8, radius), mat, shaft))
    recorder[f"{path}/head"].set_object(
        Shape(mg.Cylinder(0.2, radiusTop=0.0, radiusBottom=2.5 * radius), mat, head)
    )


def spatial_tendons(model: mujoco.MjModel) -> list[tuple[int, list[tuple[int, int]]]]:
    """The drawn spatial tendons that run between sites only (a spring from an anchor to
    a mass), each with its segments as (site, site) pairs; a tendon that wraps a geom or
    a joint (a fixed tendon), or sits in a hidden group, is left out."""
    out = []
    for tendon in range(model.ntendon):
        if int(model.tendon_group[tendon]) not in VISIBLE_GROUPS:
            continue
        adr, num = int(model.tendon_adr[tendon]), int(model.tendon_num[tendon])
        kinds = model.wrap_type[adr : adr + num]
        if num < 2 or np.any(kinds != int(mujoco.mjtWrap.mjWRAP_SITE)):
            continue
        sites = [int(x) for x in model.wrap_objid[adr : adr + num]]
        out.append((tendon, list(zip(sites[:-1], sites[1:], strict=True))))
    return out


def tendon_name(model: mujoco.MjModel, tendon: int) -> str:
    return model.tendon(tendon).name or f"tendon{tendon}"


def tendon_rgba(model: mujoco.MjModel, tendon: int) -> np.ndarray:
    """The tendon's colour: its material's, else its own rgba (MuJoCo's rule)."""
    material_id = int(model.tendon_matid[tendon])
    if material_id >= 0:
        return np.array(model.mat_rgba[material_id])
    return np.array(model.tendon_rgba[tendon])


def _draw_segment(recorder: SceneRecorder, path: str, rgba: np.ndarray, radius: float) -> None:
    """A unit cylinder along +z (0..1) of the tendon's radius; the group's z-scale sets
    its length (MuJoCo draws a spatial tendon as capsules of its width)."""
    shape = Y_TO_Z.copy()
    shape[2, 3] = 0.5
    recorder[f"{path}/shape"].set_object(
        Shape(mg.Cylinder(1.0, max(radius, 1e-4)), material(rgba), shape)
    )


#: rotations taking three.js's cylinder axis (+y) onto x, y and z
_Y_TO_AXIS = (
    np.array([[0.0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
    np.eye(4),
    Y_TO_Z,
)


def _draw_ellipsoid(
    recorder: SceneRecorder, path: str, semi_axes: np.ndarray, rgba: np.ndarray, opacity: float
) -> None:
    """A translucent ellipsoid with semi-axes ``semi_axes`` along its frame's x, y, z (a
    unit sphere scaled, on a child path: the group's pose is the caller's) and its three
    principal axes as thin opaque rods through the centre, each the ellipsoid's length."""
    recorder[f"{path}/shell"].set_object(
        Shape(mg.Sphere(1.0), material(rgba, opacity), np.diag([*semi_axes, 1.0]))
    )
    radius = 0.02 * float(np.max(semi_axes))
    for i, length in enumerate(semi_axes):
        recorder[f"{path}/axis_{i + 1}"].set_object(
            Shape(mg.Cylinder(2 * float(length), radius), material(rgba), _Y_TO_AXIS[i])
        )


def _draw_trail(recorder: SceneRecorder, path: str, points: np.ndarray, rgba: np.ndarray) -> bytes:
    color, _ = color_of(rgba)
    # the fewest points that keep the line within TRAIL_TOLERANCE of its extent
    finite = points[np.all(np.isfinite(points), axis=1)]
    extent = float(np.linalg.norm(np.ptp(finite, axis=0))) if len(finite) else 0.0
    points = points[polyline.simplified(points, TRAIL_TOLERANCE * extent)]
    line = mg.Line(
        mg.PointsGeometry(np.ascontiguousarray(points.T, dtype=np.float32)),
        mg.LineBasicMaterial(color=color, linewidth=2),
    )
    return recorder[f"{path}/line"].set_object(line)


def _bounds(points: list[tuple[np.ndarray, float]]) -> tuple[np.ndarray, float]:
    """Centre and radius of the box around every (points, radius) pair."""
    if not points:
        return np.zeros(3), 1.0
    low = np.min([pts.min(axis=0) - r for pts, r in points], axis=0)
    high = np.max([pts.max(axis=0) + r for pts, r in points], axis=0)
    return (low + high) / 2, float(np.linalg.norm(high - low) / 2)


__all__ = ["Caption", "Recording", "caption_of", "record_run", "system_path"]
