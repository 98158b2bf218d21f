"""The gyrocompass on a turning Earth (Housner & Hudson 7.14; scaled models, 1.8).

How the Earth turns in the model. The Earth is a body on a hinge ("earth_spin") with a
moment of inertia of 1e16 kg m^2, started at the Earth rate Omega: a mocap Earth would
carry no velocity into the dynamics and the gyro would never seek north (FIDELITY.md).
Gravity turns with the Earth: the compass's station sits R = g cos(lambda)/Omega^2 from the
Earth's axis, so that the centrifugal field there is exactly the horizontal part of the
local vertical, and the model's (fixed) gravity, (0, 0, -g sin(lambda)) along the axis, is
its axial part. Everything is then native MuJoCo physics evaluated at every RK4 stage.
The reduced equations in ``analytic/gyrocompass.py`` show that the compass's motion does
not depend on R: the centrifugal field's uniform part is the gravity, its gradient enters
with the Omega^2 terms already in the rigid-body kinetic energy.

Tolerances. For an oscillation of angular frequency w, RK4's relative frequency error is
(w h)^4 / 120 and its energy loss per step (w h)^6 / 72; SAFETY = 10 covers the higher
harmonics of a large swing and the couplings, as in labs/pendulum/. FLOOR is what the
measurement itself resolves (Hermite crossings, float64 sums).
"""

#: the order `dynlab list` and the report give the family's systems in (the book's);
#: discovery still finds a module not named here, after these
SYSTEMS = (
    "gyrocompass",
    "pendulous_gyrocompass",
    "damped_gyrocompass",
    "gyrocompass_scaled",
)
