"""The cathode-ray tube: electrostatic deflection between the plates and the drift beyond.

Housner & Hudson 4.9-4.11. The gun has given the particle the speed v0 = sqrt(2 (q/m) V_a)
along the tube (the launch state); the field E = V_d/d between the plates, along y, with
fringes of width w = l/n about each edge (``analytic/cathode_ray_tube.py``), is added at
every RK4 stage through ``mjcb_passive``. Measured from the path: the deflection at the
plates' end (x = l), the angle of the path after the field, and the spot's displacement
on the screen (the crossing of x = l/2 + L on the cubic Hermite interpolant).

Why RK4 is exact here, to round-off. Nothing pushes along x, so x = x0 + v0 t exactly, and
the pull across is a known function of time, a(t) = (q/m) E S(x(t)): RK4 applied to
y'' = a(t) is Simpson's rule for the velocity and a rule exact on quadratics for the
position. Between the fringes a(t) is constant or 0 (a parabola, a straight line: exact);
inside a fringe it is a polynomial of degree 7 whose first three derivatives vanish at its
ends, so the h^4 terms of the composite rules (Euler-Maclaurin: the differences of a''
and a''' between the ends) vanish too, and what is left sits at the four jumps of a''''
at the fringes' ends. A jump that falls on a step boundary costs nothing at that order
(the step after it sees a plain quartic), so the lab starts the particle at the rising
fringe's start and steps w/(16 v0): every fringe end lies on the grid (w and l are whole
numbers of steps). Measured at the defaults: the slope and the spot off by 1e-15 and 2e-14
(round-off), against 1e-9 and 2e-9 with the step 3 % off the grid
(tests/test_cathode_ray_tube.py). Their tolerances are round-off bounds. The deflection
at the plates' end is read in the middle of the falling fringe, where the rules' error has
not cancelled yet: there it is C K w^2 (h v0/w)^6, K = V_d/(2 d V_a), with C = 0.0951
measured at 16 steps a fringe (0.0938 at 8; the same to 4 digits at n = 2 to 16 and over
V_a, V_d, q/m, l and d: the error depends only on S and on h v0/w), i.e. 7.1e-10
relative at the defaults.

The book's sharp-edged plates are the fringes' limit w -> 0: the exit deflection's gap to
the book's y1 = V_d l^2/(4 d V_a) is V_d w^2/(288 d V_a) (c = 1/144), shown as an
informational quantity and followed by the convergence study as n = l/w grows (order -2).
The slope and the spot on the screen do not depend on w at all: the field's integral and
centroid are the sharp plates'.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import cathode_ray_tube as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import hermite_at
from labs.engine.overlays import Ghost, Plot, Trail, Vector
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, FLOOR, SAFETY, roundoff_over_run

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: steps per fringe width: every fringe end on the step grid (w and l whole numbers of it)
STEPS_PER_FRINGE = 16
#: measured C in the exit deflection's error C K w^2 (h v0/w)^6 (module docstring): the
#: largest over 8 to 64 steps a fringe (0.0938 at 8, 0.0951 at 16 and finer)
EXIT_CONSTANT = 0.0951


@dataclass(frozen=True)
class CathodeRayParams:
    accelerating_voltage: float = param(
        1000.0,
        unit="V",
        min=10.0,
        max=1e5,
        description="accelerating voltage $V_a$ of the gun ($q V_a = m v_0^2/2$)",
        state=True,
    )
    plate_voltage: float = param(
        50.0, unit="V", min=0.1, max=1000.0, description="voltage V_d across the plates"
    )
    plate_length: float = param(
        0.02, unit="m", min=0.005, max=0.2, description="plate length l along the tube"
    )
    plate_gap: float = param(
        0.005, unit="m", min=0.001, max=0.05, description="gap d between the plates"
    )
    screen_distance: float = param(
        0.2,
        unit="m",
        min=0.01,
        max=1.0,
        description="screen distance L from the plates' centre",
        state=True,
    )
    fringe_ratio: float = param(
        4.0,
        unit="1",
        min=2.0,
        max=64.0,
        description="plate length over the fringe field's width, n = l/w (whole: the "
        "fringes' ends then fall on the step grid; the book's sharp plates are n -> infinity)",
        integer=True,
    )
    charge_to_mass: float = param(
        1.0,
        unit="C/kg",
        min=0.01,
        max=100.0,
        description="charge-to-mass ratio q/m (scaled: the deflection does not depend on it)",
    )


def _fringe(p: CathodeRayParams) -> float:
    return p.plate_length / p.fringe_ratio


def _speed(p: CathodeRayParams) -> float:
    return theory.launch_speed(p.charge_to_mass, p.accelerating_voltage)


def _start(p: CathodeRayParams) -> float:
    """The launch x: where the rising fringe starts, -w/2 (no field before it)."""
    return -_fringe(p) / 2


def _screen(p: CathodeRayParams) -> float:
    return p.plate_length / 2 + p.screen_distance


def _roundoff_tolerance(p: CathodeRayParams, dt: float) -> float:
    """Relative. RK4 is exact here on the grid the lab steps (module docstring): round-off
    is left, a few ulps a step over the run's steps; x SAFETY; plus the crossings' floor."""
    return SAFETY * roundoff_over_run(p, dt) + FLOOR


def _exit_tolerance(p: CathodeRayParams, dt: float) -> float:
    """Relative: C K w^2 (h v0/w)^6 over the exit deflection (module docstring); x SAFETY;
    plus the round-off bound."""
    fringe = _fringe(p)
    args = (p.plate_voltage, p.accelerating_voltage, p.plate_length, p.plate_gap)
    scale = p.plate_voltage / (2 * p.plate_gap * p.accelerating_voltage)
    error = EXIT_CONSTANT * scale * fringe**2 * (dt * _speed(p) / fringe) ** 6
    return SAFETY * error / theory.fringe_exit_deflection(*args, fringe) + _roundoff_tolerance(
        p, dt
    )


def _sharp_gap_tolerance(p: CathodeRayParams, dt: float) -> float:
    """Relative: the expected size of the gap, the fringes' c w^2 term over y1; x2."""
    args = (p.plate_voltage, p.accelerating_voltage, p.plate_length, p.plate_gap)
    sharp = theory.sharp_exit_deflection(*args)
    fringe = theory.fringe_exit_deflection(*args, _fringe(p))
    return 2 * abs(fringe - sharp) / sharp


_ROUNDOFF_REASON = (
    f"{BOUND} RK4 on $y'' = a(t)$ is Simpson's rule, exact on the plates' constant pull and "
    "the drift, and the fringes' $S(u)$ has $S' = S'' = S''' = 0$ at its ends, which lie on "
    "the step grid: no $h^4$ term is left; round-off, 4 ulps a step over the run's N steps; x5"
)


@register
class CathodeRayTube(System):
    name = "cathode_ray_tube"
    title = "Cathode-ray tube: deflection by the plates' field and the drift to the screen"
    section = "4.9"
    run_covers = "the electron's flight to the screen, where the deflection is read"
    tags = ("particles", "electric field", "applied force")
    model_file = "particles/cathode_ray_tube.xml"
    Params = CathodeRayParams
    named_elements = (
        "particle",
        "x",
        "y",
        "upper_plate",
        "lower_plate",
        "screen",
        "position",
        "velocity",
        "acceleration",
    )
    notes = (
        "The spot on the screen moves by $D = l L V_d/(2 d V_a)$: linear in the plate "
        "voltage (the report's sweep) and free of $q/m$, so the lab runs a scaled particle "
        "($q/m = 1$ C/kg, $v_0 = 44.7$ m/s: an electron's $1.76 \\times 10^{11}$ C/kg would "
        "accelerate at $1.8 \\times 10^{15}$ m/s², beyond MuJoCo's $10^{10}$ check on "
        "accelerations). The field rises and falls over a fringe of width $l/n$ about each "
        "plate edge ($n = 4$: 5 mm, about the gap), with the step "
        "$35 u^4 - 84 u^5 + 70 u^6 - 20 u^7$; the slope and the spot are the sharp plates' "
        "for any fringe (the field's integral and centroid are), the deflection at the "
        "plates' end is the book's $y_1 = V_d l^2/(4 d V_a)$ plus $V_d w^2/(288 d V_a)$ "
        "(informational; the convergence study follows it as n grows, order -2). The field "
        "is added by the mjcb_passive callback at every RK4 stage, on a step grid that "
        "holds the fringes' ends: RK4 is then exact to round-off. A plate voltage that "
        "would steer the particle into a plate is refused."
    )
    quantities = (
        Quantity(
            "screen_deflection",
            "m",
            "the spot's displacement on the screen, at x = l/2 + L",
            "relative",
            _roundoff_tolerance,
            _ROUNDOFF_REASON,
        ),
        Quantity(
            "exit_angle",
            "rad",
            "angle of the path after the field, $\\arctan(v_y/v_x)$ at the screen",
            "relative",
            _roundoff_tolerance,
            _ROUNDOFF_REASON,
        ),
        Quantity(
            "exit_deflection",
            "m",
            "deflection at the plates' end x = l (with the fringes)",
            "relative",
            _exit_tolerance,
            "read mid-fringe, where RK4's rules have not cancelled: $C K w^2 (h v_0/w)^6$, "
            "$K = V_d/(2 d V_a)$, C = 0.0951 measured (the same from n = 2 to 16 and over "
            "the voltages, q/m, l and d); x5",
        ),
        Quantity(
            "exit_deflection_sharp",
            "m",
            "the same deflection against the book's sharp-edged plates, $y_1 = V_d l^2/(4 d V_a)$",
            "relative",
            _sharp_gap_tolerance,
            "the fringes add $c w^2 V_d/(2 d V_a)$, $c = 1/144$, to the book's $y_1$: the "
            "gap to sharp plates, closing as $w^2$; x2",
            graded=False,
        ),
    )
    convergence = Convergence(
        "exit_deflection_sharp",
        factors=(0.5, 1.0, 2.0, 4.0),
        expected_order=-2.0,
        parameter="fringe_ratio",
    )
    overlays = (
        Trail("particle", name="path", role="ball", description="the path: a parabola, a line"),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the closed form with the fringes",
        ),
        Ghost(
            "sharp_ghost",
            qpos="sharp_qpos",
            role="bob_secondary",
            opacity=0.4,
            description="the book's sharp plates: the line from the plates' centre",
        ),
        Vector(
            "velocity",
            at="particle",
            kind="sensor",
            sensor="velocity",
            scale=lambda p: 0.02 / _speed(p),
            unit="m/s",
            description="the velocity; v0 draws 2 cm",
        ),
        Vector(
            "field_pull",
            at="particle",
            kind="sensor",
            sensor="acceleration",
            scale=lambda p: 0.004 / (p.charge_to_mass * p.plate_voltage / p.plate_gap),
            unit="m/s^2",
            description="the pull q E/m across the tube; the full field draws 4 mm",
        ),
    )
    view_plot = Plot("joint", ("y",), "deflection across the tube")
    #: the report's sweep: the spot against the plate voltage (a straight line)
    report_sweep = ("plate_voltage", 5.0, 100.0, 12)

    def check(self, p: CathodeRayParams) -> None:
        fringe = _fringe(p)
        if p.screen_distance <= (p.plate_length + fringe) / 2:
            raise InputError(
                f"screen_distance = {p.screen_distance:g} m must exceed half the plate "
                f"length and half the fringe, {(p.plate_length + fringe) / 2:g} m: the screen "
                "would stand in the field; raise screen_distance or shorten plate_length"
            )
        args = (p.plate_voltage, p.accelerating_voltage, p.plate_length, p.plate_gap)
        exit_y = theory.fringe_exit_deflection(*args, fringe)
        if exit_y >= p.plate_gap / 2:
            raise InputError(
                f"plate_voltage = {p.plate_voltage:g} V would steer the particle into a plate "
                f"(deflection {exit_y:.3g} m at the plates' end, half the gap is "
                f"{p.plate_gap / 2:g} m); lower plate_voltage or plate_length, or raise "
                "accelerating_voltage or plate_gap"
            )

    def edit(self, spec: mujoco.MjSpec, p: CathodeRayParams) -> None:
        half = p.plate_length / 2
        for name, side in (("upper_plate", 1), ("lower_plate", -1)):
            plate = spec.geom(name)
            thickness = plate.size[1]
            plate.size = [half, thickness, plate.size[2]]
            plate.pos = [half, side * (p.plate_gap / 2 + thickness), 0.0]
        screen = spec.geom("screen")
        screen.pos = [_screen(p) + screen.size[0], 0.0, 0.0]

    def convergence_at(self, p: CathodeRayParams) -> Convergence:
        """Rungs at whole ratios m, 2m, 4m, 8m, m = max(2, floor(n/2)) (2 to 16 at the
        default 4): half of a seeded 7 is 3.5, whose fringes' ends fall off the step grid
        (the ratio must be whole)."""
        m = max(2, int(p.fringe_ratio) // 2)
        factors = tuple(k * m / p.fringe_ratio for k in (1, 2, 4, 8))
        return dataclasses.replace(self.convergence, factors=factors)

    def timestep(self, p: CathodeRayParams) -> float:
        return _fringe(p) / (STEPS_PER_FRINGE * _speed(p))

    def duration(self, p: CathodeRayParams) -> float:
        # past the screen by a few steps, so that its crossing is bracketed
        return (_screen(p) - _start(p)) / _speed(p) + 3 * self.timestep(p)

    def initial_states(self, data: mujoco.MjData, p: CathodeRayParams) -> Iterator[None]:
        data.joint("x").qpos = _start(p)
        data.joint("x").qvel = _speed(p)
        yield

    def passive_force(
        self, model: mujoco.MjModel, data: mujoco.MjData, p: CathodeRayParams
    ) -> None:
        x = float(data.qpos[0])
        fringe = _fringe(p)
        # the field's profile: the step S rising about x = 0, falling about x = l
        profile = _step((x + fringe / 2) / fringe) - _step(
            (x - p.plate_length + fringe / 2) / fringe
        )
        if profile:
            pull = p.charge_to_mass * p.plate_voltage / p.plate_gap
            data.qfrc_passive[1] += float(model.body_mass[1]) * pull * profile

    def measure(self, trajectories: list[Trajectory], p: CathodeRayParams) -> dict[str, float]:
        traj = trajectories[0]
        position, velocity = traj.sensor("position"), traj.sensor("velocity")
        t, x, y = traj.time, position[:, 0], position[:, 1]
        between = (x >= 0) & (x <= p.plate_length)
        if np.any(np.abs(y[between]) >= p.plate_gap / 2):
            raise ValueError("the particle struck a plate")
        ends = measure.crossings(t, x, velocity[:, 0], level=p.plate_length, direction=1)
        arrivals = measure.crossings(t, x, velocity[:, 0], level=_screen(p), direction=1)
        if ends.size == 0 or arrivals.size == 0:
            raise ValueError("the particle did not reach the plates' end and the screen")
        at = np.array([ends[0], arrivals[0]])
        exit_y, spot = hermite_at(t, y, velocity[:, 1], at)
        vx, vy = (
            hermite_at(t, velocity[:, 0], traj.sensor("acceleration")[:, 0], at[1:])[0],
            (hermite_at(t, velocity[:, 1], traj.sensor("acceleration")[:, 1], at[1:])[0]),
        )
        return {
            "screen_deflection": float(spot),
            "exit_angle": float(math.atan2(vy, vx)),
            "exit_deflection": float(exit_y),
            "exit_deflection_sharp": float(exit_y),
        }

    def predict(self, p: CathodeRayParams) -> dict[str, float]:
        args = (p.plate_voltage, p.accelerating_voltage, p.plate_length, p.plate_gap)
        return {
            "screen_deflection": theory.screen_deflection(*args, p.screen_distance),
            "exit_angle": math.atan(theory.exit_slope(*args)),
            "exit_deflection": theory.fringe_exit_deflection(*args, _fringe(p)),
            "exit_deflection_sharp": theory.sharp_exit_deflection(*args),
        }

    def analytic_qpos(self, p: CathodeRayParams, t: np.ndarray) -> np.ndarray:
        """The closed form with the fringes as the slides' qpos (x, y), (n, 2)."""
        x = theory.launch_speed(p.charge_to_mass, p.accelerating_voltage) * np.asarray(t) + _start(
            p
        )
        args = (p.plate_voltage, p.accelerating_voltage, p.plate_length, p.plate_gap)
        return np.column_stack([x, theory.deflection_along(x, *args, _fringe(p))])

    def sharp_qpos(self, p: CathodeRayParams, t: np.ndarray) -> np.ndarray:
        """The book's sharp-plate path as (x, y) qpos, (n, 2)."""
        x = theory.launch_speed(p.charge_to_mass, p.accelerating_voltage) * np.asarray(t) + _start(
            p
        )
        args = (p.plate_voltage, p.accelerating_voltage, p.plate_length, p.plate_gap)
        return np.column_stack([x, theory.sharp_deflection_along(x, *args)])


def _step(u: float) -> float:
    """The fringe's step 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7, 0 below u = 0 and 1 above 1."""
    if u <= 0.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    return u**4 * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u)))
