"""Reference solution of the gyrocompass worksheet."""

import math


def horizontal_period(spin_momentum, azimuth_inertia, earth_rate, latitude):
    return (
        2 * math.pi * math.sqrt(azimuth_inertia / (spin_momentum * earth_rate * math.cos(latitude)))
    )


def pendulous_period(spin_momentum, pendulous_moment, g, earth_rate, latitude):
    return (
        2
        * math.pi
        * math.sqrt(spin_momentum / (pendulous_moment * g * earth_rate * math.cos(latitude)))
    )
