"""Reactions of the shaft on an unbalanced rotor spun up by a motor (Housner & Hudson 7.10).

Rotation about a fixed axis z (7.10). A rotor of mass m (kg) whose centre of mass lies
e (m) off the axis (statically unbalanced) needs from its shaft the force that gives the
centre of mass its acceleration: in the rotor's frame, with the offset along x,
F = m e (-w^2, alpha, 0) (N), the centripetal m e w^2 toward the axis and m e alpha
along the motion (w in rad/s, alpha in rad/s^2). A rotor whose centre of mass is on the
axis but whose inertia tensor about it has products J_xz, J_yz (kg m^2, the tensor's
elements; dynamically unbalanced) needs no force but a moment, M = dH/dt with
H = w (J_xz, J_yz, J_zz): M = alpha (J_xz, J_yz, J_zz) + w^2 (-J_yz, J_xz, 0) (N m) in the
rotor's frame. Two bearings b (m) apart carry that moment's radial part as a couple,
|M_r|/b (N) each, turning with the rotor; the static rotor's force is shared, F/2 each.

The motor spins the rotor up from rest toward w_f with the time constant tau (s):
w(t) = w_f (1 - exp(-t/tau)), alpha(t) = (w_f/tau) exp(-t/tau).
"""

from __future__ import annotations

import math

import numpy as np


def spin(final_rate: float, time_constant: float, t: np.ndarray) -> np.ndarray:
    """w(t) = w_f (1 - exp(-t/tau)) (rad/s); t (s)."""
    return final_rate * -np.expm1(-np.asarray(t, dtype=float) / time_constant)


def angular_acceleration(final_rate: float, time_constant: float, t: np.ndarray) -> np.ndarray:
    """alpha(t) = (w_f/tau) exp(-t/tau) (rad/s^2); t (s)."""
    return final_rate / time_constant * np.exp(-np.asarray(t, dtype=float) / time_constant)


def static_force(
    mass: float, offset: float, rate: np.ndarray, acceleration: np.ndarray
) -> np.ndarray:
    """F = m e (-w^2, alpha) (N), (n, 2): the shaft's force on a statically unbalanced
    rotor in its own frame, the centre of mass along +x (7.10)."""
    rate, acceleration = np.asarray(rate, dtype=float), np.asarray(acceleration, dtype=float)
    return mass * offset * np.column_stack([-(rate**2), acceleration])


def dynamic_moment(
    product_xz: float, product_yz: float, rate: np.ndarray, acceleration: np.ndarray
) -> np.ndarray:
    """M_r = alpha (J_xz, J_yz) + w^2 (-J_yz, J_xz) (N m), (n, 2): the radial moment the
    shaft exerts on a rotor with products of inertia J_xz, J_yz (kg m^2, tensor elements)
    about its centre of mass on the axis, in its own frame (7.10)."""
    rate, acceleration = np.asarray(rate, dtype=float), np.asarray(acceleration, dtype=float)
    return np.column_stack(
        [
            acceleration * product_xz - rate**2 * product_yz,
            acceleration * product_yz + rate**2 * product_xz,
        ]
    )


def steady_force(mass: float, offset: float, rate: float) -> float:
    """|F| = m e w^2 (N): the statically unbalanced rotor at a constant rate (7.10)."""
    return mass * offset * rate**2


def steady_couple(product_xz: float, product_yz: float, rate: float) -> float:
    """|M_r| = w^2 sqrt(J_xz^2 + J_yz^2) (N m): the dynamically unbalanced rotor at a
    constant rate (7.10)."""
    return rate**2 * math.hypot(product_xz, product_yz)


def bearing_reaction(couple: float, bearing_spacing: float) -> float:
    """|M_r|/b (N): each of two bearings b (m) apart carries the couple's force (7.10)."""
    return couple / bearing_spacing
