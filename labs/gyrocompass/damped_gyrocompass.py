"""Damped pendulous gyrocompass settling on north: the declaration of ``damped_gyrocompass``;
the family's shared helpers are in ``labs.gyrocompass.common``.
"""

from __future__ import annotations

from dataclasses import dataclass

from labs.engine.system import Convergence, param, register
from labs.gyrocompass.common import PENDULOUS_QUANTITIES, PendulousParams, _PendulousBase


@dataclass(frozen=True)
class DampedParams(PendulousParams):
    tilt_damping: float = param(
        0.15,
        unit="N m s/rad",
        min=0.0,
        max=100.0,
        description="viscous damping c of the tilt bearing, torque $-c \\theta'$",
    )
    amplitude: float = param(
        0.01,
        unit="rad",
        min=1e-4,
        max=0.1,
        description="initial azimuth of the spin axis from its rest, "
        "started on the slow mode alone",
    )


@register
class DampedGyrocompass(_PendulousBase):
    name = "damped_gyrocompass"
    title = "Damped pendulous gyrocompass settling on north"
    tags = ("gyroscope", "core", "damped", "rigid body", "rotating frame")
    Params = DampedParams
    quantities = PENDULOUS_QUANTITIES
    #: the ladder of steps 4, 2, 1, 1/2 x the 30-steps-a-nutation step it had before the
    #: default came from the 1e-6 target (60 steps): the same runs, the same CPU time
    convergence = Convergence("nutation_period", factors=(8.0, 4.0, 2.0, 1.0), expected_order=4.0)
    notes = (
        "Viscous damping on the tilt bearing, torque $-c \\dot\\theta$, damps the "
        "north-seeking swing (gyroscopic limit: "
        "$\\ddot\\phi + (c \\Omega \\cos\\lambda/H) \\dot\\phi + \\omega^2 \\phi = 0$) and the "
        "axis settles on the meridian, azimuth 0, at the tilt $\\theta_e$ where the "
        "pendulum "
        "precesses it with the Earth's vertical rate. The settled azimuth and tilt are "
        "measured as the centre of a damped-sinusoid fit (so the run need not wait for the "
        "swing to die out); the decay rate and damped period are the fit's, against the "
        "exact linearization's eigenvalue. Tilt damping settles exactly on north; a damping "
        "couple about the vertical proportional to the tilt (Sperry's and Anschuetz's "
        "designs) would settle east of north by an angle proportional to $\\tan\\lambda$, the "
        "damped compass's latitude error, not modelled here. The tilt damping also damps "
        "the nutation, much faster (3.7/s against the swing's 0.017/s at the default "
        "$c = 0.15$ N m s/rad), so its period is measured (Prony's method) over its first "
        "6/decay seconds, and a nutation damped beyond a ratio of 0.4 is refused. "
        "Convergence (order 4) uses steps from 8x to 1x the default (60 steps a nutation "
        "period, for $10^{-6}$ on its period): for a damped mode "
        "RK4's error has a $(\\lambda h)^5$ term beside the $(\\lambda h)^4$ one, which at "
        "$c = 0.3$ lifted the fitted slope to 4.27; and below 1/8 of the default step the "
        "nutation's $2 \\times 10^{-6}$ rad amplitude meets the positions' roundoff "
        "($\\epsilon R/l$, $R = 173$ m) at about $3 \\times 10^{-8}$."
    )
