"""Reference solution of the charged-particle worksheet
(labs/exercises/worksheets/charged_particle.py)."""

import math


def cyclotron_radius(charge, mass, field, speed, angle_to_field):
    across = speed * math.sin(angle_to_field)
    return mass * across / (charge * field)


def cyclotron_period(charge, mass, field):
    return 2 * math.pi * mass / (charge * field)


def drift_speed(electric, field):
    return electric / field
