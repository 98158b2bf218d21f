"""What the rolling labs share: the helpers, parameter bases and tolerances that more
than one of the family's systems (or its tests) use."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import rolling as theory
from labs.engine import marks
from labs.engine.errors import InputError

if TYPE_CHECKING:
    import mujoco

#: solimp written in the model files (MuJoCo's default), used by the closed forms
SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)


#: critical damping of the contact (solref's second number)
DAMPRATIO = 1.0


#: impratio of the models (option impratio): friction rows 10x stiffer than normal ones
IMPRATIO = 10.0


#: steps per contact time constant: MuJoCo resolves a soft contact of time constant tc
#: at steps up to tc/2 (refsafe clamps tc to 2 dt beyond it); 20 steps keep the discrete
#: contact dynamics (a damped oscillator of rate 1/tc) accurate to well below the gaps
#: measured here
STEPS_PER_TIMECONST = 20


#: the largest timestep at which the contact closed forms hold, in time constants:
#: beyond tc/2 MuJoCo (refsafe) silently replaces tc by 2 dt, a softer contact than asked
MAX_STEP_FRACTION = 0.5


def contact_accuracy_note(steps: int) -> str:
    """The sentence each rolling lab's notes end with: what sets its accuracy."""
    return (
        " Contact accuracy: the step is $t_c/"
        f"{steps}$ (at most $t_c/2$ is accepted, beyond which MuJoCo replaces $t_c$ by "
        "$2\\,dt$); the lab's accuracy against the textbook is set by the contact time "
        "constant $t_c$, not by the step: dynlab show states the soft contact's closed-form gap "
        "to the rigid contact at the defaults (it shrinks as $t_c^2$, the convergence "
        "study), and --accuracy does not apply."
    )


#: largest penetration over radius the labs accept: beyond it the soft contact is no
#: longer a small correction to the textbook's rigid one
MAX_PENETRATION_RATIO = 0.01


def _penetration(load_per_mass: float, timeconst: float) -> float:
    """Steady penetration of a contact with this model's solref/solimp (closed form)."""
    return theory.contact_penetration(load_per_mass, timeconst, DAMPRATIO, *SOLIMP)


def _set_contact(
    spec: mujoco.MjSpec, geoms: tuple[str, ...], timeconst: float, friction: float
) -> None:
    """solref and friction on every geom of the pair (both, so nothing is averaged)."""
    for name in geoms:
        geom = spec.geom(name)
        geom.solref = [timeconst, DAMPRATIO]
        geom.friction = [friction, 0.0, 0.0]


def _check_step(trajectory_timestep: float, timeconst: float) -> None:
    """Refuse a run whose step does not resolve the contact (the closed forms fail)."""
    if trajectory_timestep > MAX_STEP_FRACTION * timeconst:
        raise InputError(
            f"timestep {trajectory_timestep:g} s does not resolve the contact: "
            f"contact_timeconst = {timeconst:g} s needs a step of at most "
            f"{MAX_STEP_FRACTION * timeconst:g} s (MuJoCo would replace the time constant "
            "by 2 dt and the contact closed forms would no longer apply)"
        )


def _quat(rotation: np.ndarray) -> np.ndarray:
    import mujoco

    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rotation.flatten())
    return quat


#: half-thickness b of the ellipsoid rim (models/rolling/disk.xml)
RIM_HALF_THICKNESS = 0.002


#: the disk is the dearest model per step (RK4): 10 steps per contact time constant gave
#: the same wobble frequency as 20 to 1e-8 and the same circle to 1e-7 (measured)
DISK_STEPS_PER_TIMECONST = 10


def _edit_disk(spec: mujoco.MjSpec, p: Any) -> None:
    """Gravity, contact and the thin disk's inertia (explicit: the ellipsoid is only the
    contact shape), C = m a^2/2 on the axis (body z), A = m a^2/4 on diameters (7.4)."""
    spec.option.gravity = [0.0, 0.0, -p.g]
    _set_contact(spec, ("floor", "disk"), p.contact_timeconst, p.mu)
    spec.geom("disk").size = [p.radius, p.radius, RIM_HALF_THICKNESS]
    marks.fit_spoke(spec, "disk_spoke", p.radius, RIM_HALF_THICKNESS)
    body = spec.body("disk")
    axial, diametral = theory.thin_disk_inertia(p.mass, p.radius)
    body.mass = p.mass
    body.inertia = [diametral, diametral, axial]


def _disk_pose(
    radius: float, tilt: float, depth: float, centre_x: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Centre position and orientation of a disk leaning by ``tilt`` toward -x while it
    rolls along +y; body axes (t, u, n): t = y forward, u up the disk, n its axis."""
    sin, cos = math.sin(tilt), math.cos(tilt)
    forward = np.array([0.0, 1.0, 0.0])
    up = np.array([-sin, 0.0, cos])
    axis = np.array([cos, 0.0, sin])
    rotation = np.stack([forward, up, axis], axis=1)
    height = math.hypot(radius * cos, RIM_HALF_THICKNESS * sin) - depth
    return np.array([centre_x, 0.0, height]), rotation
