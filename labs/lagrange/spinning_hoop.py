"""Bead on a spinning hoop: equilibria, bifurcation, small oscillations (Housner & Hudson
9.1-9.3): the declaration of ``spinning_hoop``; the family's shared helpers are in
``labs.lagrange.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import lagrange as theory
from labs.engine.overlays import Ghost, Trail
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    SAFETY,
    ULPS_PER_STEP,
    rk4_phase_error,
    rk4_timestep,
)
from labs.lagrange.common import _cases, _frequency_from_crossings, _leading

if TYPE_CHECKING:
    import mujoco

#: the spin joint's armature over m R^2: the bead's reaction changes the spin by at most
#: the inverse (the hoop is "driven" at constant rate, FIDELITY "Rotating bases")
HOOP_ARMATURE_RATIO = 1e9


#: the bead's own inertia over m R^2 (a point mass; MuJoCo wants a positive inertia, at
#: least mjMINVAL = 1e-15 kg m^2): it scales theta'' by 1 - (this), see _hoop_inertia_floor
HOOP_INERTIA_FLOOR = 1e-12


HOOP_MIN_INERTIA = 2e-15


HOOP_SEGMENTS = 36


@dataclass(frozen=True)
class HoopParams:
    radius: float = param(0.2, unit="m", min=0.02, max=5.0, description="hoop radius R")
    mass: float = param(0.01, unit="kg", min=1e-4, max=10.0, description="bead mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    spin_ratio: float = param(
        1.5,
        unit="1",
        min=1.05,
        max=5.0,
        description="fast spin $\\omega / \\sqrt{g/R}$, above the bifurcation: "
        "the bead oscillates about the off-axis equilibrium",
    )
    slow_spin_ratio: float = param(
        0.5,
        unit="1",
        min=0.0,
        max=0.95,
        description="slow spin $\\omega / \\sqrt{g/R}$, below the "
        "bifurcation: the bead oscillates about the "
        "bottom",
    )
    amplitude: float = param(
        1e-6,
        unit="rad",
        min=1e-7,
        max=0.2,
        state=True,
        description="release offset from each equilibrium",
    )
    periods: float = param(
        6.0,
        unit="1",
        min=2.0,
        max=50.0,
        state=True,
        description="periods of the slower oscillation simulated",
        run_length=True,
    )


def _hoop_bead_inertia(p: HoopParams) -> float:
    return max(HOOP_INERTIA_FLOOR * p.mass * p.radius**2, HOOP_MIN_INERTIA)


def _hoop_inertia_floor(p: HoopParams) -> float:
    """The bead's inertia over m R^2: the relative change it makes to theta''."""
    return _hoop_bead_inertia(p) / (p.mass * p.radius**2)


def _hoop_spins(p: HoopParams) -> tuple[float, float]:
    critical = theory.hoop_critical_spin(p.radius, p.g)
    return p.spin_ratio * critical, p.slow_spin_ratio * critical


def _hoop_frequencies(p: HoopParams) -> tuple[float, float]:
    fast, slow = _hoop_spins(p)
    return (
        theory.hoop_off_axis_frequency(p.radius, p.g, fast),
        theory.hoop_bottom_frequency(p.radius, p.g, slow),
    )


def _hoop_swing(p: HoopParams, case: int) -> tuple[float, float]:
    """(spin, equilibrium) of case 0 (the fast spin about theta0) or 1 (the slow spin
    about the bottom), rad/s and rad."""
    fast, slow = _hoop_spins(p)
    if case == 0:
        return fast, theory.hoop_off_axis_angle(p.radius, p.g, fast)
    return slow, 0.0


def _hoop_harmonic_amplitude(p: HoopParams, case: int) -> float:
    """The swing's first-harmonic amplitude A (rad), the one the Lindstedt series is in,
    from the release offset r: with theta'' = -Omega^2 x + a2 x^2 + ... about the
    equilibrium the swing is x = A cos(tau) + (a2 A^2 / 2 Omega^2)(1 - cos(2 tau)/3) + ...,
    so r = A + a2 A^2 / (3 Omega^2) (a2 = 0 about the bottom). Against r itself the shift
    missed a term third order in it: at spin_ratio 1.5 the frequency's residual read
    -6.3e-7, -3.7e-6, -2.9e-5, -2.5e-4, -2.3e-3 at r = 0.0125 .. 0.2 rad (x2 steps);
    against A, -2.0e-7 (the RK4 error), -2.6e-7, -1.2e-6, -1.8e-5, -3.5e-4: fourth order."""
    spin, theta0 = _hoop_swing(p, case)
    derivatives = theory.hoop_taylor(p.radius, p.g, spin, theta0)
    c = derivatives[2] / 2 / (3 * -derivatives[1])  # a2 / (3 Omega^2), 1/rad
    r = p.amplitude
    if abs(c * r) < 1e-12:
        return r
    return (math.sqrt(1 + 4 * c * r) - 1) / (2 * c)


def _hoop_shifted_frequencies(p: HoopParams) -> tuple[float, float]:
    """The two oscillations' frequencies (rad/s) at the release: the book's
    small-oscillation Omega (9.3, the amplitude -> 0 limit) plus the Lindstedt shift,
    second order in the swing's amplitude (:func:`theory.hoop_amplitude_shift` at
    :func:`_hoop_harmonic_amplitude`). Measured at a seeded point (r = 2.2e-3 rad,
    spin_ratio 4.93): the off-axis frequency's study against Omega alone sat on a floor of
    -1.39e-6 (order 3.07 of 4 over 8h .. h); the shift is -1.19e-6 of Omega, and against
    Omega plus it the rungs read -7.29e-4 .. -2.0e-7, the RK4 errors of a point at a shift
    of 1.7e-9 (order 3.95)."""
    return tuple(
        omega
        + theory.hoop_amplitude_shift(
            p.radius, p.g, *_hoop_swing(p, case), _hoop_harmonic_amplitude(p, case)
        )
        for case, omega in enumerate(_hoop_frequencies(p))
    )


def _hoop_frequency_tolerance(p: HoopParams, dt: float, case: int) -> float:
    """RK4 phase error x SAFETY + twice the Lindstedt series' a^4 terms (the prediction
    holds its a^2 shift: :func:`_hoop_shifted_frequencies`) + the bead's inertia floor."""
    omega = _hoop_frequencies(p)[case]
    spin, theta0 = _hoop_swing(p, case)
    amplitude = _hoop_harmonic_amplitude(p, case)
    remainder = theory.hoop_fourth_order_bound(p.radius, p.g, spin, theta0, amplitude)
    return (
        SAFETY * rk4_phase_error(omega, dt) + 2 * remainder / omega + _hoop_inertia_floor(p) + FLOOR
    )


#: degree of the polynomial fitted to theta''(theta): its remainder goes as amplitude^8
HOOP_FIT_DEGREE = 7


def _hoop_fit_remainder(p: HoopParams, case: int) -> float:
    """Bound on the fit's error in the root (rad) or the slope (relative): f's derivatives
    are O(w^2), so the degree-7 remainder is about w^2 a^8 / 8!, and a root moves by that
    over the slope Omega^2."""
    spin = _hoop_spins(p)[case]
    omega = _hoop_frequencies(p)[case]
    return (max(spin, omega) / omega) ** 2 * p.amplitude**8 / math.factorial(8)


def _equilibrium_tolerance(p: HoopParams) -> float:
    """The off-axis root's error, rad: SAFETY x (the spin's change over the swing, which
    moves the root by 2 cot(theta0) dw/w, dw/w = 2 sin(theta0) cos(theta0) a m R^2 / J
    with J the spin joint's armature; the fit's remainder) + the fit's round-off bound,
    (degree + 1) ULPS_PER_STEP EPS (theta0 + w^2 / Omega^2): each coefficient carries the
    ulps of theta''s terms (size w^2) over the slope Omega^2, and of theta0."""
    fast, _ = _hoop_spins(p)
    theta0 = theory.hoop_off_axis_angle(p.radius, p.g, fast)
    omega = _hoop_frequencies(p)[0]
    spin_change = 4 * math.cos(theta0) ** 2 * p.amplitude / HOOP_ARMATURE_RATIO
    roundoff = (HOOP_FIT_DEGREE + 1) * ULPS_PER_STEP * EPS * (theta0 + (fast / omega) ** 2)
    return SAFETY * (spin_change + _hoop_fit_remainder(p, 0)) + roundoff


def _equilibrium_from_accelerations(
    theta: np.ndarray, theta_acc: np.ndarray
) -> tuple[float, float]:
    """The root of theta''(theta) and the slope there, from the simulated points.

    With the spin steady, theta'' is a function of theta alone, so the points
    (theta_k, theta''_k) of the run trace it: a Chebyshev series of degree 7 fitted
    through them (on the swing's range) has its root at the equilibrium whatever the
    integrator does, and its slope there is -Omega^2, MuJoCo's own linearization.
    """
    fit = np.polynomial.Chebyshev.fit(theta, theta_acc, HOOP_FIT_DEGREE)
    roots = fit.roots()
    real = roots[np.abs(roots.imag) < 1e-9].real
    centre = float(np.mean(theta))
    root = float(real[np.argmin(np.abs(real - centre))])
    return root, float(fit.deriv()(root))


#: the unstable bottom is read while |theta| is below this (rad), or 10 release offsets,
#: before it runs away
GROWTH_WINDOW = 1e-3


#: degree of the series in theta^2 fitted to theta''/theta there
GROWTH_FIT_DEGREE = 6


def _growth_window(p: HoopParams) -> float:
    return max(GROWTH_WINDOW, 10 * p.amplitude)


def _growth_fit_remainder(p: HoopParams) -> float:
    """Relative bound on the fitted slope: theta''/theta's series in theta^2 has
    coefficients ~ w^2 / (2n + 1)!, so the degree-6 remainder over the window is about
    w^2 window^14 / 15!, over lambda^2."""
    fast, _ = _hoop_spins(p)
    growth = theory.hoop_bottom_growth_rate(p.radius, p.g, fast)
    return (fast / growth) ** 2 * _growth_window(p) ** 14 / math.factorial(15)


def _growth_stiffness(theta: np.ndarray, theta_acc: np.ndarray, window: float) -> float:
    """d theta''/d theta at the bottom (1/s^2), from the run's points while |theta| is
    below ``window``: theta'' is odd in theta, so theta''/theta is a series in theta^2
    whose value at 0 is the slope (a Chebyshev fit of degree 6 in theta^2)."""
    early = _leading(np.abs(theta) <= window)
    theta, theta_acc = theta[early], theta_acc[early]
    fit = np.polynomial.Chebyshev.fit(
        theta**2, theta_acc / theta, GROWTH_FIT_DEGREE, domain=[0.0, window**2]
    )
    return float(fit(0.0))


@register
class SpinningHoop(System):
    name = "spinning_hoop"
    title = "Bead on a spinning hoop: equilibria, bifurcation, small oscillations"
    section = "9.1-9.3"
    tags = ("lagrange", "small oscillations", "bifurcation", "conservative")
    model_file = "lagrange/hoop.xml"
    Params = HoopParams
    named_elements = (
        "hoop",
        "spin",
        "bead_arm",
        "bead",
        "axle",
        "theta",
        "theta_rate",
        "spin_rate",
        "bead_angacc",
        "hoop_yaxis",
        "bead_pos",
    )
    overlays = (
        Trail(
            site="bead",
            name="bead_path",
            role="bob",
            description="the bead's path in space: a curve on the spinning hoop",
        ),
        Ghost(
            "linear_ghost",
            role="marker",
            opacity=0.3,
            description="steady spin and the linearized oscillation about theta0",
        ),
    )
    notes = (
        "A bead slides without friction on a hoop of radius R turning at a constant "
        "rate $\\omega$ about its vertical diameter. Lagrange's equation "
        "$\\ddot\\theta = \\sin\\theta\\, (\\omega^2 \\cos\\theta - g/R)$ has the equilibria "
        "$\\theta = 0$ and $\\pi$, and $\\cos\\theta_0 = g/(\\omega^2 R)$ once "
        "$\\omega^2 > g/R$: at $\\omega_c = \\sqrt{g/R}$ the bottom loses its stability to "
        "the off-axis pair (a pitchfork bifurcation). Small oscillations: "
        "$\\Omega^2 = g/R - \\omega^2$ about the bottom, $\\Omega = \\omega \\sin\\theta_0$ "
        "about $\\theta_0$; above $\\omega_c$ the bottom is unstable, "
        "$\\theta \\sim \\cosh \\lambda t$, $\\lambda^2 = \\omega^2 - g/R$. Three cases run "
        "in one rollout: a fast spin (spin_ratio) "
        "with the bead released near $\\theta_0$ (the case the 3-D view shows), a slow spin "
        "(slow_spin_ratio) with it released near the bottom, and the fast spin with it "
        "released near the bottom, from which it runs away to $\\theta_0$. The hoop's "
        "constant rate is a spin hinge with an armature of $10^9 m R^2$ (the reaction "
        "changes $\\omega$ by $< 10^{-9}$), not a mocap body, which would "
        "carry no velocity into the dynamics. The equilibrium is measured as the root of "
        "MuJoCo's $\\ddot\\theta(\\theta)$ along the run, which does not depend on the "
        "amplitude; the frequencies from the period, at an amplitude ($10^{-6}$ rad) small "
        "enough that the nonlinear shift (Lindstedt, $\\propto$ amplitude²) is below "
        "$10^{-10}$. Near the bifurcation $\\Omega \\to 0$: the run, counted in periods, "
        "grows as $1/\\Omega$."
    )
    quantities = (
        Quantity(
            "bottom_growth_rate",
            "1/s",
            "$\\lambda = \\sqrt{\\omega^2 - g/R}$: the bottom above "
            "the bifurcation, $\\theta \\sim \\cosh \\lambda t$, from MuJoCo's linearization",
            "relative",
            lambda p, dt: (
                SAFETY
                * (_hoop_inertia_floor(p) + 1 / HOOP_ARMATURE_RATIO + _growth_fit_remainder(p))
                + 1e-9
            ),
            f"{BOUND} independent of the integrator ($\\theta''$ at each state); the inertia "
            "floor and the fit's remainder x SAFETY, and 1e-9 for the round-off of a slope "
            "fitted over 1e-6 to 1e-3 rad, a few $\\epsilon/10^{-6}$ at worst (the fit "
            "averages it: measured 3e-12 at the defaults)",
        ),
        Quantity(
            "equilibrium_angle",
            "rad",
            "off-axis equilibrium $\\theta_0$, root of $\\theta''$",
            "absolute",
            lambda p, dt: _equilibrium_tolerance(p),
            f"{BOUND} independent of the integrator ($\\theta''$ is evaluated at each state) "
            "and of the bead's inertia floor (it scales $\\theta''$, not its root), so the "
            "root is the closed form's to round-off (error 0 at the defaults): the "
            "spin's change by the bead's reaction over the swing, "
            "$2 \\cot\\theta_0\\, d\\omega/\\omega$ with "
            "$d\\omega/\\omega = 2 \\sin\\theta_0 \\cos\\theta_0\\, a\\, m R^2/J$, and "
            "the degree-7 fit's remainder $\\omega^2 a^8/(8!\\, \\Omega^2)$, x SAFETY; "
            "plus the fit's round-off, 4 ulps of $\\theta''$'s terms of size $\\omega^2$ "
            "over the slope $\\Omega^2$, and of $\\theta_0$ itself, in each of the fit's 8 "
            "coefficients: $32 \\varepsilon (\\theta_0 + \\omega^2/\\Omega^2)$",
        ),
        Quantity(
            "off_axis_frequency",
            "rad/s",
            "$\\Omega = \\omega \\sin\\theta_0$, from the period (predicted with the "
            "Lindstedt shift at the release amplitude)",
            "relative",
            lambda p, dt: _hoop_frequency_tolerance(p, dt, 0),
            "RK4 phase error $5 (\\Omega h)^4/120$, plus twice the Lindstedt series' "
            "$a^4$ terms (the prediction holds its $a^2$ shift at the release amplitude)",
        ),
        Quantity(
            "bottom_frequency",
            "rad/s",
            "$\\Omega = \\sqrt{g/R - \\omega^2}$ at the slow spin (predicted with the "
            "Lindstedt shift at the release amplitude)",
            "relative",
            lambda p, dt: _hoop_frequency_tolerance(p, dt, 1),
            "RK4 phase error $5 (\\Omega h)^4/120$, plus twice the Lindstedt series' "
            "$a^4$ terms (the prediction holds its $a^2$ shift)",
        ),
        Quantity(
            "critical_spin",
            "rad/s",
            "$\\omega_c = \\sqrt{-\\partial\\ddot{\\theta}/\\partial\\theta + "
            "\\omega_\\mathrm{slow}^2}$, the derivative at the bottom, from MuJoCo's "
            "linearization at the slow spin",
            "relative",
            lambda p, dt: (
                SAFETY
                * (_hoop_inertia_floor(p) + 1 / HOOP_ARMATURE_RATIO + _hoop_fit_remainder(p, 1))
                + 1e-9
            ),
            f"{BOUND} independent of the integrator; the inertia floor and the fit's "
            "remainder, x SAFETY, and 1e-9 for the round-off of a slope fitted over +-1e-6 "
            "rad, a few $\\epsilon/10^{-6}$ at worst (the fit averages it: measured "
            "2e-12 at the defaults)",
        ),
    )
    #: 8, 4, 2, 1 times the default step (the last rung is the run): order 3.947, local
    #: slopes 3.87, 3.97, 3.99 (errors 7.3e-4 to 2.0e-7); over 2, 1, 1/2, 1/4 it was 3.997,
    #: at 3.5 times the steps. At two of three seeded in-range points the error stops at a
    #: floor that is not the integrator's (6.6e-6 and 6.7e-7 at every fine step): 2.28 and
    #: 3.29 there on this ladder, 0.17 and 0.79 on the old one: the amplitude's Lindstedt
    #: shift, now in the prediction (:func:`_hoop_shifted_frequencies`)
    convergence = Convergence("off_axis_frequency", factors=COARSE_LADDER, expected_order=4.0)

    def edit(self, spec: mujoco.MjSpec, p: HoopParams) -> None:
        import mujoco

        spec.option.gravity = [0.0, 0.0, -p.g]
        arm = spec.body("bead_arm")
        arm.mass = p.mass
        arm.ipos = [0, 0, -p.radius]
        arm.inertia = [_hoop_bead_inertia(p)] * 3
        spec.geom("bead").pos = [0, 0, -p.radius]
        spec.geom("bead").size = [0.06 * p.radius, 0, 0]
        spec.site("bead").pos = [0, 0, -p.radius]
        spec.joint("spin").armature = HOOP_ARMATURE_RATIO * p.mass * p.radius**2
        spec.geom("axle").fromto = [0, 0, -1.5 * p.radius, 0, 0, 1.5 * p.radius]
        hoop = spec.body("hoop")
        angles = np.linspace(0, 2 * np.pi, HOOP_SEGMENTS + 1)
        for i in range(HOOP_SEGMENTS):
            a, b = angles[i], angles[i + 1]
            hoop.add_geom(
                name=f"hoop_ring_{i:02d}",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                fromto=[
                    p.radius * math.sin(a),
                    0,
                    -p.radius * math.cos(a),
                    p.radius * math.sin(b),
                    0,
                    -p.radius * math.cos(b),
                ],
                size=[0.015 * p.radius, 0, 0],
                contype=0,
                conaffinity=0,
                mass=0,
                material="rod",
            )

    #: the off-axis frequency's estimated error (its RK4 phase part) the default step is
    #: chosen for
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: HoopParams) -> float:
        # the faster of the two oscillations sets the step: (W h)^4/120 = 1e-6 (1/60 of
        # its period; was 1/90, 1/100)
        return rk4_timestep(max(_hoop_frequencies(p)), DEFAULT_ACCURACY)

    def duration(self, p: HoopParams) -> float:
        return p.periods * 2 * math.pi / min(_hoop_frequencies(p))

    def initial_states(self, data: mujoco.MjData, p: HoopParams) -> Iterator[None]:
        fast, slow = _hoop_spins(p)
        data.joint("spin").qvel = fast
        data.joint("bead").qpos = theory.hoop_off_axis_angle(p.radius, p.g, fast) + p.amplitude
        yield
        data.joint("spin").qvel = slow
        data.joint("bead").qpos = p.amplitude
        yield
        data.joint("spin").qvel = fast  # the bottom above the bifurcation: unstable
        data.joint("bead").qpos = p.amplitude
        yield

    def analytic_qpos(self, p: HoopParams, t: np.ndarray) -> np.ndarray:
        """Case 0: phi = w t, theta = theta0 + offset cos(Omega t) (linearized)."""
        fast, _ = _hoop_spins(p)
        theta0 = theory.hoop_off_axis_angle(p.radius, p.g, fast)
        omega = _hoop_frequencies(p)[0]
        return np.stack([fast * t, theta0 + p.amplitude * np.cos(omega * t)], axis=1)

    def time_history(self, trajectories: list, p: HoopParams) -> dict:
        steady, _, unstable = trajectories[:3]
        fast, _ = _hoop_spins(p)
        early = _leading(np.abs(unstable.sensor("theta")) < _growth_window(p))
        growth = theory.hoop_bottom_growth_rate(p.radius, p.g, fast)
        return {
            "theta_off_axis": {
                "time": steady.time,
                "simulated": steady.sensor("theta"),
                "predicted": self.analytic_qpos(p, steady.time)[:, 1],
                "unit": "rad",
            },
            "theta_unstable_bottom": {
                "time": unstable.time[early],
                "simulated": unstable.sensor("theta")[early],
                "predicted": p.amplitude * np.cosh(growth * unstable.time[early]),
                "unit": "rad",
            },
        }

    def measure(self, trajectories: list, p: HoopParams) -> dict[str, float]:
        results = []
        trajectories = _cases(trajectories, 3)
        for traj in trajectories[:2]:
            theta, rate = traj.sensor("theta"), traj.sensor("theta_rate")
            theta_acc = np.sum(traj.sensor("bead_angacc") * traj.sensor("hoop_yaxis"), axis=1)
            equilibrium, slope = _equilibrium_from_accelerations(theta, theta_acc)
            frequency = _frequency_from_crossings(traj.time, theta, rate, level=equilibrium)
            results.append((equilibrium, slope, frequency))
        # the slow case's spin as the run kept it (the hoop's joint rate, nearly constant
        # under its armature)
        slow = float(np.mean(trajectories[1].sensor("spin_rate")))
        unstable = trajectories[2]
        return {
            "bottom_growth_rate": math.sqrt(
                _growth_stiffness(
                    unstable.sensor("theta"),
                    np.sum(unstable.sensor("bead_angacc") * unstable.sensor("hoop_yaxis"), axis=1),
                    _growth_window(p),
                )
            ),
            "equilibrium_angle": results[0][0],
            "off_axis_frequency": results[0][2],
            "bottom_frequency": results[1][2],
            "critical_spin": math.sqrt(-results[1][1] + slow**2),
        }

    def predict(self, p: HoopParams) -> dict[str, float]:
        fast, _ = _hoop_spins(p)
        off_axis, bottom = _hoop_shifted_frequencies(p)
        return {
            "bottom_growth_rate": theory.hoop_bottom_growth_rate(p.radius, p.g, fast),
            "equilibrium_angle": theory.hoop_off_axis_angle(p.radius, p.g, fast),
            "off_axis_frequency": off_axis,
            "bottom_frequency": bottom,
            "critical_spin": theory.hoop_critical_spin(p.radius, p.g),
        }
