"""Reference solution of the bar waves worksheet (labs/exercises/worksheets/bar_waves.py)."""

import math


def wave_speed(youngs_modulus, density):
    return math.sqrt(youngs_modulus / density)


def natural_frequency(youngs_modulus, density, length, mode):
    return (2 * mode - 1) * math.pi * math.sqrt(youngs_modulus / density) / (2 * length)


def contact_time(youngs_modulus, density, length):
    return 2 * length / math.sqrt(youngs_modulus / density)
