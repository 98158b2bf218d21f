"""Impacts as contact labs: bouncing ball, two spheres, oblique impact, cradle, struck rod.

Housner & Hudson 4.4 (impact, restitution) and 7.10 (a hinged body struck: the center of
percussion). The textbook's impacts are instantaneous, with a coefficient of restitution
e. MuJoCo's contact is a spring-dashpot that cannot pull (analytic/impact.py): it lasts a
time of order t_c = pi / sqrt(k), the bodies overlap by millimetres, and its e follows
from the damping ratio by a closed form that is not the textbook spring-dashpot's. Each
lab asks for e, sets ``solref = "-k -b"`` on BOTH geoms from that closed form, and
compares the simulation with the contact's own closed form (tight) and with the ideal
textbook impact (the gap reported, with its reason).

Numerics, measured and derived (RK4, the integrator of every lab here):

* Inside a contact the motion is a linear oscillator: RK4's relative error after M steps
  per force phase is about (w h)^4 / 120 per unit of w t, w = sqrt(k) (x SAFETY).
* The force switches on with a jump (the dashpot's b v at touch-down). RK4 evaluates
  contacts at its stages, so a touch-down inside a step gives an O(h) error: the stages
  after the jump carry weights 5/6 or 1/6 instead of 1 - s, off by at most 1/3 of the
  step (a plain RK4 on the same law: 0.24 at most over 41 step sizes; MuJoCo measured
  up to 0.36, its stages straddling the jump at their own positions: the step's
  position error adds w h of it, the force's ramp k v t a kink, (w h)^2/24; with both,
  128 touch-downs measured sat within 0.91 of the bound): the separating speed errs by
  up to (b + g/v) h (1 + w h)/3 of the impact speed: the bounces after the first one
  carry this. A force that ends with a jump (a light damper under a load leaves the
  overlap still pushing) costs the same, f h (1 + w h)/3, plus its slope's kink. The
  first impact of each case starts at touch-down on the step grid (overlap 1e-12 m, in
  the closed form too), so it does not.
* The force ends with a kink (it reaches zero and stays there). A kink inside a step
  costs RK4 an O(h^2) error, at most |df/dt| h^2 / 8 in velocity (the step's quadrature
  of a function with a slope jump). The default timestep puts the first impact's
  release exactly on a step boundary (h = force time / M), so it costs nothing there
  and the convergence study sees RK4's fourth order.
"""

#: the order `dynlab list` and the report give the family's systems in (the book's);
#: discovery still finds a module not named here, after these
SYSTEMS = (
    "bouncing_ball",
    "two_spheres",
    "oblique_impact",
    "newtons_cradle",
    "struck_rod",
)
