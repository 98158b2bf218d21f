"""Reference solution of the inertia worksheet (labs/exercises/worksheets/inertia.py)."""

import math


def rod_moment_about_end(mass, length):
    return mass * length**2 / 12 + mass * (length / 2) ** 2


def composite_moment_z(box_mass, a, b, sphere_mass, radius, offset):
    centre = sphere_mass * offset / (box_mass + sphere_mass)
    box = box_mass * (a**2 + b**2) / 12 + box_mass * centre**2
    sphere = 0.4 * sphere_mass * radius**2 + sphere_mass * (offset - centre) ** 2
    return box + sphere


def box_product_xy(mass, a, b, angle):
    return mass * (a**2 - b**2) * math.sin(2 * angle) / 24


def principal_angle(moment_xx, moment_yy, product_xy):
    theta = 0.5 * math.atan2(2 * product_xy, moment_yy - moment_xx)

    # the root of least moment: I(theta) = I_xx cos^2 - 2 P sin cos + I_yy sin^2
    def moment(t):
        return (
            moment_xx * math.cos(t) ** 2
            - 2 * product_xy * math.sin(t) * math.cos(t)
            + moment_yy * math.sin(t) ** 2
        )

    if moment(theta + math.pi / 2) < moment(theta):
        theta += math.pi / 2
    if theta > math.pi / 2:
        theta -= math.pi
    elif theta <= -math.pi / 2:
        theta += math.pi
    return theta
