"""Rolling: down an incline, from sliding to rolling, the rolling disk and its stability.

Housner & Hudson 7.11 (rolling on an incline; the struck ball), 7.15 (steady circular
rolling of a disk) and 7.16 (stability of the upright rolling disk).

The textbook's contact is rigid and its friction Coulomb's. MuJoCo's contact is a soft
constraint: the body sinks by a steady penetration x, its contact point lies midway
between the surfaces (so it rolls on the radius r - x/2), and a friction row that is not
sliding still creeps at a small steady speed. Each lab compares the simulation with the
*contact-aware* prediction (the textbook's formula with those closed forms put in,
analytic/rolling.py) at a tight tolerance, and reports the gap to the ideal textbook
value beside it as its own quantity; the convergence study shrinks the contact's time
constant and shows that gap closing at the order the closed form gives (x ~ tc^2).
"""

#: the order `dynlab list` and the report give the family's systems in (the book's);
#: discovery still finds a module not named here, after these
SYSTEMS = (
    "rolling_incline",
    "struck_ball",
    "rolling_disk_circle",
    "rolling_disk_stability",
)
