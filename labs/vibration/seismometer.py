"""Seismometer: relative motion reproduces the base displacement above resonance (Housner &
Hudson 5.8): the declaration of ``seismometer``; the family's shared helpers are in
``labs.vibration.common``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from analytic import vibration as theory
from labs.engine.system import Convergence, Quantity, param, register
from labs.vibration.common import BaseParams, _base_tolerance, _BaseExcited, _lag

if TYPE_CHECKING:
    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class SeismometerParams(BaseParams):
    damping_ratio: float = param(
        0.6, unit="1", min=0.005, max=0.9, description="damping ratio $\\zeta$ of the instrument"
    )
    frequency_ratio: float = param(
        4.0,
        unit="1",
        min=0.05,
        max=10.0,
        description="measured over natural frequency $r = \\Omega/\\omega_n$",
    )


@register
class Seismometer(_BaseExcited):
    name = "seismometer"
    title = "Seismometer: relative motion reproduces the base displacement above resonance"
    section = "5.8"
    tags = ("vibration", "course", "instrument", "sweep")
    Params = SeismometerParams
    report_sweep = ("frequency_ratio", 0.5, 10.0, 20)
    notes = (
        "A soft-sprung mass in a case fixed to the vibrating ground: well above its "
        "natural frequency the mass stays nearly still and the case moves past it, so "
        "the reading $-z = y - x$ reproduces the ground displacement. Amplitude error "
        "$r^2/\\sqrt{(1 - r^2)^2 + (2 \\zeta r)^2} - 1$ and a phase lead $\\pi - \\phi$ "
        "that falls as $2 \\zeta / r$; $\\zeta$ about 0.6-0.7 flattens the amplitude error "
        "closest to the "
        "resonance."
    )
    quantities = (
        Quantity(
            "amplitude_error",
            "1",
            "Z/Y - 1: reading amplitude over the base's, minus 1",
            "absolute",
            lambda p, dt: _base_tolerance(
                p, dt, "real", theory.seismometer_ratio(p.frequency_ratio, p.damping_ratio)
            ),
            "$5 |Z/Y| \\,(|1 + e| - 1)$, $e = R_h/R - 1$ the relative error of the sampled "
            "steady ratio: RK4's map of base and mass under the held base force, solved "
            "exactly (the hold's aliasing and every order in $h$), plus twice the transient "
            "left",
        ),
        Quantity(
            "phase_error",
            "rad",
            "lead of the reading -z over the base displacement",
            "absolute",
            lambda p, dt: _base_tolerance(p, dt, "imag"),
            "$5 \\,|\\arg(1 + e)|$, $e$ as the amplitude's (RK4's map under the held base "
            "force, solved exactly), plus twice the transient left",
        ),
    )
    convergence = Convergence("amplitude_error", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)

    def measure(self, trajectories: list[Trajectory], p: SeismometerParams) -> dict[str, float]:
        ph = self.phasors(trajectories[0], p)
        relative = ph["z"] / ph["y"]  # r^2 A e^{-i phi}; the reading is its negative
        return {"amplitude_error": abs(relative) - 1, "phase_error": math.pi - _lag(relative)}

    def predict(self, p: SeismometerParams) -> dict[str, float]:
        r, z = p.frequency_ratio, p.damping_ratio
        return {
            "amplitude_error": theory.seismometer_ratio(r, z) - 1,
            "phase_error": theory.seismometer_phase_lead(r, z),
        }
