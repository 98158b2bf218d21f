"""Lecture clips: a run drawn offscreen by MuJoCo's own renderer, captioned, and encoded.

``dynlab record SYSTEM --out FILE.mp4|.gif`` draws the run's trajectory (it never steps
the physics) with :class:`mujoco.Renderer`, which needs an OpenGL context but no display:

* ``MUJOCO_GL=egl`` (the default here when ``MUJOCO_GL`` is unset): Mesa's EGL, software
  rendered (llvmpipe) without a GPU; on Debian ``libegl1``, ``libegl-mesa0`` and
  ``libgl1-mesa-dri`` (``.ci/run`` installs them). On this project's 2-core machines a
  640x480 frame takes about 10-20 ms.
* ``MUJOCO_GL=osmesa``: Mesa's off-screen library (Debian ``libosmesa6``), slower.
* ``MUJOCO_GL=glfw`` needs a display.

The user chooses by setting ``MUJOCO_GL`` (MuJoCo reads it when it is first imported).

What a frame shows, as the browser view does: the same camera direction (front, a little
above and to the side) aimed at the box around the moving bodies over the whole run, so
that nothing leaves the picture; a system with a ``view_frame`` is followed by the
camera (its target moves with that body; the camera does not turn with it, and no floor
is drawn). Trails are drawn as MuJoCo line geoms up to the frame's
time, vectors as arrow geoms to the declared scale; ghosts are not drawn. The clip's time
runs ``speed`` times the simulated time (0.25: four times slower), at ``fps`` frames per
second; a frame between two samples poses the bodies at linearly interpolated ``qpos``
(quaternions renormalized by MuJoCo's kinematics), as the browser view interpolates its
keyframes. A caption (system, book section, parameters, time and speed) is drawn into each
frame with Pillow. MP4 (H.264, yuv420p) is encoded by the ffmpeg binary inside the
``imageio-ffmpeg`` wheel; GIF by Pillow. The file is written beside its name and moved into
place, so an interrupted recording leaves no half-written clip.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from labs.engine.errors import InputError
from labs.engine.system import System

#: what ``--out`` may end in, and what encodes it
FORMATS = {".mp4": "H.264 video (imageio-ffmpeg)", ".gif": "animated GIF (Pillow)"}
#: limits of the settings (a 4K frame at most; GIFs store 100ths of a second per frame)
MAX_SIDE = 3840
MAX_FPS = 120.0
MAX_SPEED = 100.0
#: frames in one clip, at most (5 minutes at 30 fps)
MAX_FRAMES = 9000
#: the browser view's camera direction (labs/view/scene.py ``set_camera``) and distance:
#: from the target along DIRECTION at 1.7 radii, with meshcat's 75-degree vertical view;
#: MuJoCo's free camera has a 45-degree view, so the same picture needs 1.7 tan(37.5) /
#: tan(22.5) = 3.15 radii
DIRECTION = np.array([0.35, -1.0, 0.55])
DISTANCE_IN_RADII = 1.7 * math.tan(math.radians(37.5)) / math.tan(math.radians(22.5))
#: line segments of a trail, at most
TRAIL_SEGMENTS = 400


@dataclass(frozen=True)
class ClipSettings:
    """The clip asked for: frame size (pixels), frames per second, and speed (clip seconds
    per simulated second is 1 / speed)."""

    width: int = 640
    height: int = 480
    fps: float = 30.0
    speed: float = 1.0


def check_output(path: str) -> Path:
    """The output path, refused (``InputError``, exit 2) before any rendering when its
    extension is not one of :data:`FORMATS` or its folder does not exist or is not
    writable, or it names a folder."""
    from labs.output import refuse_stream

    refuse_stream(path, "--out", "clip.mp4")
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise InputError(
            f"--out must end in {' or '.join(FORMATS)}, got {path!r} "
            f"({'; '.join(f'{k}: {v}' for k, v in FORMATS.items())})"
        )
    folder = out.parent if str(out.parent) else Path(".")
    if out.is_dir():
        raise InputError(f"--out {path!r} is a folder; give a file name ending in {suffix}")
    if not folder.is_dir():
        raise InputError(f"--out {path!r}: no such folder {str(folder)!r}")
    if not os.access(folder, os.W_OK | os.X_OK) or (out.exists() and not os.access(out, os.W_OK)):
        raise InputError(f"--out {path!r}: not writable here")
    return out


def check_settings(settings: ClipSettings, suffix: str) -> ClipSettings:
    """``settings``, each checked against its range (``InputError`` names the bad one)."""
    for name in ("width", "height"):
        value = getattr(settings, name)
        if not 16 <= value <= MAX_SIDE:
            raise InputError(f"--{name} must be from 16 to {MAX_SIDE} pixels, got {value}")
        if suffix == ".mp4" and value % 2:
            raise InputError(
                f"--{name} must be even for .mp4 (H.264 yuv420p halves the colour "
                f"resolution), got {value}"
            )
    if not (math.isfinite(settings.fps) and 1 <= settings.fps <= MAX_FPS):
        raise InputError(f"--fps must be from 1 to {MAX_FPS:g}, got {settings.fps:g}")
    if not (math.isfinite(settings.speed) and 0 < settings.speed <= MAX_SPEED):
        raise InputError(
            f"--speed must be above 0 and at most {MAX_SPEED:g} (1: true speed, "
            f"0.25: four times slower), got {settings.speed:g}"
        )
    return settings


def frame_times(start: float, span: float, settings: ClipSettings) -> np.ndarray:
    """The simulated time of each frame: frame k shows ``start + k speed / fps``, from the
    run's first sample to its last (``span`` seconds after it)."""
    count = int(math.floor(span * settings.fps / settings.speed + 1e-9)) + 1
    if count > MAX_FRAMES:
        raise InputError(
            f"the clip would have {count} frames ({span:g} s simulated at speed "
            f"{settings.speed:g}, {settings.fps:g} fps); at most {MAX_FRAMES}: shorten "
            "--duration or raise --speed"
        )
    return start + np.arange(count) * settings.speed / settings.fps


def interpolated_qpos(time: np.ndarray, qpos: np.ndarray, at: np.ndarray) -> np.ndarray:
    """qpos at the times ``at``, linear between the two samples around each (n_at, nq)."""
    position = np.clip((at - time[0]) / (time[-1] - time[0]) * (len(time) - 1), 0, len(time) - 1)
    if len(time) == 1:
        return np.repeat(qpos[:1], len(at), axis=0)
    low = np.minimum(np.floor(position).astype(int), len(time) - 2)
    weight = (position - low)[:, None]
    return (1 - weight) * qpos[low] + weight * qpos[low + 1]


def caption_lines(system: System, parameters: dict[str, float], clip_speed: float) -> list[str]:
    """The caption's fixed lines: the system and book section, then its parameters."""
    units = {p.name: p.unit for p in system.parameters()}
    values = ", ".join(
        f"{k} = {v:.4g}{(' ' + units[k]) if units.get(k) not in (None, '', '1') else ''}"
        for k, v in parameters.items()
    )
    return [f"{system.name}: {system.title} (book {system.section})", values]


def record_clip(
    system: System, result: Any, out: Path, settings: ClipSettings, *, case: int = 0
) -> dict[str, Any]:
    """Render ``result`` (a RunResult) to ``out`` (.mp4 or .gif); returns what was written:
    ``{"file", "format", "frames", "width", "height", "fps", "speed", "seconds",
    "simulated_seconds", "gl"}``."""
    traj = result.trajectories[case]
    start, span = float(traj.time[0]), float(traj.time[-1] - traj.time[0])
    times = frame_times(start, span, settings)
    frames = render_frames(system, result, settings, times, case=case)
    suffix = out.suffix.lower()
    write = _write_mp4 if suffix == ".mp4" else _write_gif
    _write_atomically(out, lambda path: write(path, frames, settings))
    return {
        "file": str(out),
        "format": suffix[1:],
        "frames": len(times),
        "width": settings.width,
        "height": settings.height,
        "fps": settings.fps,
        "speed": settings.speed,
        "seconds": len(times) / settings.fps,
        "simulated_seconds": span,
        "gl": os.environ.get("MUJOCO_GL", ""),
    }


def render_frames(
    system: System, result: Any, settings: ClipSettings, times: np.ndarray, *, case: int = 0
) -> Iterator[np.ndarray]:
    """The captioned frames (height, width, 3) uint8 at ``times``, one at a time."""
    import mujoco

    from labs.view import kinematics

    traj = result.trajectories[case]
    model = _renderable(traj.model, settings)
    data = mujoco.MjData(model)
    camera, frame_body, frame_centre = _camera(system, model, traj)
    trails = _trails(system, model, traj)
    qpos = interpolated_qpos(traj.time, traj.qpos, times)
    nearest = np.clip(np.searchsorted(traj.time, times), 0, len(traj.time) - 1)
    vectors = [v for v in system.overlays if type(v).__name__ == "Vector"]
    arrows = {}
    if vectors:
        p = system.params(result.parameters)
        found = kinematics.vectors_over_time(
            model,
            traj.time[nearest],
            traj.qpos[nearest],
            traj.qvel[nearest],
            traj.act[nearest],
            traj.sensordata[nearest],
            tuple(vectors),
        )
        arrows = {
            v.name: (found[v.name][0], found[v.name][1] * v.scale_at(p), _rgba(model, v.role))
            for v in vectors
        }
    fixed = caption_lines(system, result.parameters, settings.speed)
    framing = _framing(model, traj, 0)
    scale = framing.radius
    floor = None
    if not system.view_frame and not any(
        int(model.geom_type[g]) == mujoco.mjtGeom.mjGEOM_PLANE for g in range(model.ngeom)
    ):
        # as the browser view: a floor under the motion where the model has none
        floor = (framing.centre, framing.low - max(0.05, 0.15 * scale), max(4 * scale, 2.0))
    try:
        renderer = mujoco.Renderer(model, settings.height, settings.width, max_geom=10000)
    except Exception as error:  # no OpenGL context: which MUJOCO_GL, which packages
        raise InputError(_no_context_message(error)) from None
    try:
        for k, t in enumerate(times):
            data.qpos[:] = qpos[k]
            mujoco.mj_kinematics(model, data)
            _aim(camera, data, frame_body, frame_centre)
            renderer.update_scene(data, camera)
            scene = renderer.scene
            scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
            scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
            if floor is not None:
                _add_floor(scene, *floor, _floor_rgba(model))
            for points, rgba in trails:
                upto = points[points[:, 0] <= t][:, 1:]
                _add_polyline(scene, upto, rgba, 2.0)
            for origins, values, rgba in arrows.values():
                _add_arrow(scene, origins[k], values[k], rgba, 0.012 * scale)
            speed = f", {settings.speed:g}x speed" if settings.speed != 1 else ""
            lines = [*fixed, f"t = {t - times[0]:.2f} s{speed}"]
            pixels = renderer.render()
            renderer.enable_depth_rendering()
            depth = renderer.render()
            renderer.disable_depth_rendering()
            # nothing drawn there (depth at the far plane): a light background, as the
            # browser view's, instead of OpenGL's black
            far = float(model.vis.map.zfar * model.stat.extent)
            pixels = np.where((depth >= 0.999 * far)[..., None], BACKGROUND, pixels)
            yield _captioned(pixels.astype(np.uint8), lines)
    finally:
        renderer.close()


def _renderable(model: Any, settings: ClipSettings) -> Any:
    """A copy of ``model`` for drawing (the physics is not touched): an offscreen buffer of
    the frame size asked for (MuJoCo's default is 640x480), no multisampling and a brighter
    headlight. Software OpenGL (llvmpipe) took 350 ms a 640x480 frame with MuJoCo's 4096
    shadow map and 4x multisampling, 93 ms without shadows and 5 ms without either (2 cores,
    load average 15): frames are drawn without shadows or multisampling."""
    import copy

    model = copy.copy(model)
    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), settings.width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), settings.height)
    model.vis.quality.offsamples = 0
    model.vis.headlight.ambient[:] = 0.35
    model.vis.headlight.diffuse[:] = 0.55
    return model


@dataclass(frozen=True)
class Framing:
    """What the camera takes in: the centre and radius of the box around the moving geoms
    over the run, and the lowest point of it (m)."""

    centre: np.ndarray
    radius: float
    low: float


def _framing(model: Any, traj: Any, frame_body: int) -> Framing:
    """The box around the moving geoms over the run (in the frame of ``frame_body``; 0 the
    world), as the browser view frames them (labs/view/recording.py)."""
    from labs.view import kinematics
    from labs.view.recording import _bounds, focus_points, view_focus
    from labs.view.scene import drawn_geoms

    step = max(1, len(traj.time) // 2000)
    world = kinematics.poses(model, traj.qpos[::step])
    frames = kinematics.relative_poses(world, frame_body)
    drawn = drawn_geoms(model)
    moving = [g for g in kinematics.moving_geoms(model, frame_body) if g in drawn]
    in_view = view_focus(model, frame_body, moving)
    points = focus_points(
        model, frames.geom_xpos, drawn, [g for g in moving if in_view(int(model.geom_bodyid[g]))]
    )
    centre, radius = _bounds(points)
    low = min((float(np.min(pts[:, 2])) - r for pts, r in points), default=0.0)
    return Framing(centre, radius, low)


def _camera(system: System, model: Any, traj: Any) -> tuple[Any, int, np.ndarray]:
    """A free camera looking along the browser view's direction at the run's framing, the
    view frame's body (0: none) and the framing's centre in that body's frame: with a view
    frame, :func:`_aim` moves the camera's target with the body at each frame."""
    import mujoco

    from labs.view import kinematics

    body = kinematics.frame_body(model, system.view_frame, system.name)
    framing = _framing(model, traj, body)
    camera = mujoco.MjvCamera()
    mujoco.mjv_defaultFreeCamera(model, camera)
    forward = -DIRECTION / np.linalg.norm(DIRECTION)
    camera.azimuth = math.degrees(math.atan2(forward[1], forward[0]))
    camera.elevation = math.degrees(math.asin(forward[2]))
    camera.distance = max(framing.radius, 0.05) * DISTANCE_IN_RADII
    camera.lookat[:] = framing.centre
    _clip_planes(model, camera.distance)
    return camera, body, framing.centre


def _clip_planes(model: Any, distance: float) -> None:
    """Near and far planes around a camera ``distance`` metres from its target. MuJoCo
    scales them by the model's extent, which a far-away static part sets (the
    gyrocompass's Earth, 8e5 m: its near plane, 0.01 extent, was beyond the compass)."""
    extent = float(model.stat.extent)
    if model.vis.map.znear * extent > 0.1 * distance:
        model.vis.map.znear = 0.01 * distance / extent
    if model.vis.map.zfar * extent < 20 * distance:
        model.vis.map.zfar = 20 * distance / extent


def _aim(camera: Any, data: Any, body: int, centre: np.ndarray) -> None:
    """With a view frame, the target is the framing's centre carried by the body's pose."""
    if body:
        camera.lookat[:] = data.xpos[body] + data.xmat[body].reshape(3, 3) @ centre


def _rgba(model: Any, role: str | None) -> np.ndarray:
    from labs.view.recording import role_rgba

    return np.asarray(role_rgba(model, role, np.array([1.0, 1.0, 1.0, 1.0])), dtype=np.float32)


def _trails(system: System, model: Any, traj: Any) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each trail as ((n, 4) rows of time and site position, rgba), at most
    :data:`TRAIL_SEGMENTS` segments over the run."""
    from labs.view import kinematics

    trails = [o for o in system.overlays if type(o).__name__ == "Trail"]
    if not trails:
        return []
    step = max(1, -(-len(traj.time) // TRAIL_SEGMENTS))
    poses = kinematics.poses(model, traj.qpos[::step])
    return [
        (
            np.column_stack([traj.time[::step], poses.site_xpos[:, model.site(t.site).id]]),
            _rgba(model, t.role),
        )
        for t in trails
    ]


#: the colour where nothing is drawn (RGB)
BACKGROUND = np.array([226, 232, 240], dtype=np.uint8)


def _floor_rgba(model: Any) -> np.ndarray:
    try:
        return np.asarray(model.material("floor").rgba, dtype=np.float32)
    except KeyError:
        return np.array([0.8, 0.8, 0.8, 1.0], dtype=np.float32)


def _add_floor(scene: Any, centre: np.ndarray, height: float, extent: float, rgba: Any) -> None:
    import mujoco

    geom = _add_geom(scene)
    if geom is None:
        return
    size = np.array([extent / 2, extent / 2, extent / 20])
    position = np.array([centre[0], centre[1], height])
    mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_PLANE, size, position, np.eye(3).ravel(), rgba)


def _add_geom(scene: Any) -> Any:
    if scene.ngeom >= scene.maxgeom:
        return None
    scene.ngeom += 1
    return scene.geoms[scene.ngeom - 1]


def _add_polyline(scene: Any, points: np.ndarray, rgba: np.ndarray, width: float) -> None:
    import mujoco

    for a, b in zip(points[:-1], points[1:], strict=True):
        geom = _add_geom(scene)
        if geom is None:
            return
        mujoco.mjv_initGeom(
            geom, mujoco.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3), np.zeros(9), rgba
        )
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_LINE, width, a, b)


def _add_arrow(
    scene: Any, origin: np.ndarray, vector: np.ndarray, rgba: np.ndarray, radius: float
) -> None:
    import mujoco

    if not np.linalg.norm(vector) > 1e-9:
        return
    geom = _add_geom(scene)
    if geom is None:
        return
    mujoco.mjv_initGeom(
        geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3), np.zeros(9), rgba
    )
    mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, radius, origin, origin + vector)


def _captioned(pixels: np.ndarray, lines: list[str]) -> np.ndarray:
    """``pixels`` with ``lines`` drawn at the top left on a dark band (Pillow), each line
    wrapped at word boundaries to the frame's width."""
    from PIL import Image, ImageDraw, ImageFont

    image = Image.fromarray(pixels)
    draw = ImageDraw.Draw(image, "RGBA")
    size = max(10, image.height // 32)
    font = ImageFont.load_default(size=size)
    pad = size // 2
    fitted = [piece for line in lines for piece in _fit(draw, font, line, image.width - 2 * pad)]
    step = size + pad // 2
    draw.rectangle([0, 0, image.width, pad + step * len(fitted)], fill=(0, 0, 0, 150))
    for k, line in enumerate(fitted):
        draw.text((pad, pad + step * k), line, font=font, fill=(255, 255, 255, 255))
    return np.asarray(image)


def _fit(draw: Any, font: Any, line: str, width: float) -> list[str]:
    """``line`` broken at spaces into pieces no wider than ``width`` pixels (a single word
    wider than that is left whole)."""
    pieces: list[str] = []
    current = ""
    for word in line.split(" "):
        trial = f"{current} {word}" if current else word
        if current and draw.textlength(trial, font=font) > width:
            pieces.append(current)
            current = word
        else:
            current = trial
    return [*pieces, current]


def _no_context_message(error: Exception) -> str:
    gl = os.environ.get("MUJOCO_GL", "")
    return (
        f"MuJoCo could not open an offscreen OpenGL context with MUJOCO_GL={gl!r} ({error}). "
        "Set MUJOCO_GL=egl (Debian packages libegl1 libegl-mesa0 libgl1-mesa-dri) or "
        "MUJOCO_GL=osmesa (libosmesa6)"
    )


def _write_atomically(out: Path, write: Any) -> None:
    """``write(temporary path)`` beside ``out``, then moved onto ``out``; removed on error."""
    handle, temporary = tempfile.mkstemp(
        prefix=f".{out.name}.", suffix=out.suffix, dir=out.parent if str(out.parent) else "."
    )
    os.close(handle)
    try:
        write(temporary)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # as a plain open() would (mkstemp gives 0600)
        os.replace(temporary, out)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def _write_mp4(path: str, frames: Iterator[np.ndarray], settings: ClipSettings) -> None:
    import imageio_ffmpeg

    writer = imageio_ffmpeg.write_frames(
        path,
        (settings.width, settings.height),
        fps=settings.fps,
        codec="libx264",
        pix_fmt_out="yuv420p",
        macro_block_size=1,  # the size asked for, not rounded up to 16
        quality=7,
        ffmpeg_log_level="error",
        output_params=["-movflags", "+faststart"],
    )
    writer.send(None)
    try:
        for frame in frames:
            writer.send(np.ascontiguousarray(frame))
    finally:
        writer.close()


def _write_gif(path: str, frames: Iterator[np.ndarray], settings: ClipSettings) -> None:
    from PIL import Image

    images = [Image.fromarray(f).quantize(colors=256, dither=Image.Dither.NONE) for f in frames]
    images[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=1000.0 / settings.fps,
        loop=0,
        optimize=False,
    )


__all__ = ["FORMATS", "ClipSettings", "check_output", "check_settings", "record_clip"]
