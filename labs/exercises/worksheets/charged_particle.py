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
# # Lab 10: Charged particles (Housner & Hudson, sections 4.9-4.11)
#
# A particle of charge $q$ (C) and mass $m$ (kg) in a magnetic field $\mathbf B$ (T) and an
# electric field $\mathbf E$ (V/m) feels the Lorentz force $\mathbf F = q(\mathbf E +
# \mathbf v\times\mathbf B)$. The magnetic part is always at right angles to $\mathbf v$: it
# does no work and only turns the velocity, and only its component *across* $\mathbf B$.
# That component turns at the cyclotron rate $\omega = qB/m$ (rad/s), on a circle of the
# radius for which $m v_\perp^2/r = q v_\perp B$; the component along $\mathbf B$ is kept,
# so the path is a helix. The period of a turn does not depend on the speed.
#
# Add an electric field across $\mathbf B$: the particle's guiding centre drifts along
# $\mathbf E\times\mathbf B$ at the speed where the electric and magnetic forces balance,
# the same for every charge and mass, and the particle circles about it with what is left
# of its velocity (a trochoid). Angles are in radians.

# %%
import math

from labs.catalog import registry
from labs.engine import compare

particle = registry().get("charged_particle")
print([(p.name, p.default, p.unit) for p in particle.parameters()])

# %% [markdown]
# ## 1. Predict
#
# Write the three functions. The checker calls them at many more particles than the
# examples below (a proton and an electron, strong and weak fields, velocities at angles
# to B) and compares with the book's formulas and with the simulation.


# %%
# TASK: cyclotron_radius
def cyclotron_radius(charge, mass, field, speed, angle_to_field):
    """Radius, m, of the circle of a particle whose velocity (speed m/s) makes the angle
    `angle_to_field` (rad) with B (seen along B: the helix's radius)."""
    raise NotImplementedError("your answer")


# %%
# TASK: cyclotron_period
def cyclotron_period(charge, mass, field):
    """Time of one turn about B, s."""
    raise NotImplementedError("your answer")


# %%
# TASK: drift_speed
def drift_speed(electric, field):
    """Speed, m/s, of the guiding centre's drift with E (V/m) at right angles to B (T)."""
    raise NotImplementedError("your answer")


# %%
try:
    print(
        "radius, q = m = B = 1, v = 1 m/s square to B:", cyclotron_radius(1, 1, 1, 1, math.pi / 2)
    )
    print("  the same at 30 degrees to B:", cyclotron_radius(1, 1, 1, 1, math.pi / 6))
    print("period:", cyclotron_period(1.0, 1.0, 1.0), "s")
    print("drift at E = 0.4 V/m, B = 1 T:", drift_speed(0.4, 1.0), "m/s")
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.exercises

labs.exercises.check("charged_particle", globals())

# %% [markdown]
# ## 2. Simulate
#
# The lab launches the particle along x, square to B (along z), with E along y, and
# measures from the path alone: the period from the turning points of $v_y$, the radius as
# half the path's width across the drift, the drift from the distance advanced over whole
# turns.

# %%
runs = {
    "B only": compare.run(particle, {"electric": 0.0}),
    "E x B": compare.run(particle, {"electric": 0.4}),
}
measured = {label: {q.name: q.simulated for q in r.quantities} for label, r in runs.items()}
for label, result in runs.items():
    for q in result.quantities:
        print(f"{label:7s} {q.name:12s} simulated {q.simulated:.9g}  predicted {q.predicted:.9g}")

# %% [markdown]
# ## 3. Compare

# %%
try:
    alone, crossed = measured["B only"], measured["E x B"]
    print("radius:", alone["radius"], "yours:", cyclotron_radius(1, 1, 1, 1, math.pi / 2))
    print("period:", alone["period"], "yours:", cyclotron_period(1, 1, 1))
    print("drift :", crossed["drift_speed"], "yours:", drift_speed(0.4, 1.0))
    # about the drifting centre the particle circles with the speed left over, v0 - E/B
    left = 1.0 - drift_speed(0.4, 1.0)
    print(
        "radius in E x B:",
        crossed["radius"],
        "yours:",
        cyclotron_radius(1, 1, 1, left, math.pi / 2),
    )
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.view

labs.view.notebook(particle, runs["E x B"])

# %% [markdown]
# ## 4. Explain
#
# 1. Why does the period not depend on the speed? What does that make possible in a
#    cyclotron?
# 2. A proton at $10^6$ m/s in 1.5 T: radius and period? An electron at the same speed?
#    Which turns faster, and by how much?
# 3. Why is the drift the same for a positive and a negative charge, and for any mass? What
#    happens when the launch speed equals $E/B$ (try it: the lab refuses it, and says why)?
# 4. The magnetic force does no work, yet the particle in crossed fields speeds up and
#    slows down along its path. Where does the energy come from?
