"""The rocket: dv = u ln(m0/m1), free of gravity and under g.

Housner & Hudson 4.7-4.8. Two rockets of launch mass m0 burn at mu kg/s with exhaust speed
u until the mass ratio m0/m1 is spent, one free of gravity, one under g, side by side.
Measured from the runs: the free rocket's burnout speed (the rocket equation) and distance,
and the other's burnout speed, height and apex after its coast.

How the mass changes. A compiled MuJoCo body's mass is a constant of the model: MuJoCo
4.1 builds the mass matrix from what the compiler derived, so writing ``model.body_mass``
after compiling, from the ``mjcb_passive`` callback during the run or between two
``mj_forward`` calls, changes nothing (measured: the mass matrix stayed 1000 kg with
body_mass set to 500, and the burnout speed came out as a constant-mass body's, 1500 m/s
against u ln r = 2773 m/s), and recompiling through
MjSpec between steps would hold the mass constant over each step (a first-order error)
at the cost of a compile a step (tests/test_rocket.py measures both). So the body keeps
the launch mass m0 and the callback applies, at every RK4 stage, the force that makes it
accelerate as the rocket of mass m(t) = m0 - mu t does: m0 u mu/m(t) (and -m0 g on the
rocket under gravity). That is the variable-mass equation m v' = u mu - m g of 4.7
integrated by MuJoCo, with the mass entering through m(t), not through the model.

The burnout state is read from the coast: the first sample after t_b lies on the exact
coast (below), and the coast's own motion carries it back to t_b.

Tolerances. The pull a(t) = u mu/m(t) is a known function of time, so RK4 on v' = a(t) is
Simpson's rule, off by h^5 a''''/2880 a step: summed (Euler-Maclaurin), the burnout speed
by (h^4/2880)(a'''(t_b) - a'''(0)) = h^4 u mu^4 (m1^-4 - m0^-4)/480, the height by
-(h^4/2880)(3 (a''(t_b) - a''(0)) + t_b a'''(0)) (the position rule's -h^5 a'''/720 a step,
and the speed's error carried), the apex by the height's plus v_b/g times the speed's;
x SAFETY. The thrust stops at the burnout with a jump: the step is t_b over a multiple of 8,
so the jump is on the grid, where RK4 samples it twice (the last step's end, the next
step's start, weight 1/6 each); the callback gives both the jump's mean, a(t_b)/2, with
which the two steps integrate the jump exactly (their errors +-a h/12 cancel in the speed
and in the height). Without it the burnout speed is off by a(t_b) h/6 (tests).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import rocket as theory
from labs.engine.errors import InputError
from labs.engine.extrema import extrema
from labs.engine.overlays import Ghost, Plot, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the burn in steps is a multiple of this (the convergence ladder's steps stay whole)
STEP_MULTIPLE = 8
#: the accuracy the default step meets on the burnout speed (relative, with SAFETY)
ACCURACY = 1e-8
#: the least liftoff thrust over weight accepted
MIN_THRUST_RATIO = 1.1
#: the most steps a run may take: the coast runs at the burn's step (a long coast after a
#: short burn, e.g. u = 5000 m/s with g = 0.5, would take 177 000 steps, 27 s)
MAX_STEPS = 20000


def _burn_step(p: RocketParams, safety: float, accuracy: float) -> float:
    """The burn in a multiple of 8 steps, N of them enough that ``safety`` x the speed's
    estimated error $((r - 1)/N)^4 \\ln r/480$ relative per u meets ``accuracy``."""
    m0, m1 = _masses(p)
    per_step = (m0 - m1) / m1  # mu t_b/m1: the burn's steps scale as this
    steps = per_step * (safety / (480 * math.log(p.mass_ratio) * accuracy)) ** 0.25
    multiple = max(1, math.ceil(steps / STEP_MULTIPLE))
    return _burnout(p) / (STEP_MULTIPLE * multiple)


@dataclass(frozen=True)
class RocketParams:
    exhaust_speed: float = param(
        2000.0, unit="m/s", min=100.0, max=5000.0, description="exhaust speed u, relative"
    )
    burn_rate: float = param(
        10.0,
        unit="kg/s",
        min=0.1,
        max=1000.0,
        description="burn rate $\\mu$ (mass expelled a second)",
    )
    launch_mass: float = param(1000.0, unit="kg", min=1.0, max=1e5, description="launch mass $m_0$")
    mass_ratio: float = param(
        4.0, unit="1", min=1.1, max=20.0, description="mass ratio $m_0/m_1$ at burnout"
    )
    g: float = param(9.81, unit="m/s^2", min=0.5, max=30.0, description="gravity g (second rocket)")


def _burnout(p: RocketParams) -> float:
    """t_b = (m0 - m1)/mu (s): when the propellant is spent, the burn's schedule."""
    return p.launch_mass * (1 - 1 / p.mass_ratio) / p.burn_rate


def _masses(p: RocketParams) -> tuple[float, float]:
    return p.launch_mass, p.launch_mass / p.mass_ratio


def _burn_errors(p: RocketParams, dt: float) -> tuple[float, float]:
    """(speed, height) errors at burnout, (h^4/2880)(a'''(t_b) - a'''(0)) and
    -(h^4/2880)(3 (a''(t_b) - a''(0)) + t_b a'''(0)), a = u mu/m (module docstring)."""
    m0, m1 = _masses(p)
    u, mu = p.exhaust_speed, p.burn_rate
    second = 2 * u * mu**3 * (m1**-3 - m0**-3)
    third_0, third_b = 6 * u * mu**4 / m0**4, 6 * u * mu**4 / m1**4
    speed = dt**4 / 2880 * (third_b - third_0)
    height = -(dt**4) / 2880 * (3 * second + _burnout(p) * third_0)
    return speed, height


def _args(p: RocketParams) -> tuple[float, float, float, float]:
    return (p.exhaust_speed, p.burn_rate, p.launch_mass, p.mass_ratio)


def _speed_tolerance(p: RocketParams, dt: float) -> float:
    return (
        SAFETY * abs(_burn_errors(p, dt)[0]) / theory.rocket_equation(p.exhaust_speed, p.mass_ratio)
        + FLOOR
    )


def _free_distance_tolerance(p: RocketParams, dt: float) -> float:
    return SAFETY * abs(_burn_errors(p, dt)[1]) / theory.burnout_height(*_args(p), 0.0) + FLOOR


def _gravity_speed_tolerance(p: RocketParams, dt: float) -> float:
    return SAFETY * abs(_burn_errors(p, dt)[0]) / theory.burnout_speed(*_args(p), p.g) + FLOOR


def _gravity_height_tolerance(p: RocketParams, dt: float) -> float:
    return SAFETY * abs(_burn_errors(p, dt)[1]) / theory.burnout_height(*_args(p), p.g) + FLOOR


def _apex_tolerance(p: RocketParams, dt: float) -> float:
    speed, height = _burn_errors(p, dt)
    v_b = theory.burnout_speed(*_args(p), p.g)
    return SAFETY * abs(height + v_b * speed / p.g) / theory.apex(*_args(p), p.g) + FLOOR


_REASON = (
    "RK4 on $v' = u \\mu/m(t)$ is Simpson's rule: summed, $(h^4/2880)(a'''(t_b) - a'''(0))$ "
    "in the speed and $-(h^4/2880)(3 \\Delta a'' + t_b a'''(0))$ in the height, "
    "$a = u \\mu/m$; the burnout's jump on the grid at its mean, exact; x5"
)


@register
class Rocket(System):
    name = "rocket"
    title = "Rocket: dv = u ln(m0/m1), free of gravity and under g"
    section = "4.7"
    run_covers = "the burn and the coast to the apex, where the height is read"
    tags = ("particles", "variable mass", "applied force")
    model_file = "particles/rocket.xml"
    Params = RocketParams
    named_elements = (
        "free_rocket",
        "rocket",
        "free_z",
        "z",
        "free_position",
        "free_velocity",
        "position",
        "velocity",
    )
    notes = (
        "Free of gravity the burnout speed is the rocket equation $u \\ln(m_0/m_1)$ (2773 "
        "m/s at the defaults) whatever the burn rate; under $g$ the burn loses $g t_b$ of "
        "it (736 m/s "
        "over the 75 s burn), so a faster burn climbs higher. A compiled MuJoCo body's mass "
        "is a constant: the bodies keep the launch mass $m_0$ and the mjcb_passive callback "
        "applies $m_0 u \\mu/m(t)$ at every RK4 stage, the force that accelerates them as "
        "the rocket of mass $m(t) = m_0 - \\mu t$ (writing model.body_mass during the run changes "
        "nothing; recompiling each step through MjSpec is first order and costs a compile "
        "a step). The burnout falls on the step grid, where the callback gives the thrust's "
        f"jump its mean. A liftoff thrust below {MIN_THRUST_RATIO:g} weights is refused."
    )
    quantities = (
        Quantity(
            "free_burnout_speed",
            "m/s",
            "speed of the rocket free of gravity at burnout",
            "relative",
            _speed_tolerance,
            _REASON,
        ),
        Quantity(
            "free_burnout_distance",
            "m",
            "distance it has gone at burnout",
            "relative",
            _free_distance_tolerance,
            _REASON,
        ),
        Quantity(
            "burnout_speed",
            "m/s",
            "speed of the rocket under g at burnout",
            "relative",
            _gravity_speed_tolerance,
            _REASON,
        ),
        Quantity(
            "burnout_height",
            "m",
            "its height at burnout",
            "relative",
            _gravity_height_tolerance,
            _REASON,
        ),
        Quantity(
            "apex_height",
            "m",
            "the top of its coast after burnout",
            "relative",
            _apex_tolerance,
            _REASON,
        ),
    )
    convergence = Convergence(
        "free_burnout_speed", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0
    )
    overlays = (
        Trail("free_rocket", name="free_path", role="body", description="free of gravity"),
        Trail("rocket", name="path", role="ball", description="under gravity"),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the closed forms z(t), burn and coast",
        ),
        Vector(
            "free_velocity",
            at="free_rocket",
            kind="sensor",
            sensor="free_velocity",
            scale=lambda p: (
                0.1
                * theory.burnout_height(*_args(p), 0.0)
                / theory.rocket_equation(p.exhaust_speed, p.mass_ratio)
            ),
            unit="m/s",
            description="the free rocket's velocity; u ln r draws a tenth of its burn distance",
        ),
        Vector(
            "velocity",
            at="rocket",
            kind="sensor",
            sensor="velocity",
            scale=lambda p: (
                0.1
                * theory.burnout_height(*_args(p), 0.0)
                / theory.rocket_equation(p.exhaust_speed, p.mass_ratio)
            ),
            unit="m/s",
            description="the velocity under gravity, to the same scale",
        ),
    )
    view_plot = Plot("speed", ("free_rocket", "rocket"), "speeds of the two rockets")
    #: the report's sweep: the burnout speeds against the mass ratio (u ln r)
    report_sweep = ("mass_ratio", 1.5, 20.0, 12)
    accuracy = ACCURACY / SAFETY  # the default step meets SAFETY x its estimate <= ACCURACY

    def check(self, p: RocketParams) -> None:
        thrust_ratio = p.exhaust_speed * p.burn_rate / (p.launch_mass * p.g)
        if thrust_ratio < MIN_THRUST_RATIO:
            raise InputError(
                f"exhaust_speed * burn_rate / (launch_mass * g) = {thrust_ratio:.3g}: the "
                f"liftoff thrust must be at least {MIN_THRUST_RATIO:g} times the weight, or "
                "the rocket under g sits on the pad; raise exhaust_speed or burn_rate, or "
                "lower launch_mass or g"
            )

        steps = self.duration(p) / self.timestep(p)
        if steps > MAX_STEPS:
            raise InputError(
                f"the coast to the apex would take {steps:.0f} steps of the burn's step, more "
                f"than {MAX_STEPS}: it lasts {self.duration(p) / _burnout(p):.0f} burn times; "
                "raise g or burn_rate's share of the climb (a slower burn, a lower "
                "exhaust_speed or mass_ratio)"
            )

    def edit(self, spec: mujoco.MjSpec, p: RocketParams) -> None:
        for body in ("free_rocket", "rocket"):
            spec.body(body).mass = p.launch_mass

    def timestep(self, p: RocketParams) -> float:
        # the burn in a multiple of 8 steps, enough that SAFETY x the speed's error meets
        # ACCURACY: (h^4/480) u mu^4 m1^-4 ~ ((r - 1)/N)^4/480 relative per u
        return _burn_step(p, SAFETY, ACCURACY)

    def timestep_for(self, p: RocketParams, accuracy: float | None) -> float:
        """The step whose estimated speed error $((r - 1)/N)^4 \\ln r / 480$ meets
        ``accuracy``, the burn still in a multiple of 8 steps (burnout on a sample: the
        readings there need it; a step from the engine's $h^4$ scaling alone would put
        burnout between samples, an O(h) error)."""
        if accuracy is None:
            return self.timestep(p)
        return _burn_step(p, 1.0, accuracy)

    def duration(self, p: RocketParams) -> float:
        return self.duration_for(p, self.timestep(p))

    def duration_for(self, p: RocketParams, dt: float) -> float:
        # past the apex by a few of the run's steps
        coast = theory.burnout_speed(*_args(p), p.g) / p.g
        return _burnout(p) + coast + 6 * dt

    def initial_states(self, data: mujoco.MjData, p: RocketParams) -> Iterator[None]:
        yield

    def passive_force(self, model: mujoco.MjModel, data: mujoco.MjData, p: RocketParams) -> None:
        t = float(data.time)
        burnout = _burnout(p)
        mass = float(model.body_mass[1])
        if t < burnout - float(model.opt.timestep) / 4:
            pull = p.exhaust_speed * p.burn_rate / (p.launch_mass - p.burn_rate * t)
        elif t <= burnout + float(model.opt.timestep) / 4:
            # the burnout, on the grid: the jump's mean (module docstring)
            pull = 0.5 * p.exhaust_speed * p.burn_rate / (p.launch_mass - p.burn_rate * burnout)
        else:
            pull = 0.0
        force = data.qfrc_passive
        force[0] += mass * pull
        force[1] += mass * (pull - p.g)

    def measure(self, trajectories: list[Trajectory], p: RocketParams) -> dict[str, float]:
        traj = trajectories[0]
        t = traj.time
        free_z, free_v = traj.sensor("free_position")[:, 2], traj.sensor("free_velocity")[:, 2]
        z, v = traj.sensor("position")[:, 2], traj.sensor("velocity")[:, 2]
        # The burnout falls on a sample, but the step after it still carries the thrust
        # jump's second half (module docstring): the samples from the next one on lie on
        # the exact coast, so the burnout state is read there and carried back to t_b by
        # the coast's own motion (straight; under g, the parabola).
        burnout = _burnout(p)
        after = np.nonzero(t > burnout + 0.5 * (t[1] - t[0]))[0]
        if after.size == 0:
            raise ValueError("the run ends before the burnout")
        j = int(after[0])
        back = float(t[j] - burnout)
        v_b = float(v[j]) + p.g * back
        _, tops = extrema(t, z, kind="max")
        if tops.size == 0:
            raise ValueError("the rocket under g did not reach its apex inside the run")
        return {
            "free_burnout_speed": float(free_v[j]),
            "free_burnout_distance": float(free_z[j] - free_v[j] * back),
            "burnout_speed": v_b,
            "burnout_height": float(z[j] - v_b * back + p.g * back**2 / 2),
            "apex_height": float(tops[0]),
        }

    def predict(self, p: RocketParams) -> dict[str, float]:
        return {
            "free_burnout_speed": theory.rocket_equation(p.exhaust_speed, p.mass_ratio),
            "free_burnout_distance": theory.burnout_height(*_args(p), 0.0),
            "burnout_speed": theory.burnout_speed(*_args(p), p.g),
            "burnout_height": theory.burnout_height(*_args(p), p.g),
            "apex_height": theory.apex(*_args(p), p.g),
        }

    def analytic_qpos(self, p: RocketParams, t: np.ndarray) -> np.ndarray:
        """The two closed-form heights as the slides' qpos, (n, 2)."""
        free = theory.trajectory(*_args(p), 0.0, t)
        return np.column_stack([free, theory.trajectory(*_args(p), p.g, t)])
