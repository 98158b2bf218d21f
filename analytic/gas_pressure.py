"""Gas pressure from the molecules' impacts on a wall: the book's and a soft wall's.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.6 (the pressure of a gas as the rate
of momentum its particles deliver to the walls). SI units: particle mass m (kg), velocity
components (m/s), the box's inner side L (m), the particles' radius r (m), the contact
time t_c (s), pressure (Pa = N/m^2).

The book's ideal gas. N point particles of mass m in a cube of side L, volume V = L^3,
that do not collide with one another. A particle of x-speed |v_x| hits the wall x = L
every 2 L/|v_x| and gives it 2 m |v_x| each time: its mean force is m v_x^2/L, and with
<v_x^2> = <v^2>/3 (isotropy) the pressure is p = N m <v^2>/(3 V).

A soft wall. MuJoCo's frictionless undamped contact is a linear spring of stiffness
k = (pi/t_c)^2 per unit mass along the wall's normal: a particle that touches it swings
half an oscillation of rate sqrt(k) and leaves with -v_x after t_c = pi/sqrt(k), the same
at every speed. Its centre travels L - 2 r between touches (a sphere of radius r touches
at r from the wall), so its period between hits on one wall is
T = 2 (L - 2 r)/|v_x| + 2 t_c and its mean force on that wall

    F = 2 m |v_x|/T = m v_x^2/((L - 2 r) + t_c |v_x|),

below the book's m v_x^2/L when t_c |v_x| > 2 r: the time each particle spends in the
walls is time it does not travel. The soft wall's pressure is the sum of F over the
particles over the wall's area L^2 (exact per particle, no isotropy assumed).
"""

from __future__ import annotations

import numpy as np


def book_pressure(count: int, mass: float, mean_square_speed: float, volume: float) -> float:
    """p = N m <v^2>/(3 V)  [Pa], the book's ideal gas (4.6)."""
    return float(count * mass * mean_square_speed / (3 * volume))


def soft_wall_period(
    speed_x: np.ndarray, side: float, radius: float, contact_time: float
) -> np.ndarray:
    """T = 2 (L - 2 r)/|v_x| + 2 t_c  [s] between a particle's hits on one wall (4.6)."""
    speed = np.abs(np.asarray(speed_x, dtype=float))
    return 2 * (side - 2 * radius) / speed + 2 * contact_time


def soft_wall_forces(
    mass: float, speed_x: np.ndarray, side: float, radius: float, contact_time: float
) -> np.ndarray:
    """Each particle's mean force on one wall, m v_x^2/((L - 2 r) + t_c |v_x|)  [N] (4.6)."""
    speed = np.abs(np.asarray(speed_x, dtype=float))
    return 2 * mass * speed / soft_wall_period(speed, side, radius, contact_time)


def soft_wall_pressure(
    mass: float, speed_x: np.ndarray, side: float, radius: float, contact_time: float
) -> float:
    """The soft wall's pressure, sum of the particles' mean forces over L^2  [Pa] (4.6)."""
    forces = soft_wall_forces(mass, speed_x, side, radius, contact_time)
    return float(forces.sum() / side**2)
