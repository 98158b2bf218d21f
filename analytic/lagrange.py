"""Lagrange's equations, principal modes and small oscillations, Hamilton's equations.

Housner & Hudson, *Applied Mechanics: Dynamics*, chapter 9: the bead on a spinning hoop
(9.1-9.3), coupled pendulums (9.4-9.5), a chain of masses and springs and its principal
modes (9.6-9.11), the undamped vibration absorber (9.12), and the pendulum in Hamilton's
form (9.16). numpy/scipy only. SI units; angles in radians.
"""

from __future__ import annotations

import numpy as np

from analytic import pendulum

# ---- one degree of freedom: the amplitude correction of a weakly nonlinear oscillator ----


def amplitude_frequency_shift(omega0: float, a2: float, a3: float, amplitude: float) -> float:
    """Second-order shift of the angular frequency of x'' = -omega0^2 x + a2 x^2 + a3 x^3
    at amplitude a (Lindstedt-Poincare; Landau & Lifshitz, Mechanics, 28)  [rad/s]:

        omega - omega0 = -(3 a3 / (8 omega0) + 5 a2^2 / (12 omega0^3)) a^2 + O(a^4).

    (In Landau's signs x'' + omega0^2 x = -alpha x^2 - beta x^3, alpha = -a2, beta = -a3.)
    Used to bound how far a finite-amplitude measurement sits from the small-oscillation
    frequency of 9.3.
    """
    return float(-(3 * a3 / (8 * omega0) + 5 * a2**2 / (12 * omega0**3)) * amplitude**2)


# ---- bead on a spinning hoop (9.1-9.3) ----------------------------------------------------


def hoop_critical_spin(radius: float, g: float) -> float:
    """Spin rate at which the bottom equilibrium loses stability, w_c = sqrt(g/R)  [rad/s]."""
    return float(np.sqrt(g / radius))


def hoop_acceleration(theta: np.ndarray, radius: float, g: float, spin: float) -> np.ndarray:
    """theta'' of a bead on a hoop of radius R spinning at w about the vertical diameter
    (9.2), theta from the bottom: from L = m R^2 (theta'^2 + w^2 sin^2 theta)/2
    + m g R cos theta,

        theta'' = w^2 sin theta cos theta - (g/R) sin theta      [rad/s^2].
    """
    theta = np.asarray(theta, dtype=float)
    return spin**2 * np.sin(theta) * np.cos(theta) - (g / radius) * np.sin(theta)


def hoop_equilibria(radius: float, g: float, spin: float) -> list[tuple[float, bool]]:
    """Equilibrium angles in [0, pi] with their stability, [(theta, stable), ...] (9.3).

    theta'' = sin theta (w^2 cos theta - g/R) = 0: theta = 0 and pi always, and
    cos theta = g/(w^2 R) once w^2 > g/R (a pitchfork bifurcation at w^2 = g/R). The
    bottom is stable below w_c, the off-axis pair above it; the top never is.
    """
    ratio = g / (spin**2 * radius) if spin != 0 else np.inf
    result = [(0.0, bool(spin**2 < g / radius))]
    if ratio < 1:
        result.append((float(np.arccos(ratio)), True))
    result.append((float(np.pi), False))
    return result


def hoop_off_axis_angle(radius: float, g: float, spin: float) -> float:
    """Off-axis equilibrium, cos theta0 = g/(w^2 R), defined for w^2 > g/R (9.3)  [rad]."""
    ratio = g / (spin**2 * radius)
    if not ratio < 1:
        raise ValueError(f"no off-axis equilibrium: w^2 R / g = {1 / ratio:g} <= 1")
    return float(np.arccos(ratio))


def hoop_bottom_frequency(radius: float, g: float, spin: float) -> float:
    """Small-oscillation frequency about the bottom, Omega^2 = g/R - w^2 (w < w_c)  [rad/s]."""
    value = g / radius - spin**2
    if not value > 0:
        raise ValueError(f"the bottom is not stable: g/R - w^2 = {value:g} <= 0")
    return float(np.sqrt(value))


def hoop_bottom_growth_rate(radius: float, g: float, spin: float) -> float:
    """Above the bifurcation the bottom is unstable: theta'' = (w^2 - g/R) theta, so a bead
    released at rest at theta(0) leaves as theta(0) cosh(lambda t),
    lambda = sqrt(w^2 - g/R)  [1/s] (9.3)."""
    value = spin**2 - g / radius
    if not value > 0:
        raise ValueError(f"the bottom is stable: w^2 - g/R = {value:g} <= 0")
    return float(np.sqrt(value))


def hoop_off_axis_frequency(radius: float, g: float, spin: float) -> float:
    """Small-oscillation frequency about the off-axis equilibrium (9.3)  [rad/s]:
    d theta''/d theta = w^2 cos 2 theta0 - (g/R) cos theta0 = -w^2 sin^2 theta0, so

        Omega = w sin theta0 = sqrt(w^2 - (g / (w R))^2).
    """
    return float(spin * np.sin(hoop_off_axis_angle(radius, g, spin)))


def hoop_taylor(radius: float, g: float, spin: float, theta0: float) -> list[float]:
    """f(theta0) and its first five derivatives (1/s^2 per rad^k), f = (w^2/2) sin 2 theta
    - (g/R) sin theta, theta'' of the bead on the hoop (9.2)."""
    s2, c2 = np.sin(2 * theta0), np.cos(2 * theta0)
    s, c = np.sin(theta0), np.cos(theta0)
    w2, q = spin**2, g / radius
    return [
        w2 * s2 / 2 - q * s,
        w2 * c2 - q * c,
        -2 * w2 * s2 + q * s,
        -4 * w2 * c2 + q * c,
        8 * w2 * s2 - q * s,
        16 * w2 * c2 - q * c,
    ]


def hoop_amplitude_shift(
    radius: float, g: float, spin: float, theta0: float, amplitude: float
) -> float:
    """Frequency shift (rad/s) of oscillations of amplitude a about the equilibrium theta0,
    from :func:`amplitude_frequency_shift` with the Taylor coefficients of
    f(theta) = (w^2/2) sin 2 theta - (g/R) sin theta at theta0: a2 = f''/2, a3 = f'''/6."""
    d = hoop_taylor(radius, g, spin, theta0)
    return amplitude_frequency_shift(float(np.sqrt(-d[1])), d[2] / 2, d[3] / 6, amplitude)


def hoop_fourth_order_bound(
    radius: float, g: float, spin: float, theta0: float, amplitude: float
) -> float:
    """Size (rad/s) of the a^4 terms of the Lindstedt series about theta0, estimated term by
    term: the pure quintic a5 x^5 shifts omega by -(5/16) a5 a^4 / Omega (averaging), the
    quartic through the quadratic by about a2 a4 a^4 / Omega^3, and the square of the
    second-order coefficient c2 = shift / (Omega a^2) by c2^2 a^4 Omega. Needed where the
    second-order term vanishes: at the bottom with w^2 = g/(4R), a3 = 0."""
    d = hoop_taylor(radius, g, spin, theta0)
    omega = float(np.sqrt(-d[1]))
    a2, a4, a5 = d[2] / 2, d[4] / 24, d[5] / 120
    c2 = abs(hoop_amplitude_shift(radius, g, spin, theta0, 1.0)) / omega
    return float(
        amplitude**4 * (5 / 16 * abs(a5) / omega + abs(a2 * a4) / omega**3 + c2**2 * omega)
    )


# ---- coupled pendulums (9.4-9.5) -----------------------------------------------------------


def coupled_mass_stiffness(
    mass: float, length: float, g: float, stiffness: float, attach: float
) -> tuple[np.ndarray, np.ndarray]:
    """M and K of two equal pendulums (point bobs m on rods L) joined by a spring k at
    distance a below the pivots, linearized in (theta1, theta2) (9.4):

        M = m L^2 I,   K = [[m g L + k a^2, -k a^2], [-k a^2, m g L + k a^2]].
    """
    coupling = stiffness * attach**2
    mass_matrix = mass * length**2 * np.eye(2)
    stiffness_matrix = np.array(
        [[mass * g * length + coupling, -coupling], [-coupling, mass * g * length + coupling]]
    )
    return mass_matrix, stiffness_matrix


def coupled_mode_frequencies(
    mass: float, length: float, g: float, stiffness: float, attach: float
) -> tuple[float, float]:
    """The two principal frequencies (9.5)  [rad/s]: in phase (theta1 = theta2, the spring
    idle) w1 = sqrt(g/L), and in opposition (theta1 = -theta2)
    w2 = sqrt(g/L + 2 k a^2 / (m L^2))."""
    return (
        float(np.sqrt(g / length)),
        float(np.sqrt(g / length + 2 * stiffness * attach**2 / (mass * length**2))),
    )


def beat_period(omega1: float, omega2: float) -> float:
    """Period with which the energy passes from one pendulum to the other and back,
    T_b = 2 pi / (w2 - w1)  [s] (9.5): released with theta1 = A, theta2 = 0,
    theta1 = A cos(w_bar t) cos(dw t / 2), theta2 = A sin(w_bar t) sin(dw t / 2)."""
    return float(2 * np.pi / (omega2 - omega1))


def coupled_amplitude_shifts(
    mass: float, length: float, g: float, stiffness: float, attach: float, amplitude: float
) -> tuple[float, float]:
    """Duffing shifts (rad/s) of the two modes at angular amplitude A, from the exact
    one-mode equations m L^2 theta'' = -m g L sin theta (in phase) and
    m L^2 theta'' = -m g L sin theta - k a^2 sin 2 theta (in opposition, the spring
    horizontal between the rods): x'' = -w^2 x - beta x^3 with
    beta = -w1^2/6 and -(w1^2 + 8 c)/6, c = k a^2/(m L^2); shift = 3 beta A^2/(8 w)."""
    w1, w2 = coupled_mode_frequencies(mass, length, g, stiffness, attach)
    c = stiffness * attach**2 / (mass * length**2)
    return (
        amplitude_frequency_shift(w1, 0.0, w1**2 / 6, amplitude),
        amplitude_frequency_shift(w2, 0.0, (w1**2 + 8 * c) / 6, amplitude),
    )


# ---- chain of masses and springs (9.6-9.11) ------------------------------------------------


def relative_to_absolute(n: int) -> np.ndarray:
    """T with x = T q: absolute displacements from relative ones q_i = x_i - x_(i-1)
    (lower-triangular ones)."""
    return np.tril(np.ones((n, n)))


def chain_mass_matrix(masses: np.ndarray) -> np.ndarray:
    """Mass matrix of a chain in relative coordinates q_i = x_i - x_(i-1), x_0 = 0 (9.6):
    T = sum m_i x_i'^2 / 2 with x = T q gives M = T^T diag(m) T, i.e.
    M_ij = sum of m_k for k >= max(i, j)  [kg]."""
    transform = relative_to_absolute(len(masses))
    return transform.T @ np.diag(np.asarray(masses, dtype=float)) @ transform


def chain_stiffness_matrix(springs: np.ndarray, end_spring: float = 0.0) -> np.ndarray:
    """Stiffness matrix in relative coordinates (9.6): spring i (k_1 from the wall to mass
    1, k_i between masses i-1 and i) stretches by q_i, so K = diag(k) + k_end 1 1^T, the
    last term for a spring from the last mass to a second wall (stretch x_n = sum q)
    [N/m]."""
    springs = np.asarray(springs, dtype=float)
    return np.diag(springs) + end_spring * np.ones((springs.size, springs.size))


def principal_modes(
    mass_matrix: np.ndarray, stiffness_matrix: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Solutions of K phi = w^2 M phi (9.8): frequencies ascending (rad/s) and the mode
    shapes as columns, M-orthonormal (phi_i^T M phi_j = delta_ij, 9.10)."""
    from scipy import linalg

    eigenvalues, vectors = linalg.eigh(stiffness_matrix, mass_matrix)
    return np.sqrt(eigenvalues), vectors


def uniform_chain_frequencies(n: int, stiffness: float, mass: float) -> np.ndarray:
    """Closed form for n equal masses m and n equal springs k, fixed at one end and free at
    the other: w_j = 2 sqrt(k/m) sin((2j - 1) pi / (2 (2n + 1))), j = 1..n  [rad/s]."""
    j = np.arange(1, n + 1)
    return 2 * np.sqrt(stiffness / mass) * np.sin((2 * j - 1) * np.pi / (2 * (2 * n + 1)))


# ---- vibration absorber (9.12) -------------------------------------------------------------


def absorber_steady_state(
    m1: float, k1: float, m2: float, k2: float, force: float, omega: float
) -> tuple[float, float]:
    """Steady-state amplitudes (X1, X2) [m] of main mass m1 (spring k1 to ground) carrying
    an undamped absorber m2 on k2, driven by F0 sin(W t) on m1 (9.12):

        X1 = F0 (k2 - m2 W^2) / D,  X2 = F0 k2 / D,
        D = (k1 + k2 - m1 W^2)(k2 - m2 W^2) - k2^2.

    X1 = 0 at W^2 = k2/m2: the absorber's spring then pushes on m1 with -F0 sin(W t).
    """
    det = (k1 + k2 - m1 * omega**2) * (k2 - m2 * omega**2) - k2**2
    return float(force * (k2 - m2 * omega**2) / det), float(force * k2 / det)


def absorber_natural_frequencies(m1: float, k1: float, m2: float, k2: float) -> tuple[float, float]:
    """The two resonances of the main mass with its absorber (9.12), the roots of D = 0:
    m1 m2 W^4 - (m1 k2 + m2 (k1 + k2)) W^2 + k1 k2 = 0  [rad/s], ascending."""
    a, b, c = m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2
    disc = np.sqrt(b * b - 4 * a * c)
    return float(np.sqrt((-b - disc) / (2 * a))), float(np.sqrt((-b + disc) / (2 * a)))


# ---- Hamilton's equations for the pendulum (9.16) ------------------------------------------


def pendulum_hamiltonian(
    q: np.ndarray, p: np.ndarray, mass: float, length: float, g: float
) -> np.ndarray:
    """H(q, p) = p^2 / (2 m L^2) + m g L (1 - cos q)  [J], p = m L^2 q' (9.16)."""
    return np.asarray(p) ** 2 / (2 * mass * length**2) + mass * g * length * (1 - np.cos(q))


def hamilton_rates(
    q: np.ndarray, p: np.ndarray, mass: float, length: float, g: float
) -> tuple[np.ndarray, np.ndarray]:
    """Hamilton's equations (9.16): q' = dH/dp = p / (m L^2), p' = -dH/dq = -m g L sin q."""
    return np.asarray(p) / (mass * length**2), -mass * g * length * np.sin(q)


def separatrix_energy(mass: float, length: float, g: float) -> float:
    """Energy of the separatrix, the orbit through the inverted position: 2 m g L  [J]."""
    return float(2 * mass * g * length)


def separatrix_momentum(q: np.ndarray, mass: float, length: float, g: float) -> np.ndarray:
    """Upper branch of the separatrix H = 2 m g L: p = 2 m L^2 sqrt(g/L) cos(q/2)  [kg m^2/s]."""
    return 2 * mass * length**2 * np.sqrt(g / length) * np.cos(np.asarray(q) / 2)


def separatrix_time(q: float, length: float, g: float) -> float:
    """Time to go from the bottom to angle q on the separatrix (9.16), from
    q' = 2 w0 cos(q/2): sin(q/2) = tanh(w0 t), so t = atanh(sin(q/2)) / w0  [s];
    infinite at q = pi (the motion creeps up to the inverted position forever)."""
    return float(np.arctanh(np.sin(q / 2)) / np.sqrt(g / length))


def orbit_period(energy: float, mass: float, length: float, g: float) -> float:
    """Period of the pendulum's phase orbit of energy E (9.16)  [s], k^2 = E / (2 m g L):

    * libration (k < 1): the swing of amplitude theta0, cos theta0 = 1 - E/(m g L),
      T = 4 K(k^2) / w0 (:func:`analytic.pendulum.period`);
    * rotation (k > 1): the time for q to advance by 2 pi, T = 2 K(1/k^2) / (k w0),
      from q' = 2 w0 sqrt(k^2 - sin^2(q/2));

    w0 = sqrt(g/L), K the complete elliptic integral (scipy's parameter m = k^2).
    """
    from scipy import special

    k2 = energy / separatrix_energy(mass, length, g)
    if k2 < 1:
        return pendulum.period(length, g, float(np.arccos(1 - energy / (mass * g * length))))
    if k2 == 1:
        return float("inf")
    omega0 = np.sqrt(g / length)
    return float(2 * special.ellipk(1 / k2) / (np.sqrt(k2) * omega0))


# ---- closed-form motions (for the 3-D view's ghosts and the report's time histories) ------


def linear_free_response(
    mass_matrix: np.ndarray, stiffness_matrix: np.ndarray, q0: np.ndarray, t: np.ndarray
) -> np.ndarray:
    """Free motion from rest at q0 of M q'' + K q = 0 by principal modes (9.9):
    q(t) = sum_j phi_j cos(w_j t) phi_j^T M q0, phi M-orthonormal; (n, ndof)."""
    omegas, shapes = principal_modes(mass_matrix, stiffness_matrix)
    weights = shapes.T @ mass_matrix @ np.asarray(q0, dtype=float)
    t = np.asarray(t, dtype=float)
    return (np.cos(np.outer(t, omegas)) * weights) @ shapes.T


def coupled_beat_response(
    omega1: float, omega2: float, amplitude: float, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Linear coupled pendulums released at rest with theta1 = A, theta2 = 0 (9.5):
    theta1 = (A/2)(cos w1 t + cos w2 t), theta2 = (A/2)(cos w1 t - cos w2 t)  [rad]."""
    t = np.asarray(t, dtype=float)
    first, second = np.cos(omega1 * t), np.cos(omega2 * t)
    return amplitude / 2 * (first + second), amplitude / 2 * (first - second)


def absorber_steady_motion(
    m1: float, k1: float, m2: float, k2: float, stroke: float, omega: float, t: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Shaker y = Y sin(W t) driving m1 through k1 (F0 = k1 Y) with the absorber on it:
    the steady motion y, x1 = X1 sin(W t), x2 = X2 sin(W t)  [m] (9.12)."""
    x1, x2 = absorber_steady_state(m1, k1, m2, k2, k1 * stroke, omega)
    phase = np.sin(omega * np.asarray(t, dtype=float))
    return stroke * phase, x1 * phase, x2 * phase
