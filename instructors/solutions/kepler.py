"""Reference solution of the Kepler worksheet (labs/exercises/worksheets/kepler.py)."""

import math


def period(mu, semi_major_axis):
    return 2 * math.pi * math.sqrt(semi_major_axis**3 / mu)


def orbit_period(mu, radius, speed):
    energy = speed**2 / 2 - mu / radius
    semi_major_axis = -mu / (2 * energy)
    return 2 * math.pi * math.sqrt(semi_major_axis**3 / mu)


def perihelion(semi_major_axis, eccentricity):
    return semi_major_axis * (1 - eccentricity)


def aphelion(semi_major_axis, eccentricity):
    return semi_major_axis * (1 + eccentricity)
