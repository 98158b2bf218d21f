"""``--live``: an open-ended simulation streamed to the page in real time.

The one place the viewer drives time. The model, its parameters and its initial state
come from the engine's own build functions (``build_model``, ``initial_states``, the
system's ``controls`` for as long as the recorded run lasted); a background thread steps
that model with ``mj_step`` at the run's integrator and timestep, keeping simulated time
with the wall clock, and publishes the poses :data:`FRAME_RATE` times a second. Any MuJoCo
warning stops it with a message (``error``), as in the engine.

The page frames, explains and plots the live run as the offline page does: the clock's
``view`` property is the recorded run's (framing points of the whole run, legend, plot),
since the live simulation starts from the same state with the same model and step and so
retraces it; the plot's cursor follows the live simulated time and stops at the recorded
run's end, where the live run goes on alone.
"""

from __future__ import annotations

import collections
import contextlib
import json
import math
import threading
import time
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from labs.engine.build import build_model, initial_states
from labs.engine.forces import has_passive_force, passive_forces
from labs.engine.overlays import Ghost, InertiaEllipsoid, Trail, Vector
from labs.engine.simulate import STATE_SPEC
from labs.engine.system import System
from labs.view import kinematics, presentation
from labs.view.recording import (
    _bounds,
    _draw_arrow,
    _draw_ellipsoid,
    _draw_trail,
    arrow_pose,
    body_name,
    caption_of,
    draw_bodies,
    focus_points,
    record_run,
    system_path,
    view_focus,
)
from labs.view.scene import (
    SceneRecorder,
    drawn_geoms,
    geom_rgba,
    material,
    pose,
    set_camera,
    set_floor,
)

FRAME_RATE = 30.0
#: points kept in a live trail (the last few seconds)
TRAIL_POINTS = 300
#: the trail is re-sent every this many frames
TRAIL_EVERY = 3
#: if the simulation falls this far behind the clock (s), it skips ahead instead
MAX_LAG = 0.25


class LiveSimulation:
    """Steps ``system`` at ``result``'s parameters in real time and publishes the scene."""

    def __init__(
        self, system: System, result: Any, recorder: SceneRecorder, *, case: int | None = None
    ) -> None:
        from labs.view.recording import resolve_case

        case = resolve_case(system, result, case)
        self.system, self.recorder = system, recorder
        self.p = system.params(result.parameters)
        self.model = build_model(
            system, self.p, integrator=result.integrator, timestep=result.timestep
        )
        self.initial_state = initial_states(system, self.model, self.p)[case]
        self.data = mujoco.MjData(self.model)
        mujoco.mj_setState(self.model, self.data, self.initial_state, STATE_SPEC)
        mujoco.mj_forward(self.model, self.data)
        nstep = max(1, int(math.ceil(result.duration / result.timestep - 1e-9)))
        controls = system.controls(self.model, self.p, nstep)
        self._controls = (
            None
            if controls is None
            else np.asarray(controls)[min(case, np.asarray(controls).shape[0] - 1)]
        )
        self._control_spec = system.control_components()
        self._step = 0
        self.system_path = system_path(system)
        #: the system's view frame body (0: the world): poses are drawn relative to it
        self._frame = kinematics.frame_body(self.model, system.view_frame, system.name)
        seen = f"; seen from the {system.view_frame} frame" if self._frame else ""
        self.caption = caption_of(
            system,
            result.parameters,
            float(self.data.time),
            note="live: simulated now, in real time" + seen,
        )
        self.publish: Callable[[list[bytes]], None] = lambda messages: None
        self.error: str | None = None
        self.frames = 0
        #: (simulated time, qpos) of the last frame sent
        self.last_frame: tuple[float, np.ndarray] = (float(self.data.time), self.data.qpos.copy())
        self._stop = threading.Event()
        self._paused = threading.Event()
        self._idle = threading.Event()
        self._thread: threading.Thread | None = None
        self._recorded_qpos = result.trajectories[case].qpos
        self._drawn = drawn_geoms(self.model)
        self._moving = [
            g for g in kinematics.moving_geoms(self.model, self._frame) if g in self._drawn
        ]
        self._moving_bodies = sorted({int(self.model.geom_bodyid[g]) for g in self._moving})
        #: each overlay in the recorded page's colour (presentation.PALETTE, in order)
        self._colours = {
            o.name: presentation.rgba_of_hex(presentation.hex_colour(i))
            for i, o in enumerate(system.overlays)
        }
        self._trails = {
            o.name: collections.deque(maxlen=TRAIL_POINTS)
            for o in system.overlays
            if isinstance(o, Trail)
        }
        #: the page's framing, legend and plot: the recorded run's (the live simulation
        #: starts from the same state and steps the same model, so it retraces that run
        #: before going on), at true speed; drawn in the recorded page's overlay colours
        recorded_view = record_run(system, result, SceneRecorder(), case=case, play=False).view
        self.view = {
            **recorded_view,
            "time_scale": 1.0,
            "speed_text": presentation.speed_text(1.0),
            "fps": FRAME_RATE,
            "live": True,
        }
        self._draw_scene()

    # ---- scene -------------------------------------------------------------------------
    def _path(self, *parts: str) -> str:
        return "/".join((self.system_path,) + parts)

    def _seen(self, position: np.ndarray, rotation: np.ndarray | None = None) -> np.ndarray:
        """The 4x4 pose (or, without ``rotation``, the point) as the view frame sees it at
        the current state: R_F^T (x - p_F), R_F^T X (the world's own without a frame)."""
        origin = self.data.xpos[self._frame]
        axes = self.data.xmat[self._frame].reshape(3, 3)
        point = axes.T @ (np.asarray(position) - origin)
        return point if rotation is None else pose(point, axes.T @ rotation)

    def _draw_scene(self) -> None:
        model, data, recorder = self.model, self.data, self.recorder
        draw_bodies(
            recorder,
            self._path("bodies"),
            model,
            self._drawn,
            lambda g: material(geom_rgba(model, g)),
        )
        for body in sorted({int(model.geom_bodyid[g]) for g in self._drawn}):
            recorder[self._path("bodies", body_name(model, body))].set_transform(
                self._seen(data.xpos[body], data.xmat[body].reshape(3, 3))
            )
        # frame the motion the recorded run showed (the live one continues it)
        recorded = self._recorded_qpos
        step = max(1, len(recorded) // 400)
        in_view = view_focus(model, self._frame, self._moving)
        seen = kinematics.relative_poses(kinematics.poses(model, recorded[::step]), self._frame)
        points = focus_points(
            model,
            seen.geom_xpos,
            self._drawn,
            [g for g in self._moving if in_view(int(model.geom_bodyid[g]))],
        )
        centre, radius = _bounds(points)
        for overlay in self.system.overlays:
            path = self._path("overlays", overlay.name)
            rgba = self._colours[overlay.name]
            if isinstance(overlay, Vector):
                _draw_arrow(recorder, path, rgba, radius)
            elif isinstance(overlay, Ghost):
                draw_bodies(
                    recorder,
                    path,
                    model,
                    self._moving,
                    lambda g, o=overlay, c=rgba: material(c, o.opacity),
                )
            elif isinstance(overlay, InertiaEllipsoid):
                _, semi_axes = kinematics.inertia_ellipsoid(model, overlay.body)
                _draw_ellipsoid(recorder, path, semi_axes, rgba, overlay.opacity)
        if not any(int(model.geom_type[g]) == 0 for g in self._drawn):
            low = min((float(pts[:, 2].min()) - r for pts, r in points), default=0.0)
            set_floor(recorder, self.system_path, model, low - 0.05 * radius, centre, radius)
        else:
            recorder["/Axes"].set_property("visible", False)
        set_camera(recorder, centre, radius)
        clock = recorder[self._path("clock")]
        clock.set_property("view", json.dumps(self.view, separators=(",", ":")))
        self._frame_messages()

    def _frame_messages(self) -> list[bytes]:
        """Record the current state's poses, overlays and clock; return the messages."""
        model, data, recorder = self.model, self.data, self.recorder
        mujoco.mj_forward(model, data)  # derived quantities of the current state only
        messages = []
        for body in self._moving_bodies:
            messages.append(
                recorder[self._path("bodies", body_name(model, body))].set_transform(
                    self._seen(data.xpos[body], data.xmat[body].reshape(3, 3))
                )
            )
        for overlay in self.system.overlays:
            path = self._path("overlays", overlay.name)
            if isinstance(overlay, Vector):
                vector = kinematics.vector_value(model, data, overlay) * overlay.scale_at(self.p)
                axes = data.xmat[self._frame].reshape(3, 3)
                matrix, length = arrow_pose(
                    self._seen(kinematics.anchor_position(model, data, overlay.at)), axes.T @ vector
                )
                matrix[:3, 2] *= length  # the arrow's length is its z-scale
                messages.append(recorder[path].set_transform(matrix))
            elif isinstance(overlay, Trail):
                trail = self._trails[overlay.name]
                trail.append(self._seen(data.site(overlay.site).xpos))
                if len(trail) >= 2 and self.frames % TRAIL_EVERY == 0:
                    messages.append(
                        _draw_trail(recorder, path, np.array(trail), self._colours[overlay.name])
                    )
            elif isinstance(overlay, Ghost):
                qpos = getattr(self.system, overlay.qpos)(self.p, np.array([data.time]))
                if qpos is None:
                    continue
                ghost = kinematics.poses(model, np.asarray(qpos, dtype=float))
                for body in self._moving_bodies:
                    messages.append(
                        recorder[f"{path}/{body_name(model, body)}"].set_transform(
                            self._seen(ghost.xpos[0, body], ghost.xmat[0, body])
                        )
                    )
            elif isinstance(overlay, InertiaEllipsoid):
                local, _ = kinematics.inertia_ellipsoid(model, overlay.body)
                body = model.body(overlay.body).id
                rotation = data.xmat[body].reshape(3, 3)
                messages.append(
                    recorder[path].set_transform(
                        self._seen(
                            data.xpos[body] + rotation @ local[:3, 3], rotation @ local[:3, :3]
                        )
                    )
                )
        messages.append(recorder[self._path("clock")].set_property("sim_time", float(data.time)))
        self.last_frame = (float(data.time), data.qpos.copy())
        return messages

    # ---- stepping ----------------------------------------------------------------------
    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="dynlab-live", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._paused.clear()
        if self._thread is not None:
            self._thread.join(5.0)

    def pause(self, timeout: float = 2.0) -> None:
        """Stop stepping after the frame being sent (returns once it was sent)."""
        self._idle.clear()
        self._paused.set()
        self._idle.wait(timeout)

    def resume(self) -> None:
        self._paused.clear()

    def _apply_controls(self) -> None:
        if self._controls is None:
            return
        if self._step < self._controls.shape[0]:
            mujoco.mj_setState(
                self.model, self.data, self._controls[self._step], self._control_spec
            )
        elif self._step == self._controls.shape[0]:
            mujoco.mj_setState(
                self.model, self.data, np.zeros(self._controls.shape[1]), self._control_spec
            )

    def _warned(self) -> str | None:
        for kind, entry in enumerate(self.data.warning):
            if entry.number > 0:
                return (
                    f"MuJoCo warning {mujoco.mjtWarning(kind).name} at t = "
                    f"{self.data.time:.4f} s: the live simulation stopped"
                )
        return None

    def _applied_forces(self) -> contextlib.AbstractContextManager:
        """The system's passive force (drag, central, Lorentz) for one frame's steps, as the
        engine installs it for its rollout (labs/engine/forces.py), or nothing."""
        if not has_passive_force(self.system):
            return contextlib.nullcontext()
        p = self.p
        return passive_forces(
            {id(self.model): lambda model, data: self.system.passive_force(model, data, p)}
        )

    def _run(self) -> None:
        dt = self.model.opt.timestep
        wall0, sim0 = time.monotonic(), float(self.data.time)
        while not self._stop.is_set():
            started = time.monotonic()
            if self._paused.is_set():
                self._idle.set()
                time.sleep(0.01)
                wall0, sim0 = time.monotonic(), float(self.data.time)
                continue
            target = sim0 + (time.monotonic() - wall0)
            if target - self.data.time > MAX_LAG:  # fell behind (a busy machine): skip ahead
                wall0, sim0 = time.monotonic(), float(self.data.time)
                target = sim0 + 1.0 / FRAME_RATE
            with self._applied_forces():
                while self.data.time + 0.5 * dt < target:
                    self._apply_controls()
                    mujoco.mj_step(self.model, self.data)
                    self._step += 1
            problem = self._warned()
            if problem is not None:
                self.error = problem
                return
            self.frames += 1
            self.publish(self._frame_messages())
            time.sleep(max(0.0, 1.0 / FRAME_RATE - (time.monotonic() - started)))
        self._idle.set()
