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
# # Lab 3: The gyrocompass (Housner & Hudson, section 7.14; scaled models, 1.8)
#
# A rotor of spin angular momentum $H$ whose axis is held horizontal but free to turn in
# azimuth feels the Earth turning under it. About the local north the Earth turns at
# $\Omega\cos\lambda$ (latitude $\lambda$), and the gyroscopic couple pulls the axis toward
# the meridian: it swings about north with the period
#
# $$T = 2\pi\sqrt{\frac{I_z}{H\,\Omega\cos\lambda}},$$
#
# $I_z$ the moment of inertia of all that turns in azimuth. A *pendulous* compass is held by
# gravity instead (a mass $m$ an arm $l$ below the axis): $T = 2\pi\sqrt{H/(m g l \Omega
# \cos\lambda)}$. With the real Earth rate these periods are hours: the lab runs scaled
# models (the theory of models) and maps them back.

# %%
from labs.catalog import registry
from labs.engine import compare

compass = registry().get("gyrocompass")
pendulous = registry().get("pendulous_gyrocompass")
print([(p.name, p.default, p.unit) for p in pendulous.parameters()])

# %% [markdown]
# ## 1. Predict


# %%
# TASK: horizontal_period
def horizontal_period(spin_momentum, azimuth_inertia, earth_rate, latitude):
    """North-seeking period of a gyro held horizontal, free in azimuth, s."""
    raise NotImplementedError("your answer")


# %%
# TASK: pendulous_period
def pendulous_period(spin_momentum, pendulous_moment, g, earth_rate, latitude):
    """Period of the pendulous gyrocompass, s."""
    raise NotImplementedError("your answer")


# %%
import labs.exercises

labs.exercises.check("gyrocompass", globals())

# %% [markdown]
# ## 2. Simulate, and 3. Compare
# The lab reports the simulated period and its ratio to the book's formula: the scaled Earth
# rate is not small against the spin, and the ratio shows the terms the book drops.

# %%
for system in (compass, pendulous):
    result = compare.run(system)
    for q in result.quantities[:2]:
        print(
            f"{system.name:22s} {q.name:16s} simulated {q.simulated:.8g} "
            f"predicted {q.predicted:.8g}"
        )

# %%
import labs.view

labs.view.notebook(pendulous, compare.run(pendulous))

# %% [markdown]
# ## 4. Explain
# 1. Why is there no north-seeking at the pole? What happens to the period as the latitude
#    approaches 90 degrees?
# 2. `dynlab run gyrocompass_scaled`: which dimensionless group stays constant across the
#    scaled models, and what full-scale period does it imply?
# 3. `dynlab run damped_gyrocompass`: where does the damped compass settle, and why not
#    exactly on north?
