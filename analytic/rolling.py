"""Rolling: down an incline, from sliding to rolling, the rolling disk and its stability.

Housner & Hudson, *Applied Mechanics: Dynamics*, 7.11 (plane motion of a rigid body:
rolling on an incline, the struck ball), 7.15 (the rolling disk in steady motion) and
7.16 (stability of the upright rolling disk). SI units, angles in radians.

The textbook's contact is rigid: the body touches the ground at one point (or line) that
does not move. MuJoCo's contact is a soft constraint, and the last part of this module
states in closed form what that changes for a body at rest on (or rolling over) a plane:
the steady penetration, the effective rolling radius and the creep (slip) speed. Those
functions follow MuJoCo's documented constraint model (Computation chapter: solref,
solimp, impratio) but are written here from the formulas, never by calling MuJoCo.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from analytic import closed_form_cache


def _brentq(f: Callable[[float], float], a: float, b: float, xtol: float, rtol: float) -> float:
    """``scipy.optimize.brentq(f, a, b, xtol=xtol, rtol=rtol)``: scipy's own C solver on
    the same bracket, tolerances and iteration limit (100), so the same root bit for bit,
    and as there a NaN of ``f`` refused (ValueError) and a solver that does not converge
    raising; without scipy's wrapper, whose NaN check by ``np.isnan`` on every value
    (some 90 values a soft steady circle, :func:`disk_soft_steady_circle`) made that
    circle's solve 229 us against 98 us without it (load 14). Where scipy has no such
    solver, its ``brentq`` itself."""
    solver = _scipy_brentq()
    if solver is None or rtol < 4 * np.finfo(float).eps or xtol <= 0:
        from scipy import optimize

        return optimize.brentq(f, a, b, xtol=xtol, rtol=rtol)

    def checked(x: float) -> float:
        value = f(x)
        if value != value:
            raise ValueError(f"The function value at x={x} is NaN; solver cannot continue.")
        return value

    return solver(checked, a, b, xtol, rtol, 100, (), False, True)


@closed_form_cache(maxsize=1)
def _scipy_brentq() -> Callable | None:
    """scipy's C solver behind ``optimize.brentq`` (found once), or None."""
    try:
        from scipy.optimize import _zeros
    except ImportError:
        return None
    return getattr(_zeros, "_brentq", None)


# ---- rolling on an incline (7.11) --------------------------------------------------------

#: k^2 / r^2 (radius of gyration about the rolling axis over the rolling radius)
INERTIA_RATIO = {"sphere": 2 / 5, "cylinder": 1 / 2, "hoop": 1.0}


def incline_acceleration(g: float, alpha: float, inertia_ratio: float) -> float:
    """Acceleration of a body rolling without slip down an incline of angle alpha (7.11):

    m a = m g sin(alpha) - F,  I a / r = F r  =>  a = g sin(alpha) / (1 + k^2/r^2)  [m/s^2]

    with ``inertia_ratio`` = k^2 / r^2 (2/5 sphere, 1/2 solid cylinder, 1 thin hoop).
    """
    return g * math.sin(alpha) / (1 + inertia_ratio)


def incline_friction_force(mass: float, g: float, alpha: float, inertia_ratio: float) -> float:
    """Friction the incline must supply for rolling without slip (7.11):
    F = m g sin(alpha) (k^2/r^2) / (1 + k^2/r^2)  [N], up the slope."""
    return mass * g * math.sin(alpha) * inertia_ratio / (1 + inertia_ratio)


def friction_needed(alpha: float, inertia_ratio: float) -> float:
    """Least coefficient of friction for rolling without slip (7.11):
    F <= mu N = mu m g cos(alpha)  =>  mu >= tan(alpha) / (1 + r^2/k^2)  [1]."""
    return math.tan(alpha) / (1 + 1 / inertia_ratio)


def sliding_acceleration(g: float, alpha: float, mu: float) -> float:
    """Acceleration of the centre when the body slides (mu below :func:`friction_needed`):
    a = g (sin(alpha) - mu cos(alpha))  [m/s^2] (7.11)."""
    return g * (math.sin(alpha) - mu * math.cos(alpha))


# ---- the struck ball: sliding, then rolling (7.11) ---------------------------------------


def roll_start_time(
    v0: float, mu: float, g: float, inertia_ratio: float = 2 / 5, radius_ratio: float = 1.0
) -> float:
    """Time at which a ball launched at v0 with no spin stops slipping (7.11) [s].

    While it slides, friction mu m g slows the centre, v = v0 - mu g t, and spins the ball,
    w = mu m g r_c t / I. Slip ends when v = w r_c:
    t = v0 / (mu g (1 + r_c^2 / k^2)); for a solid sphere rolling on its own radius
    (r_c = r, k^2 = 2 r^2 / 5) t = 2 v0 / (7 mu g).

    ``radius_ratio`` = r_c / r, the distance from the centre to the contact point over the
    ball's radius (1 for the rigid contact; see :func:`effective_radius`).
    """
    return v0 / (mu * g * (1 + radius_ratio**2 / inertia_ratio))


def rolling_speed(v0: float, inertia_ratio: float = 2 / 5, radius_ratio: float = 1.0) -> float:
    """Speed once rolling, for a ball launched at v0 with no spin (7.11) [m/s].

    Angular momentum about the contact line is kept (friction and the normal force pass
    through it): m v0 r_c = m v r_c + I w, w = v / r_c  =>  v = v0 / (1 + k^2 / r_c^2);
    5/7 v0 for a solid sphere on its own radius.
    """
    return v0 / (1 + inertia_ratio / radius_ratio**2)


def sliding_distance(
    v0: float, mu: float, g: float, inertia_ratio: float = 2 / 5, radius_ratio: float = 1.0
) -> float:
    """Distance the centre travels while the ball slides: v0 t - mu g t^2 / 2  [m]."""
    t = roll_start_time(v0, mu, g, inertia_ratio, radius_ratio)
    return v0 * t - 0.5 * mu * g * t * t


# ---- the rolling disk in steady circular motion (7.15) -----------------------------------


def disk_precession_squared(
    radius: float,
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    tilt: float,
    path_radius: float,
) -> float:
    """Square of the precession rate Omega of a disk in steady circular rolling (7.15).

    The disk (radius a, axial moment C, diametral A about its centre G) leans by ``tilt``
    theta from the vertical toward the centre of the circle that G describes with radius
    R (``path_radius``). Rolling: G's speed V = Omega R = -a w3 (w3 the angular velocity
    component on the axis). The moment of momentum about G, H = A Omega cos(theta) u +
    C w3 n, turns with the heading at Omega; its rate equals the moment of the contact
    force (N = m g, F = -m Omega^2 R toward the centre) about G:

    Omega^2 cos(theta) [R (C/a + m a) + A sin(theta)] = m g a sin(theta)  [rad^2/s^2].

    A thin uniform disk (C = m a^2/2, A = m a^2/4): Omega^2 = g tan(theta)/(3R/2 + a sin(theta)/4).
    """
    a, c, A = radius, axial_inertia, diametral_inertia
    return mass * g * a * math.tan(tilt) / (path_radius * (c / a + mass * a) + A * math.sin(tilt))


def disk_steady_circle(
    radius: float,
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    tilt: float,
    speed: float,
) -> tuple[float, float]:
    """Radius R of the circle the centre describes and the precession rate Omega = V / R,
    for a disk rolling steadily at tilt theta with its centre moving at ``speed`` V (7.15).

    Putting Omega = V / R in :func:`disk_precession_squared` gives a quadratic in 1/R:
    V^2 A sin(theta) cos(theta) (1/R)^2 + V^2 (C/a + m a) cos(theta) (1/R) - m g a sin(theta)
    = 0, whose positive root is taken. Returns (R [m], Omega [rad/s]).
    The contact point's circle has radius R + a sin(theta).
    """
    if not 0 < tilt < math.pi / 2:
        raise ValueError(f"tilt must be in (0, pi/2), got {tilt}")
    a, c, A = radius, axial_inertia, diametral_inertia
    q2 = speed**2 * A * math.sin(tilt) * math.cos(tilt)
    q1 = speed**2 * (c / a + mass * a) * math.cos(tilt)
    q0 = -mass * g * a * math.sin(tilt)
    inverse_radius = (-q1 + math.sqrt(q1 * q1 - 4 * q2 * q0)) / (2 * q2)
    path_radius = 1 / inverse_radius
    return path_radius, speed / path_radius


def disk_circle_wobble_squared(
    radius: float,
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    tilt: float,
    speed: float,
) -> float:
    """lambda^2 of the tilt's small oscillation about a disk's steady circle (7.15-7.16)
    [rad^2/s^2]: positive, the circle is stable and the tilt wobbles at lambda; negative,
    it is unstable and a disturbance grows as exp(sqrt(-lambda^2) t) (the disk falls).

    The rigid thin disk rolling without slip, in Euler angles: heading psi, tilt theta of
    its plane from the vertical, axial spin component w3 = psi' sin(theta) + phi'. Newton-
    Euler about the centre with the contact force eliminated (V = -a w3 rolling):

    (A + m a^2) theta'' = (C + m a^2) psi' cos(theta) w3 - A psi'^2 sin(theta) cos(theta)
                          + m g a sin(theta),
    A psi'' cos(theta) = (2 A psi' sin(theta) - C w3) theta',
    (C + m a^2) w3' = -m a^2 psi' cos(theta) theta'.

    The steady circle (theta0, psi' = Omega, w3 = -Omega R/a) is
    :func:`disk_steady_circle`. Linearized, the last two integrate to d psi' = k1 d theta,
    d w3 = k2 d theta, and (A + m a^2) d theta'' = -K d theta; the characteristic
    polynomial is s^2 (s^2 + lambda^2), lambda^2 = K/(A + m a^2) (the double zero: the
    neighbouring steady circles). With x = R/a, A = alpha m a^2, C = gamma m a^2 and
    Omega^2 from the steady relation,

    K = m g a P(x) / (cos(theta) ((gamma + 1) x + alpha sin(theta))),

    P the quadratic of :func:`disk_circle_stability_polynomial`. Upright (theta -> 0,
    w3 = w) it is :func:`disk_wobble_frequency`'s C (C + m a^2) w^2 > A m g a.
    """
    a, c, A = radius, axial_inertia, diametral_inertia
    path_radius, _ = disk_steady_circle(a, mass, c, A, g, tilt, speed)
    alpha, gamma = A / (mass * a * a), c / (mass * a * a)
    sin, cos = math.sin(tilt), math.cos(tilt)
    x = path_radius / a
    lever = (gamma + 1) * x + alpha * sin
    stiffness = mass * g * a * disk_circle_stability_polynomial(alpha, gamma, tilt, x)
    return stiffness / (cos * lever) / (A + mass * a * a)


def disk_circle_stability_polynomial(alpha: float, gamma: float, tilt: float, x: float) -> float:
    """P(x) [1], the sign of a steady circle's stability (:func:`disk_circle_wobble_squared`,
    K = m g a P / (c ((gamma + 1) x + alpha s))), a quadratic in x = R/a:

    P(x) = s gamma (gamma + 1)/alpha x^2 + ((3 gamma + 1) s^2 - (gamma + 1) c^2) x
           + s (3 alpha s^2 + c^2),

    s = sin(theta), c = cos(theta), A = alpha m a^2, C = gamma m a^2 (thin disk: 1/4,
    1/2: 3 s x^2 + (5 s^2/2 - 3 c^2/2) x + s (3 s^2/4 + c^2)). The circle is stable where
    P > 0. Independent of g and of the scale: stability is set by the tilt and R/a alone.
    """
    sin, cos = math.sin(tilt), math.cos(tilt)
    quadratic = sin * gamma * (gamma + 1) / alpha
    linear = (3 * gamma + 1) * sin**2 - (gamma + 1) * cos**2
    return (quadratic * x + linear) * x + sin * (3 * alpha * sin**2 + cos**2)


def disk_circle_unstable_speeds(
    radius: float,
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    tilt: float,
) -> tuple[float, float] | None:
    """The band of centre speeds (V_low, V_high) [m/s] over which the thin disk's steady
    circle at this tilt is unstable (7.15-7.16), or None where every circle is stable.

    The roots x1 < x2 of :func:`disk_circle_stability_polynomial` (positive when its linear
    coefficient is negative and its discriminant positive: below tan^2(theta) =
    (gamma + 1)/(3 gamma + 1), 0.6 for the thin disk, theta < 0.659 rad) are the path
    radii R = a x bounding the band; V^2 = Omega^2 R^2 = m g a s R^2 / (c (R (C/a + m a)
    + A s)) grows with R, so they map to speeds. Upright (theta -> 0) x2 -> 1/(2 s) for
    the thin disk and V_high^2 -> g a/3, the upright disk's w^2 > g/(3a); V_low -> 0.
    """
    if not 0 < tilt < math.pi / 2:
        raise ValueError(f"tilt must be in (0, pi/2), got {tilt}")
    a, c, A = radius, axial_inertia, diametral_inertia
    alpha, gamma = A / (mass * a * a), c / (mass * a * a)
    sin, cos = math.sin(tilt), math.cos(tilt)
    quadratic = sin * gamma * (gamma + 1) / alpha
    linear = (3 * gamma + 1) * sin**2 - (gamma + 1) * cos**2
    constant = sin * (3 * alpha * sin**2 + cos**2)
    discriminant = linear * linear - 4 * quadratic * constant
    if linear >= 0 or discriminant <= 0:
        return None
    root = math.sqrt(discriminant)
    # the smaller root without cancellation: x1 x2 = constant/quadratic
    high = (-linear + root) / (2 * quadratic)
    low = constant / (quadratic * high)

    def speed(x: float) -> float:
        path_radius = a * x
        return path_radius * math.sqrt(
            mass * g * a * sin / (cos * (path_radius * (c / a + mass * a) + A * sin))
        )

    return speed(low), speed(high)


def disk_circle_tilt_drift(
    radius: float,
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    tilt: float,
    speed: float,
    precession_rate: float,
    creep: float,
) -> float:
    """Rate theta' [rad/s] at which a steady circle's tilt drifts when the contact point
    creeps outward at ``creep`` v_c [m/s] (a soft contact, :func:`disk_soft_steady_circle`).

    The creep u = v_c r_hat is fixed in the frame turning at Omega, so the centre's
    acceleration gains Omega z x u = Omega v_c along the travel; in the equations of
    :func:`disk_circle_wobble_squared` it enters the axial one only,
    (C + m a^2) w3' = -m a^2 psi' cos(theta) theta' + m a Omega v_c: the integral
    w3 - k2 theta drifts at b = m a Omega v_c / (C + m a^2) (the disk slows). The tilt
    follows it quasi-statically (slowly against the wobble), K d theta = (C + m a^2)
    Omega cos(theta) b t:

    theta' = m a Omega^2 cos(theta) v_c / ((A + m a^2) lambda^2),

    large near the stability bound (lambda^2 -> 0), where the circle is soft in tilt.
    """
    wobble = disk_circle_wobble_squared(
        radius, mass, axial_inertia, diametral_inertia, g, tilt, speed
    )
    arm = diametral_inertia + mass * radius**2
    return mass * radius * precession_rate**2 * math.cos(tilt) * creep / (arm * wobble)


# ---- stability of the upright rolling disk (7.16) ----------------------------------------


def disk_critical_spin(
    radius: float, mass: float, axial_inertia: float, diametral_inertia: float, g: float
) -> float:
    """Least spin w for which upright straight rolling is stable (7.16) [rad/s]:

    w^2 > m g a A / (C (C + m a^2));  thin uniform disk: w^2 > g / (3 a).
    """
    a, c, A = radius, axial_inertia, diametral_inertia
    return math.sqrt(mass * g * a * A / (c * (c + mass * a * a)))


def disk_wobble_frequency(
    radius: float,
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    spin: float,
) -> float:
    """Angular frequency of the small tilt oscillation of an upright disk rolling straight
    at spin w (7.16), from the linearized equations:

    lambda^2 = [C (C + m a^2) w^2 - A m g a] / (A (A + m a^2))  [rad^2/s^2];

    real above the critical spin (wobble), imaginary below (the disk falls; the returned
    value is then negative: minus the growth rate).
    """
    a, c, A = radius, axial_inertia, diametral_inertia
    square = (c * (c + mass * a * a) * spin**2 - A * mass * g * a) / (A * (A + mass * a * a))
    return math.copysign(math.sqrt(abs(square)), square)


def disk_wobble_friction_needed(
    radius: float,
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    spin: float,
    kick: float,
) -> float:
    """Friction coefficient [1] the linear wobble of 7.16 needs to keep rolling: the peak
    side force over the normal force, for a disk started upright at the tilt rate
    theta'0 = ``kick`` (amplitude theta0 = theta'0/lambda, :func:`disk_wobble_frequency`).

    The side force on the rim is what moves the centre sideways, F = m (a theta'' + v psi')
    with v = a w; the heading turns as psi' = (C w/A) theta (the vertical angular momentum
    about the centre, A psi' - C w theta, stays 0 to first order) and theta'' =
    -lambda^2 theta, so

    F = m a theta (C w^2/A - lambda^2) = m a theta [C (A - C) w^2 + A m g a] / (A (A + m a^2)),

    mu_needed = a theta0 |C (A - C) w^2 + A m g a| / (g A (A + m a^2));
    thin uniform disk: (2/5) theta0 |a w^2/g - 2|.

    The normal force is m g to first order; the centre's vertical acceleration
    a lambda^2 theta0^2 (second order) raises it at the peak tilt, where F peaks. Above
    the critical spin only (lambda real).
    """
    a, c, A = radius, axial_inertia, diametral_inertia
    wobble = disk_wobble_frequency(a, mass, c, A, g, spin)
    if wobble <= 0:
        raise ValueError(f"spin {spin:g} rad/s is not above the critical spin: no wobble")
    amplitude = kick / wobble
    side = c * (A - c) * spin**2 + A * mass * g * a
    return a * amplitude * abs(side) / (g * A * (A + mass * a * a))


def disk_wobble_soft_roots(
    radius: float,
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    spin: float,
    compliance: float,
    relax_time: float,
) -> complex:
    """The wobble's root s = sigma + i lambda [1/s] of the upright rolling disk (7.16) whose
    contact point creeps sideways under the side force: a soft frictional contact.

    The rigid disk's linear equations (:func:`disk_wobble_frequency`, the side force
    F = m (a theta'' + v psi' + u'), v = a w, psi' = (C w/A) theta) with the contact
    point's sideways slip velocity u obeying a MuJoCo friction row, whose acceleration is
    its reference -u/T less R F (:func:`creep_speed`):

    u' = -u/T - (kappa/m) F,  T = ``relax_time`` (1/b = dmax tc/2),
    kappa = m R = ``compliance`` [1] ((1 - d)/(d impratio) for a free body's contact).

    With A s^2 theta = m g a theta - a F - C w psi' the characteristic polynomial is the
    cubic

    (A s^2 + C^2 w^2/A - m g a)(1 + s T (1 + kappa)) + m a^2 (s^2 + C w^2/A)(1 + s T) = 0,

    solved exactly (numpy.roots); its complex pair is the wobble (kappa = 0: the rigid
    disk's +-i lambda and the row's own -1/T). To first order in kappa, with
    S = C w^2/A - lambda^2 (the side force per m a theta) and lambda T small, the wobble
    grows at sigma = kappa m a^2 T S/(2 (A + m a^2)) and its frequency is lowered by
    sigma T (relative): slower and growing below S = 0 (a w^2/g = 2 for the thin disk),
    faster and decaying above. Above the critical spin only (lambda real).
    """
    a, c, A = radius, axial_inertia, diametral_inertia
    arm = mass * a * a
    stiff = c * c * spin**2 / A - mass * g * a
    side = c * spin**2 / A
    lag, soft = relax_time, relax_time * (1 + compliance)
    cubic = [
        A * soft + arm * lag,
        A + arm,
        stiff * soft + arm * side * lag,
        stiff + arm * side,
    ]
    roots = np.roots(cubic)
    wobble = roots[np.argmax(roots.imag)]
    if wobble.imag <= 0:
        raise ValueError(f"spin {spin:g} rad/s is not above the critical spin: no wobble")
    return complex(wobble)


def thin_disk_inertia(mass: float, radius: float) -> tuple[float, float]:
    """Axial and diametral moments of a thin uniform disk: C = m a^2/2, A = m a^2/4 (7.4)."""
    return mass * radius**2 / 2, mass * radius**2 / 4


# ---- MuJoCo's soft contact in closed form ------------------------------------------------


def impedance(
    violation: float,
    dmin: float,
    dmax: float,
    width: float,
    midpoint: float = 0.5,
    power: float = 2.0,
) -> float:
    """MuJoCo's constraint impedance d(x) in [dmin, dmax] (solimp) at penetration x [1]:

    r = x / width; y = r^p / m^(p-1) for r < m, 1 - (1 - r)^p / (1 - m)^(p-1) otherwise;
    d = dmin + y (dmax - dmin); d = dmax beyond the width.
    """
    if width <= 0 or violation >= width:
        return dmax
    r = max(violation, 0.0) / width
    if r < midpoint:
        y = r**power / midpoint ** (power - 1)
    else:
        y = 1 - (1 - r) ** power / (1 - midpoint) ** (power - 1)
    return dmin + y * (dmax - dmin)


def contact_penetration(
    load_per_mass: float,
    timeconst: float,
    dampratio: float,
    dmin: float,
    dmax: float,
    width: float,
    midpoint: float = 0.5,
    power: float = 2.0,
) -> float:
    """Steady penetration x [m] of a MuJoCo contact carrying a static load.

    A contact row's reference acceleration is aref = -B v - K d(x) (-x) with
    K = 1 / (dmax^2 tc^2 zeta^2); its force solves f = (aref - a_free) / (A + R) with the
    regularizer R = (1 - d)/d * A_hat, where A_hat is MuJoCo's approximation of the row's
    inverse inertia: 1/m for a contact on a free body's centre-line. At rest the row's
    acceleration is zero, so aref = R f; with f/m = ``load_per_mass`` (the normal force
    on this contact over the body's mass, e.g. g cos(alpha) / n for n equal contacts):

    K d(x) x = (1 - d(x))/d(x) * load_per_mass  =>  x = (1-d) dmax^2 tc^2 zeta^2 f/(m d^2).
    """
    from scipy import optimize

    stiffness = 1 / (dmax**2 * timeconst**2 * dampratio**2)

    def residual(x: float) -> float:
        d = impedance(x, dmin, dmax, width, midpoint, power)
        return stiffness * d * x - (1 - d) / d * load_per_mass

    upper = 1.0
    while residual(upper) < 0:
        upper *= 2
    return float(optimize.brentq(residual, 0.0, upper, xtol=1e-16, rtol=1e-14))


def effective_radius(radius: float, penetration: float) -> float:
    """Rolling radius of a soft contact [m]: the contact point lies midway between the
    two surfaces, r - x/2 from the centre, and the no-slip row acts on that point, so
    the body rolls as if its radius were r - x/2 (its centre sits x lower, at r - x)."""
    return radius - penetration / 2


def creep_speed(
    friction_per_mass: float, timeconst: float, dmax: float, impedance_value: float, impratio: float
) -> float:
    """Steady slip (creep) speed of a soft frictional contact carrying friction F [m/s].

    A friction row has no position term: aref = -B v with B = 2/(dmax tc). At a steady
    slip its acceleration is zero, so aref = R_t f, with R_t = R_n / impratio and
    R_n = (1 - d)/d / m (see :func:`contact_penetration`):
    v = (1 - d)/d * (F/m) / impratio * dmax tc / 2.
    """
    d = impedance_value
    return (1 - d) / d * friction_per_mass / impratio * dmax * timeconst / 2


def soft_inertia_ratio(inertia_ratio: float, radius: float, penetration: float) -> float:
    """k^2 / r_c^2 with the soft contact's rolling radius r_c = r - x/2 [1]: what replaces
    the textbook's k^2/r^2 in every rolling formula of this module."""
    return inertia_ratio * (radius / effective_radius(radius, penetration)) ** 2


def sliding_penetration(
    slip_speed: float,
    slip_acceleration: float,
    mu: float,
    g: float,
    timeconst: float,
    dampratio: float,
    dmin: float,
    dmax: float,
    width: float,
    midpoint: float = 0.5,
    power: float = 2.0,
    impratio: float = 1.0,
    depth_rate: float = 0.0,
) -> float:
    """Steady penetration x [m] of a ball sliding on a plane through MuJoCo's elliptic cone.

    While it slides, the contact sits on the regularized cone's surface (MuJoCo's
    "middle zone"). With jar = J qacc - aref per row (normal: -K d x; sliding direction:
    a_s + B v_s, B = 2/(dmax tc), v_s and a_s the slip speed and its rate), mu_r =
    mu / sqrt(impratio) and R0 = (1-d)/d / m, the normal force of that zone is
    f_n = (mu |jar_t| + K d x) / (R0 (1 + mu_r^2)); setting it to m g gives

    K d(x) x = g (1 + mu_r^2) (1 - d)/d - mu |a_s + B v_s|.

    If the depth drifts at ``depth_rate`` x' (the slip, and so the push, changes), the
    normal row's damping adds B x' to the left side.

    The last term is the soft cone's repulsion: a sliding contact is pushed apart in
    proportion to mu times the slip speed over the time constant. When it exceeds the
    first the ball leaves the plane and hops (the function returns a negative number,
    the depth the rest condition would need; there is then no steady sliding).

    One contact's many depths: :func:`sliding_penetration_of`, the same numbers.
    """
    contact = sliding_penetration_of(
        mu, g, timeconst, dampratio, dmin, dmax, width, midpoint, power, impratio
    )
    return contact(slip_speed, slip_acceleration, depth_rate)


def sliding_penetration_of(
    mu: float,
    g: float,
    timeconst: float,
    dampratio: float,
    dmin: float,
    dmax: float,
    width: float,
    midpoint: float = 0.5,
    power: float = 2.0,
    impratio: float = 1.0,
) -> Callable[[float, float, float], float]:
    """:func:`sliding_penetration` of one contact, as a function of (slip speed, its rate,
    depth rate) [m]: the contact's constants and :func:`impedance`'s computed once, the
    impedance written into the root-finder's residual, every number the same bits (the
    same operations in the same order: a constant hoisted is the product the residual
    formed first; ``0.0 if x < 0.0 else x`` is ``max(x, 0.0)``). For a soft start's
    integration (:func:`soft_roll_start`: 5 800 depths, 64 000 residuals at struck_ball's
    tc x2), where the impedance's call, ``max`` and the import in every depth were a
    quarter of the CPU: a validation's three soft starts (struck_ball's defaults, tc x2,
    x0.5) 0.42 -> 0.30-0.32 s (3 interleaved pairs, load 16)."""
    from scipy import optimize

    stiffness = 1 / (dmax**2 * timeconst**2 * dampratio**2)
    damping = 2 / (dmax * timeconst)
    mu_r2 = mu * mu / impratio
    load = g * (1 + mu_r2)
    saturated = width <= 0
    lower_scale = midpoint ** (power - 1)
    upper_scale = (1 - midpoint) ** (power - 1)
    span = dmax - dmin
    rest_d = dmin

    def depth(slip_speed: float, slip_acceleration: float, depth_rate: float = 0.0) -> float:
        push = mu * abs(slip_acceleration + damping * slip_speed)
        drift = damping * depth_rate

        def residual(x: float) -> float:
            if saturated or x >= width:
                d = dmax
            else:
                r = (0.0 if x < 0.0 else x) / width
                if r < midpoint:
                    y = r**power / lower_scale
                else:
                    y = 1 - (1 - r) ** power / upper_scale
                d = dmin + y * span
            return stiffness * d * x + drift - (load * (1 - d) / d - push)

        if residual(0.0) >= 0:
            d = rest_d
            return (load * (1 - d) / d - push - drift) / (stiffness * d)
        upper = 1.0
        while residual(upper) < 0:
            upper *= 2
        return float(optimize.brentq(residual, 0.0, upper, xtol=1e-16, rtol=1e-14))

    return depth


def soft_roll_start(
    v0: float,
    mu: float,
    g: float,
    radius: float,
    inertia_ratio: float,
    penetration_of_slip: Callable[[float], float],
) -> tuple[float, float]:
    """Roll-start time and rolling speed of a ball launched sliding at v0 with no spin,
    on a soft contact whose depth depends on the slip (7.11 with the contact's closed form).

    Coulomb's sliding force mu m g holds exactly on MuJoCo's cone surface, so the centre
    slows as in the textbook, v = v0 - mu g t; the spin grows at w' = mu g r_c / k^2 with
    the lever arm r_c = r - x/2 that the slip-dependent depth x (``penetration_of_slip``,
    a function of slip speed and its rate, e.g. :func:`sliding_penetration`) sets. Slip
    v - w r_c ends at t*; then v = v0 - mu g t* [s, m/s]. With r_c = r this is
    t* = 2 v0/(7 mu g), v = 5 v0/7.
    """
    from scipy import integrate

    k2 = inertia_ratio * radius**2

    slip_rate = -mu * g * (1 + radius**2 / k2)

    def arm(v: float, w: float) -> float:
        """r_c solving slip = v - w r_c, r_c = r - x(slip)/2 (fixed point, contracting)."""
        r_c = radius
        for _ in range(6):
            r_c = radius - penetration_of_slip(max(v - w * r_c, 0.0), slip_rate) / 2
        return r_c

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        v, w = y
        return [-mu * g, mu * g * arm(v, w) / k2]

    def stopped(_t: float, y: np.ndarray) -> float:
        v, w = y
        return v - w * arm(v, w)

    stopped.terminal = True
    t_ideal = roll_start_time(v0, mu, g, inertia_ratio)
    solution = integrate.solve_ivp(
        rhs, (0.0, 2 * t_ideal), [v0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, events=stopped
    )
    t_star = float(solution.t_events[0][0])
    return t_star, v0 - mu * g * t_star


def ellipsoid_rim_contact(radius: float, half_thickness: float, tilt: float) -> tuple[float, float]:
    """Where a disk-shaped ellipsoid (semi-axes a, a, b; b along the axis) touches a plane
    when its axis is tilted ``tilt`` from the horizontal [m, m]:

    the lowest point of the ellipsoid, G - (a^2 cos(theta) u + b^2 sin(theta) n) / h with
    h = sqrt(a^2 cos^2(theta) + b^2 sin^2(theta)) its height over the plane, u the in-plane
    unit vector up the disk and n the axis. Returns (rho, sigma), the distances along -u
    and -n; a sharp rim (b = 0) gives (a, 0).
    """
    a, b = radius, half_thickness
    height = math.sqrt((a * math.cos(tilt)) ** 2 + (b * math.sin(tilt)) ** 2)
    return a * a * math.cos(tilt) / height, b * b * math.sin(tilt) / height


def disk_steady_circle_offset(
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    tilt: float,
    speed: float,
    along_up: float,
    along_axis: float,
    lift: float = 0.0,
) -> tuple[float, float, float]:
    """Steady circular rolling (7.15) with the contact point anywhere in the disk's plane
    of symmetry: P - G = -rho u - sigma n + lift z (rho = ``along_up``, sigma =
    ``along_axis``), as for a rounded rim (:func:`ellipsoid_rim_contact`) and a soft
    contact (lift = x/2: the contact point lies midway between the surfaces).

    With d = P - G = d_x x + d_z z (x outward from the circle's centre, z up), the
    rolling condition v_G + w x d = 0 gives the spin about the axis,
    s = -Omega (R + d_x) / (sin(theta) d_x - cos(theta) d_z), w3 = Omega sin(theta) + s;
    the moment of momentum about G, turning at Omega, balances the moment of the contact
    force (m g up, m Omega^2 R inward):

    Omega cos(theta) (C w3 - A Omega sin(theta)) = -m g d_x - m Omega^2 R d_z.

    Solved for R with Omega = V/R. Returns (R [m], Omega [rad/s], w3 [rad/s]). With
    rho = a, sigma = lift = 0 it is :func:`disk_steady_circle`.
    """
    c, A, m = axial_inertia, diametral_inertia, mass
    sin, cos = math.sin(tilt), math.cos(tilt)
    d_x = along_up * sin - along_axis * cos
    d_z = -along_up * cos - along_axis * sin + lift

    def spin3(radius: float) -> float:
        omega = speed / radius
        s = -omega * (radius + d_x) / (sin * d_x - cos * d_z)
        return omega * sin + s

    def residual(radius: float) -> float:
        omega = speed / radius
        return (
            omega * cos * (c * spin3(radius) - A * omega * sin)
            + m * g * d_x
            + m * omega * omega * radius * d_z
        )

    guess = disk_steady_circle(along_up, m, c, A, g, tilt, speed)[0]
    radius = _brentq(residual, 0.5 * guess, 2 * guess, xtol=1e-15, rtol=1e-14)
    return float(radius), speed / radius, spin3(radius)


def disk_soft_steady_circle(
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    tilt: float,
    speed: float,
    radius: float,
    half_thickness: float,
    timeconst: float,
    dampratio: float,
    dmin: float,
    dmax: float,
    width: float,
    midpoint: float = 0.5,
    power: float = 2.0,
    impratio: float = 1.0,
    soft: bool = True,
    sink_rate: float = 0.0,
) -> dict[str, float]:
    """Steady circular rolling (7.15) of an ellipsoid-rimmed disk on MuJoCo's soft contact.

    MuJoCo's contact rows constrain J qacc, the acceleration of the body's material point
    at the contact, a_G + w' x d, without the velocity-product term; in steady circular
    rolling w' = s Omega cos(theta) y (the axis turns with the heading), so the rows see

    normal:  a_n = -s Omega cos(theta) d_x,
    radial (x):  a_x = -Omega^2 R + s Omega cos(theta) d_z,

    and their reference accelerations must supply them. The normal row then sinks to
    K d(x) x = (1 - d)/d g + a_n (instead of the static depth), and the radial friction
    row, carrying f_x = -m Omega^2 R, creeps at v_c = -((1-d)/d/impratio (-Omega^2 R) + a_x)/B
    (B = 2/(dmax tc)), which dissipates the power P = f_x v_c: the disk slowly loses speed.
    The depth x enters the geometry through the contact point (midway between the surfaces,
    lift x/2) and is iterated to a fixed point with :func:`disk_steady_circle_offset`.

    A disk whose depth drifts slowly (it loses speed) sinks at ``sink_rate`` x' [m/s]: the
    normal row's reference acceleration then carries its damping, aref = B x' + K d x, and
    the depth solves K d(x) x = (1 - d)/d g + a_n - B x' (0: the steady circle).

    ``soft=False`` gives the rigid contact on the same rounded rim (x = 0, no creep).
    Returns R, Omega, w3 (as :func:`disk_steady_circle_offset`), the depth x [m], the
    radial creep speed [m/s] (outward positive) and the dissipated power [W] (negative).
    """
    rho, sigma = ellipsoid_rim_contact(radius, half_thickness, tilt)
    sin, cos = math.sin(tilt), math.cos(tilt)
    stiffness = 1 / (dmax**2 * timeconst**2 * dampratio**2)
    damping = 2 / (dmax * timeconst)
    depth = 0.0
    for _ in range(8 if soft else 1):
        previous = depth
        path_radius, omega, spin3 = disk_steady_circle_offset(
            mass, axial_inertia, diametral_inertia, g, tilt, speed, rho, sigma, depth / 2
        )
        if not soft:
            break
        s = spin3 - omega * sin
        d_x = rho * sin - sigma * cos
        d_z = -rho * cos - sigma * sin + depth / 2
        normal_accel = -s * omega * cos * d_x - damping * sink_rate

        def residual(x: float, normal_accel: float = normal_accel) -> float:
            d = impedance(x, dmin, dmax, width, midpoint, power)
            return stiffness * d * x - ((1 - d) / d * g + normal_accel)

        upper = 1.0
        while residual(upper) < 0:
            upper *= 2
        depth = float(_brentq(residual, 0.0, upper, xtol=1e-16, rtol=1e-14))
        # the depth moves the circle by x/(2a) only: the fixed point gains three digits or
        # more an iteration, and once it stands still (within brentq's own rtol) the
        # remaining iterations would move nothing beyond 1e-14
        if abs(depth - previous) <= 1e-14 * depth:
            break
    result = {
        "path_radius": path_radius,
        "precession_rate": omega,
        "spin": spin3,
        "depth": depth,
        "creep": 0.0,
        "power": 0.0,
    }
    if soft:
        d = impedance(depth, dmin, dmax, width, midpoint, power)
        radial_force = -omega * omega * path_radius  # per unit mass
        radial_accel = radial_force + s * omega * cos * d_z
        creep = -((1 - d) / d / impratio * radial_force + radial_accel) / damping
        result.update(creep=creep, power=mass * radial_force * creep)
    return result


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rolling_ellipsoid_rhs(
    state: np.ndarray,
    mass: float,
    inertia: np.ndarray,
    semi_axes: np.ndarray,
    lift: float,
    g: float,
) -> np.ndarray:
    """Equations of motion of a rigid ellipsoid rolling without slip on the plane z = 0
    (Newton-Euler about the centre G, the contact force eliminated), 7.15-7.16 written
    for any convex body of this shape rather than the thin disk's reduced equations.

    state: the rotation matrix R (9, row-major) and the angular velocity w (3), world
    frame. The contact point is the ellipsoid's lowest point, d = R p + lift z with
    p = -E^2 z_b / |E z_b| (E = diag(semi_axes), z_b = R^T z), raised by ``lift`` (a soft
    contact's x/2). Rolling: v_G = -w x d, so a_G = -w' x d - w x d'. Moments about G:

    (I_w + m (|d|^2 1 - d d^T)) w' = -w x I_w w + m d x (g z - w x d'),

    with I_w = R diag(inertia) R^T. The centre's position is not needed.
    """
    # written out in scalars: the solver calls this thousands of times, and numpy's
    # per-call cost on 3-vectors (np.cross above all) was 2 ms a call, 20x the arithmetic
    r = state[:9].tolist()
    wx, wy, wz = state[9:].tolist()
    i1, i2, i3 = (float(v) for v in inertia)
    e1, e2, e3 = (float(a) ** 2 for a in semi_axes)
    zb1, zb2, zb3 = r[6], r[7], r[8]  # z_b = R^T z: the third row of R
    norm = math.sqrt(e1 * zb1 * zb1 + e2 * zb2 * zb2 + e3 * zb3 * zb3)
    p1, p2, p3 = -e1 * zb1 / norm, -e2 * zb2 / norm, -e3 * zb3 / norm
    rp1 = r[0] * p1 + r[1] * p2 + r[2] * p3  # R p
    rp2 = r[3] * p1 + r[4] * p2 + r[5] * p3
    rp3 = r[6] * p1 + r[7] * p2 + r[8] * p3
    d1, d2, d3 = rp1, rp2, rp3 + lift
    # w x z = (wy, -wx, 0); z_b' = -R^T (w x z)
    c1, c2 = wy, -wx
    zr1 = -(r[0] * c1 + r[3] * c2)
    zr2 = -(r[1] * c1 + r[4] * c2)
    zr3 = -(r[2] * c1 + r[5] * c2)
    # jac = -diag(e2)/norm + (e2 z_b)(e2 z_b)^T / norm^3, applied to z_b'
    q1, q2, q3 = e1 * zb1, e2 * zb2, e3 * zb3
    dot = (q1 * zr1 + q2 * zr2 + q3 * zr3) / norm**3
    j1 = -e1 * zr1 / norm + q1 * dot
    j2 = -e2 * zr2 / norm + q2 * dot
    j3 = -e3 * zr3 / norm + q3 * dot
    rj1 = r[0] * j1 + r[1] * j2 + r[2] * j3
    rj2 = r[3] * j1 + r[4] * j2 + r[5] * j3
    rj3 = r[6] * j1 + r[7] * j2 + r[8] * j3
    # d' = w x (R p) + R (jac z_b')
    dr1 = wy * rp3 - wz * rp2 + rj1
    dr2 = wz * rp1 - wx * rp3 + rj2
    dr3 = wx * rp2 - wy * rp1 + rj3
    # I_w = R diag(inertia) R^T, each entry the sum builtin sum() made of its three terms
    # (0.0 + t0 + t1 + t2: the same bits, without a generator per entry)
    rows = (r[0:3], r[3:6], r[6:9])
    iw = [
        [0.0 + a[0] * i1 * b[0] + a[1] * i2 * b[1] + a[2] * i3 * b[2] for b in rows] for a in rows
    ]
    dd = d1 * d1 + d2 * d2 + d3 * d3
    dv = (d1, d2, d3)
    matrix = np.array(
        [
            [iw[a][b] + mass * ((dd if a == b else 0.0) - dv[a] * dv[b]) for b in range(3)]
            for a in range(3)
        ]
    )
    h1 = iw[0][0] * wx + iw[0][1] * wy + iw[0][2] * wz  # I_w w
    h2 = iw[1][0] * wx + iw[1][1] * wy + iw[1][2] * wz
    h3 = iw[2][0] * wx + iw[2][1] * wy + iw[2][2] * wz
    u1 = wy * dr3 - wz * dr2  # w x d'
    u2 = wz * dr1 - wx * dr3
    u3 = wx * dr2 - wy * dr1
    f1, f2, f3 = -u1, -u2, g - u3  # g z - w x d'
    rhs = np.array(
        [
            -(wy * h3 - wz * h2) + mass * (d2 * f3 - d3 * f2),
            -(wz * h1 - wx * h3) + mass * (d3 * f1 - d1 * f3),
            -(wx * h2 - wy * h1) + mass * (d1 * f2 - d2 * f1),
        ]
    )
    omega_rate = np.linalg.solve(matrix, rhs)
    # R' = skew(w) R
    rotation_rate = [wy * r[6 + k] - wz * r[3 + k] for k in range(3)]
    rotation_rate += [wz * r[k] - wx * r[6 + k] for k in range(3)]
    rotation_rate += [wx * r[3 + k] - wy * r[k] for k in range(3)]
    return np.concatenate([rotation_rate, omega_rate])


def rolling_disk_wobble_numeric(
    mass: float,
    axial_inertia: float,
    diametral_inertia: float,
    g: float,
    spin: float,
    radius: float,
    half_thickness: float,
    lift: float = 0.0,
    periods: int = 3,
    kick: float = 1e-7,
) -> float:
    """Wobble frequency [rad/s] of an upright ellipsoid-rimmed disk rolling straight at
    spin w (7.16), from :func:`rolling_ellipsoid_rhs` integrated with scipy (DOP853,
    rtol 1e-9) after a tilt-rate kick (rad/s; 1e-7 by default, linear: amplitude ~1e-8
    rad): the mean spacing of the tilt's upward zero crossings. For a sharp rim
    (half_thickness -> 0), lift 0 and a small kick it is :func:`disk_wobble_frequency`; a
    larger kick gives the finite wobble's frequency, raised about as (kick/lambda)^2
    (measured +7.8e-4 at an amplitude of 0.027 rad).
    """
    from scipy import integrate

    semi_axes = np.array([radius, radius, half_thickness])
    inertia = np.array([diametral_inertia, diametral_inertia, axial_inertia])
    # upright, axis along x, rolling toward +y: body axes (forward y, up z, axis x)
    rotation = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    omega = np.array([-spin, kick, 0.0])
    guess = max(
        disk_wobble_frequency(radius, mass, axial_inertia, diametral_inertia, g, spin), 1e-3
    )

    def tilt(_t: float, y: np.ndarray) -> float:
        return y[8]  # z component of the body's z axis (the disk's axis): sin(tilt)

    tilt.direction = 1.0
    solution = integrate.solve_ivp(
        lambda t, y: rolling_ellipsoid_rhs(y, mass, inertia, semi_axes, lift, g),
        (0.0, (periods + 0.6) * 2 * math.pi / guess),
        np.concatenate([rotation.ravel(), omega]),
        method="DOP853",
        rtol=1e-9,
        atol=1e-14,
        events=tilt,
    )
    crossings = solution.t_events[0]
    crossings = crossings[crossings > 1e-9]
    if crossings.size < 2:
        raise ValueError("no wobble: the disk is not above its critical spin")
    period = float(np.polyfit(np.arange(crossings.size), crossings, 1)[0])
    return 2 * math.pi / period
