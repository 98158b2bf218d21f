"""What the page shows around the 3-D scene: playback speed, framing, legend, plot.

Everything here is computed from the recorded trajectory (and, for the plot's closed-form
curve, from the system's ``analytic_qpos`` or ``time_history``); nothing steps the physics.
The page's script reads the result from one JSON property (``view``) of the scene's clock
node, so a re-simulated run (the interactive page) brings its own framing, legend and plot.

* :func:`default_time_scale`: the playback speed that makes one loop of the run last at
  least :data:`MIN_LOOP_WALL` seconds of wall time (a 15 ms impact plays at x0.002).
* :func:`frame_points`: a few hundred points whose convex hull holds the moving bodies
  (each geom's bounding box at many instants), the trails, the arrows and the ghosts over
  the whole run; the page fits its camera to them at any aspect ratio.
* :func:`legend_entries`: one line per overlay, in the colour it is drawn in.
* :func:`plot_data`: the system's main quantity against time (:class:`Plot`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from labs.engine.overlays import Ghost, InertiaEllipsoid, Plot, Trail, Vector

#: a loop of the animation lasts at least this long in wall time (s) at the default speed
MIN_LOOP_WALL = 4.0
#: distinct colours for distinct overlays (none white, none the sky's blue, none grey)
PALETTE = (
    "#ff7f0e",  # orange
    "#d62fd0",  # magenta
    "#2ca02c",  # green
    "#d62728",  # red
    "#e8c31a",  # yellow
    "#7b3fe4",  # violet
    "#17becf",  # cyan
    "#8c564b",  # brown
)
#: instants of the run examined for the framing points
FRAME_INSTANTS = 80
#: directions along which the framing keeps the extreme points (a discrete convex hull)
FRAME_DIRECTIONS = 96
#: points of the plot's curves, at most
MAX_PLOT_POINTS = 600
_HINGE, _SLIDE, _BALL, _FREE = (
    int(mujoco.mjtJoint.mjJNT_HINGE),
    int(mujoco.mjtJoint.mjJNT_SLIDE),
    int(mujoco.mjtJoint.mjJNT_BALL),
    int(mujoco.mjtJoint.mjJNT_FREE),
)


def default_time_scale(duration: float, declared: float | None = None) -> float:
    """The default playback speed: ``declared`` if the system gives one, else the largest
    of 1, 0.5, 0.2, 0.1, 0.05, ... with ``duration / speed >= MIN_LOOP_WALL`` (true speed for
    runs of 4 s and more)."""
    if declared is not None:
        if not (declared > 0 and math.isfinite(declared)):
            raise ValueError(f"view_time_scale must be positive, got {declared}")
        return float(declared)
    if not duration > 0:
        return 1.0
    target = duration / MIN_LOOP_WALL
    if target >= 1.0:
        return 1.0
    exponent = math.floor(math.log10(target))
    for mantissa in (5.0, 2.0, 1.0):
        value = float(f"{mantissa * 10.0**exponent:.12g}")
        if value <= target * (1 + 1e-12):
            return value
    return float(f"{10.0 ** (exponent - 1) * 5:.12g}")  # pragma: no cover - unreachable


def speed_text(scale: float) -> str:
    """ "true speed", "x0.01 slow motion" or "x2 fast motion"."""
    if abs(scale - 1.0) < 1e-12:
        return "true speed"
    return f"x{scale:.3g} {'slow' if scale < 1 else 'fast'} motion"


def hex_colour(index: int) -> str:
    return PALETTE[index % len(PALETTE)]


def rgba_of_hex(colour: str, alpha: float = 1.0) -> np.ndarray:
    value = int(colour.lstrip("#"), 16)
    return np.array(
        [(value >> 16) / 255.0, ((value >> 8) & 255) / 255.0, (value & 255) / 255.0, alpha]
    )


# ---- framing ----------------------------------------------------------------------------


def geom_box_corners(
    model: mujoco.MjModel, geoms: list[int], geom_xpos: np.ndarray, geom_xmat: np.ndarray
) -> np.ndarray:
    """The corners of each geom's bounding box (MuJoCo's ``geom_aabb``, in the geom frame)
    in the world at each instant: (n instants x len(geoms) x 8, 3)."""
    if not geoms or geom_xpos.shape[0] == 0:
        return np.zeros((0, 3))
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    aabb = model.geom_aabb[geoms]  # (m, 6): centre, half sizes
    local = aabb[:, None, :3] + signs[None] * aabb[:, None, 3:]  # (m, 8, 3)
    xpos = geom_xpos[:, geoms]  # (n, m, 3)
    xmat = geom_xmat[:, geoms]  # (n, m, 3, 3)
    world = xpos[:, :, None, :] + np.einsum("nmij,mkj->nmki", xmat, local)
    return world.reshape(-1, 3)


def _directions(count: int) -> np.ndarray:
    """``count`` directions spread over the sphere (a Fibonacci lattice) and the six axes."""
    k = np.arange(count) + 0.5
    z = 1 - 2 * k / count
    phi = math.pi * (3 - math.sqrt(5)) * k
    r = np.sqrt(1 - z**2)
    lattice = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    return np.vstack([lattice, np.eye(3), -np.eye(3)])


def extreme_points(points: np.ndarray, count: int = FRAME_DIRECTIONS) -> np.ndarray:
    """The points of ``points`` (n, 3) that are farthest along each of ``count`` directions
    (both senses): vertices of its convex hull, at most 2 (count + 6) of them."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    if points.shape[0] <= 8:
        return points
    projections = points @ _directions(count).T
    chosen = np.unique(np.concatenate([projections.argmax(axis=0), projections.argmin(axis=0)]))
    return points[chosen]


def frame_points(point_sets: list[np.ndarray]) -> list[list[float]]:
    """The framing points of the page (see the module docstring), rounded to float32."""
    sets = [np.asarray(s, dtype=float).reshape(-1, 3) for s in point_sets if np.size(s)]
    if not sets:
        return []
    hull = extreme_points(np.vstack(sets))
    return [[float(np.float32(v)) for v in point] for point in hull]


def instants(count: int, limit: int = FRAME_INSTANTS) -> np.ndarray:
    """At most ``limit`` indices spread over 0..count-1, first and last included."""
    if count <= limit:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, limit).round().astype(int))


# ---- legend -----------------------------------------------------------------------------


@dataclass(frozen=True)
class LegendEntry:
    name: str
    kind: str  # "trail", "arrow", "ghost", "ellipsoid"
    colour: str
    text: str
    path: str

    def to_json(self) -> dict[str, str]:
        return {
            "name": self.name,
            "kind": self.kind,
            "colour": self.colour,
            "text": self.text,
            "path": self.path,
        }


def _readable(name: str) -> str:
    return name.replace("_", " ")


def arrow_scale_text(scale: float, unit: str) -> str:
    """ "1 cm = 0.2 m/s": the arrow's scale (metres of arrow per unit) as a reading."""
    per_cm = 0.01 / scale
    return f"1 cm = {per_cm:.3g} {unit}".rstrip()


def legend_text(overlay: Any, scale: float | None = None) -> tuple[str, str]:
    """(kind, text) of an overlay's legend line."""
    what = overlay.description or _readable(overlay.name)
    if isinstance(overlay, Trail):
        return "trail", f"trail: {what}"
    if isinstance(overlay, Ghost):
        return "ghost", f"ghost: {what}"
    if isinstance(overlay, InertiaEllipsoid):
        return "ellipsoid", f"ellipsoid: {what}"
    if isinstance(overlay, Vector):
        name = _readable(overlay.name)
        head = name if not overlay.description else f"{name}, {overlay.description}"
        unit = f" [{overlay.unit}]" if overlay.unit else ""
        # a unit-less arrow is a direction (north): its length reads nothing
        reading = f", {arrow_scale_text(scale, overlay.unit)}" if scale and overlay.unit else ""
        return "arrow", f"arrow: {head}{unit}{reading}"
    raise TypeError(f"unknown overlay {overlay!r}")


# ---- the plot ---------------------------------------------------------------------------


def _thin(count: int) -> np.ndarray:
    return instants(count, MAX_PLOT_POINTS)


def _joint_column(model: mujoco.MjModel, name: str) -> tuple[int, str, float]:
    """(qpos address, unit shown, factor to it) of a hinge or slide joint."""
    joint = model.joint(name)
    kind = int(joint.type[0]) if np.ndim(joint.type) else int(joint.type)
    adr = int(joint.qposadr[0]) if np.ndim(joint.qposadr) else int(joint.qposadr)
    if kind == _HINGE:
        return adr, "deg", 180.0 / math.pi
    if kind == _SLIDE:
        return adr, "m", 1.0
    raise ValueError(f"joint {name!r} is neither a hinge nor a slide: a plot cannot show it")


def default_plot(model: mujoco.MjModel) -> Plot | None:
    """The first hinge or slide joint's position, else the first ball joint's body's tilt
    (a top, a spherical pendulum), else the first free body's height."""
    for j in range(model.njnt):
        if int(model.jnt_type[j]) in (_HINGE, _SLIDE):
            name = model.joint(j).name
            if name:
                unit = "angle" if int(model.jnt_type[j]) == _HINGE else "position"
                return Plot("joint", (name,), f"{_readable(name)} {unit}")
    for j in range(model.njnt):
        if int(model.jnt_type[j]) == _BALL:
            body = model.body(int(model.jnt_bodyid[j])).name
            if body:
                return Plot("tilt", (body,), f"tilt of the {_readable(body)}")
    for j in range(model.njnt):
        if int(model.jnt_type[j]) == _FREE:
            body = model.body(int(model.jnt_bodyid[j])).name
            if body:
                return Plot("height", (body,), f"height of the {_readable(body)}")
    return None


def _body_values(
    model: mujoco.MjModel, kind: str, body: int, qpos: np.ndarray, qvel: np.ndarray | None
) -> np.ndarray:
    data = mujoco.MjData(model)
    out = np.empty(qpos.shape[0])
    for k in range(qpos.shape[0]):
        data.qpos[:] = qpos[k]
        if kind == "speed":
            data.qvel[:] = qvel[k]
            mujoco.mj_forward(model, data)
            mujoco.mj_subtreeVel(model, data)
            out[k] = float(np.linalg.norm(data.subtree_linvel[body]))
            continue
        mujoco.mj_kinematics(model, data)
        axis = data.xmat[body].reshape(3, 3)[:, 2]
        if kind == "tilt":
            out[k] = math.degrees(math.acos(min(1.0, max(-1.0, float(axis[2])))))
        elif kind == "lean":
            out[k] = math.degrees(math.asin(min(1.0, max(-1.0, float(axis[2])))))
        else:  # height of the centre of mass
            out[k] = float(data.xipos[body][2])
    return out


_UNITS = {"speed": "m/s", "tilt": "deg", "lean": "deg", "height": "m"}


def plot_data(
    system: Any, trajectories: list[Any], case: int, p: Any, samples: np.ndarray
) -> dict[str, Any] | None:
    """``{"label", "unit", "time": [...], "series": [{"name", "values", "colour",
    "dashed"}]}`` of the system's :class:`Plot` (or its default), at the keyframe samples
    ``samples`` of trajectory ``case`` (thinned to :data:`MAX_PLOT_POINTS`); None if the
    system has nothing to plot."""
    traj = trajectories[case]
    model = traj.model
    plot = system.view_plot
    if plot is None:
        history = system.time_history(trajectories, p)
        if history:
            plot = Plot("time_history", (next(iter(history)),), next(iter(history)))
        else:
            plot = default_plot(model)
    if plot is None:
        return None
    if plot.kind == "time_history":
        history = system.time_history(trajectories, p) or {}
        if plot.names[0] not in history:
            raise ValueError(
                f"{system.name}.view_plot: time_history has no curve {plot.names[0]!r}; "
                f"it has {', '.join(history) or 'none'}"
            )
        curve = history[plot.names[0]]
        time = np.asarray(curve["time"], dtype=float)
        keep = _thin(time.size)
        series = [("simulated", np.asarray(curve["simulated"], dtype=float)[keep], False)]
        if curve.get("predicted") is not None:
            series.append(("closed form", np.asarray(curve["predicted"], dtype=float)[keep], True))
        return _document(plot.label, str(curve.get("unit", "")), time[keep], series)
    keep = samples[_thin(samples.size)]
    time = traj.time[keep]
    predicted_qpos = _closed_form_qpos(system, p, time, model.nq)
    series: list[tuple[str, np.ndarray, bool]] = []
    unit = _UNITS.get(plot.kind, "")
    names = [n for n in plot.names if _has(model, plot.kind, n)]
    if not names:
        raise ValueError(f"{system.name}.view_plot: the model has none of {', '.join(plot.names)}")
    for name in names:
        tag = f" ({_readable(name)})" if len(names) > 1 else ""
        if plot.kind == "joint":
            adr, unit, factor = _joint_column(model, name)
            series.append((f"simulated{tag}", traj.qpos[keep, adr] * factor, False))
            if predicted_qpos is not None:
                series.append((f"closed form{tag}", predicted_qpos[:, adr] * factor, True))
            continue
        body = model.body(name).id
        values = _body_values(model, plot.kind, body, traj.qpos[keep], traj.qvel[keep])
        series.append((f"simulated{tag}", values, False))
        if predicted_qpos is not None and plot.kind != "speed":
            values = _body_values(model, plot.kind, body, predicted_qpos, None)
            series.append((f"closed form{tag}", values, True))
    return _document(plot.label, unit, time, series)


def _has(model: mujoco.MjModel, kind: str, name: str) -> bool:
    """True if the model has the joint (``kind`` "joint") or body ``name``: a declaration
    may name more than a parameter point has (the cradle's balls 1 to 9)."""
    try:
        model.joint(name) if kind == "joint" else model.body(name)
    except KeyError:
        return False
    return True


def _closed_form_qpos(system: Any, p: Any, time: np.ndarray, nq: int) -> np.ndarray | None:
    qpos = system.analytic_qpos(p, time)
    if qpos is None:
        return None
    qpos = np.asarray(qpos, dtype=float)
    return qpos if qpos.shape == (time.size, nq) and np.all(np.isfinite(qpos)) else None


_SERIES_COLOURS = ("#1f4e9c", "#d62728", "#2ca02c", "#ff7f0e", "#7b3fe4", "#8c564b")


def _document(
    label: str, unit: str, time: np.ndarray, series: list[tuple[str, np.ndarray, bool]]
) -> dict[str, Any]:
    def numbers(values: np.ndarray) -> list[float | None]:
        return [float(f"{v:.6g}") if math.isfinite(v) else None for v in values]

    return {
        "label": label,
        "unit": unit,
        "time": numbers(np.asarray(time, dtype=float)),
        "series": [
            {
                "name": name,
                "values": numbers(np.asarray(values, dtype=float)),
                "colour": _SERIES_COLOURS[i % len(_SERIES_COLOURS)],
                "dashed": dashed,
            }
            for i, (name, values, dashed) in enumerate(series)
        ],
    }
