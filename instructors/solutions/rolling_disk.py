"""Reference solution of the rolling worksheet."""

import math


def incline_acceleration(g, alpha, inertia_ratio):
    return g * math.sin(alpha) / (1 + inertia_ratio)


def roll_start_time(v0, mu, g):
    return 2 * v0 / (7 * mu * g)


def rolling_speed(v0):
    return 5 * v0 / 7


def critical_spin(radius, g):
    return math.sqrt(g / (3 * radius))
