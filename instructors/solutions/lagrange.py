"""Reference solution of the Lagrange worksheet (labs/exercises/worksheets/lagrange.py)."""

import math


def hoop_equilibrium(radius, g, spin):
    if spin**2 * radius <= g:
        return 0.0
    return math.acos(g / (spin**2 * radius))


def hoop_frequency(radius, g, spin):
    if spin**2 * radius < g:
        return math.sqrt(g / radius - spin**2)
    return spin * math.sin(math.acos(g / (spin**2 * radius)))


def mode_frequencies(length, mass, g, spring_stiffness, spring_height):
    in_phase = math.sqrt(g / length)
    opposed = math.sqrt(g / length + 2 * spring_stiffness * spring_height**2 / (mass * length**2))
    return in_phase, opposed


def beat_period(length, mass, g, spring_stiffness, spring_height):
    in_phase, opposed = mode_frequencies(length, mass, g, spring_stiffness, spring_height)
    return 2 * math.pi / (opposed - in_phase)
