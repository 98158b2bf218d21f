"""Impacts: restitution, direct and oblique impact, the cradle, a struck pendulum.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.4 (direct central impact, the
coefficient of restitution, oblique impact) and 7.10 (a body on a fixed axis struck by a
blow; the center of percussion, whose pivot formulas live in ``analytic/pendulum.py``).

Two kinds of function live here:

* the textbook's ideal impacts: instantaneous, with a coefficient of restitution e;
* the closed forms of MuJoCo's soft contact, which is what the simulation obeys instead:
  along the contact normal the relative penetration x (< 0 when overlapping) follows a
  linear spring-dashpot per unit (effective) mass, x'' = -b x' - k x - (1 - d) g_n,
  where ``solref="-k -b"`` gives k (1/s^2) and b (1/s), d is the constant impedance
  (``solimp="d d ..."``) and g_n the acceleration pushing the bodies together (gravity
  for a ball on a floor, 0 in free space). The contact force per unit mass,
  f = d g_n - b x' - k x, cannot pull: the contact ends when f falls to zero, while the
  bodies still overlap, which is why the textbook's exp(-zeta pi / sqrt(1 - zeta^2))
  (the spring-dashpot's velocity ratio after half a damped period) is NOT MuJoCo's e.

numpy/scipy only. SI units throughout.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from analytic import ClosedForms, closed_form_cache

# ---- MuJoCo's force-limited spring-dashpot ------------------------------------------------


def restitution_of_damping(zeta: float) -> float:
    """Coefficient of restitution of a force-limited linear spring-dashpot, no load.

    x'' + 2 zeta w x' + w^2 x = 0 from x = 0, x' = -v; the contact ends when the force
    -(2 zeta w x' + w^2 x) returns to zero, at w t = (pi - 2 asin zeta)/sqrt(1 - zeta^2)
    (zeta < 1); the velocity ratio there is

    * zeta < 1: e = exp(-(zeta / sqrt(1 - zeta^2)) (pi - 2 asin zeta))
    * zeta = 1: e = exp(-2)
    * zeta > 1: e = exp(-(zeta / sqrt(zeta^2 - 1)) atanh(2 zeta sqrt(zeta^2 - 1) / (2 zeta^2 - 1)))

    Independent of w and of the impact speed. Dimensionless (4.4, with MuJoCo's contact).
    """
    if zeta < 0:
        raise ValueError(f"zeta must be >= 0, got {zeta}")
    if zeta < 1 - 1e-9:
        return math.exp(-(zeta / math.sqrt(1 - zeta * zeta)) * (math.pi - 2 * math.asin(zeta)))
    if zeta <= 1 + 1e-9:
        return math.exp(-2.0)
    root = math.sqrt(zeta * zeta - 1)
    return math.exp(-(zeta / root) * math.atanh(2 * zeta * root / (2 * zeta * zeta - 1)))


def textbook_spring_dashpot_restitution(zeta: float) -> float:
    """The often-quoted e = exp(-zeta pi / sqrt(1 - zeta^2)) (zeta < 1), dimensionless.

    It is the velocity ratio of the damped oscillator after half a damped period, when
    the penetration is back to zero; it needs the contact to pull at the end, which a
    contact cannot (4.4). Smaller than :func:`restitution_of_damping` for zeta > 0 (at
    zeta = 0.1222, 0.679 against 0.700): the pull it assumes at the end also decelerates.
    """
    if not 0 <= zeta < 1:
        raise ValueError(f"zeta must be in [0, 1), got {zeta}")
    return math.exp(-zeta * math.pi / math.sqrt(1 - zeta * zeta))


def damping_for_restitution(restitution: float) -> float:
    """The damping ratio zeta whose force-limited contact gives ``restitution`` (inverse of
    :func:`restitution_of_damping`, which falls monotonically from 1 at zeta = 0 to 0 as
    zeta -> inf), found with Brent's method to 1e-14. Dimensionless (4.4)."""
    from scipy import optimize

    if not 0 < restitution <= 1:
        raise ValueError(f"restitution must be in (0, 1], got {restitution}")
    if restitution == 1:
        return 0.0
    upper = 1.0
    while restitution_of_damping(upper) > restitution:
        upper *= 2
    return float(
        optimize.brentq(
            lambda z: restitution_of_damping(z) - restitution, 0.0, upper, xtol=1e-15, rtol=1e-14
        )
    )


def damping_for_restitution_under_load(
    restitution: float,
    impact_speed: float,
    stiffness: float,
    *,
    impedance: float = 1.0,
    load: float = 0.0,
) -> float:
    """The damping ratio zeta that gives ``restitution`` at ``impact_speed`` [m/s] when a
    load g_n [m/s^2] presses during the contact (a ball on a floor), k = ``stiffness``
    [1/s^2]: the root in zeta of :func:`contact_response`'s restitution (Brent). Under a
    load e falls with the speed, so this calibrates the contact for one speed (4.4)."""
    from scipy import optimize

    def excess(zeta: float) -> float:
        damping = 2 * zeta * math.sqrt(stiffness)
        response = contact_response(
            impact_speed, stiffness, damping, impedance=impedance, load=load
        )
        return response.restitution - restitution

    guess = damping_for_restitution(restitution)
    if excess(0.0) < 0:
        raise ValueError(
            f"restitution {restitution} is out of reach at {impact_speed} m/s "
            "under this load (even an undamped contact gives less)"
        )
    upper = max(2 * guess, 0.05)
    while excess(upper) > 0:
        upper *= 2
    return float(optimize.brentq(excess, 0.0, upper, xtol=1e-14, rtol=1e-13))


def stiffness_of_contact_time(contact_time: float) -> float:
    """k = (pi / t_c)^2  [1/s^2]: the stiffness whose undamped half period is t_c [s]."""
    return (math.pi / contact_time) ** 2


def solref_for_restitution(restitution: float, contact_time: float) -> tuple[float, float]:
    """MuJoCo's direct ``solref = (-k, -b)`` for a coefficient of restitution and the
    undamped half period t_c = pi / sqrt(k) [s]: b = 2 zeta sqrt(k), zeta from
    :func:`damping_for_restitution` (4.4). Returns (-k [1/s^2], -b [1/s])."""
    k = stiffness_of_contact_time(contact_time)
    b = 2 * damping_for_restitution(restitution) * math.sqrt(k)
    return -k, -b


def soft_contact_scale(
    impedance: float, inverse_mass: float, approximate_inverse_mass: float
) -> float:
    """Factor s on a contact's k and b when MuJoCo's regularizer uses an approximate
    inverse mass (dimensionless; 4.4 with MuJoCo's contact).

    MuJoCo's soft constraint gives the normal relative acceleration a = A/(A + R) a_ref,
    with A the exact inverse mass of the contact (J M^-1 J^T), R = (1 - d)/d D and D its
    approximation from the bodies' inverse weights (for a free body 1/m, exact; for a
    body on a hinge the mean over three directions of its centre's inverse mass). The
    spring-dashpot a_ref = -(b x' + k x)/d then acts as s = (A/(A + R))/d times k and b:
    the contact time shrinks by sqrt(s) and the damping ratio grows by sqrt(s).
    s = 1 when D = A.
    """
    regularizer = (1 - impedance) / impedance * approximate_inverse_mass
    return inverse_mass / (inverse_mass + regularizer) / impedance


@dataclass(frozen=True)
class ContactResponse(metaclass=ClosedForms):
    """One impact of MuJoCo's contact along its normal (see :func:`contact_response`)."""

    exit_speed: float  #: separating speed when the overlap ends [m/s]
    restitution: float  #: exit speed / impact speed
    force_time: float  #: time from touching to the force's end [s]
    contact_time: float  #: time from touching to the end of the overlap [s]
    release_depth: float  #: overlap when the force ends (< 0) [m]
    release_speed: float  #: separating speed when the force ends [m/s]
    max_penetration: float  #: largest overlap (> 0) [m]
    force_rate_at_release: float  #: d f / dt just before the force ends [m/s^3]
    #: force per unit mass still acting when the overlap ends first (else 0) [m/s^2]
    force_at_release: float = 0.0


def free_oscillator(
    y0: float, v0: float, stiffness: float, damping: float, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """y(t), y'(t) of y'' + b y' + k y = 0 from y(0) = y0, y'(0) = v0 (k [1/s^2], b [1/s]).

    Under-damped (b^2 < 4k): y = e^(-s t) (y0 cos(w t) + (v0 + s y0)/w sin(w t)),
    s = b/2, w = sqrt(k - s^2); critically damped: y = (y0 + (v0 + s y0) t) e^(-s t);
    over-damped: y = c1 e^(r1 t) + c2 e^(r2 t), r = -s -+ sqrt(s^2 - k).
    """
    t = np.asarray(t, dtype=float)
    s = damping / 2
    disc = s * s - stiffness
    scale = max(stiffness, s * s)
    if disc < -1e-12 * scale:
        w = math.sqrt(-disc)
        c = (v0 + s * y0) / w
        decay = np.exp(-s * t)
        cos, sin = np.cos(w * t), np.sin(w * t)
        y = decay * (y0 * cos + c * sin)
        v = decay * ((c * w - s * y0) * cos - (y0 * w + s * c) * sin)
    elif disc > 1e-12 * scale:
        root = math.sqrt(disc)
        r1, r2 = -s - root, -s + root
        c2 = (v0 - r1 * y0) / (r2 - r1)
        c1 = y0 - c2
        e1, e2 = np.exp(r1 * t), np.exp(r2 * t)
        y = c1 * e1 + c2 * e2
        v = c1 * r1 * e1 + c2 * r2 * e2
    else:
        c = v0 + s * y0
        decay = np.exp(-s * t)
        y = (y0 + c * t) * decay
        v = (c - s * (y0 + c * t)) * decay
    return y, v


@closed_form_cache(maxsize=4096)
def contact_response(
    impact_speed: float,
    stiffness: float,
    damping: float,
    *,
    impedance: float = 1.0,
    load: float = 0.0,
    start_depth: float = 0.0,
) -> ContactResponse:
    """Exact response of MuJoCo's contact to an impact at ``impact_speed`` (> 0) [m/s].

    Normal overlap x (< 0 when overlapping) from x(0) = start_depth (<= 0, usually 0),
    x'(0) = -v:

      x'' = -b x' - k x - (1 - d) g_n   while  f = d g_n - b x' - k x > 0,
      x'' = -g_n                         after (until x = 0: the overlap ends),

    unless the overlap ends (x = 0) while f > 0 still, which a light damper under a load
    does (b x' < d g_n there): then the contact ends at x = 0 with a jump of the force.

    k = ``stiffness`` [1/s^2], b = ``damping`` [1/s], d = ``impedance``, g_n = ``load``
    [m/s^2]. The linear phase is :func:`free_oscillator` about the static overlap
    -(1 - d) g_n / k; the force's end is the first root of f (Brent); then
    x = x_r + v_r t - g_n t^2 / 2 reaches 0 with speed sqrt(v_r^2 + 2 g_n x_r).
    Section 4.4, for MuJoCo's contact.
    """
    from scipy import optimize

    if impact_speed <= 0:
        raise ValueError(f"impact_speed must be > 0, got {impact_speed}")
    k, b, d, g = stiffness, damping, impedance, load
    offset = -(1 - d) * g / k

    def state(t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        y, v = free_oscillator(start_depth - offset, -impact_speed, k, b, t)
        return y + offset, v

    def force(t: float | np.ndarray) -> np.ndarray:
        x, v = state(t)
        return d * g - b * v - k * x

    omega = math.sqrt(k)
    zeta = b / (2 * omega)
    horizon = (2 * math.pi + 8 * zeta) / omega
    for _ in range(8):  # an over-damped or heavily loaded contact releases late
        grid = np.linspace(0.0, horizon, 4001)
        x_grid, _ = state(grid)
        later = grid > 0
        force_ends = np.flatnonzero((force(grid) <= 0) & later)
        overlap_ends = np.flatnonzero((x_grid >= 0) & later)
        if force_ends.size or overlap_ends.size:
            break
        horizon *= 4
    else:
        raise ValueError("the contact force does not end: the bodies stay pressed together")
    never = grid.size

    def scalar_force(t: float) -> float:
        return float(force(t))

    def overlap(t: float) -> float:
        return float(state(t)[0])

    j_force = int(force_ends[0]) if force_ends.size else never
    j_overlap = int(overlap_ends[0]) if overlap_ends.size else never
    jump = 0.0
    if j_force <= j_overlap:
        t_release = float(
            optimize.brentq(scalar_force, grid[j_force - 1], grid[j_force], xtol=1e-16, rtol=1e-15)
        )
        x_r, v_r = (float(a) for a in state(t_release))
    if j_force > j_overlap or x_r > 1e-9 * impact_speed / omega:
        # the overlap ends while the contact still pushes (a light damper under a load:
        # b x' < d g at x = 0): the force drops from d g - b x' to zero at separation
        j = min(j_overlap, j_force)
        t_release = float(optimize.brentq(overlap, grid[j - 1], grid[j], xtol=1e-16, rtol=1e-15))
        x_r, v_r = 0.0, float(state(t_release)[1])
        jump = max(0.0, float(force(t_release)))
    x_r = min(x_r, 0.0)
    radicand = v_r * v_r + 2 * g * x_r
    if v_r <= 0 or radicand <= 0:
        raise ValueError("the bodies do not separate: the impact is too slow for the load")
    exit_speed = math.sqrt(radicand)
    if x_r == 0:
        flight = 0.0
    elif g > 0:
        flight = (v_r - exit_speed) / g
    else:
        flight = -x_r / v_r
    # deepest point: x' = 0 inside the force phase
    t_deep = float(
        optimize.brentq(lambda t: float(state(t)[1]), 0.0, t_release, xtol=1e-16, rtol=1e-15)
    )
    accel = -b * v_r - k * x_r - (1 - d) * g
    return ContactResponse(
        exit_speed=exit_speed,
        restitution=exit_speed / impact_speed,
        force_time=t_release,
        contact_time=float(t_release + flight),
        release_depth=x_r,
        release_speed=v_r,
        max_penetration=float(-state(t_deep)[0]),
        force_rate_at_release=0.0 if jump > 0 else float(-b * accel - k * v_r),
        force_at_release=jump,
    )


# ---- bouncing ball (4.4) ------------------------------------------------------------------


@dataclass(frozen=True)
class BounceSequence(metaclass=ClosedForms):
    """Successive impacts of a ball dropped on a floor (see :func:`bounce_sequence`)."""

    impact_speeds: np.ndarray  #: (n,) speed at each touch-down [m/s]
    restitutions: np.ndarray  #: (n,) exit / impact speed of each impact
    apex_heights: np.ndarray  #: (n,) height of the apex after each impact [m]
    touchdown_times: np.ndarray  #: (n,) time of each touch-down, the first at 0 [s]


def bounce_sequence(
    impact_speed: float,
    bounces: int,
    stiffness: float,
    damping: float,
    *,
    impedance: float = 1.0,
    g: float = 9.81,
    start_depth: float = 0.0,
) -> BounceSequence:
    """A ball's bounces on MuJoCo's contact, starting at the first touch-down [m/s].

    Each impact is :func:`contact_response` at its own speed (gravity as the load), each
    flight a parabola: apex h = v_out^2 / (2 g), next touch-down after t_contact +
    2 v_out / g with impact speed v_out. (The ideal textbook ball: h_n = e^(2n) h_0 and
    touch-downs 2 e^n v_0 / g apart, no contact time; 4.4.)

    ``start_depth`` (<= 0, m) is the first impact's overlap at t = 0 (the later ones start
    at 0): a ball started that deep at v_0 has skipped the contact's first
    -start_depth / v_0 seconds, in which it would have slowed at b v_0 - (1 - d) g, and
    leaves faster by about (b - (1 - d) g / v_0) (-start_depth) / v_0, relative (1.43e-9 at
    1e-12 m, 0.514 m/s and b = 736 1/s: 8.7e-10 s on the next 0.61 s flight).
    """
    speeds, restitutions, heights, times = [], [], [], []
    v, t = impact_speed, 0.0
    for j in range(bounces):
        response = contact_response(
            v,
            stiffness,
            damping,
            impedance=impedance,
            load=g,
            start_depth=start_depth if j == 0 else 0.0,
        )
        speeds.append(v)
        restitutions.append(response.restitution)
        heights.append(response.exit_speed**2 / (2 * g))
        times.append(t)
        t += response.contact_time + 2 * response.exit_speed / g
        v = response.exit_speed
    return BounceSequence(
        np.array(speeds), np.array(restitutions), np.array(heights), np.array(times)
    )


def ideal_bounce_heights(drop_height: float, restitution: float, bounces: int) -> np.ndarray:
    """Apex heights of an ideal bouncing ball, h_n = e^(2n) h_0, n = 1..bounces [m] (4.4)."""
    return drop_height * restitution ** (2 * np.arange(1, bounces + 1))


def ideal_touchdown_times(
    impact_speed: float, restitution: float, bounces: int, g: float = 9.81
) -> np.ndarray:
    """Touch-down times of an ideal ball, the first at 0: t_n = sum_{j<n} 2 e^j v_0 / g [s]."""
    flights = 2 * impact_speed * restitution ** np.arange(1, bounces) / g
    return np.concatenate([[0.0], np.cumsum(flights)])


def ideal_ball_height(
    t: np.ndarray, impact_speed: float, restitution: float, g: float = 9.81
) -> np.ndarray:
    """Height above touching of an ideal bouncing ball that lands at t = 0 [m] (4.4).

    After the n-th impact (n = 1, 2, ...) it leaves at e^n v0 and flies for 2 e^n v0 / g:
    z = e^n v0 tau - g tau^2 / 2, tau the time since that impact; the impacts accumulate
    at t = 2 e v0 / (g (1 - e)), after which it rests (z = 0).
    """
    t = np.asarray(t, dtype=float)
    count = 200
    speeds = impact_speed * restitution ** np.arange(1, count + 1)
    starts = np.concatenate([[0.0], np.cumsum(2 * speeds / g)])[:-1]
    n = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, count - 1)
    tau = t - starts[n]
    height = speeds[n] * tau - 0.5 * g * tau**2
    return np.where((tau <= 2 * speeds[n] / g) & (t >= 0), np.maximum(height, 0.0), 0.0)


# ---- direct central impact (4.4) ---------------------------------------------------------


def central_impact(
    m1: float, m2: float, v1: float, v2: float, restitution: float
) -> tuple[float, float]:
    """Velocities after a direct central impact [m/s] (4.4).

    Momentum m1 v1 + m2 v2 is kept and the separating speed is e times the approach speed:
    v1' = (m1 v1 + m2 v2 - m2 e (v1 - v2)) / (m1 + m2),
    v2' = (m1 v1 + m2 v2 + m1 e (v1 - v2)) / (m1 + m2).
    """
    momentum = m1 * v1 + m2 * v2
    total = m1 + m2
    return (
        (momentum - m2 * restitution * (v1 - v2)) / total,
        (momentum + m1 * restitution * (v1 - v2)) / total,
    )


def impact_energy_loss(m1: float, m2: float, v1: float, v2: float, restitution: float) -> float:
    """Kinetic energy lost in a direct central impact [J] (4.4):
    Delta T = (1 - e^2) m1 m2 (v1 - v2)^2 / (2 (m1 + m2))."""
    return (1 - restitution**2) * m1 * m2 * (v1 - v2) ** 2 / (2 * (m1 + m2))


# ---- oblique impact on a fixed plane (4.4) -----------------------------------------------


def oblique_frictionless(
    normal_speed: float, tangential_speed: float, restitution: float
) -> tuple[float, float]:
    """A smooth sphere hitting a fixed smooth plane (4.4): (normal, tangential) velocity
    after the impact [m/s]: (e v_n, v_t), the normal one away from the plane."""
    return restitution * normal_speed, tangential_speed


def oblique_with_friction(
    normal_speed: float,
    tangential_speed: float,
    restitution: float,
    friction: float,
    *,
    gyration_ratio_sq: float = 0.4,
) -> tuple[float, float, bool]:
    """A sphere (no spin) hitting a fixed rough plane, Coulomb friction mu (4.4, 7.11).

    Normal impulse per unit mass J_n = (1 + e) v_n. The tangential impulse per unit mass
    that would stop the contact point's slip is J_stick = v_t / (1 + r^2/k^2) (for a solid
    sphere k^2/r^2 = 2/5, J_stick = 2 v_t / 7); Coulomb limits it to mu J_n. So
    J_t = min(mu J_n, J_stick): the ball slides throughout (J_t = mu J_n) or ends rolling
    (v_t' = v_t / (1 + k^2/r^2) = 5/7 v_t). Returns (v_n', v_t', slides) [m/s].
    """
    normal_impulse = (1 + restitution) * normal_speed
    stick_impulse = tangential_speed / (1 + 1 / gyration_ratio_sq)
    slides = friction * normal_impulse < stick_impulse
    tangential_impulse = friction * normal_impulse if slides else stick_impulse
    return restitution * normal_speed, tangential_speed - tangential_impulse, bool(slides)


# ---- a row of balls: Newton's cradle (4.4) -----------------------------------------------


def binary_collision_chain(
    masses: np.ndarray,
    positions: np.ndarray,
    velocities: np.ndarray,
    radius: float,
    restitution: float,
    *,
    max_events: int = 1000,
) -> np.ndarray:
    """Final velocities of balls on a line colliding one pair at a time [m/s] (4.4).

    Event-driven: the next collision is the earliest touching of neighbours i, i+1 that
    approach; it is the instantaneous :func:`central_impact` with ``restitution``; repeat
    until no neighbours approach. This is the textbook's cradle when the balls do not
    touch at rest (e = 1, equal masses: the struck ball's velocity passes down the row).
    """
    m = np.asarray(masses, float)
    x = np.asarray(positions, float).copy()
    v = np.asarray(velocities, float).copy()
    for _ in range(max_events):
        gaps = x[1:] - x[:-1] - 2 * radius
        closing = v[:-1] - v[1:]
        times = np.where(
            closing > 1e-15, np.maximum(gaps, 0.0) / np.where(closing > 0, closing, 1.0), np.inf
        )
        i = int(np.argmin(times))
        if not np.isfinite(times[i]):
            return v
        x += v * times[i]
        v[i], v[i + 1] = central_impact(m[i], m[i + 1], v[i], v[i + 1], restitution)
    raise ValueError(f"more than {max_events} collisions")


def _soft_chain_rows(
    masses: Sequence[float], gaps: Sequence[float], impedance: float
) -> tuple[np.ndarray, np.ndarray, int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A row of balls' contact rows: masses m (kg), initial gaps (m), their count n, the
    n-1 x n Jacobian of the gaps (-1 on ball i, +1 on ball i + 1), M^-1 (1/kg), the
    inverse inertia in contact space A = J M^-1 J^T (1/kg) and MuJoCo's regularizer
    R = (1 - d)/d diag(A)."""
    m = np.asarray(masses, float)
    gap0 = np.asarray(gaps, float)
    n = m.size
    jac = np.zeros((n - 1, n))
    for i in range(n - 1):
        jac[i, i], jac[i, i + 1] = -1.0, 1.0
    inverse_mass = np.diag(1 / m)
    a_full = jac @ inverse_mass @ jac.T
    r_full = np.diag((1 - impedance) / impedance * np.diag(a_full))
    return m, gap0, n, jac, inverse_mass, a_full, r_full


def _soft_chain_forces(
    masses: Sequence[float],
    gaps: Sequence[float],
    stiffness: float,
    damping: float,
    impedance: float,
) -> tuple[int, np.ndarray, np.ndarray, Callable[..., np.ndarray]]:
    """The row's ball count n, gap Jacobian J, M^-1 (:func:`_soft_chain_rows`) and its
    contact forces f(y, touching=None) [N] at the state y = (u, v): on the overlapping
    pairs (or those ``touching`` marks too) the NNLS solution of MuJoCo's soft-constraint
    problem (A + R) f = a_ref, f >= 0, a_ref = -(b x' + k x)/d, through the Cholesky
    factor: min 1/2 f (A + R) f - f a_ref == min |L^T f - L^-1 a_ref|^2."""
    from scipy import optimize

    _, gap0, n, jac, inverse_mass, a_full, r_full = _soft_chain_rows(masses, gaps, impedance)
    k, b, d = stiffness, damping, impedance
    regularized = a_full + r_full
    # the Cholesky factor of each set of overlapping pairs, computed once: the same matrix
    # gives the same factor (a cradle's solve_ivp asks 1 924 times for at most 4 sets)
    factors: dict[bytes, np.ndarray] = {}

    def forces(y: np.ndarray, touching: np.ndarray | None = None) -> np.ndarray:
        overlap = gap0 + jac @ y[:n]
        active = overlap < 0
        if touching is not None:
            active = active | touching
        result = np.zeros(n - 1)
        if not np.count_nonzero(active):  # no contact, no force (4 of 5 calls in a cradle run)
            return result
        index = np.nonzero(active)[0]
        chol = factors.get(active.tobytes())
        if chol is None:
            chol = factors[active.tobytes()] = np.linalg.cholesky(regularized[np.ix_(index, index)])
        aref = -(b * (jac @ y[n:])[index] + k * overlap[index]) / d
        result[index] = optimize.nnls(chol.T, np.linalg.solve(chol, aref))[0]
        return result

    return n, jac, inverse_mass, forces


def soft_chain_velocities(
    masses: np.ndarray,
    gaps: np.ndarray,
    velocities: np.ndarray,
    stiffness: float,
    damping: float,
    *,
    impedance: float = 1.0,
    duration: float,
    rtol: float = 1e-11,
) -> np.ndarray:
    """Velocities of balls on a line after ``duration`` [s] under MuJoCo's soft contacts,
    integrated with scipy's DOP853 (4.4; the model of the contact, not its integration).

    Neighbours i, i+1 overlap by x_i = gap_i + u_{i+1} - u_i (< 0), u the displacements;
    overlapping pairs carry forces f >= 0 that solve MuJoCo's soft-constraint problem
    (A + R) f = a_ref, complementarity f >= 0, with A = J M^-1 J^T (J_i: +1 on ball i+1,
    -1 on ball i), R = (1 - d)/d diag(A) and a_ref = -(b x' + k x)/d: the NNLS form of
    that quadratic program. A single contact gives x'' = -b x' - k x exactly; when a
    ball touches two others the contacts couple through A.
    """
    from scipy import integrate

    n, jac, inverse_mass, forces = _soft_chain_forces(masses, gaps, stiffness, damping, impedance)

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate([y[n:], inverse_mass @ jac.T @ forces(y)])

    y0 = np.concatenate([np.zeros(n), np.asarray(velocities, float)])
    solution = integrate.solve_ivp(
        rhs,
        (0.0, duration),
        y0,
        method="DOP853",
        rtol=rtol,
        atol=rtol * 1e-3,
        max_step=math.pi / math.sqrt(stiffness) / 20,
    )
    return solution.y[n:, -1]


def soft_chain_releases(
    masses: np.ndarray,
    gaps: np.ndarray,
    velocities: np.ndarray,
    stiffness: float,
    damping: float,
    *,
    impedance: float = 1.0,
    duration: float,
    rtol: float = 1e-11,
    samples_per_contact: int = 200,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`soft_chain_velocities`' motion and how its contacts end (4.4): (the
    velocities after ``duration`` [m/s], the same integration; jumps [N]; slopes [N/s],
    one entry per ending).

    A contact's force ends in one of two ways. Its overlap reaches zero while the force
    f = [(A + R)^-1 a_ref]_i is still positive: the force JUMPS to zero by that left
    limit (with impedance d < 1, R couples the contacts, and a neighbour still pressed
    pushes through it; undamped, a_ref_i = -(b x' + k x)/d is 0 there, so a lone contact's
    force ends continuously but a coupled one's does not: 0.52 N = 1.7 % of the peak at
    e = 1, 5 balls, t_c = 0.01 s, v0 = 1 m/s). Or the force reaches zero first (the
    damper pulls, complementarity): a KINK, the force continuous, its slope |df/dt| just
    before. Jumps are found by solve_ivp's events on each overlap (exact); slopes from the
    dense output sampled ``samples_per_contact`` times per t_c = pi/sqrt(k) up to the last
    overlap's end, the last two
    positive samples' difference (relative error about one sample over the force's
    curvature time, about 1e-2 at 200).
    """
    from scipy import integrate

    n, jac, inverse_mass, forces = _soft_chain_forces(masses, gaps, stiffness, damping, impedance)
    gap0 = np.asarray(gaps, float)
    # M^-1 J^T, the product the right-hand side's left-to-right M^-1 @ J^T @ f begins with
    pull = inverse_mass @ jac.T

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate([y[n:], pull @ forces(y)])

    def opening(i: int) -> Callable[[float, np.ndarray], float]:
        def event(_t: float, y: np.ndarray) -> float:
            return float(gap0[i] + jac[i] @ y[:n])

        event.direction = 1.0
        return event

    y0 = np.concatenate([np.zeros(n), np.asarray(velocities, float)])
    contact_time = math.pi / math.sqrt(stiffness)
    solution = integrate.solve_ivp(
        rhs,
        (0.0, duration),
        y0,
        method="DOP853",
        rtol=rtol,
        atol=rtol * 1e-3,
        max_step=contact_time / 20,
        events=[opening(i) for i in range(n - 1)],
        dense_output=True,
    )
    jumps = []
    for i, states in enumerate(solution.y_events):
        for state in states:
            touching = np.zeros(n - 1, bool)
            touching[i] = True
            jumps.append(forces(state, touching)[i])
    step = contact_time / samples_per_contact
    # the forces end by the last overlap's end (no contact after it in a row that opens)
    ends = [t for events in solution.t_events for t in events]
    last = min(duration, max(ends, default=duration) + 2 * step)
    times = np.arange(0.0, last, step)
    sampled = np.array([forces(y) for y in solution.sol(times).T])
    slopes = []
    for i in range(n - 1):
        f = sampled[:, i]
        ends = np.flatnonzero((f[:-1] > 0) & (f[1:] == 0))
        for j in ends:
            if j >= 1 and f[j - 1] > f[j]:
                slopes.append((f[j - 1] - f[j]) / step)
    return solution.y[n:, -1], np.asarray(jumps), np.asarray(slopes)
