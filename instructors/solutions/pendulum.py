"""Reference solution of the pendulum worksheet (labs/exercises/worksheets/pendulum.py)."""

import math

from scipy.special import ellipk


def small_angle_period(length, g):
    return 2 * math.pi * math.sqrt(length / g)


def period(length, g, amplitude):
    k = math.sin(amplitude / 2)
    return 4 * math.sqrt(length / g) * ellipk(k * k)


def bar_period(bar_length, mass, pivot_offset, g):
    inertia_pivot = mass * bar_length**2 / 12 + mass * pivot_offset**2
    return 2 * math.pi * math.sqrt(inertia_pivot / (mass * g * pivot_offset))


def center_of_percussion(bar_length, pivot_offset):
    return (bar_length**2 / 12 + pivot_offset**2) / pivot_offset
