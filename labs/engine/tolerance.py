"""RK4's error on an oscillator, the estimate the labs' tolerances are derived from.

For x'' = -w^2 x one RK4 step multiplies the complex amplitude by
R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, z = i w h, whose phase is w h - (w h)^5/120 + ...
and whose modulus is 1 - (w h)^6/144 + ...: the frequency is off by (w h)^4/120
(relative) and the energy, |R|^2 per step, decays by (w h)^6/72. Each lab applies these at
the fastest rate in its motion and multiplies by :data:`SAFETY` to cover the nonlinear
terms the linear estimate leaves out; where a lab measured its error's constant it says so.
"""

from __future__ import annotations

#: the safety factor over RK4's leading-order error estimates
SAFETY = 10.0
#: what the measurements themselves resolve: Hermite-interpolated crossings and fits carry
#: errors of the integrator's order, and float64 sums over a few thousand samples about 1e-12
FLOOR = 1e-10


def rk4_phase_error(omega: float, timestep: float) -> float:
    """RK4's relative frequency error (w h)^4 / 120 on an oscillator of rate omega (rad/s)."""
    return (omega * timestep) ** 4 / 120


def rk4_energy_drift(omega: float, timestep: float, nstep: int) -> float:
    """RK4's relative energy loss N (w h)^6 / 72 after ``nstep`` steps on an oscillator."""
    return nstep * (omega * timestep) ** 6 / 72
