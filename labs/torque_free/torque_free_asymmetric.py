"""Torque-free asymmetric body: the intermediate-axis flip (Housner & Hudson 7.12): the
declaration of ``torque_free_asymmetric``; the family's shared helpers are in
``labs.torque_free.common``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import torque_free as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema
from labs.engine.overlays import Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    FLOOR,
    SAFETY,
    rk4_phase_error,
)
from labs.torque_free.common import (
    _angle_between,
    _edit_inertia,
    _invariant_drifts,
    _momentum_world,
    state_param,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class AsymmetricParams:
    inertia_1: float = param(
        1.0e-3, unit="kg m^2", min=1e-5, max=10.0, description="I1, the smallest principal moment"
    )
    inertia_2: float = param(
        1.5e-3, unit="kg m^2", min=1e-5, max=10.0, description="I2, the intermediate one"
    )
    inertia_3: float = param(
        2.0e-3, unit="kg m^2", min=1e-5, max=10.0, description="I3, the largest (at most I1 + I2)"
    )
    spin: float = state_param(
        10.0, unit="rad/s", min=0.1, max=500.0, description="s, the spin about each axis in turn"
    )
    perturbation: float = state_param(
        0.01,
        unit="1",
        min=1e-4,
        max=0.3,
        description="eps: w starts at s (0, 1, eps) for the "
        "intermediate axis, s (eps, 0, 1) and "
        "s (1, 0, eps) for the largest and smallest",
    )
    flips: float = state_param(
        2.0, unit="1", min=1.0, max=20.0, description="flip periods simulated"
    )


def _asymmetric_cases(p: AsymmetricParams) -> list[np.ndarray]:
    """Initial body-frame w of the three cases: intermediate, largest, smallest axis."""
    s, e = p.spin, p.perturbation
    return [np.array([0.0, s, e * s]), np.array([e * s, 0.0, s]), np.array([s, 0.0, e * s])]


def _asymmetric_inertia(p: AsymmetricParams) -> np.ndarray:
    return np.array([p.inertia_1, p.inertia_2, p.inertia_3])


def _linear_bounds(p: AsymmetricParams) -> tuple[float, float]:
    """The linearized largest deviations about axis 3 and axis 1 (7.12)."""
    inertia = _asymmetric_inertia(p)
    return (
        theory.linearized_deviation_bound(inertia, 3, p.perturbation),
        theory.linearized_deviation_bound(inertia, 1, p.perturbation),
    )


def _asymmetric_fastest(p: AsymmetricParams) -> float:
    """Fastest rate: the spin, or the wobble about the smallest axis (which can exceed it
    for a flat body), or the flip's growth rate."""
    inertia = _asymmetric_inertia(p)
    return max(
        p.spin, *(abs(theory.linearized_frequency(inertia, axis, p.spin)) for axis in (1, 2, 3))
    )


def _asymmetric_tolerance(p: AsymmetricParams, dt: float) -> float:
    """SAFETY (W h)^4 / 120, W the fastest rate (module docstring)."""
    return SAFETY * rk4_phase_error(_asymmetric_fastest(p), dt) + FLOOR


@register
class TorqueFreeAsymmetric(System):
    name = "torque_free_asymmetric"
    title = "Torque-free asymmetric body: the intermediate-axis flip"
    section = "7.12"
    tags = ("rigid body", "core", "conservative", "rotation", "stability")
    model_file = "torque_free/body.xml"
    Params = AsymmetricParams
    named_elements = (
        "body",
        "ball",
        "shape",
        "center",
        "axis_tip",
        "omega_body",
        "omega_world",
        "axis1",
        "axis2",
        "axis3",
    )
    overlays = (
        Trail(
            "axis_tip",
            name="axis_trail",
            role="marker",
            description="the end of axis 3: near the intermediate axis it swings over and back",
        ),
        Vector(
            "angular_momentum",
            at="center",
            kind="angular_momentum",
            body="body",
            scale=lambda p: 0.1 / (p.inertia_2 * p.spin),
            unit="kg m^2/s",
            description="H, fixed in space; I2 s draws 0.1 m",
        ),
        Vector(
            "angular_velocity",
            at="center",
            kind="angular_velocity",
            body="body",
            scale=lambda p: 0.1 / p.spin,
            unit="rad/s",
            description="w: near the intermediate axis it reverses in the body",
        ),
    )
    notes = (
        "Three bodies spun about each principal axis in turn, each slightly disturbed "
        "(one batched run). About the largest and the smallest axis the axis stays "
        "within a small angle of H: the exact largest angle (Jacobi dn's least value) "
        "is compared; the linearized bound "
        "$\\epsilon \\sqrt{I_1 I_2 (I_3 - I_1)/(I_3 - I_2)}/I_3$ (axis 3) agrees to "
        "$O(\\epsilon^2)$ and grows without bound as the body nears symmetry about "
        "that axis. About the intermediate axis the body flips over and back with the "
        "period $4 K(m)/\\lambda$ of the exact solution, which grows as "
        "$\\ln(1/\\epsilon)$. Convergence: the flip period's error falls as $h^4$."
    )
    quantities = (
        Quantity(
            "flip_period",
            "s",
            "period of w2 (axis 2 over and back) near the intermediate axis",
            "relative",
            _asymmetric_tolerance,
            "RK4 frequency error $5 (W h)^4/120$, $W$ the fastest rate",
        ),
        Quantity(
            "max_deviation_largest",
            "rad",
            "largest angle between axis 3 and H, spin about the largest axis",
            "relative",
            _asymmetric_tolerance,
            "as the flip period: the wobble's amplitude carries RK4's relative error",
        ),
        Quantity(
            "max_deviation_smallest",
            "rad",
            "largest angle between axis 1 and H, spin about the smallest axis",
            "relative",
            _asymmetric_tolerance,
            "as the largest axis",
        ),
        Quantity(
            "deviation_over_linear_largest",
            "1",
            "largest deviation about axis 3 over "
            "the linearized bound eps sqrt(I1 I2 (I3-I1)/(I3-I2))/I3",
            "relative",
            _asymmetric_tolerance,
            "as the deviation (the bound is a number)",
            presented=lambda p, deviation: deviation / _linear_bounds(p)[0],
        ),
        Quantity(
            "deviation_over_linear_smallest",
            "1",
            "largest deviation about axis 1 over "
            "the linearized bound eps sqrt(I3 I2 (I3-I1)/(I2-I1))/I1",
            "relative",
            _asymmetric_tolerance,
            "as the deviation",
            presented=lambda p, deviation: deviation / _linear_bounds(p)[1],
        ),
        Quantity(
            "energy_drift",
            "1",
            "max |T - T0| / T0 over the three bodies",
            "absolute",
            _asymmetric_tolerance,
            "bounded by the rate tolerance",
        ),
        Quantity(
            "momentum_drift",
            "1",
            "max |H - H0| / |H0| over the three bodies",
            "absolute",
            _asymmetric_tolerance,
            "bounded by the rate tolerance",
        ),
    )
    convergence = Convergence("flip_period", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    #: the report's sweep: the flip period growing as ln(1/eps)
    report_sweep = ("perturbation", 0.001, 0.1, 8)

    def check(self, p: AsymmetricParams) -> None:
        if not p.inertia_1 < p.inertia_2 < p.inertia_3:
            raise InputError(
                f"the moments must be ordered inertia_1 < inertia_2 < "
                f"inertia_3, got {p.inertia_1:g}, {p.inertia_2:g}, "
                f"{p.inertia_3:g} kg m^2"
            )
        if p.inertia_3 > p.inertia_1 + p.inertia_2:
            raise InputError(
                f"inertia_3 = {p.inertia_3:g} exceeds inertia_1 + inertia_2 = "
                f"{p.inertia_1 + p.inertia_2:g} kg m^2: no body has such moments"
            )
        for name, gap in (
            ("inertia_2 - inertia_1", p.inertia_2 - p.inertia_1),
            ("inertia_3 - inertia_2", p.inertia_3 - p.inertia_2),
        ):
            if gap < 1e-3 * p.inertia_3:
                raise InputError(
                    f"{name} = {gap:g} kg m^2 is below 1e-3 of inertia_3: the "
                    "body is symmetric to this precision, use "
                    "torque_free_symmetric"
                )

    def edit(self, spec: mujoco.MjSpec, p: AsymmetricParams) -> None:
        _edit_inertia(spec, (p.inertia_1, p.inertia_2, p.inertia_3))

    def timestep(self, p: AsymmetricParams) -> float:
        # W h = 0.05: 5 (0.05)^4/120 = 2.6e-7
        return 0.05 / _asymmetric_fastest(p)

    def duration(self, p: AsymmetricParams) -> float:
        inertia = _asymmetric_inertia(p)
        periods = [theory.flip_period(inertia, w) for w in _asymmetric_cases(p)]
        return max(p.flips * periods[0], 2 * max(periods[1:]))

    def initial_states(self, data: mujoco.MjData, p: AsymmetricParams) -> Iterator[None]:
        for w in _asymmetric_cases(p):
            data.joint("ball").qpos = [1.0, 0.0, 0.0, 0.0]
            data.joint("ball").qvel = w
            yield

    def measure(self, trajectories: list[Trajectory], p: AsymmetricParams) -> dict[str, float]:
        inertia = _asymmetric_inertia(p)
        flip, largest, smallest = trajectories
        w = flip.sensor("omega_body")
        w2_rate = (inertia[2] - inertia[0]) * w[:, 2] * w[:, 0] / inertia[1]  # Euler
        period = measure.period(measure.crossings(flip.time, w[:, 1], w2_rate), per_crossing=0.5)
        deviations = []
        for traj, axis in ((largest, "axis3"), (smallest, "axis1")):
            momentum = _momentum_world(traj, inertia)[0]
            _, peaks = extrema(traj.time, _angle_between(traj.sensor(axis), momentum))
            deviations.append(float(np.mean(peaks)))
        drifts = np.array([_invariant_drifts(tr, inertia) for tr in trajectories])
        return {
            "flip_period": period,
            "max_deviation_largest": deviations[0],
            "max_deviation_smallest": deviations[1],
            # presented over the linearized bounds by the quantities
            "deviation_over_linear_largest": deviations[0],
            "deviation_over_linear_smallest": deviations[1],
            "energy_drift": float(drifts[:, 0].max()),
            "momentum_drift": float(drifts[:, 1].max()),
        }

    def predict(self, p: AsymmetricParams) -> dict[str, float]:
        inertia = _asymmetric_inertia(p)
        flip, largest, smallest = _asymmetric_cases(p)
        exact = (
            theory.max_axis_deviation(inertia, largest),
            theory.max_axis_deviation(inertia, smallest),
        )
        bounds = _linear_bounds(p)
        return {
            "flip_period": theory.flip_period(inertia, flip),
            "max_deviation_largest": exact[0],
            "max_deviation_smallest": exact[1],
            "deviation_over_linear_largest": exact[0] / bounds[0],
            "deviation_over_linear_smallest": exact[1] / bounds[1],
            "energy_drift": 0.0,
            "momentum_drift": 0.0,
        }
