"""Fall from rest through a resisting medium: linear and quadratic drag side by side.

Housner & Hudson 4.1. Two particles of the same mass are released together, one under a
linear drag -c v, one under a quadratic drag -k v |v|, each added at every RK4 stage
through ``mjcb_passive``. Measured: the speed and the distance fallen at a chosen time,
and the speed at the end of a run long enough for both to be terminal.

Tolerances. Linear drag: RK4 replaces e^{-h/tau} by its Taylor polynomial of degree 4,
larger by (h/tau)^5/120 a step, so e^{-t/tau} is multiplied by 1 + (t/tau)(h/tau)^4/120.
Quadratic drag: in the scaled speed w = v/v_t and time s = g t/v_t the equation is
w' = 1 - w^2 whatever the parameters, so RK4's error is eta^4 E(s), eta = g h/v_t, with one
universal E. It was measured by RK4 on that equation at eta = 0.05 and 0.025 (the two
agree to 3 %: the asymptotic range) and is bounded here by envelopes that sit 1.1-4.5x
above it (speed) and 1.1-5.8x (distance) from s = 0.1 to 10.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import fall as theory
from labs.engine.errors import InputError
from labs.engine.extrema import hermite_at
from labs.engine.overlays import Ghost, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, FLOOR, SAFETY, default_steps, roundoff
from labs.particles.common import add_linear_drag, add_quadratic_drag, set_gravity, set_mass

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the run lasts this many of the slower medium's time scales: both speeds are terminal
#: to e^{-30} = 9e-14 (linear) and 2 e^{-60} (quadratic)
SCALES_RUN = 30.0
#: the two media's time scales may differ by at most this factor (the run's steps follow
#: the faster one and its length the slower one)
MAX_SCALE_RATIO = 20.0
#: at least this many steps per time scale of the faster medium, and a multiple of 8 up
#: to ``at_time``, so that it is a sample at every timestep of the convergence study
STEPS_PER_SCALE = 40


@dataclass(frozen=True)
class FallParams:
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass m of each")
    linear_drag: float = param(
        1.0, unit="N s/m", min=0.01, max=100.0, description="linear drag coefficient c (-c v)"
    )
    quadratic_drag: float = param(
        0.1,
        unit="N s^2/m^2",
        min=0.001,
        max=100.0,
        description="quadratic drag coefficient k (-k v |v|)",
    )
    g: float = param(9.81, unit="m/s^2", min=0.1, max=100.0, description="gravity g")
    at_time: float = param(
        1.0,
        unit="s",
        min=0.01,
        max=1000.0,
        description="time after release at which the speed and distance are read",
    )


def _linear_scale(p: FallParams) -> float:
    return theory.linear_time_constant(p.mass, p.linear_drag)


def _quadratic_scale(p: FallParams) -> float:
    return theory.quadratic_time_scale(p.mass, p.quadratic_drag, p.g)


def _on_grid(p: FallParams, dt: float) -> bool:
    steps = p.at_time / dt
    return abs(steps - round(steps)) < 1e-9 * max(1.0, steps)


def _sech2(s: float) -> float:
    return 1.0 / math.cosh(min(s, 350.0)) ** 2


def error_estimates(p: FallParams, dt: float) -> dict[str, float]:
    """The leading relative errors of the four readings at ``at_time`` (see the module).

    RK4 (u = t/tau, r = h/tau for linear drag; s = g t/v_t, eta = g h/v_t for quadratic):

    * linear speed: r^4/120 u e^{-u}/(1 - e^{-u});
    * linear distance: r^4/120 u e^{-u}/(u - 1 + e^{-u});
    * quadratic speed: eta^4 (0.01 + 0.15 s) sech^2 s, the measured envelope of E(s)/tanh s;
    * quadratic distance: eta^4 0.015 min(1, 1.5/s), the envelope of its error over ln cosh s.

    When ``at_time`` falls between samples (a timestep the user chose), the cubic Hermite
    interpolation adds h^4/384 times the fourth derivative, relative: r^4/384 e^{-u}/(1 -
    e^{-u}) and r^4/384 e^{-u}/(u - 1 + e^{-u}); eta^4/384 16 sech^2 s (|tanh''''| <= 16
    tanh sech^2) and eta^4/384 4 sech^2 s/ln cosh s (|tanh'''| <= 4 sech^2).
    """
    u, r = p.at_time / _linear_scale(p), dt / _linear_scale(p)
    s, eta = p.at_time / _quadratic_scale(p), dt / _quadratic_scale(p)
    decay = math.exp(-u)
    rise = -math.expm1(-u)
    lag = float(theory.linear_distance(1.0, 1.0, 1.0, np.array([u]))[0])  # u - 1 + e^{-u}
    log_cosh = float(theory.quadratic_distance(1.0, 1.0, 1.0, np.array([s]))[0])
    estimates = {
        "speed_linear": r**4 / 120 * u * decay / rise,
        "distance_linear": r**4 / 120 * u * decay / lag,
        "speed_quadratic": eta**4 * (0.01 + 0.15 * s) * _sech2(s),
        "distance_quadratic": eta**4 * 0.015 * min(1.0, 1.5 / s),
    }
    if not _on_grid(p, dt):
        estimates["speed_linear"] += r**4 / 384 * decay / rise
        estimates["distance_linear"] += r**4 / 384 * decay / lag
        estimates["speed_quadratic"] += eta**4 / 384 * 16 * _sech2(s)
        estimates["distance_quadratic"] += eta**4 / 384 * 4 * _sech2(s) / log_cosh
    return estimates


#: over the measured envelopes of the quadratic drag's error, which are upper bounds
#: already (1.1-5.8x above the measured E): 2 covers the next order in eta at 4x the step
ENVELOPE_MARGIN = 2.0


def _tolerance(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    factor = ENVELOPE_MARGIN if name.endswith("quadratic") else SAFETY

    def tolerance(p: FallParams, dt: float) -> float:
        return factor * error_estimates(p, dt)[name] + FLOOR

    return tolerance


_LINEAR_REASON = (
    "RK4 makes $e^{-h/\\tau}$ larger by $(h/\\tau)^5/120$ a step: $v$ and $x$ carry "
    "$(h/\\tau)^4/120 \\, u e^{-u}$ over $1 - e^{-u}$ and $u - 1 + e^{-u}$, $u = t/\\tau$; "
    "plus the Hermite interpolation's $h^4/384$ between samples; x10"
)
_QUADRATIC_REASON = (
    "RK4 on $w' = 1 - w^2$ ($w = v/v_t$, $s = g t/v_t$) errs by $\\eta^4 E(s)$, "
    "$\\eta = g h/v_t$, E measured and bounded by an envelope 1.1-5.8x above it; plus "
    "the Hermite interpolation's $h^4/384$ between samples; x2 over the envelope"
)


def terminal_gap(law: str, p: FallParams, dt: float) -> tuple[float, float]:
    """(the transient's relative gap to the terminal speed at the run's end, the
    relaxation time of a deviation from it, s), for the default run at ``dt``.

    The terminal speed is a fixed point of RK4 (every stage's force vanishes there), so
    what stands between the last sample and v_t is the transient the run has not shed.
    Linear drag: v_t - v = v_t e^{-T/tau}, which RK4 carries as R(-h/tau)^N with
    R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, larger than e^{-h/tau} by (h/tau)^5/120 a step:
    e^{-T/tau} (1 + (T/tau)(h/tau)^4/120); a deviation relaxes in tau = m/c. Quadratic
    drag: 1 - tanh(s) = 2 e^{-2s}/(1 + e^{-2s}) <= 2 e^{-2s}, s = g T/v_t; linearized about
    w = 1, w' = 1 - w^2 gives d' = -2 d, so a deviation relaxes in v_t/(2 g), with the
    same RK4 factor at that rate.
    """
    end = default_steps(p, dt) * dt
    if law == "linear":
        relax = _linear_scale(p)
        transient = math.exp(-end / relax)
    else:
        relax = _quadratic_scale(p) / 2
        transient = 2 * math.exp(-end / relax)
    return transient * (1 + end / relax * (dt / relax) ** 4 / 120), relax


def _terminal_tolerance(law: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: FallParams, dt: float) -> float:
        """SAFETY x the transient's gap, plus the round-off bound at the fixed point: each
        step rounds v by at most ULPS_PER_STEP ulps and a deviation shrinks by h/relax a
        step, so the sum is at most ULPS_PER_STEP eps relax/h (the run's N steps if fewer);
        plus 2 ulps for v_t's own closed form (m g/c, sqrt(m g/k))."""
        transient, relax = terminal_gap(law, p, dt)
        steps = min(default_steps(p, dt), math.ceil(relax / dt))
        return SAFETY * transient + roundoff(steps) + roundoff(2) / 4

    return tolerance


_TERMINAL_REASON = (
    "the terminal speed is a fixed point of RK4 (every stage's force vanishes there): what "
    "is left is the transient at the run's end $T$, $e^{-T/\\tau}$ (linear) or "
    "$2 e^{-2 g T/v_t}$ (quadratic), times RK4's $1 + (T/\\tau)(h/\\tau)^4/120$, x5; "
    f"{BOUND} round-off at a stable fixed point: each step rounds $v$ by at most 4 ulps "
    "and a deviation decays by $h/\\tau_r$ a step ($\\tau_r = m/c$, or $v_t/2g$), so at "
    "most $4 \\epsilon \\, \\tau_r/h$ (a worst case: it adds as a random walk)"
)


@register
class Fall(System):
    name = "fall"
    title = "Fall through a resisting medium: linear and quadratic drag"
    section = "4.1"
    run_covers = "the fall until both bodies are near their terminal speeds"
    tags = ("particles", "drag", "applied force")
    model_file = "particles/fall.xml"
    Params = FallParams
    named_elements = (
        "linear",
        "quadratic",
        "linear_z",
        "quadratic_z",
        "linear_pos",
        "linear_vel",
        "linear_acc",
        "quadratic_pos",
        "quadratic_vel",
        "quadratic_acc",
    )
    notes = (
        "Two particles fall side by side from rest: linear drag, "
        "$v = v_t (1 - e^{-c t/m})$ with $v_t = m g/c$; quadratic drag, "
        "$v = v_t \\tanh(g t/v_t)$ with $v_t = \\sqrt{m g/k}$. "
        "With the defaults both terminal speeds are about 9.8 m/s, and the quadratic one "
        "gets there sooner: its drag is weak at low speed and grows as $v^2$. The drag is "
        "added into qfrc_passive by the mjcb_passive callback at every RK4 stage. The run "
        "lasts 30 time scales of the slower medium ($m/c$ or $v_t/g$), so the terminal speeds "
        "are the speeds at its end; the two scales may differ by at most "
        f"{MAX_SCALE_RATIO:g}x, and at_time must fall inside the run."
    )
    quantities = (
        Quantity(
            "speed_linear",
            "m/s",
            "speed at at_time, linear drag",
            "relative",
            _tolerance("speed_linear"),
            _LINEAR_REASON,
        ),
        Quantity(
            "distance_linear",
            "m",
            "distance fallen at at_time, linear drag",
            "relative",
            _tolerance("distance_linear"),
            _LINEAR_REASON,
        ),
        Quantity(
            "speed_quadratic",
            "m/s",
            "speed at at_time, quadratic drag",
            "relative",
            _tolerance("speed_quadratic"),
            _QUADRATIC_REASON,
        ),
        Quantity(
            "distance_quadratic",
            "m",
            "distance fallen at at_time, quadratic drag",
            "relative",
            _tolerance("distance_quadratic"),
            _QUADRATIC_REASON,
        ),
        Quantity(
            "terminal_speed_linear",
            "m/s",
            "speed at the end of the run, linear drag",
            "relative",
            _terminal_tolerance("linear"),
            _TERMINAL_REASON,
        ),
        Quantity(
            "terminal_speed_quadratic",
            "m/s",
            "speed at the end of the run, quadratic drag",
            "relative",
            _terminal_tolerance("quadratic"),
            _TERMINAL_REASON,
        ),
    )
    convergence = Convergence("speed_quadratic", factors=(4.0, 2.0, 1.0, 0.5), expected_order=4.0)
    overlays = (
        Trail("linear", name="linear_path", role="ball", description="linear drag's fall"),
        Trail(
            "quadratic",
            name="quadratic_path",
            role="bob_secondary",
            description="quadratic drag's fall",
        ),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="both closed forms, x = v_t t - v_t τ (1 - e^(-t/τ)) and "
            "(v_t²/g) ln cosh(g t/v_t)",
        ),
        Vector(
            "linear_drag_per_mass",
            at="linear",
            kind="sensor",
            sensor="linear_acc",
            scale=lambda p: 0.5 / p.g,
            unit="m/s^2",
            description="what an accelerometer reads, the drag over the mass; g draws 0.5 m",
        ),
        Vector(
            "quadratic_drag_per_mass",
            at="quadratic",
            kind="sensor",
            sensor="quadratic_acc",
            scale=lambda p: 0.5 / p.g,
            unit="m/s^2",
            description="what an accelerometer reads, the drag over the mass; g draws 0.5 m",
        ),
    )
    #: the report's sweep: both speeds against the reading time, the approach to terminal
    report_sweep = ("at_time", 0.1, 5.0, 12)

    def check(self, p: FallParams) -> None:
        fast, slow = sorted((_linear_scale(p), _quadratic_scale(p)))
        if slow > MAX_SCALE_RATIO * fast:
            raise InputError(
                f"the time scales m/c = {_linear_scale(p):.3g} s and v_t/g = "
                f"{_quadratic_scale(p):.3g} s differ by more than {MAX_SCALE_RATIO:g}x: "
                "bring linear_drag and quadratic_drag closer (v_t = m g/c and sqrt(m g/k))"
            )
        if p.at_time > SCALES_RUN * slow:
            raise InputError(
                f"at_time = {p.at_time:g} s is after the run's end, {SCALES_RUN:g} time scales "
                f"= {SCALES_RUN * slow:.4g} s (both speeds are terminal long before); "
                "choose a smaller at_time"
            )

    def edit(self, spec: mujoco.MjSpec, p: FallParams) -> None:
        set_gravity(spec, p.g)
        set_mass(spec, "linear", p.mass)
        set_mass(spec, "quadratic", p.mass)

    def timestep(self, p: FallParams) -> float:
        fast = min(_linear_scale(p), _quadratic_scale(p))
        steps = 8 * math.ceil(STEPS_PER_SCALE * p.at_time / fast / 8)
        return p.at_time / steps

    def step_grid(self, p: FallParams) -> tuple[float, int]:
        # an --accuracy step keeps at_time on a sample, in a multiple of 8 steps, as the
        # default's does (the readings then need no interpolation between samples)
        return p.at_time, 8

    error_model_reason = (
        "the quadratic drag's error envelopes were measured, with ENVELOPE_MARGIN = 2 "
        "for the next order in g h/v_t, up to 4x the default step (the convergence "
        "ladder's coarsest rung); past it the speed's error outgrows them (1.1x its "
        "tolerance at 25x the default step, at_time = 5 s; 6.5x off the sample grid)"
    )

    def error_model_steps(self, p: FallParams) -> tuple[float, float]:
        return 0.0, 4 * self.timestep(p)

    def duration(self, p: FallParams) -> float:
        return SCALES_RUN * max(_linear_scale(p), _quadratic_scale(p))

    def initial_states(self, data: mujoco.MjData, p: FallParams) -> Iterator[None]:
        yield  # both at rest at the release

    def passive_force(self, model: mujoco.MjModel, data: mujoco.MjData, p: FallParams) -> None:
        add_linear_drag(data, range(0, 1), p.linear_drag)
        add_quadratic_drag(data, range(1, 2), p.quadratic_drag)

    def measure(self, trajectories: list[Trajectory], p: FallParams) -> dict[str, float]:
        traj = trajectories[0]
        result = {}
        for law in ("linear", "quadratic"):
            depth = -traj.sensor(f"{law}_pos")[:, 2]
            speed = -traj.sensor(f"{law}_vel")[:, 2]
            # framelinacc is a - g (the drag per mass): the downward acceleration is g - it
            acceleration = p.g - traj.sensor(f"{law}_acc")[:, 2]
            at = np.array([p.at_time])
            result[f"speed_{law}"] = float(hermite_at(traj.time, speed, acceleration, at)[0])
            result[f"distance_{law}"] = float(hermite_at(traj.time, depth, speed, at)[0])
            result[f"terminal_speed_{law}"] = float(speed[-1])
        return result

    def predict(self, p: FallParams) -> dict[str, float]:
        t = np.array([p.at_time])
        linear = (p.mass, p.linear_drag, p.g)
        quadratic = (p.mass, p.quadratic_drag, p.g)
        return {
            "speed_linear": float(theory.linear_speed(*linear, t)[0]),
            "distance_linear": float(theory.linear_distance(*linear, t)[0]),
            "speed_quadratic": float(theory.quadratic_speed(*quadratic, t)[0]),
            "distance_quadratic": float(theory.quadratic_distance(*quadratic, t)[0]),
            "terminal_speed_linear": theory.linear_terminal_speed(*linear),
            "terminal_speed_quadratic": theory.quadratic_terminal_speed(*quadratic),
        }

    def analytic_qpos(self, p: FallParams, t: np.ndarray) -> np.ndarray:
        """Both closed-form falls as the slides' qpos (downward is -z), (n, 2)."""
        return -np.column_stack(
            [
                theory.linear_distance(p.mass, p.linear_drag, p.g, t),
                theory.quadratic_distance(p.mass, p.quadratic_drag, p.g, t),
            ]
        )
