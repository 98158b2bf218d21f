"""Reference solution of the brachistochrone worksheet
(labs/exercises/worksheets/brachistochrone.py)."""

import math


def cycloid_time(a, g):
    return math.pi * math.sqrt(a / g)


def chute_time(a, g):
    length = a * math.sqrt(math.pi**2 + 4)
    acceleration = g * 2 * a / length
    return math.sqrt(2 * length / acceleration)


def tautochrone_time(a, g, start_fraction):
    return math.pi * math.sqrt(a / g)
