"""Helpers shared by the particle labs: gravity, a particle's mass, the drag laws.

The drag helpers run inside MuJoCo's ``mjcb_passive`` callback, four times a step, so they
are written for a few scalar dofs: the velocities read once as Python floats and the forces
added element by element. Measured on this project's 2-core machine under load, for two
dofs: 6.8 us a call this way, 21 us with numpy slice arithmetic on ``data`` (each
temporary array costs more than the arithmetic).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import mujoco


def set_gravity(spec: mujoco.MjSpec, g: float) -> None:
    """Gravity g (m/s^2) along -z."""
    spec.option.gravity = [0.0, 0.0, -g]


def set_mass(spec: mujoco.MjSpec, body: str, mass: float) -> None:
    """The particle's mass (kg), through the spec so the compiler recomputes the model."""
    spec.body(body).mass = mass


def add_linear_drag(data: mujoco.MjData, dofs: range, coefficient: float) -> None:
    """Linear drag F = -c v (c in N s/m) on Cartesian slide dofs ``dofs`` (qvel = v)."""
    velocity = data.qvel.tolist()
    force = data.qfrc_passive
    for i in dofs:
        force[i] -= coefficient * velocity[i]


def add_quadratic_drag(data: mujoco.MjData, dofs: range, coefficient: float) -> None:
    """Quadratic drag F = -k |v| v (k in N s^2/m^2) on Cartesian slide dofs ``dofs``."""
    velocity = data.qvel.tolist()
    speed = math.sqrt(sum(velocity[i] ** 2 for i in dofs))
    force = data.qfrc_passive
    for i in dofs:
        force[i] -= coefficient * speed * velocity[i]


def add_inverse_square(model: mujoco.MjModel, data: mujoco.MjData, mu: float) -> None:
    """The attraction -mu m r/r^3 toward the origin (mu in m^3/s^2) on a particle whose
    first two dofs are slides along x and y, m its body's mass (body 1)."""
    x, y = data.qpos.tolist()[:2]
    pull = float(model.body_mass[1]) * mu / (x * x + y * y) ** 1.5
    force = data.qfrc_passive
    force[0] -= pull * x
    force[1] -= pull * y
