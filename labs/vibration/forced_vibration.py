"""Forced vibration: resonance curve and phase (Housner & Hudson 5.6): the declaration of
``forced_vibration``; the family's shared helpers are in ``labs.vibration.common``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import vibration as theory
from labs.engine.overlays import Ghost
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY
from labs.vibration.common import (
    RESIDUAL,
    _check_harmonic,
    _forcing,
    _harmonic_duration,
    _harmonic_timestep,
    _held_oscillator,
    _lag,
    _mass,
    _rk4_relative,
    _set_oscillator,
    _stiffness,
    _wn,
    drive_frequency,
    drive_phasor,
    phasor,
    step_times,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class ForcedParams:
    mass: float = _mass()
    stiffness: float = _stiffness()
    damping_ratio: float = param(
        0.05,
        unit="1",
        min=0.005,
        max=0.9,
        description="damping ratio $\\zeta$ (> 0: a steady state exists)",
    )
    frequency_ratio: float = param(
        1.0,
        unit="1",
        min=0.05,
        max=10.0,
        description="forcing over natural frequency $r = \\Omega/\\omega_n$",
    )
    force_amplitude: float = param(
        1.0,
        unit="N",
        min=1e-3,
        max=1e3,
        description="amplitude $F_0$ of the force $F_0 \\sin(\\Omega t)$",
    )
    window_periods: float = param(
        4.0, unit="1", min=1.0, max=50.0, description="forcing periods fitted after the transient"
    )


def hold_error_forced(
    natural: float, damping_ratio: float, omega: float, timestep: float
) -> complex:
    """dX/X that holding the force over each step (at its midpoint value) causes in the
    sampled steady state, exactly: to leading order -(Omega h)^2/24, the staircase's
    fundamental sinc(Omega h/2) (no phase), plus its harmonics aliased onto Omega."""
    held, continuous = _held_oscillator(natural, damping_ratio, omega, timestep)
    return held / continuous - 1


def _forced_amplitude_tolerance(p: ForcedParams, dt: float) -> float:
    hold = hold_error_forced(_wn(p), p.damping_ratio, _forcing(p), dt)
    return SAFETY * (abs(hold.real) + _rk4_relative(p, dt)) + 2 * RESIDUAL + FLOOR


def _forced_phase_tolerance(p: ForcedParams, dt: float) -> float:
    hold = hold_error_forced(_wn(p), p.damping_ratio, _forcing(p), dt)
    return SAFETY * (abs(hold.imag) + _rk4_relative(p, dt)) + 2 * RESIDUAL + FLOOR


@register
class ForcedVibration(System):
    name = "forced_vibration"
    title = "Forced vibration: resonance curve and phase"
    section = "5.6"
    run_covers = (
        "the transient's decay and then window_periods forcing periods, over which the "
        "steady amplitude and phase are fitted"
    )
    tags = ("vibration", "course", "resonance", "sweep")
    model_file = "vibration/oscillator.xml"
    Params = ForcedParams
    named_elements = ("mass", "x", "x_rate", "force", "applied_force", "spring")
    report_sweep = ("frequency_ratio", 0.1, 3.0, 30)
    notes = (
        "A force $F_0 \\sin(\\Omega t)$ (the motor actuator, its control prescribed per "
        "step) drives the mass from rest. The free part of the motion decays as "
        "$e^{-\\zeta \\omega_n t}$; the steady amplitude and phase are fitted over the last "
        "window_periods forcing periods once that part is below $10^{-9}$ of the steady "
        "amplitude, after $t_s = \\ln(B/10^{-9})/(\\zeta \\omega_n)$, "
        "$B = 1 + (r + \\zeta)/\\sqrt{1 - \\zeta^2}$ the largest starting transient: at "
        "$\\zeta = 0.05$ and $r = 1$ that is 68 s (68 natural periods); at $\\zeta = 0.01$ "
        "it is 340 s. The force is held constant over each step at its midpoint value, "
        "so the mass feels $F_0\\, \\mathrm{sinc}(\\Omega h/2)$ at the "
        "forcing frequency: the amplitude ratio is low by $(\\Omega h)^2/24$ "
        "($1.6 \\times 10^{-4}$ at "
        "100 steps a period) and converges at order 2, the phase at RK4's order. "
        "`dynlab sweep forced_vibration --vary frequency_ratio=0.1:3:59` draws the "
        "resonance curve."
    )
    quantities = (
        Quantity(
            "amplitude_ratio",
            "1",
            "$X k / F_0$, steady-state magnification",
            "relative",
            _forced_amplitude_tolerance,
            "zero-order hold (exactly; leading term $(\\Omega h)^2/24$) plus RK4's error "
            "under a held force ($h (hA)^4/120$ through the steady state), x2, plus "
            "twice the transient left",
        ),
        Quantity(
            "phase",
            "rad",
            "lag $\\phi$ of $x$ behind the force",
            "absolute",
            _forced_phase_tolerance,
            "RK4's error under a held force ($h (hA)^4/120$ through the steady state) "
            "and the hold's aliased harmonics (the midpoint hold's fundamental adds "
            "no phase), x2, plus twice the transient left",
        ),
    )
    convergence = Convergence("amplitude_ratio", factors=COARSE_LADDER, expected_order=2.0)
    overlays = (
        Ghost(
            "exact_ghost",
            role="marker",
            opacity=0.3,
            description="the closed-form response from rest: the steady state "
            "X sin(Omega t - phi) plus the decaying transient",
        ),
    )

    def analytic_qpos(self, p: ForcedParams, t: np.ndarray) -> np.ndarray:
        return theory.harmonic_response_from_rest(
            t, p.force_amplitude / p.stiffness, _wn(p), p.damping_ratio, p.frequency_ratio
        )[:, None]

    def check(self, p: ForcedParams) -> None:
        _check_harmonic(p)

    def edit(self, spec: mujoco.MjSpec, p: ForcedParams) -> None:
        _set_oscillator(spec, "x", "mass", p.mass, p.stiffness, p.damping_ratio)

    def timestep(self, p: ForcedParams) -> float:
        return _harmonic_timestep(p)

    def duration(self, p: ForcedParams) -> float:
        return _harmonic_duration(p)

    def controls(self, model: mujoco.MjModel, p: ForcedParams, nstep: int) -> np.ndarray:
        """F0 sin(Omega t) at each step's midpoint, held over the step."""
        midpoints = (np.arange(nstep) + 0.5) * model.opt.timestep
        force = p.force_amplitude * np.sin(_forcing(p) * midpoints)
        return force.reshape(1, nstep, 1)

    def measure(self, trajectories: list[Trajectory], p: ForcedParams) -> dict[str, float]:
        traj = trajectories[0]
        t = step_times(traj)
        omega = drive_frequency(traj)
        window = t >= t[-1] - p.window_periods * 2 * math.pi / omega - 1e-9
        response = phasor(t[window], traj.sensor("x")[window], omega)
        ratio = response / p.force_amplitude
        # the lag behind the force as applied, fitted over the same samples at the same
        # frequency: an error in the frequency read from the controls cancels (drive_phasor)
        lag = _lag(response / drive_phasor(traj, window, omega))
        return {"amplitude_ratio": abs(ratio) * p.stiffness, "phase": lag}

    def predict(self, p: ForcedParams) -> dict[str, float]:
        return {
            "amplitude_ratio": theory.amplitude_ratio(p.frequency_ratio, p.damping_ratio),
            "phase": theory.phase_angle(p.frequency_ratio, p.damping_ratio),
        }
