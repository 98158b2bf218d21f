"""Reference solution of the vibration worksheet (labs/exercises/worksheets/vibration.py)."""

import math


def natural_frequency(stiffness, mass):
    return math.sqrt(stiffness / mass)


def damped_frequency(stiffness, mass, damping_constant):
    natural = math.sqrt(stiffness / mass)
    damping_ratio = damping_constant / (2 * math.sqrt(stiffness * mass))
    return natural * math.sqrt(1 - damping_ratio**2)


def log_decrement(damping_ratio):
    return 2 * math.pi * damping_ratio / math.sqrt(1 - damping_ratio**2)


def amplitude_ratio(frequency_ratio, damping_ratio):
    r, z = frequency_ratio, damping_ratio
    return 1 / math.sqrt((1 - r**2) ** 2 + (2 * z * r) ** 2)


def transmissibility(frequency_ratio, damping_ratio):
    r, z = frequency_ratio, damping_ratio
    return math.sqrt(1 + (2 * z * r) ** 2) / math.sqrt((1 - r**2) ** 2 + (2 * z * r) ** 2)
