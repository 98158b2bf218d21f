"""Accelerometer: relative motion proportional to base acceleration below resonance (Housner &
Hudson 5.8): the declaration of ``accelerometer``; the family's shared helpers are in
``labs.vibration.common``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from analytic import vibration as theory
from labs.engine.system import Convergence, Quantity, param, register
from labs.vibration.common import (
    BaseParams,
    _base_tolerance,
    _BaseExcited,
    _forcing,
    _lag,
    drive_frequency,
)

if TYPE_CHECKING:
    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class AccelerometerParams(BaseParams):
    damping_ratio: float = param(
        0.7, unit="1", min=0.005, max=0.9, description="damping ratio $\\zeta$ of the instrument"
    )
    frequency_ratio: float = param(
        0.2,
        unit="1",
        min=0.05,
        max=10.0,
        description="measured over natural frequency $r = \\Omega/\\omega_n$",
    )


@register
class Accelerometer(_BaseExcited):
    name = "accelerometer"
    title = "Accelerometer: relative motion proportional to base acceleration below resonance"
    section = "5.8"
    tags = ("vibration", "course", "instrument", "sweep")
    Params = AccelerometerParams
    report_sweep = ("frequency_ratio", 0.05, 1.0, 20)
    notes = (
        "A stiff-sprung mass in a case: well below its natural frequency the spring "
        "force $k z$ must accelerate the mass with the case, so $-\\omega_n^2 z$ reads the "
        "case's acceleration. Amplitude error $1/\\sqrt{(1 - r^2)^2 + (2 \\zeta r)^2} - 1$ "
        "and a phase lag $\\phi$; near $\\zeta = 0.7$ the lag grows in proportion to the "
        "frequency (a pure time delay of about $2 \\zeta / \\omega_n$), so a waveform of "
        "many frequencies "
        "is delayed but not distorted."
    )
    quantities = (
        Quantity(
            "amplitude_error",
            "1",
            "reading $-\\omega_n^2 z$ over the base acceleration amplitude, minus 1",
            "absolute",
            lambda p, dt: _base_tolerance(
                p, dt, "real", theory.accelerometer_ratio(p.frequency_ratio, p.damping_ratio)
            ),
            "$5 |Z/Y| \\,(|1 + e| - 1)$, $e = R_h/R - 1$ the relative error of the sampled "
            "steady ratio: RK4's map of base and mass under the held base force, solved "
            "exactly (the hold's aliasing and every order in $h$), plus twice the transient "
            "left",
        ),
        Quantity(
            "phase_error",
            "rad",
            "lag of the reading behind the base acceleration",
            "absolute",
            lambda p, dt: _base_tolerance(p, dt, "imag"),
            "$5 \\,|\\arg(1 + e)|$, $e$ as the amplitude's (RK4's map under the held base "
            "force, solved exactly), plus twice the transient left",
        ),
        Quantity(
            "time_delay",
            "s",
            "the lag as a time, $\\phi / \\Omega$",
            "relative",
            lambda p, dt: (
                _base_tolerance(p, dt, "imag")
                / theory.accelerometer_phase_lag(p.frequency_ratio, p.damping_ratio)
            ),
            "the phase's tolerance relative to the phase",
        ),
    )
    convergence = Convergence("amplitude_error", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)

    def measure(self, trajectories: list[Trajectory], p: AccelerometerParams) -> dict[str, float]:
        ph = self.phasors(trajectories[0], p)
        omega = drive_frequency(trajectories[0])
        # the base's acceleration phasor is -Omega^2 Y; the reading's -(k/m) Z (the
        # instrument's calibration: its spring over its mass)
        reading = (-(p.stiffness / p.mass) * ph["z"]) / (-(omega**2) * ph["y"])
        lag = _lag(reading)
        return {"amplitude_error": abs(reading) - 1, "phase_error": lag, "time_delay": lag / omega}

    def predict(self, p: AccelerometerParams) -> dict[str, float]:
        r, z = p.frequency_ratio, p.damping_ratio
        lag = theory.accelerometer_phase_lag(r, z)
        return {
            "amplitude_error": theory.accelerometer_ratio(r, z) - 1,
            "phase_error": lag,
            "time_delay": lag / _forcing(p),
        }
