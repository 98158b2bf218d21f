"""Reference solution of the projectile worksheet (labs/exercises/worksheets/projectile.py)."""

import math


def range_free(speed, angle, g):
    return speed**2 * math.sin(2 * angle) / g


def flight_time_free(speed, angle, g):
    return 2 * speed * math.sin(angle) / g


def apex_free(speed, angle, g):
    return (speed * math.sin(angle)) ** 2 / (2 * g)


def apex_drag(speed, angle, g, drag, mass):
    rate = drag / mass
    climb = speed * math.sin(angle)
    return climb / rate - g / rate**2 * math.log(1 + rate * climb / g)


def horizontal_distance(speed, angle, drag, mass, time):
    rate = drag / mass
    return speed * math.cos(angle) / rate * (1 - math.exp(-rate * time))
