"""Bearing reactions of a statically and of a dynamically unbalanced rotor.

Housner & Hudson 7.10. Two rotors on fixed vertical shafts are spun up from rest by
motors (velocity actuators, time constant tau) toward the rate w_f. The statically
unbalanced rotor's centre of mass lies e off the axis: its shaft must push it round, with
the force m e (-w^2, alpha) in the rotor's frame, shared by the two bearings. The
dynamically unbalanced rotor's centre of mass is on the axis, but its inertia has a
product J_xz: its shaft feels no force but the moment alpha (J_xz, 0) + w^2 (0, J_xz),
which the bearings b apart carry as a couple, |M_r|/b each, turning with the rotor.

Measured by MuJoCo's force and torque sensors at each rotor's centre (what the shaft
exerts on the rotor, in the rotor's frame) over the whole spin-up, against the closed
forms at the same times, and at the end, at the rate reached. The spin-up is the only
dynamics: w' = (w_f - w)/tau, whose exponential RK4 carries with its error (h/tau)^4/120
a step; the reactions follow the measured state exactly (they are its accelerations).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import unbalanced_rotor as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Plot, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    default_steps,
    rk4_timestep,
    run_scale,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class RotorParams:
    mass: float = param(2.0, unit="kg", min=0.1, max=100.0, description="each rotor's mass m")
    offset: float = param(
        0.005,
        unit="m",
        min=1e-4,
        max=0.05,
        description="the static rotor's centre of mass off the axis, e",
    )
    product_of_inertia: float = param(
        5e-4,
        unit="kg m^2",
        min=1e-5,
        max=2e-3,
        description="the dynamic rotor's product of inertia |J_xz| about its centre of mass",
    )
    axial_inertia: float = param(
        0.01, unit="kg m^2", min=0.005, max=1.0, description="each rotor's I_zz (spin axis)"
    )
    transverse_inertia: float = param(
        0.006,
        unit="kg m^2",
        min=0.0035,
        max=1.0,
        description="each rotor's I_xx = I_yy about its centre of mass",
    )
    bearing_spacing: float = param(
        0.2, unit="m", min=0.05, max=2.0, description="the bearings' distance b along the shaft"
    )
    spin: float = param(
        100.0, unit="rad/s", min=1.0, max=1000.0, description="the motors' final rate w_f"
    )
    spin_up_time: float = param(
        0.1, unit="s", min=0.01, max=10.0, description="the spin-up's time constant $\\tau$"
    )
    time_constants: float = param(
        8,
        unit="1",
        min=2,
        max=30,
        description="the run's length in time constants $\\tau$",
        state=True,
        integer=True,
        run_length=True,
    )


def _static_axis_inertia(p: RotorParams) -> float:
    """The static rotor's moment about the shaft, I_zz + m e^2 (kg m^2) (parallel axes)."""
    return p.axial_inertia + p.mass * p.offset**2


def _nstep(p: RotorParams, dt: float) -> int:
    return default_steps(p, dt)


def _rk4_transient(p: RotorParams, dt: float) -> float:
    """RK4 replaces exp(-h/tau) by its degree-4 Taylor polynomial, larger by (h/tau)^5/120
    a step: after t/h steps the transient exp(-t/tau) is multiplied by
    1 + (t/tau)(h/tau)^4/120, so the rate errs by w_f (t/tau) exp(-t/tau) (h/tau)^4/120,
    at most e^-1 (h/tau)^4/120 of w_f (at t = tau). Relative to w_f."""
    return math.exp(-1) * (dt / p.spin_up_time) ** 4 / 120


def _curve_tolerance(p: RotorParams, dt: float) -> float:
    """The reactions' gap over the run, in units of their final size: the w^2 component
    errs by twice the rate's error, the alpha component ((w_f - w)/tau, read from the
    state) by the rate's error over w_f tau; x SAFETY, plus the floor."""
    return SAFETY * _rk4_transient(p, dt) * (2 + 1 / (p.spin * p.spin_up_time)) + FLOOR


def _end_tolerance(p: RotorParams, dt: float) -> float:
    """At the end, T = n tau, the rate's error has decayed to n e^-n (h/tau)^4/120 of w_f:
    twice that on w^2, x SAFETY, plus the floor."""
    n = p.time_constants * run_scale(p)
    return SAFETY * 2 * n * math.exp(-n) * (dt / p.spin_up_time) ** 4 / 120 + FLOOR


def _closed_form_curves(p: RotorParams, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The shaft's force on the static rotor, m e (-w^2, alpha) (N), and its moment on the
    dynamic one (N m), (n, 2) each, at the sampled times ``t`` (s) of the spin-up
    w(t) = w_f (1 - exp(-t/tau)) (7.10): the closed forms both curves' gaps compare with,
    evaluated once for the two (the last point and times kept: a run asks them twice)."""
    key = (p, t.tobytes())
    if _CURVES and _CURVES[0] == key:
        return _CURVES[1]
    rate = theory.spin(p.spin, p.spin_up_time, t)
    acceleration = theory.angular_acceleration(p.spin, p.spin_up_time, t)
    curves = (
        theory.static_force(p.mass, p.offset, rate, acceleration),
        theory.dynamic_moment(-p.product_of_inertia, 0.0, rate, acceleration),
    )
    _CURVES[:] = [key, curves]
    return curves


#: the last (point, times) of :func:`_closed_form_curves` and its curves
_CURVES: list = []


def _force_gap(p: RotorParams, curve: tuple) -> float:
    t, force = curve
    exact = _closed_form_curves(p, t)[0]
    scale = theory.steady_force(p.mass, p.offset, p.spin)
    return float(_largest_gap(force, exact) / scale)


def _moment_gap(p: RotorParams, curve: tuple) -> float:
    t, moment = curve
    exact = _closed_form_curves(p, t)[1]
    scale = theory.steady_couple(-p.product_of_inertia, 0.0, p.spin)
    return float(_largest_gap(moment, exact) / scale)


def _largest_gap(measured: np.ndarray, exact: np.ndarray) -> float:
    """max over the samples of |measured - exact| (rows (n, 2)): ``np.linalg.norm(...,
    axis=1)``'s operations (the squares' row sums, ``add.reduce``) and its largest's
    square root, the same bits as the largest of the rows' roots (the rounded square root
    is monotone), without norm's argument handling and the n roots."""
    gap = measured - exact
    return math.sqrt(float(np.max(np.add.reduce(gap * gap, axis=1))))


def _end_state(p: RotorParams, end_time: float) -> tuple[float, float]:
    """(w, alpha) (rad/s, rad/s^2) of the spin-up at ``end_time`` (s) (7.10); the last point
    and time kept (a run's prediction asks the same every run)."""
    key = (p, end_time)
    if _END and _END[0] == key:
        return _END[1]
    state = (
        float(theory.spin(p.spin, p.spin_up_time, np.array([end_time]))[0]),
        float(theory.angular_acceleration(p.spin, p.spin_up_time, np.array([end_time]))[0]),
    )
    _END[:] = [key, state]
    return state


#: the last (point, time) of :func:`_end_state` and its state
_END: list = []


@register
class UnbalancedRotor(System):
    name = "unbalanced_rotor"
    title = "Unbalanced rotors: the bearing reactions, static and dynamic"
    section = "7.10"
    tags = ("rigid body", "fixed axis", "course")
    model_file = "rotors/unbalanced_rotor.xml"
    Params = RotorParams
    named_elements = (
        "static_rotor",
        "dynamic_rotor",
        "static_spin",
        "dynamic_spin",
        "static_motor",
        "dynamic_motor",
        "static_centre",
        "dynamic_centre",
        "static_weight",
        "static_rate",
        "dynamic_rate",
        "static_force",
        "static_torque",
        "dynamic_force",
        "dynamic_torque",
    )
    notes = (
        "Two rotors on fixed vertical shafts spin up from rest toward $\\omega_f$ (motors "
        "with the time constant $\\tau$). The statically unbalanced one (centre of mass $e$ "
        "off the axis) needs the force $m e (-\\omega^2, \\alpha)$ in its own frame: at the "
        "final rate $m e \\omega^2$ toward the axis, turning with it, half on each bearing. "
        "The dynamically unbalanced one (centre of mass on the axis, a product of inertia "
        "$J_{xz}$) needs no force but the moment $\\omega^2 J_{xz}$ (plus $\\alpha J_{xz}$ "
        "while it speeds up): the bearings $b$ apart carry it as a couple, "
        "$\\omega^2 |J_{xz}|/b$ each. Both grow as $\\omega^2$: the report sweeps the rate. "
        "MuJoCo's force and torque sensors read what the shaft exerts on each rotor, in the "
        "rotor's frame; gravity is off, so the reactions are the unbalance's alone."
    )
    quantities = (
        Quantity(
            "static_force_curve",
            "1",
            "largest gap of the shaft's force on the static rotor from "
            "$m e (-\\omega^2, \\alpha)$ over the spin-up, over $m e \\omega_f^2$",
            "absolute",
            _curve_tolerance,
            "RK4's error on the spin-up's exponential, $e^{-1} (h/\\tau)^4/120$ of "
            "$\\omega_f$ at most: twice on $\\omega^2$, $1/(\\omega_f \\tau)$ of it on "
            "$\\alpha$; x5",
            presented=_force_gap,
        ),
        Quantity(
            "steady_force",
            "N",
            "the static rotor's force at the end: $m e \\omega^2$ at the rate reached "
            "(with $m e \\alpha$, $e^{-n}$ of the start's)",
            "relative",
            _end_tolerance,
            "the rate's error at $T = n\\tau$: $n e^{-n} (h/\\tau)^4/120$, twice, x5",
        ),
        Quantity(
            "static_bearing_reaction",
            "N",
            "each bearing's share of the static rotor's force at the end, $|F|/2$",
            "relative",
            _end_tolerance,
            "as the steady force (the share is statics)",
            presented=lambda p, force: force / 2,
        ),
        Quantity(
            "dynamic_couple_curve",
            "1",
            "largest gap of the shaft's radial moment on the dynamic rotor from "
            "$(\\alpha J_{xz}, \\omega^2 J_{xz})$ over the spin-up, over "
            "$\\omega_f^2 |J_{xz}|$",
            "absolute",
            _curve_tolerance,
            "as the static force's curve",
            presented=_moment_gap,
        ),
        Quantity(
            "steady_couple",
            "N m",
            "the dynamic rotor's radial moment at the end: $\\omega^2 |J_{xz}|$ at the rate "
            "reached (with $\\alpha |J_{xz}|$)",
            "relative",
            _end_tolerance,
            "as the steady force",
        ),
        Quantity(
            "dynamic_bearing_reaction",
            "N",
            "each bearing's force on the dynamic rotor at the end: the couple over "
            "$b$, $\\omega^2 |J_{xz}|/b$",
            "relative",
            _end_tolerance,
            "as the steady couple (the split is statics)",
            presented=lambda p, couple: couple / p.bearing_spacing,
        ),
    )
    convergence = Convergence(
        "static_force_curve", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0
    )
    overlays = (
        Trail(
            "static_weight",
            name="unbalance_path",
            role="bob",
            description="the static rotor's unbalance mark",
        ),
        Vector(
            "dynamic_momentum",
            at="dynamic_centre",
            kind="angular_momentum",
            body="dynamic_rotor",
            scale=lambda p: 0.15 / (p.axial_inertia * p.spin),
            unit="kg m^2/s",
            description="the dynamic rotor's moment of momentum: tilted off the shaft by "
            "J_xz/J_zz, it turns with the rotor, and turning it takes the couple; "
            "J_zz ω_f drawn 0.15 m",
        ),
    )
    view_plot = Plot("joint", ("static_spin",), "the static rotor's angle")
    #: the report's sweep: the reactions against the final rate (the w^2 law)
    report_sweep = ("spin", 20.0, 200.0, 10)
    #: the default step's target: RK4's error on the spin-up's exponential
    accuracy = DEFAULT_ACCURACY

    def check(self, p: RotorParams) -> None:
        tensor = np.array(
            [
                [p.transverse_inertia, 0.0, -p.product_of_inertia],
                [0.0, p.transverse_inertia, 0.0],
                [-p.product_of_inertia, 0.0, p.axial_inertia],
            ]
        )
        principal = np.linalg.eigvalsh(tensor)
        # a rigid body's principal moments obey the triangle inequality A + B >= C
        if principal[0] <= 0 or principal[0] + principal[1] < principal[2]:
            raise InputError(
                f"axial_inertia = {p.axial_inertia:g}, transverse_inertia = "
                f"{p.transverse_inertia:g} and product_of_inertia = "
                f"{p.product_of_inertia:g} kg m^2 are no rigid body's: its principal "
                f"moments {', '.join(f'{v:.4g}' for v in principal)} break A + B >= C; "
                "give axial_inertia at most about twice transverse_inertia"
            )

    def edit(self, spec: mujoco.MjSpec, p: RotorParams) -> None:
        static = spec.body("static_rotor")
        static.mass = p.mass
        static.ipos = [p.offset, 0.0, 0.0]
        static.inertia = [p.transverse_inertia, p.transverse_inertia, p.axial_inertia]
        dynamic = spec.body("dynamic_rotor")
        dynamic.mass = p.mass
        dynamic.fullinertia = [
            p.transverse_inertia,
            p.transverse_inertia,
            p.axial_inertia,
            0.0,
            -p.product_of_inertia,
            0.0,
        ]
        for name, inertia in (
            ("static_motor", _static_axis_inertia(p)),
            ("dynamic_motor", p.axial_inertia),
        ):
            kv = inertia / p.spin_up_time
            motor = spec.actuator(name)
            motor.gainprm[0] = kv
            motor.biasprm[2] = -kv
        for part in ("top", "bottom"):
            sign = 1 if part == "top" else -1
            for rotor, x in (("static", 0.0), ("dynamic", 0.4)):
                spec.geom(f"{rotor}_bearing_{part}").pos = [x, 0.0, sign * p.bearing_spacing / 2]

    def timestep(self, p: RotorParams) -> float:
        # the convergence quantity's own estimate, e^-1 (h/tau)^4/120 (2 + 1/(w_f tau))
        # (_curve_tolerance without SAFETY), meets the target: rk4_timestep at the rate
        # 1/tau scaled by that estimate's constant
        constant = math.exp(-1) * (2 + 1 / (p.spin * p.spin_up_time))
        return rk4_timestep(1 / p.spin_up_time, DEFAULT_ACCURACY / constant)

    def duration(self, p: RotorParams) -> float:
        return p.time_constants * p.spin_up_time

    def controls(self, model: mujoco.MjModel, p: RotorParams, nstep: int) -> np.ndarray:
        return np.full((1, nstep, model.nu), p.spin)

    def measure(self, trajectories: list[Trajectory], p: RotorParams) -> dict[str, object]:
        traj = trajectories[0]
        force = traj.sensor("static_force")[:, :2]
        moment = traj.sensor("dynamic_torque")[:, :2]
        end_force = float(np.linalg.norm(force[-1]))
        end_couple = float(np.linalg.norm(moment[-1]))
        return {
            "static_force_curve": (traj.time, force),
            "steady_force": end_force,
            "static_bearing_reaction": end_force,
            "dynamic_couple_curve": (traj.time, moment),
            "steady_couple": end_couple,
            "dynamic_bearing_reaction": end_couple,
            "end_time": float(traj.time[-1]),
        }

    def predict(self, p: RotorParams) -> dict[str, float]:
        return self.predict_measured(p, {"end_time": self.duration(p)})

    def predict_measured(self, p: RotorParams, measured: dict) -> dict[str, float]:
        rate, acceleration = _end_state(p, float(measured["end_time"]))
        force = p.mass * p.offset * math.hypot(rate**2, acceleration)
        couple = p.product_of_inertia * math.hypot(rate**2, acceleration)
        return {
            "static_force_curve": 0.0,
            "steady_force": force,
            "static_bearing_reaction": force / 2,
            "dynamic_couple_curve": 0.0,
            "steady_couple": couple,
            "dynamic_bearing_reaction": theory.bearing_reaction(couple, p.bearing_spacing),
        }
