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
# # The brachistochrone and the tautochrone (Housner & Hudson, sections 9.13-9.14)
#
# A bead slides without friction from rest at the origin to a point $\pi a$ across and
# $2a$ below it. Of all curves, the one of least time is the cycloid
# $x = a(\theta - \sin\theta)$, depth $a(1 - \cos\theta)$ (9.13, the *brachistochrone*).
# Along its arc length $s$ from the cusp the depth is $2a(1 - (1 - s/4a)^2)$, so the
# bead obeys $\ddot s = g(1 - s/4a)$: simple harmonic about the bottom $s = 4a$ with
# $\omega^2 = g/4a$. Hence its descent time does not depend on where it starts (9.14, the
# *tautochrone*). A straight chute to the same point is shorter but slower.
#
# The lab `brachistochrone` runs four beads, each a slide joint in its curve's arc length
# driven by the weight's component along the curve: the cycloid from the cusp and from part
# way down, the straight chute and a circular arc.

# %%
from labs.catalog import registry
from labs.engine import compare

lab = registry().get("brachistochrone")
print([(p.name, p.default, p.unit) for p in lab.parameters()])

# %% [markdown]
# ## 1. Predict
#
# Write the three functions. The checker calls them on Earth, the Moon and Jupiter, for
# cycloids from 0.1 m to 3 m, and against the simulated beads.


# %%
# TASK: cycloid_time
def cycloid_time(a, g):
    """Descent time (s) from rest at the cusp to the bottom of the cycloid of rolling radius
    a (m), gravity g (m/s^2)."""
    raise NotImplementedError("your answer")


# %%
# TASK: chute_time
def chute_time(a, g):
    """Descent time (s) from rest along the straight chute from the cusp to the cycloid's
    bottom, pi a across and 2 a down."""
    raise NotImplementedError("your answer")


# %%
# TASK: tautochrone_time
def tautochrone_time(a, g, start_fraction):
    """Descent time (s) to the bottom of the cycloid from rest part way down: start_fraction
    of the arc from the cusp to the bottom (0: the cusp)."""
    raise NotImplementedError("your answer")


# %%
try:
    print("cycloid, a = 1 m:", cycloid_time(1.0, 9.81))
    print("chute, a = 1 m:", chute_time(1.0, 9.81))
    print("from half way down:", tautochrone_time(1.0, 9.81, 0.5))
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.exercises

labs.exercises.check("brachistochrone", globals())

# %% [markdown]
# ## 2. Simulate
#
# Each descent time is the instant the bead's arc length reaches its curve's end, found
# between steps on the cubic through the samples and their velocities.

# %%
result = compare.run(lab)
for q in result.quantities:
    print(f"{q.name:18s} simulated {q.simulated:.9f} s  predicted {q.predicted:.9f} s")

# %% [markdown]
# ## 3. Compare
#
# The tautochrone: the second cycloid bead from several starts (`dynlab sweep
# brachistochrone --vary late_start=0:0.9:10` runs them in one batch).

# %%
for start in (0.0, 0.3, 0.6, 0.9):
    run = compare.run(lab, {"late_start": start})
    time = next(q.simulated for q in run.quantities if q.name == "tautochrone_time")
    print(f"start {start:.1f} of the way down: {time:.9f} s")

# %%
import labs.view

labs.view.notebook(lab, result)

# %% [markdown]
# ## 4. Explain
#
# 1. The chute is the shortest path, yet 18.5 % slower than the cycloid. Where does the
#    cycloid gain its time?
# 2. A bead started near the bottom has almost no distance to go and almost no slope to
#    speed it. Show from $\ddot s = -(g/4a)(s - 4a)$ why the two effects cancel exactly.
# 3. The circular arc through the same two points is only 1.2 % slower than the cycloid.
#    Why is it so close? (Compare the arc's and the cycloid's slope near the bottom.)
