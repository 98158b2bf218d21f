"""Reference solution of the impacts worksheet."""

import math


def mujoco_restitution(zeta):
    if zeta < 1:
        return math.exp(-zeta / math.sqrt(1 - zeta**2) * (math.pi - 2 * math.asin(zeta)))
    if zeta == 1:
        return math.exp(-2)
    root = math.sqrt(zeta**2 - 1)
    return math.exp(-zeta / root * math.atanh(2 * zeta * root / (2 * zeta**2 - 1)))


def final_velocities(mass1, mass2, velocity1, velocity2, restitution):
    momentum = mass1 * velocity1 + mass2 * velocity2
    approach = velocity1 - velocity2
    total = mass1 + mass2
    return (
        (momentum - mass2 * restitution * approach) / total,
        (momentum + mass1 * restitution * approach) / total,
    )


def bounce_height(drop_height, restitution, bounce):
    return drop_height * restitution ** (2 * bounce)
