"""The gyrocompass: a gyro on the rotating Earth that seeks the meridian.

Housner & Hudson, *Applied Mechanics: Dynamics*, 7.14 (the gyrocompass) and 1.8 (the
theory of models, for the scaled runs). SI units, angles in radians.

Frames and signs. The local frame at latitude lambda is east-north-up (E, N, U); the
Earth's angular velocity there is Omega (cos(lambda) N + sin(lambda) U). The azimuth phi
of the spin axis is measured from north, counter-clockwise seen from above (toward west),
the elevation theta of the axis's north end upward. The rotor (axial moment C, transverse
B about its centre, which sits at the pivot) spins about the axis with the *absolute*
angular velocity w3 (relative spin plus the Earth rate's component on the axis);
H = C w3 is its spin angular momentum, which a frictionless spin bearing keeps constant.

Everything below is exact for an Earth turning uniformly, with no small-rate assumption,
unless a function says otherwise (the ``*_gyroscopic`` ones are the textbook's
approximations). Derivation (Routh's procedure, 9.x): the spin angle is cyclic, so with
its momentum H fixed the azimuth and tilt move under the reduced Lagrangian

    R = 1/2 sum_i J_i (w . c_i)^2 + H (w . c_1) + 1/2 sum_i A_i (w_g . g_i)^2 + m g l cos(theta)

where w is the case's absolute angular velocity in the case axes c_i (c_1 the spin axis,
c_2 the tilt axis, c_3 the case's up), w_g the gimbal's in the gimbal axes g_i, J_i the
case's principal moments about the pivot plus the rotor's transverse B (J_1 without the
rotor's C, which H carries), A_i the gimbal's, and m l the pendulous mass times arm. With
the Earth's rate resolved in those axes (phi about U, then theta about the east-west axis),

    w . c_1 = Omega c cos(phi) cos(theta) + (Omega s + phi') sin(theta)
    w . c_2 = -Omega c sin(phi) - theta'
    w . c_3 = -Omega c cos(phi) sin(theta) + (Omega s + phi') cos(theta)
    w_g = (Omega c cos(phi), -Omega c sin(phi), Omega s + phi'),   c = cos(lambda), s = sin(lambda).

The book's approximations follow when Omega is small against the precession rates:
the terms quadratic in Omega (the rotor and case turning with the Earth) drop, and so
does the inertia of the slow motion against the gyroscopic couple.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from analytic import ClosedForms

#: the Earth's sidereal rotation rate (rad/s), 2 pi / 86164.0905 s
EARTH_RATE = 7.2921159e-5

#: harmonics of the slow swing in :meth:`PendulousCompass.slow_period_at`: 6, so that the
#: orbit carries the 5th and 6th harmonics beyond the lab fit's three (the 5th of the
#: azimuth, 1.17e-9 rad at phi0 = 0.1 at a point of 7.1 kg m^2 gimbal, moved that fit's
#: period by -7.0e-11 and its centre by -1.27e-11 rad); at 4 the period agreed with 6 and 8
#: to 3.7e-12 relative there, 6 with 8 to 7e-17
SLOW_HARMONICS = 6


def _check_latitude(latitude: float) -> None:
    if not abs(latitude) < math.pi / 2:
        raise ValueError(
            f"latitude = {latitude:g} rad: at the poles (|lambda| = pi/2) the Earth's rate "
            "has no horizontal component and the gyrocompass has no north to seek"
        )


# ---- spin axis held horizontal, free in azimuth (7.14) ------------------------------------


def horizontal_period_gyroscopic(
    spin_momentum: float, azimuth_inertia: float, earth_rate: float, latitude: float
) -> float:
    """The book's period of a gyro whose spin axis is held horizontal, free in azimuth [s]:

    I_z phi'' + H Omega cos(lambda) phi = 0  =>  T = 2 pi sqrt(I_z / (H Omega cos(lambda))),

    H the spin angular momentum (kg m^2/s), I_z the moment of inertia of everything that
    turns in azimuth about the vertical (kg m^2), Omega the Earth's rate (rad/s) (7.14).
    Small amplitude, terms in Omega^2 neglected.
    """
    _check_latitude(latitude)
    return float(
        2 * np.pi * np.sqrt(azimuth_inertia / (spin_momentum * earth_rate * np.cos(latitude)))
    )


def horizontal_stiffnesses(
    spin_momentum: float,
    rotor_transverse: float,
    gimbal_inertias: tuple[float, float, float],
    earth_rate: float,
    latitude: float,
) -> tuple[float, float, float]:
    """(I_z, K0, kappa) of the exact azimuth equation of the horizontal gyro (7.14):

    I_z phi'' + K0 sin(phi) - kappa sin(phi) cos(phi) = 0,
    I_z = B + A_u,  K0 = H Omega cos(lambda),  kappa = (Omega cos(lambda))^2 (A_t + B - A_s),

    A_s, A_t, A_u the gimbal's moments about the spin axis, the horizontal axis across it
    and the vertical; B the rotor's transverse moment (kg m^2). kappa is the Earth's rate
    turning the rotor and gimbal with it (the "centrifugal" couple of a rotating frame).
    """
    _check_latitude(latitude)
    a_s, a_t, a_u = gimbal_inertias
    horizontal_rate = earth_rate * np.cos(latitude)
    return (
        float(rotor_transverse + a_u),
        float(spin_momentum * horizontal_rate),
        float(horizontal_rate**2 * (a_t + rotor_transverse - a_s)),
    )


def horizontal_period(
    spin_momentum: float,
    rotor_transverse: float,
    gimbal_inertias: tuple[float, float, float],
    earth_rate: float,
    latitude: float,
    amplitude: float,
) -> float:
    """Exact period of the horizontal gyro's azimuth swing of amplitude phi0 [s] (7.14).

    From the energy integral of I_z phi'' = -K0 sin(phi) + kappa sin(phi) cos(phi) and the
    substitution sin(phi/2) = k sin(u), k = sin(phi0/2) (as for the pendulum's K(k)):

    T = 4 sqrt(I_z) int_0^{pi/2} du / sqrt((1 - k^2 sin^2 u)(K0 - kappa (1 - k^2 - k^2 sin^2 u))).

    With kappa = 0 it is 4 sqrt(I_z/K0) K(k); at small amplitude 2 pi sqrt(I_z/(K0 - kappa)).
    """
    from scipy import integrate

    inertia, k0, kappa = horizontal_stiffnesses(
        spin_momentum, rotor_transverse, gimbal_inertias, earth_rate, latitude
    )
    k = math.sin(abs(amplitude) / 2)
    if k0 - kappa * (1 - k * k) <= 0 or k0 <= kappa:
        raise ValueError(
            "no north-seeking oscillation: the Earth-rate couple kappa exceeds "
            "the gyroscopic stiffness H Omega cos(lambda)"
        )

    def integrand(u: float) -> float:
        sin2 = math.sin(u) ** 2
        return 1 / math.sqrt((1 - k * k * sin2) * (k0 - kappa * (1 - k * k - k * k * sin2)))

    value, _ = integrate.quad(integrand, 0, math.pi / 2, epsabs=0, epsrel=1e-13, limit=200)
    return float(4 * math.sqrt(inertia) * value)


def horizontal_jacobi(
    inertia: float, k0: float, kappa: float, phi: np.ndarray, phi_rate: np.ndarray
) -> np.ndarray:
    """The Jacobi integral of the horizontal gyro, conserved when the Earth turns uniformly:

    E_J = I_z phi'^2 / 2 - K0 cos(phi) - kappa sin^2(phi) / 2   [J]   (7.14; Routh 9.x).
    """
    return 0.5 * inertia * phi_rate**2 - k0 * np.cos(phi) - 0.5 * kappa * np.sin(phi) ** 2


# ---- the pendulous (gravity-controlled) compass (7.14) ----------------------------------


def pendulous_period_gyroscopic(
    spin_momentum: float, pendulous_moment: float, g: float, earth_rate: float, latitude: float
) -> float:
    """The book's period of the pendulous gyrocompass [s] (7.14):

    H phi' = -m g l theta,  H theta' = H Omega cos(lambda) phi  =>
    T = 2 pi sqrt(H / (m g l Omega cos(lambda))),

    m l the pendulous mass times arm (kg m). Gyroscopic approximation: the case's inertia
    and the terms in Omega that the motion itself adds are neglected.
    """
    _check_latitude(latitude)
    return float(
        2 * np.pi * np.sqrt(spin_momentum / (pendulous_moment * g * earth_rate * np.cos(latitude)))
    )


def pendulous_tilt_gyroscopic(
    spin_momentum: float, pendulous_moment: float, g: float, earth_rate: float, latitude: float
) -> float:
    """The tilt at which the pendulous compass rests on the meridian, gyroscopic approx.:
    theta_e = H Omega sin(lambda) / (m g l)  [rad]: the pendulum's couple makes the axis
    precess about the vertical with the Earth's vertical rate (7.14)."""
    return float(spin_momentum * earth_rate * np.sin(latitude) / (pendulous_moment * g))


class PendulousCompass(metaclass=ClosedForms):
    """Exact reduced dynamics of the pendulous gyrocompass (7.14, Routh's procedure).

    Args:
      spin_momentum: H = C w3, absolute (kg m^2/s).
      case_inertias: (J1, J2, J3), kg m^2, about the pivot in the case's axes (spin, tilt,
        up), the case's own moments (pendulum included) plus the rotor's transverse B on
        J2 and J3 (not its axial C, carried by H).
      gimbal_inertias: (A1, A2, A3), kg m^2, the azimuth gimbal's about the pivot.
      pendulous_moment: m l, kg m (the case's mass times the depth of its centre below the
        pivot); g in m/s^2.
      earth_rate, latitude: Omega (rad/s), lambda (rad).
      tilt_damping: viscous coefficient c (N m s/rad) on the tilt bearing, torque -c theta'.
    """

    def __init__(
        self,
        *,
        spin_momentum: float,
        case_inertias: tuple[float, float, float],
        gimbal_inertias: tuple[float, float, float],
        pendulous_moment: float,
        g: float,
        earth_rate: float,
        latitude: float,
        tilt_damping: float = 0.0,
    ):
        _check_latitude(latitude)
        self.H = float(spin_momentum)
        self.J = np.asarray(case_inertias, dtype=float)
        self.A = np.asarray(gimbal_inertias, dtype=float)
        self.mgl = float(pendulous_moment * g)
        self.Omega = float(earth_rate)
        self.latitude = float(latitude)
        self.damping = float(tilt_damping)

    # the case's and the gimbal's angular velocities at zero relative rates, and the
    # columns that multiply (phi', theta'): w = w0(q) + E(q) q'
    def _w0(self, phi: complex, theta: complex) -> tuple:
        c, s = math.cos(self.latitude), math.sin(self.latitude)
        o = self.Omega
        w1 = o * c * np.cos(phi) * np.cos(theta) + o * s * np.sin(theta)
        w2 = -o * c * np.sin(phi)
        w3 = -o * c * np.cos(phi) * np.sin(theta) + o * s * np.cos(theta)
        wg = (o * c * np.cos(phi), -o * c * np.sin(phi), o * s)
        return (w1, w2, w3), wg

    def potential_gradient(self, phi: complex, theta: complex) -> np.ndarray:
        """d U0 / d(phi, theta), U0 = R at rest relative to the Earth (the negative of the
        potential): U0 = 1/2 sum J_i w_i^2 + H w_1 + 1/2 sum A_i wg_i^2 + m g l cos(theta)."""
        (w1, w2, w3), _ = self._w0(phi, theta)
        c = math.cos(self.latitude)
        o = self.Omega
        J1, J2, J3 = self.J
        A1, A2, _ = self.A
        w1_phi = -o * c * np.sin(phi) * np.cos(theta)
        w2_phi = -o * c * np.cos(phi)
        w3_phi = o * c * np.sin(phi) * np.sin(theta)
        d_phi = (
            J1 * w1 * w1_phi
            + J2 * w2 * w2_phi
            + J3 * w3 * w3_phi
            + self.H * w1_phi
            + (A2 - A1) * (o * c) ** 2 * np.sin(phi) * np.cos(phi)
        )
        d_theta = (J1 - J3) * w1 * w3 + self.H * w3 - self.mgl * np.sin(theta)
        return np.array([d_phi, d_theta])

    def gyroscopic_vector(self, phi: complex, theta: complex) -> np.ndarray:
        """b(q), the part of R linear in the rates: R = 1/2 q'^T M q' + b . q' + U0."""
        (w1, w2, w3), _ = self._w0(phi, theta)
        J1, J2, J3 = self.J
        b_phi = (
            J1 * w1 * np.sin(theta)
            + J3 * w3 * np.cos(theta)
            + self.H * np.sin(theta)
            + self.A[2] * self.Omega * math.sin(self.latitude)
        )
        b_theta = -J2 * w2
        return np.array([b_phi, b_theta])

    def mass_matrix(self, theta: float) -> np.ndarray:
        """M(theta) = [[J1 sin^2 + J3 cos^2 + A3, 0], [0, J2]]  (kg m^2)."""
        J1, J2, J3 = self.J
        return np.array(
            [[J1 * math.sin(theta) ** 2 + J3 * math.cos(theta) ** 2 + self.A[2], 0.0], [0.0, J2]]
        )

    def equilibrium(self) -> tuple[float, float]:
        """(phi_e, theta_e): the compass at rest relative to the Earth, on the meridian.

        phi_e = 0 (the mirror symmetry east-west); theta_e solves d U0/d theta = 0:
        (J1 - J3) Omega^2 cos(theta - lambda) sin(lambda - theta) + H Omega sin(lambda - theta)
        = m g l sin(theta),  near the gyroscopic H Omega sin(lambda)/(m g l).

        Solved once per compass and kept (:meth:`state_rate` reads it at every state: the
        normal form's ~400 evaluations had solved it each time).
        """
        rest = self.__dict__.get("_rest")
        if rest is None:
            rest = self._rest = self._solve_equilibrium()
        return rest

    def _solve_equilibrium(self) -> tuple[float, float]:
        """:meth:`equilibrium`, solved (Brent's method on d U0/d theta)."""
        from scipy import optimize

        def f(theta: float) -> float:
            return float(np.real(self.potential_gradient(0.0, theta)[1]))

        # the rest lies between the horizontal and the Earth's axis (theta = lambda), where
        # the pendulum's couple alone remains: f(lambda) = -m g l sin(lambda)
        low, high = sorted((0.0, self.latitude))
        if not f(low) * f(high) < 0:
            guess = pendulous_tilt_gyroscopic(self.H, self.mgl, 1.0, self.Omega, self.latitude)
            low, high = -abs(guess) * 2 - 0.1, abs(guess) * 2 + 0.1
        theta = optimize.brentq(f, low, high, xtol=1e-16, rtol=4 * np.finfo(float).eps)
        return 0.0, float(theta)

    def _complex_step(
        self, function: Callable[[np.ndarray], np.ndarray], q: np.ndarray
    ) -> np.ndarray:
        """Jacobian of an analytic vector function by the complex step (exact to roundoff)."""
        h = 1e-30
        columns = []
        for j in range(2):
            point = q.astype(complex)
            point[j] += 1j * h
            columns.append(np.imag(function(*point)) / h)
        return np.stack(columns, axis=1)

    def linearized(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, G, K) of M dq'' + G dq' + K dq = 0 about the equilibrium, q = (phi, theta).

        G = (db/dq)^T - db/dq (gyroscopic, skew) plus the damping diag(0, c);
        K = -d^2 U0 / dq^2. Lagrange's equations of R: d/dt(M q' + b) - dR/dq = Q.
        """
        q = np.array(self.equilibrium())
        db = self._complex_step(self.gyroscopic_vector, q)  # db[i, j] = d b_i / d q_j
        gyro = db - db.T
        stiffness = -self._complex_step(self.potential_gradient, q)
        stiffness = 0.5 * (stiffness + stiffness.T)
        damping = np.diag([0.0, self.damping])
        return self.mass_matrix(q[1]), gyro + damping, stiffness

    def modes(self) -> tuple[np.ndarray, np.ndarray]:
        """Eigenvalues (s, 1/s) of the linearized motion, sorted by |Im| (slow first, one of
        each conjugate pair, Im > 0), and the matching state eigenvectors (phi, theta, phi',
        theta'). s = -sigma + i w_d: sigma the decay rate, w_d the damped frequency."""
        from scipy import linalg

        mass, gyro, stiffness = self.linearized()
        inverse = np.linalg.inv(mass)
        system = np.block([[np.zeros((2, 2)), np.eye(2)], [-inverse @ stiffness, -inverse @ gyro]])
        values, vectors = linalg.eig(system)
        keep = np.flatnonzero(values.imag > 0)
        order = keep[np.argsort(values.imag[keep])]
        return values[order], vectors[:, order]

    def slow_period(self) -> float:
        """Period of the north-seeking (slow) mode, exact linearization [s]: 2 pi / w_d."""
        values, _ = self.modes()
        return float(2 * np.pi / values[0].imag)

    def nutation_frequency(self) -> float:
        """Angular frequency of the fast (nutation) mode [rad/s], about H / sqrt(J2 M_phi)."""
        values, _ = self.modes()
        return float(values[1].imag)

    def decay_rate(self) -> float:
        """sigma (1/s) of the slow mode: its amplitude goes as exp(-sigma t)."""
        values, _ = self.modes()
        return float(-values[0].real)

    def slow_mode_state(self, azimuth_amplitude: float) -> np.ndarray:
        """(phi, theta, phi', theta') at t = 0 on the slow mode alone, phi = phi_e + phi0:
        the real part of the complex mode scaled so that its azimuth is phi0 and real."""
        _, vectors = self.modes()
        mode = vectors[:, 0] / vectors[0, 0]
        phi_e, theta_e = self.equilibrium()
        return np.real(mode * azimuth_amplitude) + np.array([phi_e, theta_e, 0.0, 0.0])

    def mean_shift(self, azimuth_amplitude: float) -> np.ndarray:
        """The mean of (phi, theta) over the undamped slow swing of azimuth amplitude phi0,
        less the rest (rad), to second order in phi0 (7.14; the mean of a weakly nonlinear
        oscillation, as a pendulum's mean sits off its rest when its restoring couple is
        not odd).

        Averaged over a period, Lagrange's equations of R = q'^T M q'/2 + b.q' + U0 leave
        <dR/dq> = 0 (the time derivatives average out). Expanded about the rest q_e with
        q = q_e + dq + q1, q1 = Re(phi0 u e^{i w t}) the linear slow mode (u its shape,
        azimuth 1) and dq the constant shift:

        K dq = 1/2 U0_kij <q1_i q1_j> + b_j,ki <q1_i q1'_j> + 1/2 M_ij,k <q1'_i q1'_j>,

        K = -d^2 U0/dq^2, <Re(a e^{iwt}) Re(c e^{iwt})> = Re(a conj(c))/2. The third
        derivatives of U0 and the second of b are central differences (step 1e-4 rad) of
        their complex-step Jacobians, exact to about 1e-9 relative. Undamped only: a damped
        swing's shift decays with its amplitude squared.
        """
        if self.damping != 0:
            raise ValueError("mean_shift is the undamped swing's; this compass is damped")
        values, vectors = self.modes()
        omega = float(values[0].imag)
        shape = vectors[:2, 0] / vectors[0, 0] * azimuth_amplitude
        rate = 1j * omega * shape
        q = np.array(self.equilibrium())
        step = 1e-4

        def derivative(function: Callable[..., np.ndarray], k: int) -> np.ndarray:
            offset = np.zeros(2)
            offset[k] = step
            plus = self._complex_step(function, q + offset)
            minus = self._complex_step(function, q - offset)
            return (plus - minus) / (2 * step)

        def mean(a: np.ndarray, c: np.ndarray) -> np.ndarray:
            return 0.5 * np.real(np.outer(a, np.conj(c)))  # [i, j] = <Re a_i.. Re c_j..>

        positions, mixed, rates = mean(shape, shape), mean(shape, rate), mean(rate, rate)
        theta = q[1]
        J1, _, J3 = self.J
        force = np.zeros(2)
        for k in range(2):
            hessian_k = derivative(self.potential_gradient, k)  # [j, i] = U0_{j i k}
            db_k = derivative(self.gyroscopic_vector, k)  # [j, i] = b_{j, i k}
            mass_k = np.zeros((2, 2))
            if k == 1:
                mass_k[0, 0] = 2 * (J1 - J3) * math.sin(theta) * math.cos(theta)
            force[k] = (
                0.5 * np.sum(hessian_k * positions)
                + np.sum(db_k.T * mixed)
                + 0.5 * np.sum(mass_k * rates)
            )
        _, _, stiffness = self.linearized()
        return np.linalg.solve(stiffness, force)

    def state_rate(self, x: np.ndarray) -> np.ndarray:
        """x' = f(x) of the reduced equations (7.14) in the state x = (phi - phi_e,
        theta - theta_e, phi', theta') about the rest (rad, rad/s): the rates and the
        accelerations q'' = -M(theta)^-1 r, r = :meth:`equation_residual` at q'' = 0."""
        rest = np.array(self.equilibrium())
        q, rate = rest + x[:2], x[2:]
        force = self.equation_residual(q, rate, np.zeros(2))
        return np.concatenate([rate, np.linalg.solve(self.mass_matrix(q[1]), -force)])

    def slow_cubic_coefficient(
        self, step: float = 1e-3
    ) -> tuple[complex, complex, np.ndarray, np.ndarray]:
        """(s, kappa, kappa_seen, h11) of the slow mode's weakly nonlinear motion, damped or not
        (7.14; the normal form of a weakly nonlinear oscillation, as the pendulum's
        1 + phi0^2/16 is its undamped case (7.10)).

        On the slow mode's invariant surface the state is x = z v + z* v* + (h20 z^2 +
        2 h11 |z|^2 + h02 z*^2)/2 + (h21 z^2 z* + c.c.)/2 + ..., v the slow eigenvector
        with azimuth 1/2 (so that phi = Re z: |z| is the azimuth amplitude, rad), and the
        complex amplitude obeys z' = s z + kappa z |z|^2 + O(|z|^5): the amplitude rho
        decays at sigma - Re(kappa) rho^2 and the phase turns at w + Im(kappa) rho^2 (1/s,
        kappa in 1/(s rad^2)). With f(x) = L x + B(x, x)/2 + C(x, x, x)/6,

        (2 s - L) h20 = B(v, v),  (s + s* - L) h11 = B(v, v*),
        kappa = u^T G / 2,  G = C(v, v, v*) + B(v*, h20) + 2 B(v, h11),

        u the left eigenvector (u^T L = s u^T, u^T v = 1). The azimuth itself carries
        h21's share, phi = Re(z (1 + h21_phi |z|^2)) at that order, with h21/2 = (2 s + s*
        - L)^-1 (G/2 - v kappa) off the slow mode: while |z|^2 decays as exp(2 Re(s) t),
        each coordinate's own complex rate moves by kappa_seen_i = kappa + 2 Re(s) h21_i /
        u_i per rad^2 (u = 2 v the mode's shape; the same as kappa undamped): kappa_seen is
        (azimuth, tilt). h11 (azimuth, tilt; rad per rad^2) is the swing's second-order
        mean, h11 |z|^2 (undamped: :meth:`mean_shift`). B and C are central differences of
        :meth:`state_rate` along unit directions (``step``; their error is step^2
        relative, 1e-6, and the undamped -Im(kappa) phi0^2/w agreed with
        :meth:`slow_period_at`'s shift to 1e-5 relative at phi0 = 0.01 rad)."""
        origin = np.zeros(4)
        f0 = self.state_rate(origin)

        def along(direction: np.ndarray, order: int) -> np.ndarray:
            size = float(np.linalg.norm(direction))
            if size == 0:
                return np.zeros(4)
            u = direction / size * step
            if order == 2:
                value = self.state_rate(u) - 2 * f0 + self.state_rate(-u)
            else:
                value = (
                    self.state_rate(2 * u)
                    - 2 * self.state_rate(u)
                    + 2 * self.state_rate(-u)
                    - self.state_rate(-2 * u)
                ) / 2
            return value * (size / step) ** order

        def real_b(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            return (along(a + b, 2) - along(a - b, 2)) / 4

        def quadratic(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            return (
                real_b(a.real, b.real)
                - real_b(a.imag, b.imag)
                + 1j * (real_b(a.real, b.imag) + real_b(a.imag, b.real))
            )

        def cubic_aab(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            return (along(a + b, 3) - along(a - b, 3) - 2 * along(b, 3)) / 6

        def real_c(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
            return (
                along(a + b + c, 3)
                - along(a + b - c, 3)
                - along(a - b + c, 3)
                + along(a - b - c, 3)
            ) / 24

        def trilinear(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
            total = np.zeros(4, dtype=complex)
            for pa, fa in ((a.real, 1), (a.imag, 1j)):
                for pb, fb in ((b.real, 1), (b.imag, 1j)):
                    for pc, fc in ((c.real, 1), (c.imag, 1j)):
                        total += fa * fb * fc * real_c(pa, pb, pc)
            return total

        mass, gyro, stiffness = self.linearized()
        inverse = np.linalg.inv(mass)
        linear = np.block([[np.zeros((2, 2)), np.eye(2)], [-inverse @ stiffness, -inverse @ gyro]])
        values, vectors = np.linalg.eig(linear)
        slow = int(np.argmin(np.abs(values - self.modes()[0][0])))
        s = complex(values[slow])
        v = vectors[:, slow] / vectors[0, slow] / 2
        rows = np.linalg.inv(vectors)  # the left eigenvectors, rows[j] @ vectors[:, j] = 1
        left = rows[slow] / (rows[slow] @ v)
        r, m = v.real, v.imag
        # C(v, v, v*) of v = r + i m, by the trilinear form's symmetry
        cubic = along(r, 3) + cubic_aab(m, r) + 1j * (cubic_aab(r, m) + along(m, 3))
        h20 = np.linalg.solve(2 * s * np.eye(4) - linear, quadratic(v, v))
        h11 = np.linalg.solve(2 * s.real * np.eye(4) - linear, quadratic(v, v.conj()))
        g = cubic + quadratic(v.conj(), h20) + 2 * quadratic(v, h11)
        kappa = complex(left @ g) / 2
        parts = rows @ (g / 2 - v * kappa)
        parts[slow] = 0
        denominator = 2 * s + s.conjugate() - values
        denominator[slow] = 1.0  # its part is 0: undamped, 2 s + s* = s exactly
        h21 = 2 * vectors @ (parts / denominator)
        shape = 2 * v[:2]
        seen = kappa + 2 * s.real * h21[:2] / shape
        self._normal_form = {
            "step": step,
            "trilinear": trilinear,
            "quadratic": quadratic,
            "linear": linear,
            "values": values,
            "vectors": vectors,
            "rows": rows,
            "slow": slow,
            "v": v,
            "h20": h20,
            "h11": h11,
        }
        return s, kappa, seen, h11[:2]

    def start_nutation(
        self, azimuth_amplitude: float, step: float = 1e-3
    ) -> tuple[complex, complex, np.ndarray]:
        """(s_n, kappa_n, y) of the nutation that a start on the linear slow mode excites
        (7.14; the normal form of :meth:`slow_cubic_coefficient` with the nutation beside
        the slow mode): the start x0 = Re(phi0 u) lacks the slow surface's second-order
        terms (Re(h20) + h11) phi0^2, whose nutation part is y0 = r_n . x0's lack, r_n the
        nutation's left eigenvector; the nutation's complex rate is then s_n + kappa_n
        |z|^2 while the swing lasts, with

        kappa_n = r_n^T [C(v, v*, v_n) + B(v_n, h11) + B(v, h_zn*) + B(v*, h_zn)],
        (s + s_n - L) h_zn = B(v, v_n),  (s* + s_n - L) h_zn* = B(v*, v_n)

        (1/(s rad^2)); y (complex, shape (2,), rad) is the azimuth's and the tilt's
        nutation, Re(y e^(s_n t)) at its linear rate."""
        if getattr(self, "_normal_form", None) is None or self._normal_form["step"] != step:
            self.slow_cubic_coefficient(step)
        form = self._normal_form
        values, vectors, rows, slow = form["values"], form["vectors"], form["rows"], form["slow"]
        v, h20, h11 = form["v"], form["h20"], form["h11"]
        fast = int(np.argmax(values.imag))
        s, s_n = values[slow], values[fast]
        v_n = vectors[:, fast]
        left = rows[fast]
        eye = np.eye(4)
        quadratic, trilinear, linear = form["quadratic"], form["trilinear"], form["linear"]
        h_zn = np.linalg.solve((s + s_n) * eye - linear, quadratic(v, v_n))
        h_zbn = np.linalg.solve((s.conjugate() + s_n) * eye - linear, quadratic(v.conj(), v_n))
        g = (
            trilinear(v, v.conj(), v_n)
            + quadratic(v_n, h11)
            + quadratic(v, h_zbn)
            + quadratic(v.conj(), h_zn)
        )
        kappa_n = complex(left @ g / (left @ v_n))
        lack = -(h20.real + h11.real) * azimuth_amplitude**2
        y0 = complex(left @ lack / (left @ v_n))
        return complex(s_n), kappa_n, 2 * y0 * v_n[:2]

    def equation_residual(
        self, q: np.ndarray, rate: np.ndarray, acceleration: np.ndarray
    ) -> np.ndarray:
        """Lagrange's equations of R at one state (7.14), d/dt(M q' + b) - dR/dq + (0, c theta')
        (N m; zero on a motion): M q'' + M' q' - 1/2 q'^T M_q q' + (db/dq - db/dq^T) q'
        - dU0/dq + (0, c theta'), q = (phi, theta)."""
        theta = float(q[1])
        J1, _, J3 = self.J
        mass_slope = 2 * (J1 - J3) * math.sin(theta) * math.cos(theta)  # d M_phiphi / d theta
        db = self._complex_step(self.gyroscopic_vector, np.asarray(q, dtype=float))
        v = np.asarray(rate, dtype=float)
        inertia = self.mass_matrix(theta) @ acceleration + np.array(
            [mass_slope * v[1] * v[0], -0.5 * mass_slope * v[0] ** 2]
        )
        force = np.real(self.potential_gradient(q[0], q[1]))
        return inertia + (db - db.T) @ v - force + np.array([0.0, self.damping * v[1]])

    def equation_residuals(
        self, q: np.ndarray, rate: np.ndarray, acceleration: np.ndarray
    ) -> np.ndarray:
        """:meth:`equation_residual` at n states at once (N m, shape (2, n)): the columns of
        q = (phi, theta), q' and q'' (each shape (2, n)) are the states, the same formula
        term by term on arrays (M is diagonal; db/dq by the complex step, the gyroscopic
        term (db/dq - db/dq^T) q' is ((b_phi,theta - b_theta,phi) theta',
        -(b_phi,theta - b_theta,phi) phi')). The harmonic balance's residual over its
        4K + 4 points a period in one pass (a Python loop over them had cost 20x)."""
        phi, theta = (np.asarray(row, dtype=float) for row in q)
        v = np.asarray(rate, dtype=float)
        a = np.asarray(acceleration, dtype=float)
        J1, J2, J3 = self.J
        sin, cos = np.sin(theta), np.cos(theta)
        mass_slope = 2 * (J1 - J3) * sin * cos  # d M_phiphi / d theta
        h = 1e-30
        b_phi_theta = np.imag(self.gyroscopic_vector(phi.astype(complex), theta + 1j * h)[0]) / h
        b_theta_phi = np.imag(self.gyroscopic_vector(phi + 1j * h, theta.astype(complex))[1]) / h
        curl = b_phi_theta - b_theta_phi
        force = np.real(self.potential_gradient(phi, theta))
        inertia = np.array(
            [
                (J1 * sin**2 + J3 * cos**2 + self.A[2]) * a[0] + mass_slope * v[1] * v[0],
                J2 * a[1] - 0.5 * mass_slope * v[0] ** 2,
            ]
        )
        gyroscopic = np.array([curl * v[1], -curl * v[0]])
        return inertia + gyroscopic - force + np.array([np.zeros_like(theta), self.damping * v[1]])

    def slow_period_at(self, azimuth_amplitude: float, harmonics: int = SLOW_HARMONICS) -> float:
        """Period [s] of the undamped slow swing at azimuth amplitude phi0, to all orders in
        phi0 (:meth:`slow_orbit`)."""
        return self.slow_orbit(azimuth_amplitude, harmonics)[0]

    def slow_orbit(
        self, azimuth_amplitude: float, harmonics: int = SLOW_HARMONICS
    ) -> tuple[float, np.ndarray]:
        """Period [s] of the undamped slow swing at azimuth amplitude phi0, to all orders in
        phi0: the periodic orbit that continues the linear slow mode (Lyapunov's centre
        theorem; the nutation is no multiple of it), by harmonic balance on the exact
        reduced equations (:meth:`equation_residual`).

        q(t) = c_0 + sum_{k=1..K} (a_k cos(k w t) + b_k sin(k w t)) for phi and theta; the
        equations' Fourier components 0..K (Galerkin, on 4K + 4 points a period) vanish,
        with the orbit started at a turning point of the azimuth, phi(0) = phi_e + phi0,
        phi'(0) = 0 (as the labs start it); unknowns the c, a, b and w, solved by least
        squares from the linear mode. The harmonics dropped beyond K change w by about the
        square of the (K+1)-th one, phi0^(2K+2) relative (1e-14 at phi0 = 0.1, K = 6;
        K = 4, 6 and 8 agreed to 3.7e-12 at a seeded point there, 6 and 8 to 7e-17). In
        the gyroscopic limit it is the pendulum's T_lin (1 + phi0^2/16 + ...) (7.10); away
        from it the Earth rate, the tilt's inertia and the rest tilt change the phi0^2
        coefficient: at spin 200 rad/s, m l = 1 kg m it is 1.63/16.

        Returns (T [s], the orbit's state (phi, theta, phi', theta') at t = 0).
        """
        from scipy import optimize

        if self.damping != 0:
            raise ValueError("slow_orbit is the undamped swing's; this compass is damped")
        values, vectors = self.modes()
        omega = float(values[0].imag)
        shape = vectors[:2, 0] / vectors[0, 0]
        rest = np.array(self.equilibrium())
        count = 4 * harmonics + 4
        tau = 2 * math.pi * np.arange(count) / count
        k = np.arange(1, harmonics + 1)
        cosines, sines = np.cos(np.outer(tau, k)), np.sin(np.outer(tau, k))

        def equations(x: np.ndarray) -> np.ndarray:
            w, c = x[-1], x[:-1].reshape(2, 2 * harmonics + 1)
            a, b = c[:, 1 : harmonics + 1], c[:, harmonics + 1 :]
            q = c[:, :1] + a @ cosines.T + b @ sines.T
            rate = w * (-(a * k) @ sines.T + (b * k) @ cosines.T)
            acceleration = -(w**2) * ((a * k**2) @ cosines.T + (b * k**2) @ sines.T)
            residual = self.equation_residuals(q, rate, acceleration)
            components = np.concatenate(
                [
                    residual.mean(axis=1)[:, None],
                    2 * residual @ cosines / count,
                    2 * residual @ sines / count,
                ],
                axis=1,
            )
            start = [c[0, 0] + a[0].sum() - rest[0] - azimuth_amplitude, (b[0] * k).sum()]
            # in units of phi0: least_squares' gtol is absolute, and a residual of size
            # phi0 met it at the linear guess (phi0 = 1e-4, 1.25e-4 rad at a seeded point:
            # the shift 0 returned for 6.2e-10, 9.7e-10 relative, the lab's period off by it)
            return np.concatenate([components.ravel() / self.mgl, start]) / azimuth_amplitude

        guess = np.zeros((2, 2 * harmonics + 1))
        guess[:, 0] = rest
        guess[:, 1] = np.real(shape) * azimuth_amplitude
        guess[:, harmonics + 1] = -np.imag(shape) * azimuth_amplitude
        solution = optimize.least_squares(
            equations,
            np.concatenate([guess.ravel(), [omega]]),
            x_scale="jac",
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
        )
        w, c = solution.x[-1], solution.x[:-1].reshape(2, 2 * harmonics + 1)
        self._series = (float(azimuth_amplitude), harmonics, float(w), c)
        start = c[:, 0] + c[:, 1 : harmonics + 1].sum(axis=1)
        start_rate = w * (c[:, harmonics + 1 :] * k).sum(axis=1)
        return float(2 * math.pi / w), np.concatenate([start, start_rate])

    def slow_orbit_series(
        self, azimuth_amplitude: float, harmonics: int = SLOW_HARMONICS
    ) -> tuple[float, np.ndarray]:
        """(w [rad/s], c) of :meth:`slow_orbit`'s periodic orbit (7.14): c[i] = (c_0, a_1..a_K,
        b_1..b_K) of q_i(t) = c_0 + sum_k a_k cos(k w t) + b_k sin(k w t), rad, i = 0 the
        azimuth, 1 the tilt, t = 0 at the azimuth's turning point phi_e + phi0. The k-th
        harmonic's amplitude grows as phi0^k (the quadratic couplings' k-fold products)."""
        cached = getattr(self, "_series", None)
        if cached is None or cached[:2] != (float(azimuth_amplitude), harmonics):
            self.slow_orbit(azimuth_amplitude, harmonics)
        _, _, w, c = self._series
        return w, c.copy()


def dimensionless_period(
    period: float,
    spin_momentum: float,
    pendulous_moment: float,
    g: float,
    earth_rate: float,
    latitude: float,
) -> float:
    """The theory of models' period group (1.8): Pi_T = T sqrt(m g l Omega cos(lambda) / H).

    2 pi for the book's pendulous compass whatever its size and Earth rate; a scaled model
    with the same Pi_T as the prototype (and the same small distortion groups) has the same
    motion in units of its own time scale.
    """
    return float(
        period * np.sqrt(pendulous_moment * g * earth_rate * np.cos(latitude) / spin_momentum)
    )


def distortion_factor(compass: PendulousCompass) -> float:
    """Pi_T(exact) / 2 pi: how far the exact linearized period of ``compass`` sits from the
    book's, through the groups the scaling changes: Omega cos(lambda) H/(m g l) (the Earth
    rate against the pendulum's precession rate), Omega J/H (the Earth rate against the
    spin) and w J/H (the slow motion's own inertia) (1.8, 7.14). The first order terms:
    T/T_book = 1 - Omega cos(lambda) H / (2 m g l) + ..."""
    book = pendulous_period_gyroscopic(compass.H, compass.mgl, 1.0, compass.Omega, compass.latitude)
    return compass.slow_period() / book


def elliptic_period(inertia: float, stiffness: float, amplitude: float) -> float:
    """4 sqrt(I/K) K(k), k = sin(phi0/2): the period of I phi'' + K sin(phi) = 0 [s]."""
    from scipy import special

    k = math.sin(abs(amplitude) / 2)
    return float(4 * math.sqrt(inertia / stiffness) * special.ellipk(k * k))
