"""Helpers shared by the particle labs: gravity, a particle's mass, the drag laws."""

from __future__ import annotations

import mujoco
import numpy as np


def set_gravity(spec: mujoco.MjSpec, g: float) -> None:
    """Gravity g (m/s^2) along -z."""
    spec.option.gravity = [0.0, 0.0, -g]


def set_mass(spec: mujoco.MjSpec, body: str, mass: float) -> None:
    """The particle's mass (kg), through the spec so the compiler recomputes the model."""
    spec.body(body).mass = mass


def add_linear_drag(data: mujoco.MjData, dofs: slice, coefficient: float) -> None:
    """Linear drag F = -c v (c in N s/m) on Cartesian slide dofs ``dofs`` (qvel = v)."""
    data.qfrc_passive[dofs] -= coefficient * data.qvel[dofs]


def add_quadratic_drag(data: mujoco.MjData, dofs: slice, coefficient: float) -> None:
    """Quadratic drag F = -k |v| v (k in N s^2/m^2) on Cartesian slide dofs ``dofs``."""
    velocity = data.qvel[dofs]
    data.qfrc_passive[dofs] -= coefficient * float(np.sqrt(velocity @ velocity)) * velocity
