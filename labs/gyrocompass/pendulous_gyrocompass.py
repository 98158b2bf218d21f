"""Pendulous (gravity-controlled) gyrocompass: the declaration of ``pendulous_gyrocompass``;
the family's shared helpers are in ``labs.gyrocompass.common``.
"""

from __future__ import annotations

from labs.engine.system import Convergence, register
from labs.gyrocompass.common import PENDULOUS_QUANTITIES, PendulousParams, _PendulousBase


@register
class PendulousGyrocompass(_PendulousBase):
    name = "pendulous_gyrocompass"
    title = "Pendulous (gravity-controlled) gyrocompass"
    tags = ("gyroscope", "core", "conservative", "rigid body", "rotating frame")
    Params = PendulousParams
    quantities = PENDULOUS_QUANTITIES
    #: steps 4, 2, 1 x the default (60 steps a nutation, from the 1e-6 target): observed
    #: order 3.96 at the defaults and 3.89-3.96 at each parameter's low and high (local
    #: slopes 3.92-3.99), where 4, 2, 1, 1/2 read 3.96-4.03 (3.58 at earth_rate_scale
    #: 20000, whose h/2 rung met round-off) at 3.7 times the rungs' steps (the h/2 rung,
    #: 28 528 steps, was the study's dearest)
    convergence = Convergence("nutation_period", factors=(4.0, 2.0, 1.0), expected_order=4.0)
    notes = (
        "The spin axis is free in azimuth and tilt, the case hangs below the pivot. When the "
        "axis points east of north the Earth's turning raises its north end; the pendulum's "
        "couple $m g l \\theta$ then precesses it back toward the meridian: "
        "$H \\dot\\phi = -m g l \\theta$, $\\dot\\theta = \\Omega \\cos\\lambda\\, \\phi$, "
        "$T = 2 \\pi \\sqrt{H/(m g l \\Omega \\cos\\lambda)}$ (7.14), about the tilt "
        "$\\theta_e = H \\Omega \\sin\\lambda/(m g l)$ at which the pendulum makes the axis follow "
        "the Earth's vertical rate. The prediction is the exact linearization (Routh's "
        "reduced equations with the Earth's rate in full, analytic/gyrocompass.py): it adds "
        "the Earth rate against the pendulum's precession rate, "
        "$\\Omega \\cos\\lambda\\, H/(m g l)$ ($T$ shorter by about half of it), and the "
        "slow motion's own inertia, $M_\\phi m g l / H^2$ ($T$ longer by half of it): at the "
        "default Earth rate (0.2 rad/s) "
        "the book's period is 2.8 % long, at 0.05 rad/s 0.5 % short (the inertia term "
        "wins), at 0.44 rad/s 8 % long. A second case starts on "
        "the fast nutation mode, frequency about $H/\\sqrt{J_2 M_\\phi}$, which sets the "
        "timestep (60 steps a nutation period: its period's RK4 error "
        "$(\\omega h)^4/120 = 10^{-6}$); "
        "the convergence study follows its period (order 4; the slow period's RK4 error is "
        "below $10^{-10}$ at that step). At the poles the horizontal Earth rate vanishes and "
        "the compass has no north; the period grows as $1/\\sqrt{\\cos\\lambda}$."
    )
