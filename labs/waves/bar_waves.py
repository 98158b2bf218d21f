"""Longitudinal waves in a lumped elastic bar: wave speed and natural frequencies.

Housner & Hudson 8.1-8.2. A bar clamped at x = 0 and free at x = L is lumped into N
segments: node i (x_i = i L/N, i = 1..N) is a body on a slide joint u_i carrying the
segment mass m = rho A L/N (the free end's node m/2), and each segment is a spring of
stiffness k = E A N/L (the clamp's is node 1's joint spring, the others fixed tendons of
length u_i - u_(i-1)). MuJoCo's mass matrix is then diagonal and each step costs O(N).

Two cases from rest:

* the pulse: a Gaussian bump of displacement (width sigma) centred at 0.3 L splits into
  two halves running at +-c; the right-running half's peak passes the stations near 0.5 L
  and 0.8 L, and the wave speed is the stations' distance (the model's own node
  positions) over the time between the two peaks (quartic-refined maxima of the stations'
  displacements). The lumped bar is dispersive (its phase speed is c sin(kappa dx/2)/
  (kappa dx/2)), so the peak runs slow by dx^2/(8 sigma^2) (analytic.bar_waves.
  pulse_peak_speed_gap): 5e-3 at the defaults (dx/sigma = 0.2);
* the modes: the three lowest mode shapes sin((2n - 1) pi x_i/(2L)) added with equal
  amplitude (they are the lumped bar's own eigenvectors exactly, sampled at the nodes); a
  three-sinusoid least-squares fit of the free end's and the middle node's displacement
  gives the three frequencies, against the chain's 2 sqrt(k/m) sin((2n - 1) pi/(4N))
  (graded) and the continuum's (2n - 1) pi c/(2L) (the lumping's gap,
  1 - sin(phi)/phi ~ phi^2/6 with phi = (2n - 1) pi/(4N), shown; its order in N is the
  convergence study's).

The step: the chain's highest frequency is below 2 sqrt(k/m) and RK4 is stable only for
w h < 2.83, so the step is h = 1/sqrt(k/m) = dx/c (a Courant number of 1: w h < 2 on every
mode). The lowest modes then sit far inside RK4's accurate range: (w_n h)^4/120 with
w_n h = 2 sin((2n - 1) pi/(4N)).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import bar_waves as theory
from labs.engine import measure
from labs.engine.errors import InputError
from labs.engine.extrema import extrema
from labs.engine.overlays import Plot, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import FLOOR, SAFETY, rk4_phase_error

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the bar's cross-section (m^2); it cancels from every result (models/waves/README.md)
AREA = 1e-4
#: the pulse's centre and the two stations, as fractions of the length
PULSE_CENTRE = 0.3
NEAR_STATION = 0.5
FAR_STATION = 0.8
#: the fewest nodes per pulse width: at sigma/dx = 2.5 the peak's leading-order slowdown
#: dx^2/(8 sigma^2) is 2 %; measured at N = 50..400 and sigma = 0.03..0.06 L, the
#: slowdown is 0.88 to 1.02 times it (0.88-0.9 at the coarsest, 2.5-3.3 nodes a width)
MIN_NODES_PER_WIDTH = 2.5
#: the wave speed's tolerance over the leading-order slowdown: the measured 0.88-1.02 of
#: it, with room for the next order, (dx/sigma)^4, at the coarsest pulses
DISPERSION_FACTOR = 2.0
#: periods of the fundamental in the run: the three modes (frequencies 1 : 3 : 5) are
#: separated by 2 w_1, 4 times the spectrum's resolution 2 pi/T over two periods, which
#: the least-squares fit refines to RK4's own error (the fit is exact on a noise-free sum
#: of sinusoids); the pulse needs 0.5 L/c of them
PERIODS = 2
MODES = 3
#: the modes' amplitude relative to the length (the bar is linear: it sets the scale only)
MODE_AMPLITUDE = 0.01


@dataclass(frozen=True)
class BarWavesParams:
    length: float = param(1.0, unit="m", min=0.1, max=10.0, description="bar length L")
    youngs_modulus: float = param(
        2.0e11, unit="Pa", min=1e6, max=5e11, description="Young's modulus E (steel: 2e11)"
    )
    density: float = param(
        7800.0, unit="kg/m^3", min=500.0, max=25000.0, description="density $\\rho$ (steel: 7800)"
    )
    lumps: float = param(
        100,
        unit="1",
        min=50,
        max=400,
        description="segments N the bar is lumped into (N nodes move; the clamp is fixed)",
        integer=True,
    )
    pulse_width: float = param(
        0.05,
        unit="1",
        min=0.03,
        max=0.06,
        description="the pulse's Gaussian width $\\sigma$ over the length $L$",
        state=True,
    )
    pulse_amplitude: float = param(
        0.02,
        unit="1",
        min=1e-6,
        max=0.05,
        description="the pulse's peak displacement over L (a linear bar: the picture's scale)",
        state=True,
    )


def _nodes(p: BarWavesParams) -> int:
    return int(p.lumps)


def _spacing(p: BarWavesParams) -> float:
    return p.length / p.lumps


def station_node(p: BarWavesParams, fraction: float) -> int:
    """The node nearest ``fraction`` of the length (1..N)."""
    return max(1, min(_nodes(p), round(fraction * p.lumps)))


def _rates(p: BarWavesParams) -> tuple[float, float]:
    """(sqrt(k/m), the pulse's rate c/sigma) in 1/s."""
    c = theory.wave_speed(p.youngs_modulus, p.density)
    return c / _spacing(p), c / (p.pulse_width * p.length)


def _chain_frequencies(p: BarWavesParams) -> np.ndarray:
    n = _nodes(p)
    k = theory.lump_stiffness(p.youngs_modulus, AREA, p.length, n)
    m = theory.lump_mass(p.density, AREA, p.length, n)
    return theory.clamped_free_chain_frequencies(k, m, n, MODES)


def _frequency_tolerance(mode: int):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: BarWavesParams, dt: float) -> float:
        return SAFETY * rk4_phase_error(float(_chain_frequencies(p)[mode - 1]), dt) + FLOOR

    return tolerance


_FREQUENCY_REASON = (
    "RK4's phase error $(\\omega_n h)^4/120$ (the fit holds the model's own eigenvectors, "
    "so the frequency carries RK4's error alone), x5, plus the fit's floor $10^{-10}$"
)


def _continuum_gap(mode: int):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: BarWavesParams, dt: float) -> float:
        phi = (2 * mode - 1) * math.pi / (4 * p.lumps)
        return phi**2 / 6 + _frequency_tolerance(mode)(p, dt)

    return tolerance


_CONTINUUM_REASON = (
    "the lumping's gap $1 - \\sin\\phi/\\phi < \\phi^2/6$, $\\phi = (2n - 1)\\pi/(4N)$: "
    "it falls as $1/N^2$ (the convergence study); plus RK4's share, as the graded frequency's"
)


def wave_speed_tolerance(p: BarWavesParams, dt: float) -> float:
    """The pulse's peak runs slow by dx^2/(8 sigma^2) (the chain's dispersion, to leading
    order), x DISPERSION_FACTOR for the next order; RK4's phase error at the pulse's rate
    c/sigma (x SAFETY) and the peaks' quartic refinement (O(h^5), far below) add a few
    1e-7."""
    _, pulse_rate = _rates(p)
    gap = theory.pulse_peak_speed_gap(_spacing(p), p.pulse_width * p.length)
    return DISPERSION_FACTOR * gap + SAFETY * rk4_phase_error(pulse_rate, dt) + FLOOR


_SPEED_REASON = (
    "the lumped bar's dispersion slows a Gaussian pulse's peak by $\\Delta x^2/(8\\sigma^2)$ "
    "(to leading order; $5 \\times 10^{-3}$ at the defaults; measured 0.88 to 1.02 of it), "
    "x2, plus RK4's $(c h/\\sigma)^4/120$, x5"
)


@register
class BarWaves(System):
    name = "bar_waves"
    title = "Longitudinal waves in a lumped elastic bar: wave speed, natural frequencies"
    section = "8.1-8.2"
    tags = ("continuum", "waves", "modes", "lumped model")
    model_file = "waves/bar_waves.xml"
    Params = BarWavesParams
    named_elements = ("clamp", "node_1", "u_1", "station_near", "station_far", "tip", "near", "far")
    notes = (
        "A steel bar ($c = \\sqrt{E/\\rho} = 5064$ m/s) clamped at $x = 0$ and free at "
        "$x = L$, lumped into $N$ segments: $N$ nodes on slide joints (the free end's with "
        "half a segment's mass) joined by springs $E A N/L$. Case 1, the pulse: a Gaussian "
        "bump released from rest splits into two halves at $\\pm c$; the wave speed is the "
        "distance "
        "between two stations ($0.5 L$ and $0.8 L$) over the time between the right half's "
        "peaks there. The lumped bar is dispersive: the peak runs slow by "
        "$\\Delta x^2/(8 \\sigma^2)$, "
        "which the tolerance carries (the continuum has no such gap). Case 2, the modes: "
        "the three lowest clamped-free shapes, the lumped bar's own eigenvectors; their "
        "frequencies against the chain's $2 \\sqrt{k/m} \\sin((2n - 1) \\pi/(4N))$ (graded) "
        "and the continuum's $(2n - 1) \\pi c/(2L)$ (the lumping's gap, about $\\phi^2/6$, "
        "shown); the convergence study doubles $N$ and measures that gap's order, -2. The "
        "step is $\\Delta x/c$ (RK4 is stable only below $\\omega h = 2.83$ on the chain's "
        "fastest mode, $2 \\sqrt{k/m}$)."
    )
    quantities = (
        Quantity(
            "wave_speed",
            "m/s",
            "the pulse's speed between the stations, $c = \\sqrt{E/\\rho}$",
            "relative",
            wave_speed_tolerance,
            _SPEED_REASON,
        ),
        *(
            Quantity(
                f"omega_{n}",
                "rad/s",
                f"natural frequency {n} of the lumped bar, "
                f"$2 \\sqrt{{k/m}} \\sin({2 * n - 1} \\pi/(4N))$",
                "relative",
                _frequency_tolerance(n),
                _FREQUENCY_REASON,
            )
            for n in range(1, MODES + 1)
        ),
        Quantity(
            "omega_1_continuum",
            "rad/s",
            "the lumped bar's fundamental against the continuous bar's $\\pi c/(2L)$",
            "relative",
            _continuum_gap(1),
            _CONTINUUM_REASON,
            graded=False,
        ),
        Quantity(
            "omega_3_continuum",
            "rad/s",
            "the lumped bar's third frequency against the continuous bar's $5 \\pi c/(2L)$",
            "relative",
            _continuum_gap(3),
            _CONTINUUM_REASON,
            graded=False,
        ),
    )
    #: the lumping's gap to the continuum against the number of segments: order -2
    convergence = Convergence(
        "omega_1_continuum",
        factors=(0.5, 1.0, 2.0),
        expected_order=-2.0,
        parameter="lumps",
    )
    overlays = (
        Trail("station_near", name="near_station", role="marker", description="station 0.5 L"),
        Trail("station_far", name="far_station", role="bob", description="station 0.8 L"),
        Trail("tip", name="free_end", role="ball", description="the free end's travel"),
    )
    view_plot = Plot("time_history", ("u at 0.8 L",), "displacement at the far station")
    #: the report's sweep: the frequencies' gap to the continuum against N
    report_sweep = ("lumps", 50, 200, 4)

    def check(self, p: BarWavesParams) -> None:
        per_width = p.pulse_width * p.length / _spacing(p)
        if per_width < MIN_NODES_PER_WIDTH * (1 - 1e-12):
            raise InputError(
                f"pulse_width {p.pulse_width:g} L spans {per_width:.3g} segments of the "
                f"{p.lumps:g}-segment bar; at least {MIN_NODES_PER_WIDTH:g} are needed "
                "(the lumped bar's dispersion grows as (dx/sigma)^2): raise lumps or "
                "pulse_width"
            )

    def edit(self, spec: mujoco.MjSpec, p: BarWavesParams) -> None:
        import mujoco

        n = _nodes(p)
        dx = _spacing(p)
        k = theory.lump_stiffness(p.youngs_modulus, AREA, p.length, n)
        m = theory.lump_mass(p.density, AREA, p.length, n)
        plate = [0.15 * dx, 0.03, 0.03]
        sites = {
            station_node(p, NEAR_STATION): "station_near",
            station_node(p, FAR_STATION): "station_far",
        }
        for i in range(1, n + 1):
            body = spec.worldbody.add_body(name=f"node_{i}", pos=[i * dx, 0.0, 0.0])
            body.add_joint(
                name=f"u_{i}",
                type=mujoco.mjtJoint.mjJNT_SLIDE,
                axis=[1.0, 0.0, 0.0],
                stiffness=[k if i == 1 else 0.0, 0.0, 0.0],
            )
            body.mass = m / 2 if i == n else m
            body.inertia = [1e-9, 1e-9, 1e-9]
            body.explicitinertial = True
            body.add_geom(
                name=f"plate_{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=plate,
                material="body" if i % 2 else "body_secondary",
                contype=0,
                conaffinity=0,
                mass=0,
            )
            if i in sites:
                body.add_site(name=sites[i], pos=[0.0, 0.0, 0.04])
            if i == n:
                body.add_site(name="tip", pos=[0.0, 0.0, 0.04])
            if i > 1:
                tendon = spec.add_tendon(name=f"spring_{i}", stiffness=[k, 0.0, 0.0])
                tendon.springlength = [0.0, 0.0]
                tendon.wrap_joint(f"u_{i}", 1.0)
                tendon.wrap_joint(f"u_{i - 1}", -1.0)
        for sensor, joint in (
            ("near", station_node(p, NEAR_STATION)),
            ("far", station_node(p, FAR_STATION)),
            ("middle", max(1, n // 2)),
            ("free_end", n),
        ):
            spec.add_sensor(
                name=sensor,
                type=mujoco.mjtSensor.mjSENS_JOINTPOS,
                objtype=mujoco.mjtObj.mjOBJ_JOINT,
                objname=f"u_{joint}",
            )

    def convergence_at(self, p: BarWavesParams) -> Convergence:
        """Rungs at whole counts m, 2m, 4m, m = floor(N/2) (N/2, N, 2N at an even N): half
        of a seeded 255 lumps is 127.5, which the model built as 127 while the fit was told
        127.5 (orders -3.41 and -3.60 against -2 at two seeded points)."""
        m = int(p.lumps) // 2
        factors = tuple(k * m / p.lumps for k in (1, 2, 4))
        return dataclasses.replace(self.convergence, factors=factors)

    def timestep(self, p: BarWavesParams) -> float:
        return 1.0 / _rates(p)[0]

    def duration(self, p: BarWavesParams) -> float:
        c = theory.wave_speed(p.youngs_modulus, p.density)
        fundamental = theory.clamped_free_continuum_frequencies(c, p.length, 1)[0]
        return PERIODS * 2 * math.pi / fundamental

    def initial_states(self, data: mujoco.MjData, p: BarWavesParams) -> Iterator[None]:
        n = _nodes(p)
        x = np.arange(1, n + 1) * _spacing(p)
        sigma = p.pulse_width * p.length
        pulse = (
            p.pulse_amplitude
            * p.length
            * np.exp(-((x - PULSE_CENTRE * p.length) ** 2) / (2 * sigma**2))
        )
        data.qpos[:] = pulse
        yield
        shapes = sum(theory.clamped_free_mode_shape(x, p.length, j) for j in range(1, MODES + 1))
        data.qpos[:] = MODE_AMPLITUDE * p.length * shapes / MODES
        yield

    def measure(self, trajectories: list[Trajectory], p: BarWavesParams) -> dict[str, float]:
        if len(trajectories) != 2:
            raise ValueError(f"expected the pulse and the modes cases, got {len(trajectories)}")
        pulse, modes = trajectories
        model = pulse.model
        arrivals = []
        for sensor in ("near", "far"):
            displacement = pulse.sensor(sensor)
            times, values = extrema(pulse.time, displacement, kind="max")
            # the right-running half: the first maximum above a quarter of the station's
            # largest displacement (before it the station only sees the bump's tail)
            passing = values >= 0.25 * float(np.max(np.abs(displacement)))
            if not np.any(passing):
                raise ValueError(f"no pulse passed the {sensor} station")
            arrivals.append(float(times[np.argmax(passing)]))
        near = model.body(model.site("station_near").bodyid[0]).pos[0]
        far = model.body(model.site("station_far").bodyid[0]).pos[0]
        speed = float(far - near) / (arrivals[1] - arrivals[0])
        signals = np.stack([modes.sensor("free_end"), modes.sensor("middle")], axis=1)
        omegas, _ = measure.frequencies(modes.time, signals, MODES)
        return {
            "wave_speed": speed,
            "omega_1": float(omegas[0]),
            "omega_2": float(omegas[1]),
            "omega_3": float(omegas[2]),
            "omega_1_continuum": float(omegas[0]),
            "omega_3_continuum": float(omegas[2]),
        }

    def predict(self, p: BarWavesParams) -> dict[str, float]:
        c = theory.wave_speed(p.youngs_modulus, p.density)
        chain = _chain_frequencies(p)
        continuum = theory.clamped_free_continuum_frequencies(c, p.length, MODES)
        return {
            "wave_speed": c,
            "omega_1": float(chain[0]),
            "omega_2": float(chain[1]),
            "omega_3": float(chain[2]),
            "omega_1_continuum": float(continuum[0]),
            "omega_3_continuum": float(continuum[2]),
        }

    def time_history(self, trajectories: list[Trajectory], p: BarWavesParams) -> dict:
        """The far station's displacement in the pulse case against d'Alembert's solution
        for the continuous bar (with the clamp's and the free end's images)."""
        pulse = trajectories[0]
        model = pulse.model
        c = theory.wave_speed(p.youngs_modulus, p.density)
        far = float(model.body(model.site("station_far").bodyid[0]).pos[0])
        predicted = theory.clamped_free_pulse(
            far,
            pulse.time,
            centre=PULSE_CENTRE * p.length,
            width=p.pulse_width * p.length,
            amplitude=p.pulse_amplitude * p.length,
            length=p.length,
            speed=c,
        )
        return {
            "u at 0.8 L": {
                "time": pulse.time,
                "simulated": pulse.sensor("far"),
                "predicted": predicted,
                "unit": "m",
            }
        }
