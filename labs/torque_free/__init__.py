"""Torque-free rigid bodies: the symmetric body's two cones; the asymmetric body's stable
and unstable axes.

Housner & Hudson 7.12. The body sits on a ball joint at its centre of mass with gravity
off: no moment acts, and the motion is Euler's free motion (the joint only holds the
centre still, which a free body's centre of mass does anyway). Measurements come from the
MJCF sensors: the body-frame angular velocity (gyro), the world-frame one
(frameangvel) and the body axes in space (framexaxis/yaxis/zaxis).

Tolerances are derived from RK4's error at the step in use. For a rotation the error
comes from the change of w within a step, not from w itself (a spin about a principal
axis is integrated exactly by the ball joint's quaternion exponential); its relative size
per unit time goes as (W h)^4, W the fastest rate in the motion, with RK4's oscillator
constant 1/120 and the safety factor SAFETY = 5. On the symmetric body w turns in the
body at the body-cone rate lambda = (I3 - I1) w3 / I1, like a 2-D oscillator: the
body-cone rate, the body-cone angle and the energy follow RK4's oscillator error at
lambda exactly (measured 1.0 +- 0.05 of (lambda h)^4/120, N (lambda h)^6/144 and
N (lambda h)^6/72 of the transverse energy, at the defaults and at random points).
What is seen in space (the axis, H) carries the orientation's error, which has no such
clean model: it is graded against the fastest rate max(|H|/I1, lambda), 300-800x above
its error at the defaults, and past it on slender bodies over long runs.
"""

#: the order `dynlab list` and the report give the family's systems in (the book's);
#: discovery still finds a module not named here, after these
SYSTEMS = (
    "torque_free_symmetric",
    "torque_free_asymmetric",
)
