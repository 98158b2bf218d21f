"""Moments and products of inertia, parallel and rotated axes, principal axes.

Housner & Hudson 7.3-7.7. Every moment is in kg m^2 about axes through the body's centre
of mass unless a function says otherwise; masses in kg, lengths in m, densities in
kg/m^3 (a shell's in kg/m^2). Tensors are the 3x3 inertia matrices
I = [[Ixx, -Pxy, -Pxz], ...] with the products of inertia P_xy = integral of x y dm (7.4).
"""

from __future__ import annotations

import math

import numpy as np


def sphere_mass(density: float, radius: float) -> float:
    """m = rho (4/3) pi r^3 (kg) of a solid sphere."""
    return density * 4.0 / 3.0 * math.pi * radius**3


def solid_sphere_moment(mass: float, radius: float) -> float:
    """I = (2/5) m r^2 about any diameter of a solid sphere (7.3)."""
    return 0.4 * mass * radius**2


def shell_mass(surface_density: float, radius: float) -> float:
    """m = sigma 4 pi r^2 (kg) of a thin spherical shell, sigma in kg/m^2."""
    return surface_density * 4.0 * math.pi * radius**2


def shell_sphere_moment(mass: float, radius: float) -> float:
    """I = (2/3) m r^2 about any diameter of a thin spherical shell (7.3)."""
    return 2.0 / 3.0 * mass * radius**2


def box_mass(density: float, a: float, b: float, c: float) -> float:
    """m = rho a b c (kg) of a box with full edge lengths a, b, c along x, y, z."""
    return density * a * b * c


def box_moments(mass: float, a: float, b: float, c: float) -> tuple[float, float, float]:
    """(m (b^2 + c^2)/12, m (a^2 + c^2)/12, m (a^2 + b^2)/12) about the box's axes (7.3)."""
    return (
        mass * (b * b + c * c) / 12.0,
        mass * (a * a + c * c) / 12.0,
        mass * (a * a + b * b) / 12.0,
    )


def cylinder_mass(density: float, radius: float, length: float) -> float:
    """m = rho pi r^2 L (kg) of a solid circular cylinder."""
    return density * math.pi * radius**2 * length


def cylinder_moments(mass: float, radius: float, length: float) -> tuple[float, float]:
    """(m r^2/2 about the axis, m (3 r^2 + L^2)/12 about a diameter through the centre)."""
    return 0.5 * mass * radius**2, mass * (3.0 * radius**2 + length**2) / 12.0


def thin_rod_moment(mass: float, length: float) -> float:
    """I = m L^2/12 of a thin rod about a perpendicular axis through its centre (7.3)."""
    return mass * length**2 / 12.0


def thin_disk_diameter_moment(mass: float, radius: float) -> float:
    """I = m r^2/4 of a thin disk about a diameter (7.3; the axial moment is m r^2/2)."""
    return 0.25 * mass * radius**2


def cone_mass(density: float, radius: float, height: float) -> float:
    """m = rho pi r^2 h/3 (kg) of a solid right circular cone."""
    return density * math.pi * radius**2 * height / 3.0


def cone_moments(mass: float, radius: float, height: float) -> tuple[float, float]:
    """(3 m r^2/10 about the axis, 3 m r^2/20 + 3 m h^2/80 about a transverse axis through
    the centre of mass, which lies h/4 above the base) of a solid right circular cone."""
    return 0.3 * mass * radius**2, 0.15 * mass * radius**2 + 0.0375 * mass * height**2


def pyramid_mass(density: float, radius: float, height: float, facets: int) -> float:
    """m = rho A h/3 of a right pyramid on a regular n-gon of circumradius r, whose area is
    A = (n/2) r^2 sin(2 pi/n): the mesh of a cone with n side facets."""
    area = 0.5 * facets * radius**2 * math.sin(2.0 * math.pi / facets)
    return density * area * height / 3.0


def pyramid_moments(mass: float, radius: float, height: float, facets: int) -> tuple[float, float]:
    """The cone's moments with r^2 replaced by f r^2, f = (1 + 2 cos^2(pi/n))/3.

    A regular n-gon (n >= 3) of circumradius r has the polar radius of gyration squared
    r^2 (1 + 2 cos^2(pi/n))/6 against the disk's r^2/2, and, like the disk, equal moments
    about every in-plane axis; each slice of the pyramid is such an n-gon, so the cone's
    r^2 terms scale by f and its h^2 term is unchanged. The relative gap of the axial
    moment at equal mass, 1 - f = (2/3) sin^2(pi/n), falls as 1/n^2.
    """
    f = (1.0 + 2.0 * math.cos(math.pi / facets) ** 2) / 3.0
    return 0.3 * mass * f * radius**2, 0.15 * mass * f * radius**2 + 0.0375 * mass * height**2


def polygon_pyramid(
    density: float, base: np.ndarray, height: float
) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, centre of mass, tensor about it) of a pyramid whose base is the polygon
    ``base`` (an (n, 2) array of its vertices (x_k, y_k) in z = 0, counter-clockwise) and
    whose apex (0, 0, h) stands over the origin: a mesh cone's exact mass properties from
    its vertices as stored (7.3-7.4).

    The slice at height z is the base scaled by s = 1 - z/h about the origin, so every
    volume integral is a moment of the base's area times an integral over s:
    m = rho A h/3, x_c = 3 S_x/(4 A), z_c = h/4, integral x^2 dm = rho J_xx h/5, and about
    the centre of mass C_zz = rho A h^3/80, C_xz = -rho S_x h^2/80. The base's moments are
    Green's theorem over its edges, c_k = x_k y_(k+1) - x_(k+1) y_k (twice the area of
    the triangle the origin makes with edge k): A = sum c_k/2, S_x = sum c_k (x_k + x_(k+1))/6,
    J_xx = sum c_k (x_k^2 + x_k x_(k+1) + x_(k+1)^2)/12, J_xy = sum c_k (2 x_k y_k
    + x_k y_(k+1) + x_(k+1) y_k + 2 x_(k+1) y_(k+1))/24. The tensor is tr(C) E - C, C the
    second moments about the centre of mass. Each c_k > 0 for a convex base around the
    origin, so the sums add terms of one sign: a few ulps of round-off, flat in n (float32
    vertices, as MuJoCo stores a mesh's, multiply exactly in double precision).
    """
    x, y = np.asarray(base, dtype=float).T
    x_next, y_next = np.roll(x, -1), np.roll(y, -1)
    cross = x * y_next - x_next * y
    area = cross.sum() / 2
    first_x = (cross * (x + x_next)).sum() / 6
    first_y = (cross * (y + y_next)).sum() / 6
    second_xx = (cross * (x * x + x * x_next + x_next * x_next)).sum() / 12
    second_yy = (cross * (y * y + y * y_next + y_next * y_next)).sum() / 12
    second_xy = (cross * (2 * x * y + x * y_next + x_next * y + 2 * x_next * y_next)).sum() / 24
    volume = area * height / 3
    centre = np.array([0.75 * first_x / area, 0.75 * first_y / area, height / 4])
    covariance = np.empty((3, 3))
    covariance[0, 0] = second_xx * height / 5 - volume * centre[0] ** 2
    covariance[1, 1] = second_yy * height / 5 - volume * centre[1] ** 2
    covariance[0, 1] = covariance[1, 0] = second_xy * height / 5 - volume * centre[0] * centre[1]
    covariance[0, 2] = covariance[2, 0] = -first_x * height**2 / 80
    covariance[1, 2] = covariance[2, 1] = -first_y * height**2 / 80
    covariance[2, 2] = area * height**3 / 80
    tensor = np.trace(covariance) * np.eye(3) - covariance
    return density * volume, centre, density * tensor


def rotation_z(angle: float) -> np.ndarray:
    """The rotation matrix by ``angle`` (rad) about z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotated(tensor: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """R I R^T: the tensor of a body turned by R, in the fixed axes (7.5)."""
    return rotation @ tensor @ rotation.T


def parallel_axis(tensor: np.ndarray, mass: float, offset: np.ndarray) -> np.ndarray:
    """I + m (|d|^2 E - d d^T): the tensor about a point at -d from the centre of mass
    (the parallel-axis theorem for moments and products, 7.4)."""
    d = np.asarray(offset, dtype=float)
    return tensor + mass * (float(d @ d) * np.eye(3) - np.outer(d, d))


def composite(
    parts: list[tuple[float, np.ndarray, np.ndarray]],
) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, centre of mass, tensor about it) of parts (m_i, centre c_i, tensor about c_i)."""
    mass = sum(m for m, _, _ in parts)
    centre = sum(m * np.asarray(c, dtype=float) for m, c, _ in parts) / mass
    tensor = sum(parallel_axis(t, m, np.asarray(c) - centre) for m, c, t in parts)
    return mass, centre, tensor


def principal_axes(tensor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(principal moments ascending, unit axes as columns) of a symmetric tensor (7.6)."""
    moments, axes = np.linalg.eigh(tensor)
    return moments, axes


def in_plane_angle(axis: np.ndarray) -> float:
    """The angle (rad) in (-pi/2, pi/2] of an axis's projection on the x-y plane from x
    (an axis has no sign: a direction and its opposite give the same angle)."""
    angle = math.atan2(float(axis[1]), float(axis[0]))
    if angle <= -math.pi / 2:
        angle += math.pi
    elif angle > math.pi / 2:
        angle -= math.pi
    return angle
