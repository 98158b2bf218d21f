# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Lab 9: Kepler orbits (Housner & Hudson, section 4.3)
#
# A particle attracted to a fixed centre by the inverse-square force $-\mu m\,\mathbf r/r^3$
# ($\mu = GM$ in m$^3$/s$^2$: the gravitational constant is already inside it) keeps its
# energy and its angular momentum per unit mass,
#
# $$E = \tfrac12 v^2 - \frac{\mu}{r} = -\frac{\mu}{2a}, \qquad h = r^2\dot\theta =
# \sqrt{\mu a(1 - e^2)},$$
#
# and moves on the ellipse $r = a(1 - e^2)/(1 + e\cos\theta)$ with the centre at a focus. Its
# semi-major axis $a$ (half the longest diameter, *not* the distance at any one moment) and
# eccentricity $e$ fix the nearest and farthest distances (the perihelion and the aphelion),
# and Kepler's third law gives the period, $T^2 = 4\pi^2 a^3/\mu$, whatever the
# eccentricity.

# %%
from labs.catalog import registry
from labs.engine import compare

kepler = registry().get("kepler")
print([(p.name, p.default, p.unit) for p in kepler.parameters()])

# %% [markdown]
# ## 1. Predict
#
# Write the four functions. The checker calls them at many more orbits than the examples
# below (circles and long ellipses, a satellite, the Earth about the Sun) and compares with
# the book's formulas and with the simulation.


# %%
# TASK: period
def period(mu, semi_major_axis):
    """Orbital period, s, about a centre with mu = G M (m^3/s^2)."""
    raise NotImplementedError("your answer")


# %%
# TASK: orbit_period
def orbit_period(mu, radius, speed):
    """Period, s, of the orbit launched at distance `radius` with `speed` perpendicular to
    the radius (the launch is at the perihelion or the aphelion)."""
    raise NotImplementedError("your answer")


# %%
# TASK: perihelion
def perihelion(semi_major_axis, eccentricity):
    """Nearest distance from the centre of attraction, m."""
    raise NotImplementedError("your answer")


# %%
# TASK: aphelion
def aphelion(semi_major_axis, eccentricity):
    """Farthest distance from the centre of attraction, m."""
    raise NotImplementedError("your answer")


# %%
try:
    print("period at mu = 1, a = 1:", period(1.0, 1.0), "s")
    print("the same orbit launched at r = 0.5 with v = sqrt 3:", orbit_period(1.0, 0.5, 3**0.5))
    print("apsides at a = 1, e = 0.5:", perihelion(1.0, 0.5), aphelion(1.0, 0.5))
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.exercises

labs.exercises.check("kepler", globals())

# %% [markdown]
# ## 2. Simulate
#
# The lab releases the planet at its perihelion $a(1-e)$ with the speed the energy gives
# there, and measures from the orbit alone: the period from the crossings of the apse line,
# the apsides from the extrema of $r$, and how well the energy and $h$ are kept.

# %%
run = compare.run(kepler, {"semi_major_axis": 1.0, "eccentricity": 0.5})
measured = {q.name: q.simulated for q in run.quantities}
for q in run.quantities:
    print(f"{q.name:24s} simulated {q.simulated:.9g}  predicted {q.predicted:.9g}")

# %% [markdown]
# ## 3. Compare

# %%
try:
    print("period    :", measured["period"], "yours:", period(1.0, 1.0))
    print("perihelion:", measured["perihelion"], "yours:", perihelion(1.0, 0.5))
    print("aphelion  :", measured["aphelion"], "yours:", aphelion(1.0, 0.5))
except NotImplementedError:
    print("write the functions above first")

# %% [markdown]
# The period does not depend on the eccentricity (`dynlab sweep kepler --vary
# eccentricity=0:0.9:10` runs the whole family at one $a$):

# %%
for e in (0.0, 0.3, 0.6):
    result = compare.run(kepler, {"eccentricity": e, "orbits": 1.0})
    simulated = next(q.simulated for q in result.quantities if q.name == "period")
    print(f"e = {e}: period {simulated:.9g} s")

# %%
import labs.view

labs.view.notebook(kepler, run)

# %% [markdown]
# ## 4. Explain
#
# 1. Two planets launched at the same distance, one at the circular speed and one 20 %
#    faster. Which has the longer period, and why does the launch radius alone not decide?
# 2. Show from $E$ and $h$ that the two apsides are the roots of
#    $2Er^2 + 2\mu r - h^2 = 0$, so that $r_p + r_a = 2a$ and $r_p r_a = a^2(1 - e^2)$.
# 3. The Earth: $\mu_\odot = 1.327\times 10^{20}$ m$^3$/s$^2$, $a = 1.496\times 10^{11}$ m.
#    What period does your `period` give, in days? What would you get with $G\mu$?
# 4. The lab's energy drift grows with the eccentricity at a fixed number of steps per
#    orbit. Where on the orbit is the error made, and why does the lab's step follow the
#    perihelion's time scale $\sqrt{r_p^3/\mu}$?
