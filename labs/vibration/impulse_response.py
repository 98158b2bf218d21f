"""Response to an impulse (a short blow) (Housner & Hudson 5.9): the declaration of
``impulse_response``; the family's shared helpers are in ``labs.vibration.common``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import vibration as theory
from labs.engine.overlays import Ghost
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY
from labs.vibration.common import (
    _mass,
    _period,
    _pulse_controls,
    _pulse_steps,
    _set_oscillator,
    _stiffness,
    _wn,
    interval_accelerations,
    maxima,
    peak_reading_error,
    rk4_response_error,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class ImpulseParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(0.1, unit="1", min=0.0, max=0.9, description="damping ratio")
    impulse: float = param(
        0.5, unit="N s", min=1e-4, max=100.0, description="impulse I of the blow"
    )
    pulse_ratio: float = param(
        0.01,
        unit="1",
        min=0.001,
        max=0.1,
        description="the blow's length over the natural period, $\\tau/T$ "
        "(the textbook's impulse is the limit $\\tau \\to 0$)",
    )


def _impulse_peak_exact(p: ImpulseParams) -> float:
    """The peak of the response to the rectangular pulse of length tau and impulse I,
    from the closed form (5.9), on a fine grid refined by the grid's parabola."""
    tau = p.pulse_ratio * _period(p)
    t_p, _ = theory.impulse_peak(p.impulse, p.mass, _wn(p), p.damping_ratio)
    times = np.linspace(0.5 * t_p, 1.5 * t_p + tau, 20001)
    x = theory.rectangular_pulse_response(
        times, p.impulse / tau, tau, p.stiffness, _wn(p), p.damping_ratio
    )
    k = int(np.argmax(x))
    a, b, c = x[k - 1], x[k], x[k + 1]
    return float(b + 0.125 * (a - c) ** 2 / (2 * b - a - c))


def _impulse_tolerance(p: ImpulseParams, dt: float) -> float:
    """The finite blow (the closed-form pulse peak against the impulse's; it goes as
    tau^2: the response to a pulse is the impulse response delayed by tau/2 to first
    order, and a delay leaves the peak unchanged) plus RK4's error of the free motion
    after it and the quintic peak reading's, x5."""
    _, peak = theory.impulse_peak(p.impulse, p.mass, _wn(p), p.damping_ratio)
    blow = abs(_impulse_peak_exact(p) - peak) / peak
    times = np.linspace(0, 2 * _period(p), 2001)
    ex, _ = rk4_response_error(times, 0.0, p.impulse / p.mass, _wn(p), p.damping_ratio, dt)
    rk4 = float(np.max(np.abs(ex))) / peak
    reading = peak_reading_error(_wn(p), p.damping_ratio, dt)
    return SAFETY * (blow + rk4 + reading) + FLOOR


@register
class ImpulseResponse(System):
    name = "impulse_response"
    title = "Response to an impulse (a short blow)"
    section = "5.9"
    run_covers = "the pulse, the response's peak and a quarter period after it"
    tags = ("vibration", "course", "transient", "impulse")
    model_file = "vibration/oscillator.xml"
    Params = ImpulseParams
    named_elements = ("mass", "x", "x_rate", "acceleration", "force", "spring")
    notes = (
        "A blow of impulse $I$ on a mass at rest starts a free vibration with "
        "$\\dot x(0) = I/m$: $x = \\frac{I}{m \\omega_d} e^{-\\zeta \\omega t} "
        "\\sin(\\omega_d t)$. The blow here is a rectangular force $I/\\tau$ for a short "
        "$\\tau$ (the motor actuator, $\\tau$ a whole number of steps); the peak differs "
        "from the impulse's by a relative $(\\omega \\tau)^2/24$ when undamped (the pulse "
        "acts like the impulse delayed by $\\tau/2$, which moves the peak in time but not "
        "in height), so the convergence study shrinks $\\tau$ and shows order 2."
    )
    quantities = (
        Quantity(
            "peak_ratio",
            "1",
            "$x_{max} m \\omega_n / I$",
            "relative",
            _impulse_tolerance,
            "the finite blow's effect from the closed-form pulse response, plus RK4's "
            "error of the free motion, plus the quintic peak reading's, x5",
            presented=lambda p, peak: peak * p.mass * _wn(p) / p.impulse,
        ),
    )
    convergence = Convergence(
        "peak_ratio", factors=(4.0, 2.0, 1.0, 0.5), expected_order=2.0, parameter="pulse_ratio"
    )
    overlays = (
        Ghost(
            "impulse_ghost",
            role="marker",
            opacity=0.3,
            description="the ideal impulse's response (I/(m ω_d)) e^(−ζ ω t) sin(ω_d t)",
        ),
    )

    def analytic_qpos(self, p: ImpulseParams, t: np.ndarray) -> np.ndarray:
        return theory.impulse_response(t, p.impulse, p.mass, _wn(p), p.damping_ratio)[:, None]

    def edit(self, spec: mujoco.MjSpec, p: ImpulseParams) -> None:
        _set_oscillator(spec, "x", "mass", p.mass, p.stiffness, p.damping_ratio)

    def timestep(self, p: ImpulseParams) -> float:
        return _pulse_steps(p.pulse_ratio * _period(p), _period(p))[1]

    def duration(self, p: ImpulseParams) -> float:
        t_p, _ = theory.impulse_peak(p.impulse, p.mass, _wn(p), p.damping_ratio)
        return p.pulse_ratio * _period(p) + t_p + 0.25 * _period(p)

    def controls(self, model: mujoco.MjModel, p: ImpulseParams, nstep: int) -> np.ndarray:
        tau = p.pulse_ratio * _period(p)
        return _pulse_controls(model, p.impulse / tau, tau, nstep)

    def measure(self, trajectories: list[Trajectory], p: ImpulseParams) -> dict[str, float]:
        traj = trajectories[0]
        t, x, v = traj.time, traj.sensor("x"), traj.sensor("x_rate")
        _, peaks = maxima(t, x, v, *interval_accelerations(traj))
        return {"peak_ratio": float(peaks[0])}  # x_max [m], presented as x_max m w_n / I

    def predict(self, p: ImpulseParams) -> dict[str, float]:
        _, peak = theory.impulse_peak(p.impulse, p.mass, _wn(p), p.damping_ratio)
        return {"peak_ratio": peak * p.mass * _wn(p) / p.impulse}
