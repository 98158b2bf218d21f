"""Undamped vibration absorber (Housner & Hudson 9.12): the declaration of
``vibration_absorber``; the family's shared helpers are in ``labs.lagrange.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import lagrange as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Trail
from labs.engine.system import COARSE_LADDER, Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    SAFETY,
    rk4_energy_drift,
    rk4_phase_error,
    rk4_timestep,
    run_duration,
)
from labs.lagrange.common import _cases, _fit_frequencies, _frequency_from_crossings

if TYPE_CHECKING:
    import mujoco

#: the shaker's armature over m1 + m2: the springs' reaction moves it by ~ the inverse
SHAKER_ARMATURE_RATIO = 1e12


#: the forcing may come no closer to a resonance than this (relative): the steady state
#: is unbounded there
RESONANCE_MARGIN = 0.02


@dataclass(frozen=True)
class AbsorberParams:
    main_mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="main mass $m_1$")
    main_stiffness: float = param(
        100.0, unit="N/m", min=1.0, max=1e5, description="main spring $k_1$ (to the ground)"
    )
    mass_ratio: float = param(
        0.2, unit="1", min=0.01, max=2.0, description="absorber mass over main mass, $m_2/m_1$"
    )
    tuning: float = param(
        1.0,
        unit="1",
        min=0.2,
        max=5.0,
        description="absorber frequency $\\sqrt{k_2/m_2}$ over $\\sqrt{k_1/m_1}$",
    )
    forcing_ratio: float = param(
        1.0,
        unit="1",
        min=0.05,
        max=5.0,
        description="forcing frequency $W$ over $\\sqrt{k_2/m_2}$ "
        "(1: the absorber is tuned to the forcing)",
    )
    shaker_amplitude: float = param(
        0.02,
        unit="m",
        min=1e-5,
        max=0.05,
        state=True,
        description="shaker stroke $Y$; the force is $F_0 = k_1 Y$ (a "
        "linear system: it sets the picture's scale)",
    )
    periods: float = param(
        20.0,
        unit="1",
        min=5.0,
        max=200.0,
        state=True,
        description="periods of the slowest motion simulated",
        run_length=True,
    )


def _absorber_system(p: AbsorberParams) -> tuple[float, float, float, float, float]:
    """m1, k1, m2, k2 and the forcing frequency W."""
    m2 = p.mass_ratio * p.main_mass
    absorber_omega = p.tuning * math.sqrt(p.main_stiffness / p.main_mass)
    return (
        p.main_mass,
        p.main_stiffness,
        m2,
        m2 * absorber_omega**2,
        p.forcing_ratio * absorber_omega,
    )


def _absorber_resonances(p: AbsorberParams) -> tuple[float, float]:
    m1, k1, m2, k2, _ = _absorber_system(p)
    return theory.absorber_natural_frequencies(m1, k1, m2, k2)


def _absorber_steady(p: AbsorberParams) -> tuple[float, float]:
    """Steady amplitudes X1, X2 in units of the static deflection F0/k1 = Y."""
    m1, k1, m2, k2, omega = _absorber_system(p)
    x1, x2 = theory.absorber_steady_state(m1, k1, m2, k2, k1 * p.shaker_amplitude, omega)
    return x1 / p.shaker_amplitude, x2 / p.shaker_amplitude


def _absorber_duration(p: AbsorberParams) -> float:
    low, high = _absorber_resonances(p)
    omega = _absorber_system(p)[4]
    return max(p.periods * 2 * math.pi / min(low, omega), 8 * math.pi / (high - low))


def _absorber_decay(p: AbsorberParams, dt: float) -> float:
    """RK4's amplitude loss of the forced motion over the run, N (W h)^6 / 144."""
    omega = _absorber_system(p)[4]
    return rk4_energy_drift(omega, dt, round(_absorber_duration(p) / dt)) / 2


def _absorber_amplitude_tolerance(p: AbsorberParams, dt: float, which: int) -> float:
    """In units of Y, for X1 (which = 0) or X2 (1). The steady motion is an invariant
    subspace of the linear system and RK4's step R(hA) keeps it: a start on it stays on
    it, scaled by RK4's amplitude loss, so the error is that loss times the amplitude
    itself (x SAFETY), plus the shaker's share of the springs' reaction, 1/armature ratio of
    the largest amplitude (x SAFETY)."""
    amplitudes = _absorber_steady(p)
    largest = max(abs(amplitudes[0]), abs(amplitudes[1]), 1.0)
    return SAFETY * (
        abs(amplitudes[which]) * _absorber_decay(p, dt) + largest / SHAKER_ARMATURE_RATIO
    ) + _position_roundoff(p)


#: the farthest body's rest position along the line, m: models/lagrange/absorber.xml puts
#: the main mass 0.6 m from the shaker and the absorber 0.5 m beyond it
ABSORBER_REST = 1.1


def _position_roundoff(p: AbsorberParams) -> float:
    """In units of Y: the displacement is a difference of two world positions, each
    rounded to EPS of at most ABSORBER_REST (plus the stroke), so a sample is off by at
    most 2 EPS ABSORBER_REST / Y, and a least-squares amplitude or a peak, a weighted mean
    of samples, by no more. It stands where the registry's FLOOR (1e-10) stood: that
    floor was 570x the amplitudes' error at a seeded point (forcing_ratio 0.075, Y =
    9.1e-3 m: error 1.9e-13, RK4's and the shaker's terms 1.6e-12 estimated)."""
    return 2 * EPS * (ABSORBER_REST + 2 * p.shaker_amplitude) / p.shaker_amplitude


def _refined_peak(samples: np.ndarray) -> float:
    """max |x| of a sampled smooth oscillation: at each interior sample larger than its
    neighbours, the vertex of the parabola through the three, y0 + (y+ - y-)^2 /
    (8 (2 y0 - y- - y+)). On A cos(W t) sampled at h, the vertex falls short of A by at
    most 3 (W h)^4/128 of it (a sample half a step from the peak; never above it),
    against (W h)^2/8 for the largest sample alone."""
    y = np.abs(np.asarray(samples, dtype=float))
    inner = np.flatnonzero((y[1:-1] >= y[:-2]) & (y[1:-1] > y[2:])) + 1
    if inner.size == 0:
        raise ValueError("the main mass's motion has no peak to refine")
    below, peak, above = y[inner - 1], y[inner], y[inner + 1]
    curvature = 2 * peak - below - above
    vertex = peak + np.where(curvature > 0, (above - below) ** 2 / (8 * curvature), 0.0)
    return float(np.max(vertex))


def _absorber_peak_tolerance(p: AbsorberParams, dt: float) -> float:
    """In units of Y, on max |x1| (:func:`_refined_peak`). The steady motion started
    exactly only loses amplitude to RK4, so its largest peak lies between the first one,
    a quarter period in, and |X1|: |X1| SAFETY (pi/(2 W h)) (W h)^6/144 (RK4's amplitude
    loss to it), plus the parabola's worst shortfall 3 (W h)^4/128 |X1| (a bound over
    the sample's phase), plus SAFETY x the shaker's reaction share and the positions'
    round-off (:func:`_position_roundoff`)."""
    omega = _absorber_system(p)[4]
    amplitude = abs(_absorber_steady(p)[0])
    largest = max(amplitude, abs(_absorber_steady(p)[1]), 1.0)
    turn = omega * dt
    quarter_loss = (math.pi / (2 * turn)) * turn**6 / 144
    shortfall = 3 * turn**4 / 128
    return (
        amplitude * (SAFETY * quarter_loss + shortfall)
        + SAFETY * largest / SHAKER_ARMATURE_RATIO
        + _position_roundoff(p)
    )


def _free_modes(p: AbsorberParams) -> tuple[tuple[float, float], tuple[float, float]]:
    """The free case's two modal components in the absolute positions (x1, x2), m: from
    x1 = Y, x2 = 0 at rest, a mode at W has x2/x1 = r = k2/(k2 - m2 W^2), so
    x = a_lo (1, r_lo) cos(W_lo t) + a_hi (1, r_hi) cos(W_hi t) with a_lo + a_hi = Y,
    a_lo r_lo + a_hi r_hi = 0 (9.12)."""
    _, _, m2, k2, _ = _absorber_system(p)
    ratios = [k2 / (k2 - m2 * w**2) for w in _absorber_resonances(p)]
    y = p.shaker_amplitude
    a_lo = y * ratios[1] / (ratios[1] - ratios[0])
    a_hi = y - a_lo
    return (a_lo, a_lo * ratios[0]), (a_hi, a_hi * ratios[1])


def _resonance_leak(p: AbsorberParams, dt: float, which: int) -> float:
    """Relative error of resonance ``which`` (0 low, 1 high) that the two-sinusoid fit
    takes from the other mode's RK4 amplitude loss. RK4 shrinks a mode of rate w_k by
    (w_k h)^6/144 a step, a decay rate lam_k = (w_k h)^6/(144 h) 1/s; the fit's
    constant-amplitude sinusoid leaves -lam_k (t - T/2) x_k(t) over, whose overlap with
    the other mode's frequency column -A_j t sin(w_j t), against that column's own norm
    T^3/24 sum_c A_j,c^2 (the mean of t taken by the amplitude columns), is, to first
    order,
    dw_j / w_j = 3 lam_k |sum_c A_k,c A_j,c| (1/|w_k - w_j| + 1/(w_k + w_j)) (1 - cos)
    / (T w_j sum_c A_j,c^2), the (1 - cos) the boundary terms' phase at t = T (0 to 2;
    its average 1 taken here, the worst 2 inside SAFETY). Far-apart modes with a fast,
    strong mode (mass ratio 1.83, tuning 4.88: w_hi h = 0.105, lam_hi = 1.9e-4 1/s) put
    1.28e-9 on the low resonance, where its own (w h)^4/120 is 2.7e-11 (RK4's exact
    discrete map R(hA)); a synthetic fit with that decay gives the same 1.28e-9, and the
    bias falls 38x and 30x at h/2 and h/4 (N (w h)^6 at fixed T: h^5). Estimated here
    2.0e-9."""
    modes = _free_modes(p)
    rates = _absorber_resonances(p)
    other = 1 - which
    decay = (rates[other] * dt) ** 6 / (144 * dt)
    overlap = abs(sum(a * b for a, b in zip(modes[other], modes[which], strict=True)))
    norm = sum(a * a for a in modes[which])
    spacing = 1 / abs(rates[other] - rates[which]) + 1 / (rates[other] + rates[which])
    return 3 * decay * overlap * spacing / (run_duration(p) * rates[which] * norm)


def _resonance_tolerance(p: AbsorberParams, dt: float, which: int) -> float:
    """Relative: SAFETY x (RK4's phase error (w h)^4/120 on the mode itself plus the
    other mode's decay leaking into the fit, :func:`_resonance_leak`) + FLOOR."""
    own = rk4_phase_error(_absorber_resonances(p)[which], dt)
    return SAFETY * (own + _resonance_leak(p, dt, which)) + FLOOR


@register
class VibrationAbsorber(System):
    name = "vibration_absorber"
    title = "Undamped vibration absorber"
    section = "9.12"
    tags = ("lagrange", "forced vibration", "absorber", "modes")
    model_file = "lagrange/absorber.xml"
    Params = AbsorberParams
    named_elements = (
        "shaker",
        "main",
        "absorber",
        "base_x",
        "main_pos",
        "absorber_pos",
        "main_vel",
        "main_spring_visual",
        "absorber_spring_visual",
    )
    overlays = (
        Trail(site="main", name="main_path", role="body"),
        Trail(site="absorber", name="absorber_path", role="body_secondary"),
        Ghost(
            "steady_ghost",
            role="marker",
            opacity=0.3,
            description="the steady state X1 sin(W t), X2 sin(W t)",
        ),
    )
    notes = (
        "A main mass $m_1$ on a spring $k_1$, driven by $F_0 \\sin(W t)$, carries an "
        "absorber $m_2$ on $k_2$. In steady state $X_1 = F_0 (k_2 - m_2 W^2)/D$, "
        "$X_2 = F_0 k_2/D$, $D = (k_1 + k_2 - m_1 W^2)(k_2 - m_2 W^2) - k_2^2$: tuned, "
        "$k_2/m_2 = W^2$, the main mass stands still and the absorber's spring pushes on it "
        "with $-F_0 \\sin(W t)$ ($X_2 = -F_0/k_2$). The absorber splits the main resonance "
        "into two, the roots of $D = 0$, on either side of the tuning. The force comes "
        "through $k_1$ from a shaker moving as $Y \\sin(W t)$ "
        "($k_1 (y - x_1) = k_1 Y \\sin(W t) - k_1 x_1$, the textbook's force with "
        "$F_0 = k_1 Y$): a heavy oscillator (armature $10^{12} (m_1 + m_2)$) in its own "
        "motion, so the model stays linear, autonomous and smooth; a force held per "
        "step would cut RK4 to first order. Two cases: the steady state started "
        "exactly (from the closed form; any error in it would show as free vibration "
        "that never dies out, undamped) and a free vibration with the shaker at rest, "
        "whose two-sinusoid fit gives the resonances. Undamped: from rest the "
        "transient never decays, so the steady state is started, not waited for. "
        "Forcing within 2 % of a resonance is refused (the steady state is unbounded)."
    )
    quantities = (
        Quantity(
            "main_amplitude",
            "1",
            "$X_1/(F_0/k_1)$: the main mass's steady amplitude (signed, least squares at $W$)",
            "absolute",
            lambda p, dt: _absorber_amplitude_tolerance(p, dt, 0),
            "RK4 keeps the steady motion's subspace: its amplitude loss $N (W h)^6/144$ "
            "times $|X_1|$, and the shaker's reaction share 1e-12, x SAFETY, plus the "
            "positions' round-off $2 \\epsilon\\, x_{rest}/Y$",
        ),
        Quantity(
            "main_peak",
            "1",
            "$\\max |x_1|/(F_0/k_1)$ over the run, each sampled peak refined by the parabola "
            "through it and its neighbours",
            "absolute",
            _absorber_peak_tolerance,
            f"{BOUND} the largest refined peak lies between the first true peak less the "
            "parabola's worst shortfall $3 (W h)^4/128$ (a sample half a step off the peak) "
            "and the steady amplitude itself: $|X_1|$ times RK4's loss over the quarter "
            "period to the first peak, $(\\pi/(2 W h)) (W h)^6/144$ (x SAFETY), plus that "
            "shortfall, plus the shaker's reaction share 1e-12 (x SAFETY) and the "
            "positions' round-off $2 \\epsilon\\, x_{rest}/Y$",
        ),
        Quantity(
            "absorber_amplitude",
            "1",
            "$X_2/(F_0/k_1)$ (signed, least squares at $W$)",
            "relative",
            lambda p, dt: _absorber_amplitude_tolerance(p, dt, 1) / abs(_absorber_steady(p)[1]),
            "as main_amplitude, relative to $X_2$",
        ),
        Quantity(
            "resonance_low",
            "rad/s",
            "lower natural frequency, free vibration",
            "relative",
            lambda p, dt: _resonance_tolerance(p, dt, 0),
            "RK4 phase error $(\\omega h)^4/120$, plus the upper mode's RK4 decay "
            "$\\lambda = (\\omega_2 h)^6/(144 h)$ leaking into the constant-amplitude fit, "
            "$3 \\lambda\\, |A_2 \\cdot A_1| (1/(\\omega_2 - \\omega_1) + 1/(\\omega_2 + "
            "\\omega_1)) / (T \\omega_1 |A_1|^2)$, x SAFETY",
        ),
        Quantity(
            "resonance_high",
            "rad/s",
            "upper natural frequency, free vibration",
            "relative",
            lambda p, dt: _resonance_tolerance(p, dt, 1),
            "RK4 phase error $(\\omega h)^4/120$, plus the lower mode's RK4 decay leaking "
            "into the fit (as resonance_low's, the modes swapped), x SAFETY",
        ),
    )
    convergence = Convergence("resonance_high", factors=COARSE_LADDER, expected_order=4.0)

    def check(self, p: AbsorberParams) -> None:
        omega = _absorber_system(p)[4]
        for name, resonance in zip(("lower", "upper"), _absorber_resonances(p), strict=True):
            if abs(omega / resonance - 1) < RESONANCE_MARGIN:
                raise InputError(
                    f"forcing_ratio = {p.forcing_ratio:g} puts the forcing {omega:.4g} rad/s "
                    f"within {RESONANCE_MARGIN:.0%} of the {name} resonance {resonance:.4g} "
                    "rad/s, where the undamped steady state is unbounded"
                )

    def edit(self, spec: mujoco.MjSpec, p: AbsorberParams) -> None:
        m1, k1, m2, k2, omega = _absorber_system(p)
        spec.body("main").mass = m1
        spec.body("absorber").mass = m2
        spec.joint("main").stiffness = [k1, 0, 0]
        spec.joint("absorber").stiffness = [k2, 0, 0]
        shaker = spec.body("shaker")
        shaker.mass = m1
        armature = SHAKER_ARMATURE_RATIO * (m1 + m2)
        spec.joint("shaker").armature = armature
        # the shaker alone, (armature + its mass) y'' = -k y, oscillates at W
        spec.joint("shaker").stiffness = [(armature + m1) * omega**2, 0, 0]

    #: the upper resonance's estimated error the default step is chosen for
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: AbsorberParams) -> float:
        # (W h)^4/120 = 1e-6 at the faster of the forcing and the upper resonance
        # (1/60 of its period; was 1/90, 1/100)
        fastest = max(_absorber_system(p)[4], _absorber_resonances(p)[1])
        return rk4_timestep(fastest, DEFAULT_ACCURACY)

    def duration(self, p: AbsorberParams) -> float:
        return _absorber_duration(p)

    def initial_states(self, data: mujoco.MjData, p: AbsorberParams) -> Iterator[None]:
        omega = _absorber_system(p)[4]
        x1, x2 = _absorber_steady(p)
        y = p.shaker_amplitude
        # steady state at t = 0: every displacement zero, velocities X W (relative joints)
        data.joint("shaker").qvel = y * omega
        data.joint("main").qvel = (x1 - 1.0) * y * omega
        data.joint("absorber").qvel = (x2 - x1) * y * omega
        yield
        # free vibration, shaker at rest: main mass displaced by Y, absorber in place
        data.joint("main").qpos = y
        data.joint("absorber").qpos = -y
        yield

    def _steady_motion(self, p: AbsorberParams, t: np.ndarray) -> tuple[np.ndarray, ...]:
        m1, k1, m2, k2, omega = _absorber_system(p)
        return theory.absorber_steady_motion(m1, k1, m2, k2, p.shaker_amplitude, omega, t)

    def analytic_qpos(self, p: AbsorberParams, t: np.ndarray) -> np.ndarray:
        """Case 0 in the joints' relative coordinates: y, x1 - y, x2 - x1."""
        y, x1, x2 = self._steady_motion(p, t)
        return np.stack([y, x1 - y, x2 - x1], axis=1)

    def time_history(self, trajectories: list, p: AbsorberParams) -> dict:
        forced = trajectories[0]
        _, x1, x2 = self._steady_motion(p, forced.time)
        simulated = {
            name: forced.sensor(f"{name}_pos")[:, 0] - forced.sensor(f"{name}_pos")[0, 0]
            for name in ("main", "absorber")
        }
        return {
            "x_main": {
                "time": forced.time,
                "simulated": simulated["main"],
                "predicted": x1,
                "unit": "m",
            },
            "x_absorber": {
                "time": forced.time,
                "simulated": simulated["absorber"],
                "predicted": x2,
                "unit": "m",
            },
        }

    def measure(self, trajectories: list, p: AbsorberParams) -> dict[str, float]:
        forced, free = _cases(trajectories, 2)
        y = p.shaker_amplitude
        rest_main = forced.sensor("main_pos")[0, 0]
        rest_absorber = forced.sensor("absorber_pos")[0, 0]
        x1 = forced.sensor("main_pos")[:, 0] - rest_main
        x2 = forced.sensor("absorber_pos")[:, 0] - rest_absorber
        # the forcing frequency as the shaker really ran it (its reaction and RK4's phase)
        omega = _frequency_from_crossings(
            forced.time,
            forced.sensor("base_x"),
            forced.qvel[:, forced.model.joint("shaker").dofadr[0]],
        )
        basis = np.stack(
            [np.sin(omega * forced.time), np.cos(omega * forced.time), np.ones_like(forced.time)],
            axis=1,
        )
        (a1, _, _), *_ = np.linalg.lstsq(basis, x1, rcond=None)
        (a2, _, _), *_ = np.linalg.lstsq(basis, x2, rcond=None)
        free_x = np.stack(
            [
                free.sensor("main_pos")[:, 0] - rest_main,
                free.sensor("absorber_pos")[:, 0] - rest_absorber,
            ],
            axis=1,
        )
        resonances, _ = _fit_frequencies(free.time, free_x, 2)
        return {
            "main_amplitude": a1 / y,
            "main_peak": _refined_peak(x1) / y,
            "absorber_amplitude": a2 / y,
            "resonance_low": resonances[0],
            "resonance_high": resonances[1],
        }

    def predict(self, p: AbsorberParams) -> dict[str, float]:
        x1, x2 = _absorber_steady(p)
        low, high = _absorber_resonances(p)
        return {
            "main_amplitude": x1,
            "main_peak": abs(x1),
            "absorber_amplitude": x2,
            "resonance_low": low,
            "resonance_high": high,
        }
