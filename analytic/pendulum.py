"""Pendulums: simple (any amplitude), physical, spherical (conical), double.

Housner & Hudson, *Applied Mechanics: Dynamics*, 7.10 (rotation about a fixed axis, the
physical pendulum and the center of percussion) and the pendulum results used throughout
(simple pendulum at large amplitude; conical pendulum; two degrees of freedom, 9.4-9.5).
SI units, angles in radians measured from the downward vertical.
"""

from __future__ import annotations

import numpy as np


def small_angle_period(length: float, g: float) -> float:
    """Small-amplitude period of a simple pendulum, T0 = 2 pi sqrt(L/g)  [s]."""
    return float(2 * np.pi * np.sqrt(length / g))


def period(length: float, g: float, amplitude: float) -> float:
    """Exact period of a simple pendulum released at rest from ``amplitude`` [s].

    T = 4 sqrt(L/g) K(k), k = sin(theta0/2), K the complete elliptic integral of the
    first kind. scipy's ``ellipk`` takes the parameter m = k^2.
    """
    from scipy import special

    if not 0 <= amplitude < np.pi:
        raise ValueError(f"amplitude must be in [0, pi), got {amplitude}")
    k = np.sin(amplitude / 2)
    return float(4 * np.sqrt(length / g) * special.ellipk(k * k))


def period_ratio(amplitude: float) -> float:
    """T / T0 = (2/pi) K(sin^2(theta0/2)): how much longer a large swing takes."""
    from scipy import special

    k = np.sin(amplitude / 2)
    return float(2 / np.pi * special.ellipk(k * k))


def period_series(amplitude: float, terms: int = 4) -> float:
    """T / T0 from the series 1 + (1/16) theta0^2 + (11/3072) theta0^4 + ...

    The classical expansion in the amplitude, an independent check of :func:`period_ratio`
    for small and moderate amplitudes (terms up to theta0^6).
    """
    coefficients = [1.0, 1 / 16, 11 / 3072, 173 / 737280]
    return float(sum(c * amplitude ** (2 * i) for i, c in enumerate(coefficients[:terms])))


def small_angle_angle(length: float, g: float, amplitude: float, t: np.ndarray) -> np.ndarray:
    """Linearized swing released at rest, theta(t) = theta0 cos(w0 t), w0 = sqrt(g/L)
    [rad]: the small-angle approximation the exact motion is compared with."""
    return amplitude * np.cos(np.sqrt(g / length) * np.asarray(t, dtype=float))


def exact_angle(length: float, g: float, amplitude: float, t: np.ndarray) -> np.ndarray:
    """Exact swing of a simple pendulum released at rest from ``amplitude`` at t = 0 [rad].

    theta'' = -(g/L) sin theta, theta(0) = theta0, theta'(0) = 0 is solved by Jacobi's
    elliptic sine (the large-amplitude pendulum, as in the period 4 sqrt(L/g) K(k)):

        sin(theta/2) = k sn(K - w0 t, k),  k = sin(theta0/2),  w0 = sqrt(g/L),

    K = K(k) the complete elliptic integral of the first kind; at t = 0 sn(K) = 1 gives
    theta = theta0, and the motion repeats after 4K/w0, the exact period. scipy's
    ``ellipj`` and ``ellipk`` take the parameter m = k^2.
    """
    from scipy import special

    if not 0 <= amplitude < np.pi:
        raise ValueError(f"amplitude must be in [0, pi), got {amplitude}")
    k = np.sin(amplitude / 2)
    quarter = special.ellipk(k * k)
    sn, _, _, _ = special.ellipj(quarter - np.sqrt(g / length) * np.asarray(t, dtype=float), k * k)
    return 2 * np.arcsin(np.clip(k * sn, -1.0, 1.0))


def energy(
    mass: float, length: float, g: float, theta: np.ndarray, theta_dot: np.ndarray
) -> np.ndarray:
    """E = m g L (1 - cos theta) + m L^2 theta_dot^2 / 2  [J], zero at rest hanging."""
    return mass * g * length * (1 - np.cos(theta)) + 0.5 * mass * length**2 * theta_dot**2


# ---- physical pendulum (7.10) -----------------------------------------------------------


def rod_inertia_about_point(mass: float, rod_length: float, distance: float) -> float:
    """Moment of inertia of a thin uniform rod about an axis at ``distance`` from its
    center, perpendicular to it: I_O = m l^2 / 12 + m d^2 (parallel axes, 7.5)  [kg m^2]."""
    return mass * rod_length**2 / 12 + mass * distance**2


def equivalent_length(inertia_pivot: float, mass: float, distance: float) -> float:
    """Length of the simple pendulum with the same period, L_eq = I_O / (m d)  [m].

    It is also the distance from the pivot to the center of percussion (7.10).
    """
    return inertia_pivot / (mass * distance)


def physical_period(
    inertia_pivot: float, mass: float, distance: float, g: float, amplitude: float = 0.0
) -> float:
    """Period of a physical pendulum, T = 2 pi sqrt(I_O/(m g d)) at small amplitude [s];
    at amplitude theta0 the simple pendulum's exact period with L = L_eq."""
    return period(equivalent_length(inertia_pivot, mass, distance), g, amplitude)


def center_of_percussion(inertia_pivot: float, mass: float, distance: float) -> float:
    """Distance from the pivot at which a blow produces no pivot impulse (7.10) [m]:
    q = I_O / (m d) = L_eq."""
    return equivalent_length(inertia_pivot, mass, distance)


def pivot_impulse_ratio(
    inertia_pivot: float, mass: float, distance: float, strike_distance: float
) -> float:
    """Impulse of the pivot on the body over the blow's impulse, both along the blow, for a
    body at rest struck at distance b from the pivot perpendicular to the line pivot-CM
    (7.10):

    angular impulse about the pivot  P b = I_O w,  linear  P + R = m d w
    =>  R / P = m d b / I_O - 1.
    Negative above the center of percussion (the pivot holds the body back), zero at it,
    positive below it.
    """
    return mass * distance * strike_distance / inertia_pivot - 1


# ---- spherical pendulum ----------------------------------------------------------------


def conical_rate(length: float, g: float, cone_angle: float) -> float:
    """Azimuth rate of the conical pendulum at cone angle alpha from the downward vertical,
    Omega = sqrt(g / (L cos alpha))  [rad/s] (radial: m Omega^2 L sin a = T sin a,
    vertical: T cos a = m g)."""
    return float(np.sqrt(g / (length * np.cos(cone_angle))))


def conical_oscillation_frequency(length: float, g: float, cone_angle: float) -> float:
    """Angular frequency of small oscillations of the polar angle about conical motion
    with the same angular momentum about the vertical [rad/s]:

    theta'' = h^2 cos(theta)/sin^3(theta) - (g/L) sin(theta), h = sin^2(theta) phi';
    linearized at alpha:
        w^2 = (g / (L cos alpha)) (1 + 3 cos^2 alpha) = Omega^2 (1 + 3 cos^2 alpha).
    At alpha -> 0 it tends to 2 sqrt(g/L): the orbit is an ellipse centred on the axis.
    """
    rate = conical_rate(length, g, cone_angle)
    return float(rate * np.sqrt(1 + 3 * np.cos(cone_angle) ** 2))


# ---- double pendulum (two point masses) -------------------------------------------------


def double_mass_stiffness(
    m1: float, m2: float, l1: float, l2: float, g: float
) -> tuple[np.ndarray, np.ndarray]:
    """Mass and stiffness matrices of the linearized double pendulum in (theta1, theta2),
    absolute angles from the vertical (Lagrange, 9.4):

    M = [[(m1 + m2) l1^2, m2 l1 l2], [m2 l1 l2, m2 l2^2]],  K = diag((m1 + m2) g l1, m2 g l2).
    """
    mass = np.array([[(m1 + m2) * l1**2, m2 * l1 * l2], [m2 * l1 * l2, m2 * l2**2]])
    stiffness = np.diag([(m1 + m2) * g * l1, m2 * g * l2])
    return mass, stiffness


def double_normal_modes(
    m1: float, m2: float, l1: float, l2: float, g: float
) -> tuple[np.ndarray, np.ndarray]:
    """Normal-mode angular frequencies (ascending, rad/s) and mode shapes of the double
    pendulum: K phi = w^2 M phi. Shapes are columns scaled so theta1 = 1."""
    from scipy import linalg

    mass, stiffness = double_mass_stiffness(m1, m2, l1, l2, g)
    eigenvalues, vectors = linalg.eigh(stiffness, mass)
    return np.sqrt(eigenvalues), vectors / vectors[0]


#: points per phase of the torus average in :func:`double_amplitude_shifts`: the cubic
#: terms are trigonometric polynomials of degree 4 in each phase (times cos phi_i), which a
#: uniform grid of more than 5 points integrates exactly
_TORUS_POINTS = 16


def _double_cubic_terms(
    m1: float,
    m2: float,
    l1: float,
    l2: float,
    g: float,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
) -> np.ndarray:
    """The cubic part N3 of the double pendulum's equations of motion in absolute angles,
    M0 q'' + K0 q + N3 = 0 (Lagrange, 9.4), with D = theta1 - theta2:

    N3_1 = m2 l1 l2 (-(D^2/2) theta2'' + D theta2'^2) - (m1 + m2) g l1 theta1^3 / 6,
    N3_2 = m2 l1 l2 (-(D^2/2) theta1'' - D theta1'^2) - m2 g l2 theta2^3 / 6,

    from cos D = 1 - D^2/2, sin D = D, sin theta = theta - theta^3/6. Arrays (2, ...)."""
    d = q[0] - q[1]
    c = m2 * l1 * l2
    first = c * (-0.5 * d**2 * qdd[1] + d * qd[1] ** 2) - (m1 + m2) * g * l1 * q[0] ** 3 / 6
    second = c * (-0.5 * d**2 * qdd[0] - d * qd[0] ** 2) - m2 * g * l2 * q[1] ** 3 / 6
    return np.stack([first, second])


def double_amplitude_shifts(
    m1: float, m2: float, l1: float, l2: float, g: float, theta1: float, theta2: float
) -> tuple[np.ndarray, np.ndarray]:
    """First-order (amplitude^2) relative shifts of the double pendulum's two normal-mode
    frequencies and mode shapes theta2/theta1 (ascending modes, dimensionless), for a
    release at rest from the absolute angles (theta1, theta2) rad (9.4, with Lindstedt's
    method of 7.10).

    In mass-normalized modal coordinates q = V eta (V^T M0 V = I, V^T K0 V = diag w^2) the
    equations are eta'' + w^2 eta + V^T N3 = 0 (:func:`_double_cubic_terms`). On the
    linear motion eta_k = a_k cos(phi_k), a = V^T M0 q(0), the component of mode j's
    cubic force at mode i's frequency is F_ji = 2 <f_j cos(phi_i)>, averaged over the
    torus of the two phases (the frequencies are incommensurate). Then

    dw_i / w_i = F_ii / (2 a_i w_i^2)      (the in-phase part shifts the frequency),
    b_ji = -F_ji / (w_j^2 - w_i^2)         (mode j driven at w_i, j != i),

    and the motion at w_i has the shape a_i V_i + b_ji V_j, so theta2/theta1 moves by
    (a_i V_2i + b_ji V_2j) / (a_i V_1i + b_ji V_1j) / (V_2i / V_1i) - 1.
    """
    from scipy import linalg

    mass, stiffness = double_mass_stiffness(m1, m2, l1, l2, g)
    eigenvalues, vectors = linalg.eigh(stiffness, mass)
    omega = np.sqrt(eigenvalues)
    a = vectors.T @ mass @ np.array([theta1, theta2])
    phases = 2 * np.pi * np.arange(_TORUS_POINTS) / _TORUS_POINTS
    phi = np.stack(np.meshgrid(phases, phases, indexing="ij"))  # (2, n, n): phi_1, phi_2
    eta = a[:, None, None] * np.cos(phi)
    eta_rate = -(a * omega)[:, None, None] * np.sin(phi)
    eta_acc = -(a * omega**2)[:, None, None] * np.cos(phi)
    q, qd, qdd = (np.tensordot(vectors, x, axes=1) for x in (eta, eta_rate, eta_acc))
    force = np.tensordot(vectors.T, _double_cubic_terms(m1, m2, l1, l2, g, q, qd, qdd), axes=1)
    # F[j, i]: mode j's cubic force at mode i's frequency
    component = 2 * np.einsum("jab,iab->ji", force, np.cos(phi)) / _TORUS_POINTS**2
    frequency = np.array([component[i, i] / (2 * a[i] * omega[i] ** 2) for i in (0, 1)])
    shape = np.empty(2)
    for i, j in ((0, 1), (1, 0)):
        driven = -component[j, i] / (omega[j] ** 2 - omega[i] ** 2)
        top = a[i] * vectors[1, i] + driven * vectors[1, j]
        bottom = a[i] * vectors[0, i] + driven * vectors[0, j]
        shape[i] = (top / bottom) / (vectors[1, i] / vectors[0, i]) - 1
    return frequency, shape


#: the combination tones (n1, n2) of the cubic terms off the two modes' own frequencies:
#: each at n1 w1 + n2 w2, |n1| + |n2| = 3
_DOUBLE_TONES = ((3, 0), (0, 3), (2, 1), (2, -1), (1, 2), (-1, 2))


def double_combination_tones(
    m1: float, m2: float, l1: float, l2: float, g: float, theta1: float, theta2: float
) -> tuple[np.ndarray, np.ndarray]:
    """The forced response of the double pendulum at the cubic terms' combination tones
    off the modes' own frequencies, for a release at rest from (theta1, theta2) rad
    (9.4, the harmonics of 7.10's Lindstedt method): frequencies W = |n1 w1 + n2 w2|
    (rad/s, |n1| + |n2| = 3, six tones) and each tone's amplitude in theta1 and theta2
    (rad, (6, 2), each tone as c cos(W t) from the release).

    With the cubic force's component at the tone G_k = 2 <f_k cos(n1 phi1 + n2 phi2)> over
    the torus (as :func:`double_amplitude_shifts`), mode k answers
    eta_k = -G_k / (w_k^2 - W^2) cos(W t), and the angles are q = V eta. Near an internal
    resonance (3 w1 = w2: the slow mode's third harmonic at the fast mode) the
    denominator is small and the tone large: this is first-order, not valid at it."""
    from scipy import linalg

    mass, stiffness = double_mass_stiffness(m1, m2, l1, l2, g)
    eigenvalues, vectors = linalg.eigh(stiffness, mass)
    omega = np.sqrt(eigenvalues)
    a = vectors.T @ mass @ np.array([theta1, theta2])
    phases = 2 * np.pi * np.arange(_TORUS_POINTS) / _TORUS_POINTS
    phi = np.stack(np.meshgrid(phases, phases, indexing="ij"))
    eta = a[:, None, None] * np.cos(phi)
    eta_rate = -(a * omega)[:, None, None] * np.sin(phi)
    eta_acc = -(a * omega**2)[:, None, None] * np.cos(phi)
    q, qd, qdd = (np.tensordot(vectors, x, axes=1) for x in (eta, eta_rate, eta_acc))
    force = np.tensordot(vectors.T, _double_cubic_terms(m1, m2, l1, l2, g, q, qd, qdd), axes=1)
    frequencies = np.empty(len(_DOUBLE_TONES))
    columns = np.empty((len(_DOUBLE_TONES), 2))
    for index, (n1, n2) in enumerate(_DOUBLE_TONES):
        tone = n1 * omega[0] + n2 * omega[1]
        component = (
            2 * np.einsum("kab,ab->k", force, np.cos(n1 * phi[0] + n2 * phi[1])) / _TORUS_POINTS**2
        )
        frequencies[index] = abs(tone)
        columns[index] = vectors @ (-component / (omega**2 - tone**2))
    return frequencies, columns


def double_energy(
    m1: float,
    m2: float,
    l1: float,
    l2: float,
    g: float,
    theta1: np.ndarray,
    theta2: np.ndarray,
    w1: np.ndarray,
    w2: np.ndarray,
) -> np.ndarray:
    """Total energy of the double pendulum in absolute angles and rates [J]."""
    kinetic = (
        0.5 * (m1 + m2) * l1**2 * w1**2
        + 0.5 * m2 * l2**2 * w2**2
        + m2 * l1 * l2 * w1 * w2 * np.cos(theta1 - theta2)
    )
    potential = -(m1 + m2) * g * l1 * np.cos(theta1) - m2 * g * l2 * np.cos(theta2)
    return kinetic + potential
