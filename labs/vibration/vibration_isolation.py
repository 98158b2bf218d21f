"""Vibration isolation: transmissibility of a shaken base (Housner & Hudson 5.7): the
declaration of ``vibration_isolation``; the family's shared helpers are in
``labs.vibration.common``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from analytic import vibration as theory
from labs.engine.system import Convergence, Quantity, register
from labs.vibration.common import BaseParams, _BaseExcited, _isolation_tolerance, _lag

if TYPE_CHECKING:
    from labs.engine.simulate import Trajectory


@register
class VibrationIsolation(_BaseExcited):
    name = "vibration_isolation"
    title = "Vibration isolation: transmissibility of a shaken base"
    section = "5.7"
    tags = ("vibration", "course", "isolation", "sweep")
    Params = BaseParams
    report_sweep = ("frequency_ratio", 0.2, 4.0, 20)
    notes = (
        "The base moves as $Y \\sin(\\Omega t)$ (a heavy body driven by a prescribed force); "
        "the mass rides on a spring and dashpot (the relative slide joint's own "
        "stiffness and damping, acting on $z = x - y$). The transmissibility $X/Y$ is 1 "
        "at $r = \\sqrt{2}$ for every damping ratio and below 1 (isolation) only above it, "
        "where more damping makes isolation worse. X and Y are both fitted from the "
        "simulation after the transient (as in forced_vibration), so the base's own "
        "small deviations ($10^{-4}$ from the reaction, the hold's sinc factor) cancel. "
        "The command dynlab sweep vibration_isolation --vary frequency_ratio=0.1:4:79 draws the "
        "curve."
    )
    quantities = (
        Quantity(
            "transmissibility",
            "1",
            "X / Y, absolute motion of the mass over the base's",
            "relative",
            lambda p, dt: _isolation_tolerance(p, dt, "real"),
            "$5 \\,(|1 + e| - 1)$, $e = (1 + R_h)/(1 + R) - 1$ the relative error of the "
            "sampled $X/Y = 1 + Z/Y$: RK4's map of base and mass under the held base force, "
            "solved exactly (the hold's aliasing and every order in $h$), plus twice the "
            "transient left",
        ),
        Quantity(
            "phase",
            "rad",
            "lag of the mass's motion behind the base's",
            "absolute",
            lambda p, dt: _isolation_tolerance(p, dt, "imag"),
            "$5 \\,|\\arg(1 + e)|$, $e$ as the transmissibility's (RK4's map under the "
            "held base force, solved exactly), plus twice the transient left",
        ),
    )
    convergence = Convergence("transmissibility", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)

    def measure(self, trajectories: list[Trajectory], p: BaseParams) -> dict[str, float]:
        ph = self.phasors(trajectories[0], p)
        ratio = ph["x"] / ph["y"]
        return {"transmissibility": abs(ratio), "phase": _lag(ratio)}

    def predict(self, p: BaseParams) -> dict[str, float]:
        return {
            "transmissibility": theory.transmissibility(p.frequency_ratio, p.damping_ratio),
            "phase": theory.transmissibility_phase(p.frequency_ratio, p.damping_ratio),
        }
