"""The pendulums: simple (any amplitude), physical, center of percussion, spherical, double.

Housner & Hudson 7.10 and the pendulum results used throughout. Each system declares
its parameters, what it measures and the closed form it is compared with; the engine
runs it. Tolerances are derived from RK4's error on an oscillator at the step in use:
for x'' = -w^2 x the RK4 step multiplies the phase by e^{i w h} with a relative
frequency error (w h)^4 / 120 and the amplitude by 1 - (w h)^6 / 144, so after N steps
the energy has drifted by about N (w h)^6 / 72 (relative). The safety factor SAFETY = 5
(labs/engine/tolerance.py) covers the nonlinear pendulum's higher harmonics and the
measurement's own floor.
"""

#: the order `dynlab list` and the report give the family's systems in (the book's);
#: discovery still finds a module not named here, after these
SYSTEMS = (
    "simple_pendulum",
    "physical_pendulum",
    "center_of_percussion",
    "spherical_pendulum",
    "double_pendulum",
)
