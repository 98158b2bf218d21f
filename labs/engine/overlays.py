"""What a system asks its 3-D view to draw beside the bodies: pure declarations.

A system lists overlays in its ``overlays`` class attribute; the viewer (``labs/view``)
turns each into a named path of the meshcat scene (``/meshcat/<system>/overlays/<name>``),
so it can be switched off in the viewer's tree. Nothing here imports meshcat or runs a
simulation: every overlay is computed from the recorded trajectory (or, for a ghost, from
the system's closed form), never by stepping the physics.

* :class:`Trail`: the path a site traces over the run (the pendulum bob, a top's apex,
  a rolling disk's contact point).
* :class:`Vector`: an arrow drawn to scale at a site or body, from a 3-vector sensor or a
  quantity the viewer computes from the state (angular velocity, angular momentum,
  gravity torque).
* :class:`Ghost`: a translucent copy of the model posed by a closed-form qpos(t), the
  system method named by ``qpos`` (signature ``(p, t) -> (n, nq) array or None``).
* :class:`InertiaEllipsoid`: a body's ellipsoid of inertia (Housner & Hudson 7.7), from
  MuJoCo's compiled principal moments and axes, with its three principal axes drawn.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

#: what a :class:`Vector` shows
VectorKind = Literal["sensor", "angular_velocity", "angular_momentum", "gravity_torque"]

#: the material roles of models/common/materials.xml an overlay may be drawn in
ROLES = ("bob", "bob_secondary", "body", "body_secondary", "marker", "ball", "rod", "support")


@dataclass(frozen=True)
class Trail:
    """The path traced by site ``site`` over the whole run, drawn as a line.

    ``role`` names the colour (a material role of models/common/materials.xml).
    """

    site: str
    name: str
    role: str = "bob"
    description: str = ""


@dataclass(frozen=True)
class Vector:
    """An arrow at ``at`` (a site or body name) showing a 3-vector over time.

    ``kind``:

    * ``"sensor"``: the 3-dimensional MJCF sensor ``sensor``, in the world frame
      (framelinvel, frameangvel, subtreeangmom and the like), recorded with the run;
    * ``"angular_velocity"``: body ``body``'s angular velocity w (rad/s), world frame;
    * ``"angular_momentum"``: the angular momentum of body ``body``'s subtree about the
      point ``at``, H_P = H_G + (r_G - r_P) x m v_G (kg m^2/s), world frame;
    * ``"gravity_torque"``: the moment of gravity on that subtree about ``at``,
      (r_G - r_P) x m g (N m), world frame.

    ``scale`` converts the vector's unit into metres of arrow (m per unit), so that
    arrows are drawn to a stated scale: a number, or a function of the parameters
    ``(p) -> m per unit`` (e.g. a torque scaled by m g L); ``unit`` is shown with the name.
    """

    name: str
    at: str
    kind: VectorKind
    scale: float | Callable[[Any], float]
    body: str | None = None
    sensor: str | None = None
    unit: str = ""
    role: str = "marker"
    description: str = ""

    def __post_init__(self) -> None:
        if self.kind == "sensor" and not self.sensor:
            raise ValueError(f"vector {self.name!r}: kind 'sensor' needs sensor=")
        if self.kind != "sensor" and not self.body:
            raise ValueError(f"vector {self.name!r}: kind {self.kind!r} needs body=")
        if not callable(self.scale) and not self.scale > 0:
            raise ValueError(f"vector {self.name!r}: scale must be positive, got {self.scale}")

    def scale_at(self, p: Any) -> float:
        """Metres of arrow per unit of the vector, at parameters ``p``."""
        scale = float(self.scale(p)) if callable(self.scale) else float(self.scale)
        if not scale > 0:
            raise ValueError(f"vector {self.name!r}: scale must be positive, got {scale}")
        return scale


@dataclass(frozen=True)
class Ghost:
    """A translucent copy of the moving bodies, posed by the closed form.

    ``qpos`` names the system method ``(p, t) -> (n, nq) array or None`` that gives the
    generalized positions at the times ``t`` (the default hook is
    :meth:`~labs.engine.system.System.analytic_qpos`); ``opacity`` in (0, 1).
    """

    name: str
    qpos: str = "analytic_qpos"
    opacity: float = 0.35
    role: str | None = None
    description: str = ""


@dataclass(frozen=True)
class InertiaEllipsoid:
    """Body ``body``'s ellipsoid of inertia about its centre of mass, drawn with its
    principal axes, posed with the body.

    The ellipsoid x^T I x = const (7.7) has its semi-axes along the principal axes, in
    proportion to 1/sqrt(I_i): longest along the axis of least moment. The viewer reads
    MuJoCo's compiled ``body_ipos``, ``body_iquat`` and ``body_inertia`` (the model's own
    principal form) and scales the ellipsoid so that its longest semi-axis is the body's
    extent from its centre of mass (the largest of its geoms' distances plus bounding
    radii): the shape and the axes are the tensor's, the size is for the eye.
    ``opacity`` in (0, 1).
    """

    name: str
    body: str
    role: str = "marker"
    opacity: float = 0.35
    description: str = ""

    def __post_init__(self) -> None:
        if not 0 < self.opacity < 1:
            raise ValueError(f"ellipsoid {self.name!r}: opacity must be in (0, 1)")


Overlay = Trail | Vector | Ghost | InertiaEllipsoid


#: what a :class:`Plot` draws against time
PlotKind = Literal["joint", "speed", "tilt", "lean", "height", "time_history"]


@dataclass(frozen=True)
class Plot:
    """The quantity the 3-D view plots beside the scene against time, with a cursor.

    ``kind``:

    * ``"joint"``: the position of each hinge or slide joint in ``names`` (rad shown in
      degrees, m);
    * ``"speed"``: the speed |v| (m/s) of each body in ``names`` (its centre of mass);
    * ``"tilt"``: the angle (degrees) between each body's own z axis and the world's
      vertical (a top's tilt);
    * ``"lean"``: the angle (degrees) of each body's z axis out of the horizontal plane,
      asin(z_z) (a rolling disk's lean: 0 upright, its axle level);
    * ``"height"``: the height z (m) of each body's centre of mass;
    * ``"time_history"``: the curve of the system's ``time_history`` labelled ``names[0]``
      (simulated against the closed form at the same times).

    The simulated curve is measured from the recorded trajectory; where the system has a
    closed-form ``analytic_qpos``, the same quantity of the closed-form pose is drawn too.
    """

    kind: PlotKind
    names: tuple[str, ...]
    label: str

    def __post_init__(self) -> None:
        if not self.names:
            raise ValueError(f"plot {self.label!r}: names must not be empty")
