"""The symmetric heavy top on a fixed point, the sleeping top and the gyroscope.

Housner & Hudson, *Applied Mechanics: Dynamics*, 7.13 (motion of a top; steady
precession; the gyroscope and its approximate precession rate). Symbols:

* m [kg], g [m/s^2], l [m] the distance from the fixed point to the centre of mass;
* I1 [kg m^2] the transverse moment of inertia ABOUT THE FIXED POINT (I1_cm + m l^2),
  I3 [kg m^2] the axial moment;
* theta [rad] the tilt of the symmetry axis from the upward vertical, phi the precession
  (azimuth) angle, w3 [rad/s] the total spin component along the symmetry axis,
  w3 = psi' + phi' cos(theta), which is conserved.

Integrals (Euler angles): the momentum about the symmetry axis p_psi = I3 w3, about the
vertical p_phi = I1 phi' sin^2 theta + I3 w3 cos theta, and the energy
E = I1 (theta'^2 + phi'^2 sin^2 theta)/2 + I3 w3^2/2 + m g l cos theta.
With u = cos(theta), a = I3 w3 / I1, b = p_phi / I1, beta = 2 m g l / I1 and
alpha = (2 E - I3 w3^2)/I1 they give the cubic
    u'^2 = f(u) = (1 - u^2)(alpha - beta u) - (b - a u)^2,
whose roots u1 <= u2 in [-1, 1] bound the nutation; phi' = (b - a u)/(1 - u^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analytic import ClosedForms


def pivot_inertia(inertia_transverse_cm: float, mass: float, arm: float) -> float:
    """Transverse moment about the fixed point, I1 = I1_cm + m l^2 (parallel axes, 7.5)
    [kg m^2]."""
    return inertia_transverse_cm + mass * arm**2


# ---- steady precession ---------------------------------------------------------------


def precession_discriminant(
    inertia_transverse: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    tilt: float,
    spin: float,
) -> float:
    """D = (I3 w3)^2 - 4 I1 cos(theta) m g l of the steady-precession quadratic (7.13)
    [(kg m^2/s)^2]; steady precession at this tilt needs D >= 0."""
    return (inertia_axial * spin) ** 2 - 4 * inertia_transverse * math.cos(tilt) * mass * g * arm


def minimum_spin_for_steady_precession(
    inertia_transverse: float, inertia_axial: float, mass: float, g: float, arm: float, tilt: float
) -> float:
    """Least |w3| at which steady precession at tilt theta exists (7.13) [rad/s]:
    w3_min = sqrt(4 I1 m g l cos theta) / I3 for theta < 90 deg, 0 at or below the
    horizontal (the quadratic's roots are then real for any spin)."""
    c = math.cos(tilt)
    return math.sqrt(4 * inertia_transverse * mass * g * arm * c) / inertia_axial if c > 0 else 0.0


def steady_precession_rates(
    inertia_transverse: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    tilt: float,
    spin: float,
) -> tuple[float, float]:
    """Both steady-precession rates (slow, fast) at tilt theta and spin w3 (7.13) [rad/s].

    theta = const needs theta'' = 0 in Lagrange's theta equation, which for
    sin(theta) != 0 is the quadratic in Omega = phi'
        I1 cos(theta) Omega^2 - I3 w3 Omega + m g l = 0,
    Omega = [I3 w3 -+ sqrt(D)] / (2 I1 cos theta), D = (I3 w3)^2 - 4 I1 m g l cos theta.
    The slow root is written 2 m g l / (I3 w3 + sign(w3) sqrt(D)) (no cancellation); it
    tends to the gyroscopic m g l/(I3 w3) for a fast top. The fast root tends to
    I3 w3 / (I1 cos theta); it is infinite (returned as inf) on the horizontal, negative
    (retrograde) below it.

    Raises:
      ValueError: D < 0 (the spin is too low for any steady precession at this tilt).
    """
    d = precession_discriminant(inertia_transverse, inertia_axial, mass, g, arm, tilt, spin)
    if d < 0:
        raise ValueError(
            f"no steady precession: (I3 w3)^2 = {(inertia_axial * spin) ** 2:.6g} < "
            f"4 I1 m g l cos(theta) = {(inertia_axial * spin) ** 2 - d:.6g}"
        )
    h = inertia_axial * spin
    big = h + math.copysign(math.sqrt(d), h)
    slow = 2 * mass * g * arm / big
    c = math.cos(tilt)
    # on the horizontal (cos(pi/2) rounds to 6e-17, not 0) the fast root is infinite
    fast = big / (2 * inertia_transverse * c) if abs(c) > 1e-12 else math.inf
    return slow, fast


def steady_nutation_frequency(
    inertia_transverse: float, inertia_axial: float, tilt: float, spin: float, rate: float
) -> float:
    """Frequency of small nutations about a steady precession (7.13) [rad/s]:

        w_n^2 = (a - 2 Omega cos(theta))^2 + Omega^2 sin^2(theta),  a = I3 w3 / I1,

    Omega the steady rate at tilt theta (either root). Lagrange's theta equation at fixed
    p_phi, I1 theta'' = I1 phi'^2 sin cos - I3 w3 phi' sin + m g l sin with
    phi' = (p_phi - I3 w3 cos)/(I1 sin^2), linearized about theta0 (m g l eliminated by
    the quadratic). On the slow root of a fast top w_n -> a, the fast nutation; where the
    roots merge (a = 2 Omega cos(theta), the least spin) w_n = Omega sin(theta), and
    a - 2 Omega cos(theta) = +- sqrt(D)/I1 on the slow and fast root."""
    a = inertia_axial * spin / inertia_transverse
    return math.hypot(a - 2 * rate * math.cos(tilt), rate * math.sin(tilt))


def gyroscopic_precession(
    inertia_axial: float, mass: float, g: float, arm: float, spin: float
) -> float:
    """The gyroscopic approximation Omega = m g l / (I3 w3) (7.13) [rad/s]: the torque
    m g l sin(theta) turning H = I3 w3 (the spin part alone) at dH/dt = Omega H sin theta.
    Exact on the horizontal; elsewhere its relative error is about
    I1 m g l cos(theta) / (I3 w3)^2 (the neglected I1 Omega^2 cos(theta) term)."""
    return mass * g * arm / (inertia_axial * spin)


# ---- released top: nutation ------------------------------------------------------------


@dataclass(frozen=True)
class Nutation(metaclass=ClosedForms):
    """The nutation of a heavy top (7.13): bounds, period and mean precession rate."""

    #: roots of the cubic f(u), ascending: u1 <= u2 bound the motion, u3 >= 1
    roots: tuple[float, float, float]
    theta_min: float  # rad, = acos(u2)
    theta_max: float  # rad, = acos(u1)
    period: float  # s, of theta(t)
    mean_precession_rate: float  # rad/s, phi' averaged over a nutation period
    a: float  # I3 w3 / I1, rad/s
    b: float  # p_phi / I1, rad/s
    alpha: float  # 1/s^2
    beta: float  # 2 m g l / I1, 1/s^2


def _polish(coefficients: np.ndarray, root: float) -> float:
    """Two Newton steps on the cubic: np.roots is accurate to about eps/|f'|."""
    d = np.polyder(coefficients)
    for _ in range(3):
        slope = np.polyval(d, root)
        if slope == 0:
            break
        root -= np.polyval(coefficients, root) / slope
    return float(root)


def nutation(
    inertia_transverse: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    spin: float,
    tilt: float,
    tilt_rate: float = 0.0,
    precession_rate: float = 0.0,
    *,
    with_precession: bool = True,
) -> Nutation:
    """Nutation of a top started at tilt theta0 with theta0', phi0' and spin w3 (7.13).

    f(u) = beta u^3 - (alpha + a^2) u^2 + (2 a b - beta) u + (alpha - b^2)
         = beta (u - u1)(u - u2)(u - u3);
    the bounds are theta = acos(u2) .. acos(u1); the period, from dt = du / sqrt(f),
        T = 2 int_{u1}^{u2} du / sqrt(f(u)) = 4 K(m) / sqrt(beta (u3 - u1)),
        m = (u2 - u1)/(u3 - u1)   (complete elliptic integral of the first kind);
    the mean precession rate (2/T) int_{u1}^{u2} phi'(u) du / sqrt(f(u)) with
    phi' = (b - a u)/(1 - u^2) = [(b - a)/(1 - u) + (b + a)/(1 + u)] / 2, whose two
    integrals are complete elliptic integrals of the third kind: with
    u = u1 + (u2 - u1) sin^2(chi),
        int du / ((1 -+ u) sqrt(f)) = 2 Pi(n_-+ | m) / ((1 -+ u1) sqrt(beta (u3 - u1))),
        n_- = (u2 - u1)/(1 - u1),  n_+ = -(u2 - u1)/(1 + u1),
    Pi(n | m) = R_F(0, 1 - m, 1) + (n/3) R_J(0, 1 - m, 1, 1 - n) (Carlson's forms, exact
    even when the axis passes close to the vertical, n_- -> 1, where a quadrature of the
    peaked phi' struggles; :func:`mean_precession_quadrature` is the independent check).
    When theta0' = 0, u0 = cos(theta0) is a root: the cubic is deflated by it exactly.
    ``with_precession=False`` leaves mean_precession_rate nan (not needed by the caller).
    """
    start = _released(
        inertia_transverse, inertia_axial, mass, g, arm, spin, tilt, tilt_rate, precession_rate
    )
    a, d0, _, _, _, _, beta, period = start.arguments
    u0 = math.cos(tilt)
    u1, u2, u3 = start.roots
    b = d0 + a * u0
    alpha = tilt_rate**2 + precession_rate**2 * math.sin(tilt) ** 2 + beta * u0

    mean_rate = math.nan
    if with_precession:
        mean_rate = _mean_precession(*start.arguments)
    return Nutation(
        roots=(u1, u2, u3),
        theta_min=math.acos(u2),
        theta_max=math.acos(u1),
        period=float(period),
        mean_precession_rate=mean_rate,
        a=a,
        b=b,
        alpha=alpha,
        beta=beta,
    )


@dataclass(frozen=True)
class _Released:
    """The released top's depths and the mean precession's arguments (:func:`_released`)."""

    #: (a, d0, 1 - u0, x1, x2, x3, beta, T): :func:`_mean_precession`'s arguments
    arguments: tuple[float, float, float, float, float, float, float, float]
    #: the cubic's roots u1 <= u2 <= u3, the bounds clamped to [-1, 1]
    roots: tuple[float, float, float]


def _released(
    inertia_transverse: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    spin: float,
    tilt: float,
    tilt_rate: float,
    precession_rate: float,
) -> _Released:
    """The cubic's depths x = u0 - u below the start (x1 >= x2 >= x3, the bounds clamped to
    u in [-1, 1]) and the period T = 4 K(m)/sqrt(beta (x1 - x3)), m = (x1 - x2)/(x1 - x3),
    with a = I3 w3/I1, d0 = phi0' sin^2(theta0), 1 - u0 = 2 sin^2(theta0/2) (without
    cancellation near the vertical), beta = 2 m g l/I1 (7.13)."""
    from scipy import special

    i1, i3 = inertia_transverse, inertia_axial
    u0 = math.cos(tilt)
    s2 = math.sin(tilt) ** 2
    one_minus_u0 = 2 * math.sin(tilt / 2) ** 2
    a = i3 * spin / i1
    beta = 2 * mass * g * arm / i1
    # u = u0 - x: the deepest point is u1, the shallowest u2, the root above 1 is u3
    x1, x2, x3 = _nutation_depths(a, beta, u0, s2, tilt_rate, precession_rate)
    u1, u2, u3 = u0 - x1, u0 - x2, u0 - x3
    if u1 < -1.0:
        u1, x1 = -1.0, u0 + 1.0
    if u2 > 1.0:
        u2, x2 = 1.0, -one_minus_u0
    m = (x1 - x2) / (x1 - x3)
    period = float(4 * special.ellipk(m) / math.sqrt(beta * (x1 - x3)))
    return _Released(
        (a, precession_rate * s2, one_minus_u0, x1, x2, x3, beta, period), (u1, u2, u3)
    )


def mean_precession_condition(
    inertia_transverse: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    spin: float,
    tilt: float,
    tilt_rate: float = 0.0,
    precession_rate: float = 0.0,
) -> float:
    """The condition number of :func:`nutation`'s mean precession rate in its own
    arguments, kappa = sum_i |z_i d ln(mean phi')/d z_i| over z = (a, d0, 1 - u0, x1, x2,
    x3, beta, T) (:func:`_released`), by central differences over 1e-6 of each [1].

    Each argument is rounded (to an ulp or a few, the depths polished to that), so the
    float mean rate errs by about eps kappa: its sum cancels where the mean is a small
    remainder of the axis's loops (d0 (I- + I+) against a (below + above), kappa about
    the loop gain max|phi'|/(2 pi |mean phi'|)), and 1 -+ u at a bound near the vertical
    is (1 -+ u0) -+ x, a difference (eps x/(1 + u1) relative: 4e-13 at theta_max =
    pi - 0.022). Against 40-digit mpmath at 13 points (the defaults, 10 seeded released
    tops, two thrown oblate ones; kappa 2.6 to 1.9e8): 0.007 to 0.94 of eps kappa."""
    start = _released(
        inertia_transverse, inertia_axial, mass, g, arm, spin, tilt, tilt_rate, precession_rate
    )
    arguments = list(start.arguments)
    base = _mean_precession(*arguments)
    condition = 0.0
    for index, value in enumerate(arguments):
        if value == 0.0:  # an exact zero carries no rounding
            continue
        up, down = list(arguments), list(arguments)
        up[index] = value * (1 + 1e-6)
        down[index] = value * (1 - 1e-6)
        slope = (_mean_precession(*up) - _mean_precession(*down)) / (2e-6 * base)
        condition += abs(slope)
    return condition


def _nutation_depths(
    a: float, beta: float, u0: float, s2: float, tilt_rate: float, precession_rate: float
) -> tuple[float, float, float]:
    """The roots of f in the depth x = u0 - u below the start, descending (x1 >= x2 >= x3).

    f(u0 - x) = (c0 + beta x)(s^2 + 2 u0 x - x^2) - (d0 + a x)^2, with c0 = theta0'^2 +
    phi0'^2 s^2 and d0 = phi0' s^2 (s = sin theta0), is the cubic
        -beta x^3 + (2 beta u0 - c0 - a^2) x^2 + (beta s^2 + 2 u0 c0 - 2 a d0) x + theta0'^2 s^2,
    whose coefficients carry no cancellation: the nutation's depth, about beta s^2/a^2 for a
    fast top, is found to full relative precision (in u the cubic's coefficients cancel to
    that depth: 1.7e-9 relative lost at I3 w3/I1 = 268). Released with theta0' = 0, x = 0
    is a root and the quadratic is solved by the stable formula; else Newton polishes the
    companion-matrix roots."""
    c0 = tilt_rate**2 + precession_rate**2 * s2
    d0 = precession_rate * s2
    cubic = np.array(
        [-beta, 2 * beta * u0 - c0 - a * a, beta * s2 + 2 * u0 * c0 - 2 * a * d0, tilt_rate**2 * s2]
    )
    if tilt_rate == 0.0:
        qa, qb, qc = cubic[:3]
        q = -0.5 * (qb + math.copysign(math.sqrt(qb * qb - 4 * qa * qc), qb))
        others = [q / qa, qc / q]
        roots = [0.0, *(_polish(cubic, r) for r in others)]
    else:
        roots = [_polish(cubic, r) for r in np.roots(cubic).real]
    x1, x2, x3 = sorted(roots, reverse=True)
    return float(x1), float(x2), float(x3)


def _mean_precession(
    a: float,
    d0: float,
    one_minus_u0: float,
    x1: float,
    x2: float,
    x3: float,
    beta: float,
    period: float,
) -> float:
    """phi' averaged over a nutation period [rad/s], from the depths x = u0 - u.

    phi' = (b - a u)/(1 - u^2) = (d0 + a x)/(1 - u^2), d0 = phi0' sin^2(theta0); with
    I+- = int du/((1 +- u) sqrt f) (Carlson's Pi, see :func:`nutation`) and
    I0 = int du/sqrt f = T/2 over [u1, u2],
        int x/(1 - u^2) du/sqrt f = [I0 - (1 - u0) I-]/2 + [(1 + u0) I+ - I0]/2,
    and each bracket is written with Pi(n | m) - K(m) = (n/3) R_J(0, 1 - m, 1, 1 - n) so
    that no O(1) terms cancel to the O(x) result (the partial fractions (b -+ a)/(1 -+ u)
    lose the ratio of the nutation's depth to 1 - u0 that way)."""
    from scipy import special

    width = x1 - x2
    m = width / (x1 - x3)
    scale = 2 / math.sqrt(beta * (x1 - x3))
    one_minus_u1 = one_minus_u0 + x1
    one_plus_u1 = 2 - one_minus_u0 - x1
    one_minus_u2 = one_minus_u0 + x2
    n_minus, n_plus = width / one_minus_u1, -width / one_plus_u1
    k = float(special.ellipk(m))
    rj_minus = float(special.elliprj(0.0, 1 - m, 1.0, one_minus_u2 / one_minus_u1))
    rj_plus = float(special.elliprj(0.0, 1 - m, 1.0, 1 - n_plus))
    pi_minus = k + n_minus / 3 * rj_minus
    pi_plus = k + n_plus / 3 * rj_plus
    i_minus = scale * pi_minus / one_minus_u1
    i_plus = scale * pi_plus / one_plus_u1
    # I0 - (1 - u0) I- = scale/(1 - u1) [x1 K - (1 - u0) (n-/3) R_J(n-)]
    below = scale / one_minus_u1 * (x1 * k - one_minus_u0 * n_minus / 3 * rj_minus)
    # (1 + u0) I+ - I0 = scale/(1 + u1) [x1 K + (1 + u0) (n+/3) R_J(n+)]
    above = scale / one_plus_u1 * (x1 * k + (2 - one_minus_u0) * n_plus / 3 * rj_plus)
    swept = d0 * (i_minus + i_plus) + a * (below + above)
    return float(swept / period)


def mean_precession_quadrature(n: Nutation) -> float:
    """The mean precession rate (2/T) int phi'(u) du / sqrt(f) by quadrature after
    u = u1 + (u2 - u1) sin^2(chi) (du / sqrt(f) = 2 d chi / sqrt(beta (u3 - u))): an
    independent check of the elliptic form of :func:`nutation` (7.13) [rad/s]."""
    from scipy import integrate

    u1, u2, u3 = n.roots

    def integrand(chi: float) -> float:
        u = u1 + (u2 - u1) * math.sin(chi) ** 2
        return (n.b - n.a * u) / (1 - u * u) * 2 / math.sqrt(n.beta * (u3 - u))

    swept, _ = integrate.quad(integrand, 0, math.pi / 2, epsabs=0, epsrel=1e-12, limit=200)
    return 2 * swept / n.period


def tilt_history(n: Nutation, t: np.ndarray, since_least: float = 0.0) -> np.ndarray:
    """The exact tilt theta(t) of a nutating top (7.13) [rad], (n,):

        u(t) = u1 + (u2 - u1) sn^2(lambda (t + t0) + K | m)
             = u1 + (u2 - u1) cn^2 / dn^2 (lambda (t + t0) | m),
        lambda = sqrt(beta (u3 - u1)) / 2,  m = (u2 - u1)/(u3 - u1):
    then u - u1 = (u2 - u1) sn^2, u2 - u = (u2 - u1) cn^2, u3 - u = (u3 - u1) dn^2 (of the
    shifted argument) and u'^2 = beta (u - u1)(u2 - u)(u3 - u); the period is
    2K/lambda, that of :func:`nutation`. ``since_least`` = t0, the time since the axis
    was last at its least tilt theta_min (0 for a top released from rest, which starts
    there)."""
    from scipy import special

    u1, u2, u3 = n.roots
    lam = math.sqrt(n.beta * (u3 - u1)) / 2
    m = (u2 - u1) / (u3 - u1)
    _, cn, dn, _ = special.ellipj(lam * (np.asarray(t, dtype=float) + since_least), m)
    return np.arccos(np.clip(u1 + (u2 - u1) * (cn / dn) ** 2, -1.0, 1.0))


def time_since_least_tilt(n: Nutation, tilt: float, tilt_rate: float) -> float:
    """t0 of :func:`tilt_history` for a start at ``tilt`` with ``tilt_rate`` (7.13) [s]: the time
    from theta_min to theta0, negative if the tilt is falling back toward theta_min, half
    a period if the start is the other turning point."""
    if tilt_rate == 0.0:
        return (
            0.0
            if abs(math.cos(tilt) - n.roots[1]) <= abs(math.cos(tilt) - n.roots[0])
            else n.period / 2
        )
    t0 = time_to_tilt(n, tilt)
    return t0 if tilt_rate > 0 else -t0


def nutation_period_quadrature(n: Nutation) -> float:
    """T = 2 int du / sqrt(f(u)) by quadrature (the same substitution as :func:`nutation`):
    an independent check of the elliptic-integral form (7.13) [s]."""
    from scipy import integrate

    u1, u2, u3 = n.roots
    value, _ = integrate.quad(
        lambda chi: 2 / math.sqrt(n.beta * (u3 - u1 - (u2 - u1) * math.sin(chi) ** 2)),
        0,
        math.pi / 2,
        epsabs=0,
        epsrel=1e-13,
    )
    return 2 * value


def time_to_tilt(n: Nutation, tilt: float) -> float:
    """Time for the axis to go from its least tilt theta_min to ``tilt`` (7.13) [s]:
    t = int_{u}^{u2} du / sqrt(f(u)) = int_{chi}^{pi/2} 2 d chi / sqrt(beta (u3 - u)),
    with u = u1 + (u2 - u1) sin^2(chi); half the nutation period at ``tilt`` = theta_max,
    infinite beyond it (the axis never gets there)."""
    from scipy import integrate

    u1, u2, u3 = n.roots
    u = math.cos(tilt)
    if u > u2:
        return 0.0
    if u < u1:
        return math.inf
    chi = math.asin(math.sqrt((u - u1) / (u2 - u1)))
    value, _ = integrate.quad(
        lambda c: 2 / math.sqrt(n.beta * (u3 - u1 - (u2 - u1) * math.sin(c) ** 2)),
        chi,
        math.pi / 2,
        epsabs=0,
        epsrel=1e-10,
    )
    return value


def fast_top_nutation(
    inertia_transverse: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    spin: float,
    tilt: float,
) -> dict[str, float]:
    """The fast-top limit of a top released with theta0' = phi0' = 0 (7.13):
    nutation frequency a = I3 w3 / I1, amplitude in u: beta sin^2(theta0) / a^2 (u falls
    from u0 by that much), mean precession beta / (2 a) = m g l / (I3 w3)."""
    a = inertia_axial * spin / inertia_transverse
    beta = 2 * mass * g * arm / inertia_transverse
    return {
        "frequency": a,
        "u_drop": beta * math.sin(tilt) ** 2 / a**2,
        "mean_precession_rate": beta / (2 * a),
    }


# ---- sleeping top ----------------------------------------------------------------------


def sleeping_threshold_spin(
    inertia_transverse: float, inertia_axial: float, mass: float, g: float, arm: float
) -> float:
    """Least spin for which the upright ("sleeping") top is stable (7.13) [rad/s]:
    (I3 w3)^2 > 4 I1 m g l, i.e. w3 > sqrt(4 I1 m g l) / I3, I1 about the fixed point.
    From the linearized motion xi = theta e^{i phi}: I1 xi'' - i I3 w3 xi' - m g l xi = 0,
    xi ~ e^{i s t}, I1 s^2 - I3 w3 s + m g l = 0, real s when the condition holds."""
    return math.sqrt(4 * inertia_transverse * mass * g * arm) / inertia_axial


def sleeping_top_max_tilt(
    inertia_transverse: float,
    inertia_axial: float,
    mass: float,
    g: float,
    arm: float,
    spin: float,
    tilt: float,
) -> float:
    """Largest tilt of a top released at small tilt theta0 with theta0' = phi0' = 0
    (7.13) [rad], in closed form. With x = 1 - u (x0 = 1 - cos theta0) the cubic factors
    as f = (x - x0)[beta x (2 - x) - a^2 (x - x0)], so the far turning point solves
        beta x^2 + (a^2 - 2 beta) x - a^2 x0 = 0.
    Above the sleeping spin (a^2 > 2 beta) x_max = x0 a^2/(a^2 - 2 beta) + O(x0^2): the
    tilt stays of the order of theta0; below it x_max -> 2 (1 - a^2/(2 beta)) as x0 -> 0:
    the top falls whatever the disturbance."""
    a2 = (inertia_axial * spin / inertia_transverse) ** 2
    beta = 2 * mass * g * arm / inertia_transverse
    x0 = 1 - math.cos(tilt)
    p = a2 - 2 * beta
    # positive root of beta x^2 + p x - a2 x0 = 0, written without cancellation
    x = (
        2 * a2 * x0 / (p + math.sqrt(p * p + 4 * beta * a2 * x0))
        if p > 0
        else (-p + math.sqrt(p * p + 4 * beta * a2 * x0)) / (2 * beta)
    )
    return math.acos(1 - min(x, 2.0))


def sleeping_threshold_from_tilt(spin: float, tilt: float, max_tilt: float) -> float:
    """The sleeping threshold spin inferred from one released top's largest tilt (7.13)
    [rad/s]: the turning-point equation x^2 + 2 (r^2 - 1) x - 2 r^2 x0 = 0
    (x = 1 - cos theta_max, x0 = 1 - cos theta0, r = w3 / w3_c) solved for r,
        r^2 = x (2 - x) / (2 (x - x0)),   w3_c = w3 / r.
    Needs no moments of inertia: the top's own motion measures its threshold."""
    x0 = 2 * math.sin(tilt / 2) ** 2
    x = 2 * math.sin(max_tilt / 2) ** 2
    if not x > x0:
        raise ValueError(f"the largest tilt {max_tilt} must exceed the release tilt {tilt}")
    return spin / math.sqrt(x * (2 - x) / (2 * (x - x0)))


def sleeping_frequencies(
    inertia_transverse: float, inertia_axial: float, mass: float, g: float, arm: float, spin: float
) -> tuple[float, float]:
    """The two precession frequencies of small motions of the upright top (7.13) [rad/s]:
    s = [I3 w3 -+ sqrt((I3 w3)^2 - 4 I1 m g l)] / (2 I1); the tilt beats at their
    difference."""
    h = inertia_axial * spin
    d = h * h - 4 * inertia_transverse * mass * g * arm
    if d < 0:
        raise ValueError("below the sleeping threshold the upright top has no real frequency")
    return (
        (h - math.sqrt(d)) / (2 * inertia_transverse),
        (h + math.sqrt(d)) / (2 * inertia_transverse),
    )


# ---- gyroscope: a disk on an axle ------------------------------------------------------


def disk_inertias(mass: float, radius: float, thickness: float) -> tuple[float, float]:
    """(I1_cm, I3) of a uniform solid cylinder (7.4 table) [kg m^2]:
    I3 = m r^2 / 2 about its axis, I1 = m (3 r^2 + t^2) / 12 about a diameter."""
    return mass * (3 * radius**2 + thickness**2) / 12, mass * radius**2 / 2


# ---- kinematics: Euler angles --------------------------------------------------------------


def euler_quaternion(
    precession: np.ndarray, tilt: np.ndarray, spin_angle: np.ndarray
) -> np.ndarray:
    """Unit quaternions (w, x, y, z), (n, 4), of R = Rz(phi) Rx(theta) Rz(psi): the
    z-x-z Euler angles of 7.13 (phi the precession about the vertical, theta the tilt
    about the line of nodes, psi the spin about the body axis).

    The body-frame angular velocity of this rotation is
    phi' Rz(psi)^T Rx(theta)^T z + theta' Rz(psi)^T x + psi' z; at psi = 0:
    (theta', phi' sin theta, phi' cos theta + psi').
    """
    phi, theta, psi = (
        np.broadcast_to(
            np.asarray(a, dtype=float), np.broadcast(precession, tilt, spin_angle).shape
        )
        for a in (precession, tilt, spin_angle)
    )
    # q = qz(phi) qx(theta) qz(psi), multiplied out
    cp, sp = np.cos(phi / 2), np.sin(phi / 2)
    ct, st = np.cos(theta / 2), np.sin(theta / 2)
    cs, ss = np.cos(psi / 2), np.sin(psi / 2)
    w = ct * (cp * cs - sp * ss)
    x = st * (cp * cs + sp * ss)
    y = st * (sp * cs - cp * ss)
    z = ct * (sp * cs + cp * ss)
    return np.stack([w, x, y, z], axis=-1)
