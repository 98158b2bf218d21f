"""Heavy top: steady precession (slow and fast roots) (Housner & Hudson 7.13): the declaration
of ``heavy_top_steady``; the family's shared helpers are in ``labs.top.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import top as theory
from labs.engine.errors import InputError
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, register
from labs.engine.tolerance import DEFAULT_ACCURACY, SAFETY, default_steps
from labs.top.common import (
    _TOP_ELEMENTS,
    TopBody,
    _check_body,
    _drift_quantities,
    _edit_top,
    _i1,
    _start,
    _top_overlays,
    energy_roundoff,
    initial_momentum,
    model_top,
    rk4_rate_tolerance,
    scan_top,
    state_param,
    transverse_energy_drift,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class SteadyParams(TopBody):
    spin: float = state_param(
        100.0,
        unit="rad/s",
        min=1.0,
        max=2000.0,
        description="$\\omega_3$, the spin component along the axis",
    )
    tilt: float = state_param(
        math.radians(30),
        unit="rad",
        min=0.05,
        max=math.pi - 0.05,
        description="$\\theta$, the axis's tilt from the upward vertical",
    )
    root: float = state_param(
        0.0,
        unit="1",
        min=0.0,
        max=1.0,
        description="which steady precession: 0 the slow root, 1 the fast",
    )
    periods: float = state_param(
        2.0, unit="1", min=0.5, max=20.0, description="precession periods simulated"
    )


def _steady_rate(p: SteadyParams) -> float:
    slow, fast = theory.steady_precession_rates(
        _i1(p), p.inertia_axial, p.mass, p.g, p.arm, p.tilt, p.spin
    )
    return fast if p.root == 1.0 else slow


def _steady_fastest(p: SteadyParams) -> float:
    """W = |w3| + |Omega|: the spin and the precession add in the body's rotation."""
    return abs(p.spin) + abs(_steady_rate(p))


def _steady_tolerance(p: SteadyParams, dt: float) -> float:
    return rk4_rate_tolerance(_steady_fastest(p), dt, _i1(p) / p.inertia_axial)


def _steady_timestep(p: SteadyParams, accuracy: float) -> float:
    """The step whose estimated precession-rate error, the rate tolerance without SAFETY,
    max(1, I1/I3) (W h)^4/120, equals ``accuracy``: h = (120 acc / max(1, I1/I3))^(1/4) / W."""
    ratio = max(1.0, _i1(p) / p.inertia_axial)
    return (120 * accuracy / ratio) ** 0.25 / _steady_fastest(p)


def _steady_energy_tolerance(p: SteadyParams, dt: float) -> float:
    """SAFETY x :func:`transverse_energy_drift` of the steady precession, plus round-off:
    w_perp = Omega sin(theta) (constant in the nodal frame) turns in the body at
    psi' = w3 - Omega cos(theta)."""
    rate = _steady_rate(p)
    transverse = 0.5 * _i1(p) * (rate * math.sin(p.tilt)) ** 2
    body_rate = abs(p.spin - rate * math.cos(p.tilt))
    estimate = transverse_energy_drift(
        transverse, 0.5 * p.inertia_axial * p.spin**2, body_rate, dt, default_steps(p, dt)
    )
    return SAFETY * estimate + energy_roundoff(p, dt)


@register
class HeavyTopSteady(System):
    name = "heavy_top_steady"
    title = "Heavy top: steady precession (slow and fast roots)"
    section = "7.13"
    tags = ("rigid body", "core", "conservative", "top")
    model_file = "top/top.xml"
    Params = SteadyParams
    named_elements = _TOP_ELEMENTS
    overlays = _top_overlays(ghost=True)
    notes = (
        "$\\theta$ stays constant when "
        "$I_1 \\cos\\theta\\, \\Omega^2 - I_3 \\omega_3 \\Omega + m g l = 0$ ($I_1$ about the "
        "tip): a slow root near the gyroscopic $m g l/(I_3 \\omega_3)$ and a fast one near "
        "$I_3 \\omega_3/(I_1 \\cos\\theta)$; none when "
        "$(I_3 \\omega_3)^2 < 4 I_1 m g l \\cos\\theta$ "
        "(refused). Started exactly on a root the simulated top keeps its tilt and "
        "precesses at that rate. Only RK4 is accurate here; the precession-rate error "
        "falls as $h^4$ in the convergence study: about $0.7 (I_1/I_3) (W h)^4/120$ on the "
        "slow root, $W = \\omega_3 + \\Omega$, the estimate the tolerance uses with "
        "a safety factor of 5 and the default step meets at $10^{-6}$; it grows with "
        "$I_1/I_3$ (up to $1.4 (I_1/I_3) (W h)^4/120$ measured)."
    )
    quantities = (
        Quantity(
            "precession_rate",
            "rad/s",
            "mean $\\varphi'$ of the axis (framezaxis)",
            "relative",
            lambda p, dt: _steady_tolerance(p, dt),
            "RK4 rate error $5 \\max(1, I_1/I_3) (W h)^4/120$, $W = |\\omega_3| + |\\Omega|$ (the "
            "$I_1/I_3$ "
            "growth measured, see rk4_rate_tolerance)",
        ),
        Quantity(
            "tilt_deviation",
            "rad",
            "$\\max |\\theta - \\theta_0|$ over the run",
            "absolute",
            lambda p, dt: _steady_tolerance(p, dt),
            "the rate tolerance: a relative error of the balance of moments turns into "
            "a nutation of at most that many radians",
        ),
        *_drift_quantities(
            _steady_energy_tolerance,
            lambda p, dt: _steady_tolerance(p, dt),
            "the rate tolerance: a relative error of the balance of moments moves the tilt "
            "and with it $H_z$ (measured 35x under it at the defaults; the energy's own "
            "estimate times $(I_3 \\omega_3^2/2)/(m g l)$ misses some tops by up to 50x)",
        ),
    )
    convergence = Convergence("precession_rate", factors=COARSE_LADDER, expected_order=4.0)
    #: the report's sweep: the slow root from a nearly upright to a hanging top
    report_sweep = ("tilt", 0.2, 2.8, 8)

    def check(self, p: SteadyParams) -> None:
        _check_body(p)
        if p.root not in (0.0, 1.0):
            raise InputError(f"root = {p.root:g}: choose 0 (slow precession) or 1 (fast)")
        i1 = _i1(p)
        try:
            theory.steady_precession_rates(i1, p.inertia_axial, p.mass, p.g, p.arm, p.tilt, p.spin)
        except ValueError:
            least = theory.minimum_spin_for_steady_precession(
                i1, p.inertia_axial, p.mass, p.g, p.arm, p.tilt
            )
            raise InputError(
                f"spin = {p.spin:g} rad/s is too low for any steady precession at tilt = "
                f"{p.tilt:g} rad: it needs (I3 w3)^2 >= 4 I1 m g l cos(theta), "
                f"spin >= {least:.6g} rad/s"
            ) from None
        if p.root == 1.0 and math.cos(p.tilt) <= 0.0:
            raise InputError(
                f"tilt = {p.tilt:g} rad is at or below the horizontal: the fast "
                "root is infinite there or retrograde below; use root = 0"
            )

    def edit(self, spec: mujoco.MjSpec, p: SteadyParams) -> None:
        _edit_top(spec, p)

    #: the default step meets 1e-6 on the precession rate (its estimate, no safety factor)
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: SteadyParams) -> float:
        # was W h = 0.1 whatever I1/I3: an estimated 2.1e-6 at the defaults (measured
        # 1.4e-6), up to 2e-5 on a slender top
        return _steady_timestep(p, DEFAULT_ACCURACY)

    def duration(self, p: SteadyParams) -> float:
        return p.periods * 2 * math.pi / abs(_steady_rate(p))

    def initial_states(self, data: mujoco.MjData, p: SteadyParams) -> Iterator[None]:
        _start(data, "tip", p.tilt, 0.0, _steady_rate(p), p.spin)
        yield

    def measure(self, trajectories: list[Trajectory], p: SteadyParams) -> dict[str, float]:
        # one pass over the record a block at a time (scan_top): the tilt's and the
        # invariants' extremes the whole run's numbers, the precession rate the same
        # least-squares slope accumulated block by block (0 to 4.4e-16 relative from
        # np.polyfit's over every sample; tests/test_memory.py)
        traj = trajectories[0]
        body = model_top(traj)
        scale = initial_momentum(traj, body[0], body[1])
        scan = scan_top(
            traj, body, 0.5 * p.inertia_axial * p.spin**2, scale, tilt=p.tilt, rate=True
        )
        return {
            "precession_rate": scan.precession_rate,
            "tilt_deviation": scan.tilt_deviation,
            **scan.drifts,
        }

    def analytic_qpos(self, p: SteadyParams, t: np.ndarray) -> np.ndarray:
        """The exact steady precession as the tip's quaternion, (n, 4):
        Rz(Omega t) Rx(theta) Rz(psi' t), psi' = w3 - Omega cos(theta)."""
        rate = _steady_rate(p)
        t = np.asarray(t, dtype=float)
        return theory.euler_quaternion(rate * t, p.tilt, (p.spin - rate * math.cos(p.tilt)) * t)

    def predict(self, p: SteadyParams) -> dict[str, float]:
        return {
            "precession_rate": _steady_rate(p),
            "tilt_deviation": 0.0,
            "energy_drift": 0.0,
            "vertical_momentum_drift": 0.0,
            "axial_momentum_drift": 0.0,
        }
