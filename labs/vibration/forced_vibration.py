"""Forced vibration: resonance curve and phase (Housner & Hudson 5.6): the declaration of
``forced_vibration``; the family's shared helpers are in ``labs.vibration.common``.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import vibration as theory
from labs.engine.overlays import Ghost
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY, run_duration
from labs.vibration.common import (
    _check_harmonic,
    _forcing,
    _harmonic_duration,
    _harmonic_timestep,
    _held_oscillator,
    _lag,
    _mass,
    _set_oscillator,
    _stiffness,
    _wn,
    drive_frequency,
    drive_phasor,
    phasor,
    rk4_held_step,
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


def rk4_held_error(natural: float, damping_ratio: float, omega: float, timestep: float) -> complex:
    """dX/X of the sampled steady state that RK4 computes under the force held over each
    step at its midpoint value, against the continuous steady state X, exactly: the hold
    (:func:`hold_error_forced`) and RK4's error under it (:func:`rk4_forced_error` to
    leading order) together, with no expansion in h.

    On x'' + 2 zeta w x' + w^2 x = u, s = (x, x'), RK4 with u held is the linear map
    s_{k+1} = T4(hA) s_k + h R4(hA) B u_k, T4(z) = 1 + z + z^2/2 + z^3/6 + z^4/24,
    R4(z) = 1 + z/2 + z^2/6 + z^3/24, A = [[0, 1], [-w^2, -2 zeta w]], B = (0, 1). Under
    u_k = Im(e^{i Omega (k + 1/2) h}) its steady state is s_k = Im(S q^k), q = e^{i Omega h},
    (q - T4(hA)) S = h R4(hA) B e^{i Omega h/2}; the continuous one (i Omega - A) S = B.
    The result is S_x / X - 1: 1 + it has the amplitude ratio as its modulus and minus
    the extra phase lag as its argument (with :func:`transient_left`, the runs' own errors
    to 3e-12 at 7 points, each at its default step and at --accuracy 1e-4, 1e-6, 1e-8)."""
    w, z, h = natural, damping_ratio, timestep
    a = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    b = np.array([0.0, 1.0])
    t4, r4 = rk4_held_step(a, b, h)
    one = np.eye(2)
    q = np.exp(1j * omega * h)
    held = np.linalg.solve(q * one - t4, r4)[0] * np.exp(0.5j * omega * h)
    continuous = np.linalg.solve(1j * omega * one - a, b)[0]
    return complex(held / continuous - 1)


#: the most samples :func:`transient_left` fits: the window's own samples, every m-th
#: (at least 80 a forcing period over the longest window, 50 periods): a least-squares
#: projection of a smooth signal, which the thinning moved by 0.03 % to 1.4 % against all
#: 0.7 M to 5 M samples of 20- and 50-period windows at --accuracy 1e-8 (by 8e-15 where
#: the part itself is 1e-14, at r = 0.05: far under PHASE_FLOOR)
TRANSIENT_SAMPLES = 4096


def transient_left(p: ForcedParams, dt: float) -> complex:
    """dX/X that the transient left in the fitted window puts in the measured phasor, from
    the run itself: the free vibration from rest's offset to the steady state,
    x_tr(t) = e^{-zeta w t}(x0 cos w_d t + ((v0 + zeta w x0)/w_d) sin w_d t) with
    (x0, v0) = (X sin phi, -X Omega cos phi) (5.6), sampled on the run's grid t_k = k h
    over its last window_periods forcing periods (the run of :func:`run_duration`, which
    ``--duration`` moves) and fitted at Omega as :meth:`ForcedVibration.measure` fits,
    over the steady phasor X e^{-i phi}.

    Its size at the window's start is at most RESIDUAL (1e-9) by the run's design (the
    largest starting transient, :func:`_settle`); the part that reaches the fit is its
    actual start (1/2.05 of the largest at r = 1), its decay over the window, and its
    projection onto the steady state's phase: at the defaults -2.3e-10 of the amplitude
    and -1.5e-10 rad of the phase (a transient at resonance starts in antiphase to the
    steady state and mostly moves the amplitude); 1e-15 to 1e-11 rad away from r = 1,
    where the free vibration at w_d is nearly orthogonal to the fit's sinusoid at Omega."""
    return _transient_left(p, dt, run_duration(p))


@closed_form_cache(maxsize=256)
def _transient_left(p: ForcedParams, dt: float, duration: float) -> complex:
    omega, wn, zeta = _forcing(p), _wn(p), p.damping_ratio
    r = p.frequency_ratio
    amplitude = p.force_amplitude / p.stiffness * theory.amplitude_ratio(r, zeta)
    phi = theory.phase_angle(r, zeta)
    end = math.ceil(duration / dt - 1e-9)  # the run's steps (labs/engine/tolerance.py)
    first = math.ceil((end * dt - p.window_periods * 2 * math.pi / omega - 1e-9) / dt - 1e-9)
    first = max(0, first)
    stride = max(1, math.ceil((end - first + 1) / TRANSIENT_SAMPLES))
    t = dt * np.arange(first, end + 1, stride)
    free, _ = theory.free_response(
        t, amplitude * math.sin(phi), -amplitude * omega * math.cos(phi), wn, zeta
    )
    return phasor(t, free, omega) / (amplitude * complex(math.cos(phi), -math.sin(phi)))


def forced_error(p: ForcedParams, dt: float) -> complex:
    """The relative error dP/P of the phasor the run measures: RK4's steady state under the
    held force (:func:`rk4_held_error`) times the transient's part (:func:`transient_left`),
    (1 + e_steady)(1 + e_transient) - 1. They add with their signs: at the defaults and
    --accuracy 1e-6 RK4's +9.2e-11 rad and the transient's -1.5e-10 rad leave -5.9e-11
    rad, which the run reads to 2e-13."""
    steady = rk4_held_error(_wn(p), p.damping_ratio, _forcing(p), dt)
    return (1 + steady) * (1 + transient_left(p, dt)) - 1


def _forced_amplitude_tolerance(p: ForcedParams, dt: float) -> float:
    """SAFETY x the relative amplitude error |1 + dP/P| - 1 (:func:`forced_error`), plus
    the floor."""
    return SAFETY * abs(abs(1 + forced_error(p, dt)) - 1) + FLOOR


#: what the fitted phase resolves (rad): the run's phase error minus its error model
#: (:func:`forced_error`) measured at most 2e-13 rad wherever the error is under 1e-9
#: (1.4e-12 at the smallest corner at --accuracy 1e-4, 5e-9 of its error there), over the
#: defaults, both corners, r = 0.05 and three seeded points at 1e-4, 1e-6 and 1e-8 (up to
#: 1.2 M steps), with the drive's frequency read at a quarter-period lag
#: (common.drive_frequency; read at lag 1 it left 5e-11). Five times that: at 1e-8 the
#: phase's error is the transient's 3e-13 to 1.5e-10 rad, which FLOOR (1e-10, what the
#: registry's crossings and fits resolve) would have covered up to 300 times
PHASE_FLOOR = 1e-12


def _forced_phase_tolerance(p: ForcedParams, dt: float) -> float:
    """SAFETY x the phase error |arg(1 + dP/P)| in rad (:func:`forced_error`), plus what
    the fit resolves (:data:`PHASE_FLOOR`)."""
    return SAFETY * abs(cmath.phase(1 + forced_error(p, dt))) + PHASE_FLOOR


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
        "The command dynlab sweep forced_vibration --vary frequency_ratio=0.1:3:59 draws the "
        "resonance curve."
    )
    quantities = (
        Quantity(
            "amplitude_ratio",
            "1",
            "$X k / F_0$, steady-state magnification",
            "relative",
            _forced_amplitude_tolerance,
            "RK4's steady state under the midpoint-held force, solved exactly as the "
            "linear map it is (the hold's leading term $(\\Omega h)^2/24$, RK4's "
            "$h (hA)^4/120$), with the transient left in the fitted window (the free "
            "vibration from rest, decayed to the window and fitted as the run is), "
            "x SAFETY, plus the floor",
        ),
        Quantity(
            "phase",
            "rad",
            "lag $\\phi$ of $x$ behind the force",
            "absolute",
            _forced_phase_tolerance,
            "the phase of RK4's steady state under the midpoint-held force, solved "
            "exactly (RK4's $h (hA)^4/120$ and the hold's aliased harmonics; the "
            "midpoint hold's fundamental adds no phase), with the transient left in the "
            "fitted window (the free vibration from rest, decayed to the window and "
            "fitted as the run is), x SAFETY, plus what the fit resolves (1e-12 rad)",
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
        t = traj.time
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
