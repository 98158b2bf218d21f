"""The symmetric heavy top on a fixed point: steady precession, nutation, the sleeping top,
and the gyroscope on a pivot.

Housner & Hudson 7.13. The top sits on a ball joint at its tip; its centre of mass lies on
the symmetry axis (body z) at l. The state is started through the joint: the quaternion of
a tilt theta about the world x axis, and the body-frame angular velocity
w = (theta', phi' sin theta, w3) (the precession phi' about the vertical seen in the
tilted body, plus the spin w3 along the axis). Measured from the MJCF sensors: the axis in
space (framezaxis) gives theta and phi; the world-frame angular velocity gives their rates
(e3' = w x e3); the body axes and the gyro give the energy and the angular momentum about
the vertical and about the symmetry axis, the three integrals of the motion.

The momentum about the symmetry axis, I3 w3, stays constant to roundoff (4e-15) in every
run: with I1 = I2 and the gravity moment perpendicular to the axis, each RK4 stage's axial
acceleration is exactly zero. The energy and the momentum about the vertical show RK4's
real drift.

Integrator: RK4 only (../shared FIDELITY.md: Euler, implicitfast and discrete diverge on a
fast-spinning ball joint, implicit loses several percent of the precession rate).
Tolerances: RK4's relative frequency error (W h)^4/120 for the fastest rate W of the
motion (the spin for a fast top), times I1/I3 (measured: a slender top's error grows so,
see :func:`rk4_rate_tolerance`), times the safety factor SAFETY = 5; the measured errors and
their h^4 convergence are in the notes of each system.
"""

#: the order `dynlab list` and the report give the family's systems in (the book's);
#: discovery still finds a module not named here, after these
SYSTEMS = (
    "heavy_top_steady",
    "heavy_top_nutation",
    "sleeping_top",
    "gyroscope",
)
