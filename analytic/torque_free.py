"""Torque-free rigid body: Euler's equations without moments.

Housner & Hudson, *Applied Mechanics: Dynamics*, 7.12 (motion of a body under no forces:
the symmetric body's body and space cones; the asymmetric body's stability about its
principal axes). Principal moments I1, I2, I3 about the centre of mass [kg m^2]; angular
velocity components w1, w2, w3 along the principal axes (body frame) [rad/s].

Euler's equations with no moment:
    I1 w1' = (I2 - I3) w2 w3,  I2 w2' = (I3 - I1) w3 w1,  I3 w3' = (I1 - I2) w1 w2.
Their integrals: the kinetic energy 2T = sum I_i w_i^2 and the angular momentum
magnitude M^2 = sum I_i^2 w_i^2 (the vector H is fixed in space).
"""

from __future__ import annotations

import numpy as np

# ---- symmetric body (I1 = I2) ------------------------------------------------------------


def body_cone_rate(inertia_transverse: float, inertia_axial: float, spin: float) -> float:
    """Rate at which w turns about the symmetry axis, seen in the body (7.12) [rad/s]:

    lambda = (I3 - I1)/I1 w3, positive: counterclockwise about +e3. From Euler's equations
    with I1 = I2: w1' = -lambda w2, w2' = lambda w1. Positive for a flat (oblate, I3 > I1)
    body, negative for a long (prolate) one.
    """
    return (inertia_axial - inertia_transverse) / inertia_transverse * spin


def angular_momentum(
    inertia_transverse: float, inertia_axial: float, spin: float, transverse_rate: float
) -> float:
    """|H| = sqrt((I1 w_perp)^2 + (I3 w3)^2) of a symmetric body [kg m^2/s] (7.12)."""
    return float(np.hypot(inertia_transverse * transverse_rate, inertia_axial * spin))


def space_cone_rate(
    inertia_transverse: float, inertia_axial: float, spin: float, transverse_rate: float
) -> float:
    """Rate at which the symmetry axis (and w) turn about the fixed H, in space (7.12)
    [rad/s]:  phi' = |H| / I1  (the Euler-angle precession rate of a free symmetric body).
    """
    return (
        angular_momentum(inertia_transverse, inertia_axial, spin, transverse_rate)
        / inertia_transverse
    )


def body_cone_angle(spin: float, transverse_rate: float) -> float:
    """Half-angle of the body cone, the angle between w and the symmetry axis (7.12):
    tan(beta) = w_perp / w3  [rad]."""
    return float(np.arctan2(abs(transverse_rate), spin))


def nutation_angle(
    inertia_transverse: float, inertia_axial: float, spin: float, transverse_rate: float
) -> float:
    """Angle between the symmetry axis and H, constant in free motion (7.12):
    tan(theta) = I1 w_perp / (I3 w3)  [rad]."""
    return float(np.arctan2(inertia_transverse * abs(transverse_rate), inertia_axial * spin))


def space_cone_angle(
    inertia_transverse: float, inertia_axial: float, spin: float, transverse_rate: float
) -> float:
    """Half-angle of the space cone, the angle between w and H (7.12) [rad]:
    |theta - beta|. The axis, w and H lie in one plane: H between the axis and w for a
    flat (oblate, I3 > I1) body, whose space cone rolls inside the body cone; w between
    the axis and H for a long (prolate) one, whose body cone rolls on the outside."""
    return abs(
        nutation_angle(inertia_transverse, inertia_axial, spin, transverse_rate)
        - body_cone_angle(spin, transverse_rate)
    )


# ---- asymmetric body: the exact solution ------------------------------------------------


def energy(inertia: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Kinetic energy T = (I1 w1^2 + I2 w2^2 + I3 w3^2)/2 [J] (7.12); omega (..., 3)."""
    return 0.5 * np.sum(np.asarray(inertia) * np.asarray(omega) ** 2, axis=-1)


def momentum_squared(inertia: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """M^2 = |H|^2 = sum (I_i w_i)^2 [(kg m^2/s)^2] (7.12); omega (..., 3)."""
    return np.sum((np.asarray(inertia) * np.asarray(omega)) ** 2, axis=-1)


def _check_ordered(inertia: np.ndarray) -> np.ndarray:
    inertia = np.asarray(inertia, dtype=float)
    if inertia.shape != (3,) or not (0 < inertia[0] < inertia[1] < inertia[2]):
        raise ValueError(f"principal moments must satisfy 0 < I1 < I2 < I3, got {inertia}")
    return inertia


def _circulation(inertia: np.ndarray, omega0: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Relabel so that the motion circulates about the new third axis.

    If M^2 > 2 T I2 the tip of w circles axis 3; else axis 1. Exchanging axes 1 and 3
    turns Euler's equations into themselves if w2 changes sign (the exchange reverses the
    handedness), so the axis-3 formulas serve both cases.
    """
    t2 = 2 * energy(inertia, omega0)
    m2 = momentum_squared(inertia, omega0)
    if m2 > t2 * inertia[1]:
        return inertia, np.array(omega0, dtype=float), False
    flipped = np.array([omega0[2], -omega0[1], omega0[0]], dtype=float)
    return inertia[::-1].copy(), flipped, True


def elliptic_constants(inertia: np.ndarray, omega0: np.ndarray) -> dict[str, float]:
    """The constants of the exact solution of Euler's equations (Landau & Lifshitz sec. 37;
    the book's 7.12 treats the linearized case), for I1 < I2 < I3 and motion circulating
    about axis 3 (M^2 > 2 T I2; else axes 1 and 3 exchange roles):

        w1 = A1 cn(tau), w2 = A2 sn(tau), w3 = A3 dn(tau),  tau = lambda (t - t0),
        A1^2 = (2T I3 - M^2)/(I1 (I3 - I1)),  A2^2 = (2T I3 - M^2)/(I2 (I3 - I2)),
        A3^2 = (M^2 - 2T I1)/(I3 (I3 - I1)),
        lambda^2 = (I3 - I2)(M^2 - 2T I1)/(I1 I2 I3),
        m = k^2 = (I2 - I1)(2T I3 - M^2)/((I3 - I2)(M^2 - 2T I1)).

    Returns the amplitudes (rad/s), lambda (rad/s), m and 1 - m (1, the latter computed
    without cancellation), and ``about``: 3 or 1, the axis that the tip of w circles.
    """
    inertia = _check_ordered(inertia)
    i_c, w_c, flipped = _circulation(inertia, np.asarray(omega0, dtype=float))
    i1, i2, i3 = i_c
    # the differences 2T I_k - M^2 = sum_i I_i (I_k - I_i) w_i^2, summed without cancellation
    # (near the intermediate axis 1 - m is tiny and 1 - m from m would lose its digits)
    w2 = w_c**2

    def excess(k: float) -> float:  # M^2 - 2 T k
        return float(np.sum(i_c * (i_c - k) * w2))

    a1 = np.sqrt(-excess(i3) / (i1 * (i3 - i1)))
    a2 = np.sqrt(-excess(i3) / (i2 * (i3 - i2)))
    a3 = np.sqrt(excess(i1) / (i3 * (i3 - i1)))
    lam = np.sqrt((i3 - i2) * excess(i1) / (i1 * i2 * i3))
    m = (i2 - i1) * -excess(i3) / ((i3 - i2) * excess(i1))
    # 1 - m = (I3 - I1)(M^2 - 2T I2) / ((I3 - I2)(M^2 - 2T I1)), from the identity
    # (I3-I2)(M^2-2T I1) - (I2-I1)(2T I3-M^2) = (I3-I1)(M^2-2T I2)
    m1 = (i3 - i1) * excess(i2) / ((i3 - i2) * excess(i1))
    return {
        "A1": float(a1),
        "A2": float(a2),
        "A3": float(a3),
        "lambda": float(lam),
        "m": float(m),
        "one_minus_m": float(m1),
        "about": 1 if flipped else 3,
    }


def flip_period(inertia: np.ndarray, omega0: np.ndarray) -> float:
    """Period of the components that change sign, T = 4 K(m) / lambda [s] (sn and cn
    have period 4K). For a spin near the intermediate axis, w2 = A2 sn: the axis turns
    over in half of it and back in the other half; K(m) -> infinity (logarithmically) as
    the perturbation -> 0 (m -> 1), so the flips come ever later. K from ``ellipk``
    (parameter m = k^2), as ``ellipkm1(1 - m)``: near the intermediate axis 1 - m ~ eps^2,
    which m itself would round away."""
    from scipy import special

    c = elliptic_constants(inertia, omega0)
    return float(4 * special.ellipkm1(c["one_minus_m"]) / c["lambda"])


def angular_velocity(inertia: np.ndarray, omega0: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The exact body-frame angular velocity w(t) (..., 3) [rad/s] from w(0) = omega0.

    Jacobi functions from ``scipy.special.ellipj``; the phase tau0 at t = 0 is the
    incomplete integral F(phi0 | m) of the amplitude phi0 = atan2(sn, cn). Signs: w3 keeps
    its sign s3 (that of omega0 along the circulation axis) and the relation
    s2 = sign(I3 - I1) s1 s3 follows from w2' = (I3 - I1) w3 w1 / I2 (in the relabelled
    axes, where I3 - I1 may be negative); s1 = +1 fixes the phase.
    """
    from scipy import special

    inertia = _check_ordered(inertia)
    omega0 = np.asarray(omega0, dtype=float)
    c = elliptic_constants(inertia, omega0)
    i_c, w_c, flipped = _circulation(inertia, omega0)
    s3 = 1.0 if w_c[2] >= 0 else -1.0
    s2 = s3 * np.sign(i_c[2] - i_c[0])
    sn0 = np.clip(w_c[1] / (s2 * c["A2"]), -1, 1) if c["A2"] > 0 else 0.0
    cn0 = np.clip(w_c[0] / c["A1"], -1, 1) if c["A1"] > 0 else 1.0
    phi0 = np.arctan2(sn0, cn0)
    tau0 = special.ellipkinc(phi0, c["m"])
    sn, cn, dn, _ = special.ellipj(c["lambda"] * np.asarray(t, dtype=float) + tau0, c["m"])
    w = np.stack([c["A1"] * cn, s2 * c["A2"] * sn, s3 * c["A3"] * dn], axis=-1)
    if flipped:  # back to the caller's labels: (w1, w2, w3) = (w3', -w2', w1')
        w = np.stack([w[..., 2], -w[..., 1], w[..., 0]], axis=-1)
    return w


def max_axis_deviation(inertia: np.ndarray, omega0: np.ndarray) -> float:
    """Largest angle between the circulation axis (3 if M^2 > 2T I2, else 1) and the fixed
    H over the exact motion [rad] (7.12).

    |w_c| = A3 dn(tau) is least, A3 sqrt(1 - m), where cn = 0 and |sn| = 1, i.e. where
    w = (0, +-A2, A3 sqrt(1 - m)): there H_perp = I2 A2, so
        angle = atan2(I2 A2, I_c A3 sqrt(1 - m))   (no acos near 1).
    """
    c = elliptic_constants(inertia, omega0)
    inertia = _check_ordered(inertia)
    i_c = inertia[2] if c["about"] == 3 else inertia[0]
    return float(np.arctan2(inertia[1] * c["A2"], i_c * c["A3"] * np.sqrt(c["one_minus_m"])))


def linearized_deviation_bound(inertia: np.ndarray, axis: int, perturbation: float) -> float:
    """Linearized largest angle between a stable principal axis and H (7.12) [rad], for a
    spin s about ``axis`` (3, the largest, or 1, the smallest) whose angular velocity starts
    tilted by the small ratio eps toward the other extreme axis, w(0) = s (eps, 0, 1) or
    s (1, 0, eps):

    linear Euler equations about axis 3: w1 = eps s cos(W t),
    w2 = eps s sqrt(I1 (I3 - I1) / (I2 (I3 - I2))) sin(W t); the angle between e3 and H,
    |H_perp| / (I3 s), is largest when H_perp is along e2:
        axis 3: eps sqrt(I1 I2 (I3 - I1) / (I3 - I2)) / I3,
        axis 1: eps sqrt(I3 I2 (I3 - I1) / (I2 - I1)) / I1   (1 and 3 exchanged).
    It grows without bound as I2 -> I3 (axis 3) or I2 -> I1 (axis 1): a near-symmetric
    body about its odd axis is stable only marginally in this sense.
    """
    i1, i2, i3 = _check_ordered(inertia)
    if axis == 3:
        return float(abs(perturbation) * np.sqrt(i1 * i2 * (i3 - i1) / (i3 - i2)) / i3)
    if axis == 1:
        return float(abs(perturbation) * np.sqrt(i3 * i2 * (i3 - i1) / (i2 - i1)) / i1)
    raise ValueError(f"axis must be 1 or 3 (a stable axis), got {axis}")


def linearized_frequency(inertia: np.ndarray, axis: int, spin: float) -> float:
    """Wobble frequency of small motions about a principal axis (7.12) [rad/s]:
    W^2 = s^2 (I_a - I_b)(I_a - I_c)/(I_b I_c) for a spin s about axis a, b and c the
    others: real (stable) about the largest and smallest, imaginary about the intermediate,
    where W is then the exponential growth rate (returned as a negative number)."""
    inertia = np.asarray(inertia, dtype=float)
    a = axis - 1
    b, c = [k for k in range(3) if k != a]
    w2 = spin**2 * (inertia[a] - inertia[b]) * (inertia[a] - inertia[c]) / (inertia[b] * inertia[c])
    return float(np.sqrt(w2)) if w2 >= 0 else -float(np.sqrt(-w2))


def precession_per_period(inertia: np.ndarray, omega0: np.ndarray, samples: int = 4096) -> float:
    """The angle [rad] the body turns about the fixed H in one period T of
    :func:`flip_period`: after T, w is back in the body and the attitude is the start's
    turned about H by this angle (Landau & Lifshitz sec. 37; the book's 7.12 gives the
    symmetric case, phi' = |H|/I1). With the circulation axis c (3 if M^2 > 2T I2, else 1)
    as the Euler angles' polar axis and i, j the others, the precession rate is

        phi' = M (I_i w_i^2 + I_j w_j^2) / (I_i^2 w_i^2 + I_j^2 w_j^2),

    finite along the motion (w_i = w_j = 0 would need w along axis c, a steady spin), and
    the spin angle about c returns to its start (or turns by 2 pi) after T, so the angle
    is the integral of phi' over T: the trapezoid rule on ``samples`` equal steps, exact
    to round-off for a smooth periodic integrand once the fast passages (of width about
    1/lambda in a period 4 K(m)/lambda) hold some ten samples each."""
    inertia = _check_ordered(inertia)
    omega0 = np.asarray(omega0, dtype=float)
    period = flip_period(inertia, omega0)
    t = np.arange(samples) * (period / samples)
    w = angular_velocity(inertia, omega0, t)
    about = elliptic_constants(inertia, omega0)["about"]
    others = [k for k in range(3) if k != about - 1]
    num = sum(inertia[k] * w[:, k] ** 2 for k in others)
    den = sum((inertia[k] * w[:, k]) ** 2 for k in others)
    return float(np.sqrt(momentum_squared(inertia, omega0)) * period * np.mean(num / den))
