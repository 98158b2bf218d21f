"""Coupled pendulums: principal modes and beats (Housner & Hudson 9.4-9.5): the declaration of
``coupled_pendulums``; the family's shared helpers are in ``labs.lagrange.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import lagrange as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Trail
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import DEFAULT_ACCURACY, FLOOR, SAFETY, rk4_phase_error, rk4_timestep
from labs.lagrange.common import _cases, _frequency_from_crossings

if TYPE_CHECKING:
    import mujoco


#: the weakest coupling k a^2 / (m g L) accepted: the beat then lasts about 1000 swings
MIN_COUPLING = 1e-3


@dataclass(frozen=True)
class CoupledParams:
    length: float = param(1.0, unit="m", min=0.1, max=10.0, description="rod length L")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="each bob's mass m")
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    spring_stiffness: float = param(
        2.0, unit="N/m", min=1e-3, max=1e4, description="coupling spring k"
    )
    spring_height: float = param(
        0.5,
        unit="m",
        min=0.01,
        max=10.0,
        description="distance a from the pivots down to the spring (at most L)",
    )
    separation: float = param(
        0.5,
        unit="m",
        min=0.05,
        max=5.0,
        description="distance d between the pivots (the spring's rest length)",
    )
    amplitude: float = param(
        1e-5,
        unit="rad",
        min=1e-7,
        max=0.3,
        state=True,
        description="release angle A of the first pendulum",
    )
    beats: float = param(
        2.0,
        unit="1",
        min=1.5,
        max=20.0,
        state=True,
        description="beat periods simulated",
        run_length=True,
    )
    view_amplitude: float = param(
        0.15,
        unit="rad",
        min=0.0,
        max=0.5,
        state=True,
        description="release angle of the first case, a beat drawn "
        "at a visible amplitude for the 3-D view (not "
        "measured)",
    )


def _coupling(p: CoupledParams) -> float:
    return p.spring_stiffness * p.spring_height**2 / (p.mass * p.g * p.length)


def _coupled_omegas(p: CoupledParams) -> tuple[float, float]:
    return theory.coupled_mode_frequencies(
        p.mass, p.length, p.g, p.spring_stiffness, p.spring_height
    )


def _coupled_shifts(p: CoupledParams) -> tuple[float, float]:
    return theory.coupled_amplitude_shifts(
        p.mass, p.length, p.g, p.spring_stiffness, p.spring_height, p.amplitude
    )


def _mode_tolerance(p: CoupledParams, dt: float, mode: int) -> float:
    omega = _coupled_omegas(p)[mode]
    return SAFETY * rk4_phase_error(omega, dt) + 2 * abs(_coupled_shifts(p)[mode]) / omega + FLOOR


def _beat_tolerance(p: CoupledParams, dt: float) -> float:
    """Relative error of 2 pi / (w2 - w1). RK4 moves each w by w (w h)^4/120, so the
    difference by about 5 (w2 h)^4/120 (w2 - w1): not amplified by the weak coupling.
    The amplitude shifts are: their difference over w2 - w1, bounded by the sum, x2.

    In the beat both modes run at once, and the spring couples them at fourth order: with
    u, v the in-phase and opposed angles, its energy 2 k a^2 v^2 (1 - u^2) softens each
    mode by the other's amplitude (A/2 each): w1^2 - c A^2/4 and w2^2 - c A^2/4,
    c = k a^2/(m L^2), so w2 - w1 moves by c A^2/8 (1/w1 - 1/w2) and the beat period by
    c A^2/(8 w1 w2) of itself. That is the coupling k a^2/(m g L) times A^2 w1/(8 w2):
    measured 4.7e-6, 4.9e-5 and 5.2e-4 where this gives 4.9e-6, 4.9e-5 and 4.9e-4 (strong
    coupling, w2/w1 = 256, k a^2/(m g L) A^2 = 0.01, 0.1, 1). Twice it, as the shifts."""
    w1, w2 = _coupled_omegas(p)
    s1, s2 = _coupled_shifts(p)
    c = p.spring_stiffness * p.spring_height**2 / (p.mass * p.length**2)
    cross = c * p.amplitude**2 / (8 * w1 * w2)
    return (
        SAFETY * 5 * rk4_phase_error(w2, dt)
        + 2 * (abs(s1) + abs(s2)) / (w2 - w1)
        + 2 * cross
        + FLOOR * w2 / (w2 - w1)
    )


@register
class CoupledPendulums(System):
    name = "coupled_pendulums"
    title = "Coupled pendulums: principal modes and beats"
    section = "9.4-9.5"
    tags = ("lagrange", "modes", "beats", "conservative")
    model_file = "lagrange/coupled_pendulums.xml"
    Params = CoupledParams
    named_elements = (
        "left",
        "right",
        "left_pivot",
        "right_pivot",
        "left_spring",
        "right_spring",
        "left_bob",
        "right_bob",
        "left_rod",
        "right_rod",
        "spring",
        "support",
        "theta_left",
        "rate_left",
        "theta_right",
        "rate_right",
        "spring_length",
    )
    overlays = (
        Trail(site="left_bob", name="left_path", role="bob"),
        Trail(site="right_bob", name="right_path", role="bob_secondary"),
        Ghost(
            "linear_ghost",
            role="marker",
            opacity=0.3,
            description="the linear beat (A/2)(cos w1 t +- cos w2 t)",
        ),
    )
    notes = (
        "Two equal pendulums joined by a spring $k$ at a distance $a$ below the pivots. "
        "Linearized, $M = m L^2 I$ and $K = \\begin{pmatrix} m g L + k a^2 & -k a^2 \\\\ "
        "-k a^2 & m g L + k a^2 \\end{pmatrix}$: the principal modes are in phase, "
        "$\\omega_1 = \\sqrt{g/L}$ (the spring idle), and in opposition, "
        "$\\omega_2 = \\sqrt{g/L + 2 k a^2/(m L^2)}$. Released with one "
        "pendulum displaced, each mode carries half the motion and the energy passes "
        "to the other pendulum and back with the beat period $2 \\pi/(\\omega_2 - \\omega_1)$. "
        "Four "
        "cases run in one rollout: a beat at a visible amplitude (view_amplitude, "
        "0.15 rad) that the 3-D view shows and nothing measures (there the amplitude "
        "changes the beat period by about $A^2/13$, $2 \\times 10^{-3}$ at 0.15 rad, "
        "measured, which would "
        "hide RK4's error), then each mode and "
        "the beat at the small measuring amplitude. The beat is measured from "
        "the zero crossings of $W_1 - W_2$, "
        "$W_i = \\dot\\theta_i^2 + \\omega_1 \\omega_2 \\theta_i^2$ with the measured "
        "$\\omega_1$ and $\\omega_2$: for the linear system "
        "$W_1 - W_2 = A^2 \\omega_1 \\omega_2 \\cos((\\omega_2 - \\omega_1) t)$ exactly (a "
        "pendulum's own energy would carry a ripple at $2 \\omega$). The spring is a "
        "MuJoCo spatial tendon with its rest length at qpos0; its geometry and "
        "$\\sin\\theta$ make the frequencies depend on amplitude as $A^2/16$ (Duffing), "
        "hence the small default amplitude. Weak coupling (the hard case: nearly equal "
        "frequencies) lengthens the beat as 1/coupling; coupling $k a^2/(m g L)$ below "
        "$10^{-3}$ is refused."
    )
    quantities = (
        Quantity(
            "in_phase_frequency",
            "rad/s",
            "$\\omega_1 = \\sqrt{g/L}$, $\\theta_1 = \\theta_2$",
            "relative",
            lambda p, dt: _mode_tolerance(p, dt, 0),
            "RK4 phase error $5 (\\omega_1 h)^4/120$ plus twice the Duffing shift $A^2/16$",
        ),
        Quantity(
            "anti_phase_frequency",
            "rad/s",
            "$\\omega_2 = \\sqrt{g/L + 2 k a^2/(m L^2)}$, $\\theta_1 = -\\theta_2$",
            "relative",
            lambda p, dt: _mode_tolerance(p, dt, 1),
            "RK4 phase error $5 (\\omega_2 h)^4/120$ plus twice the Duffing shift",
        ),
        Quantity(
            "beat_period",
            "s",
            "$2 \\pi/(\\omega_2 - \\omega_1)$, from the energy exchange",
            "relative",
            lambda p, dt: _beat_tolerance(p, dt),
            "RK4 moves $\\omega_2 - \\omega_1$ by $5 (\\omega h)^4/120$ of itself, x SAFETY; "
            "the amplitude shifts over $\\omega_2 - \\omega_1$, x2; the modes' cross-coupling "
            "through the spring in the beat, "
            "$c A^2/(8 \\omega_1 \\omega_2)$ with $c = k a^2/(m L^2)$, x2",
        ),
    )
    convergence = Convergence("anti_phase_frequency", factors=COARSE_LADDER, expected_order=4.0)

    def check(self, p: CoupledParams) -> None:
        swing = max(p.amplitude, p.view_amplitude)
        if 2 * p.spring_height * math.sin(swing) >= p.separation:
            raise InputError(
                f"amplitude {swing:g} rad is too large for separation = {p.separation:g} m: "
                f"the spring's ends would move together by up to 2 a sin(A) = "
                f"{2 * p.spring_height * math.sin(swing):.3g} m and cross; the spring "
                "between the rods needs 2 a sin(A) < d (lower amplitude or view_amplitude, "
                "or raise separation)"
            )
        softening = _coupling(p) * p.amplitude**2 / 4
        if softening >= 1:
            raise InputError(
                f"amplitude = {p.amplitude:g} rad is too large for the coupling "
                f"k a^2/(m g L) = {_coupling(p):.3g}: in the beat the spring softens the "
                f"in-phase mode by c A^2/4 = {softening:.3g} w1^2 (c = k a^2/(m L^2)), which "
                "leaves it no stiffness (the beat grew from 0.017 to 2 rad at 2.3 w1^2); "
                f"use amplitude < {2 / math.sqrt(_coupling(p)):.3g} rad"
            )
        if p.spring_height > p.length:
            raise InputError(
                f"spring_height = {p.spring_height:g} m must be at most length = "
                f"{p.length:g} m (the spring is fixed to the rods)"
            )
        if _coupling(p) < MIN_COUPLING:
            raise InputError(
                f"spring_stiffness = {p.spring_stiffness:g} N/m gives a coupling "
                f"k a^2/(m g L) = {_coupling(p):.3g} below {MIN_COUPLING:g}: the beat would "
                f"last more than about {1 / MIN_COUPLING:.0f} swings; raise spring_stiffness "
                "or spring_height"
            )

    def edit(self, spec: mujoco.MjSpec, p: CoupledParams) -> None:
        spec.option.gravity = [0.0, 0.0, -p.g]
        for side, sign in (("left", -1.0), ("right", 1.0)):
            body = spec.body(side)
            body.pos = [sign * p.separation / 2, 0, 0]
            body.mass = p.mass
            body.ipos = [0, 0, -p.length]
            spec.geom(f"{side}_rod").fromto = [0, 0, 0, 0, 0, -p.length]
            spec.geom(f"{side}_bob").pos = [0, 0, -p.length]
            spec.site(f"{side}_bob").pos = [0, 0, -p.length]
            spec.site(f"{side}_spring").pos = [0, 0, -p.spring_height]
        spec.geom("support").size = [0.5 * p.separation + 0.15, 0.03, 0.02]
        spec.tendon("spring").stiffness = [p.spring_stiffness, 0, 0]

    #: the anti-phase frequency's estimated error the default step is chosen for
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: CoupledParams) -> float:
        # (w2 h)^4/120 = 1e-6 at the anti-phase mode, the faster (1/60 of its period;
        # was 1/90, 1/100)
        return rk4_timestep(_coupled_omegas(p)[1], DEFAULT_ACCURACY)

    def duration(self, p: CoupledParams) -> float:
        # strong coupling makes the beat shorter than a swing: keep 4 swings at least, so
        # that each mode's period has crossings to be measured from
        omega1, omega2 = _coupled_omegas(p)
        return max(p.beats * theory.beat_period(omega1, omega2), 4 * 2 * math.pi / omega1)

    def initial_states(self, data: mujoco.MjData, p: CoupledParams) -> Iterator[None]:
        # case 0, for the 3-D view (which shows the first case): a visible beat
        data.joint("left_pivot").qpos = p.view_amplitude
        yield
        for right in (p.amplitude, -p.amplitude, 0.0):  # in phase, opposed, beat
            data.joint("left_pivot").qpos = p.amplitude
            data.joint("right_pivot").qpos = right
            yield

    def analytic_qpos(self, p: CoupledParams, t: np.ndarray) -> np.ndarray:
        """Case 0 (the view's beat) as the linear theory draws it."""
        return np.stack(
            theory.coupled_beat_response(*_coupled_omegas(p), p.view_amplitude, t), axis=1
        )

    def time_history(self, trajectories: list, p: CoupledParams) -> dict:
        beat = trajectories[3]
        left, right = theory.coupled_beat_response(*_coupled_omegas(p), p.amplitude, beat.time)
        return {
            side: {
                "time": beat.time,
                "simulated": beat.sensor(f"theta_{side}"),
                "predicted": exact,
                "unit": "rad",
            }
            for side, exact in (("left", left), ("right", right))
        }

    def measure(self, trajectories: list, p: CoupledParams) -> dict[str, float]:
        _, in_phase, opposed, beat = _cases(trajectories, 4)
        omega1 = _frequency_from_crossings(
            in_phase.time, in_phase.sensor("theta_left"), in_phase.sensor("rate_left")
        )
        omega2 = _frequency_from_crossings(
            opposed.time, opposed.sensor("theta_left"), opposed.sensor("rate_left")
        )
        kappa = omega1 * omega2

        def exchange(side: str) -> np.ndarray:
            return beat.sensor(f"rate_{side}") ** 2 + kappa * beat.sensor(f"theta_{side}") ** 2

        difference = exchange("left") - exchange("right")
        # the difference varies on the beat's scale, thousands of steps: linear
        # interpolation of its zeros errs by O((dw h)^2), far below the tolerance
        times = measure.crossings(beat.time, difference)
        return {
            "in_phase_frequency": omega1,
            "anti_phase_frequency": omega2,
            "beat_period": measure.period(times, per_crossing=0.5),
        }

    def predict(self, p: CoupledParams) -> dict[str, float]:
        omega1, omega2 = _coupled_omegas(p)
        return {
            "in_phase_frequency": omega1,
            "anti_phase_frequency": omega2,
            "beat_period": theory.beat_period(omega1, omega2),
        }
