"""Reference solution of the tops worksheet."""

import math


def steady_precession_rates(inertia_transverse_cm, inertia_axial, mass, g, arm, tilt, spin):
    inertia = inertia_transverse_cm + mass * arm**2  # about the pivot
    h = inertia_axial * spin
    c = math.cos(tilt)
    root = math.sqrt(h * h - 4 * inertia * c * mass * g * arm)
    slow = 2 * mass * g * arm / (h + root)  # the small root without cancellation
    fast = (h + root) / (2 * inertia * c)
    return slow, fast


def sleeping_threshold_spin(inertia_transverse_cm, inertia_axial, mass, g, arm):
    inertia = inertia_transverse_cm + mass * arm**2
    return math.sqrt(4 * inertia * mass * g * arm) / inertia_axial


def gyroscopic_precession(inertia_axial, mass, g, arm, spin):
    return mass * g * arm / (inertia_axial * spin)
