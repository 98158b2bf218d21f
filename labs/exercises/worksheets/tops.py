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
# # Lab 2: Tops and gyroscopes (Housner & Hudson, section 7.13)
#
# A symmetric top of mass $m$ spins at $\omega_3$ about its axis, whose point is fixed; its
# centre of mass is $l$ up the axis, its moments are $I_3$ about the axis and $I_1$ about a
# transverse axis **through the point**. Held at the tilt $\theta$ it can precess steadily at
# a rate $\Omega$ that solves
#
# $$I_1\cos\theta\,\Omega^2 - I_3\omega_3\,\Omega + m g l = 0,$$
#
# two roots, slow and fast, when $(I_3\omega_3)^2 > 4 I_1 m g l \cos\theta$ and none below.
# For a fast top the slow root tends to the *gyroscopic approximation* $m g l/(I_3\omega_3)$.
# Spinning upright, the top "sleeps" (stays up) when $(I_3\omega_3)^2 > 4 I_1 m g l$.

# %%
import numpy as np

from labs.catalog import registry
from labs.engine import compare

steady = registry().get("heavy_top_steady")
print([(p.name, p.default, p.unit) for p in steady.parameters()])

# %% [markdown]
# ## 1. Predict
# The lab's parameter is `inertia_transverse_cm`, the transverse moment about the **centre
# of mass**: the equations above want it about the point.


# %%
# TASK: steady_precession_rates
def steady_precession_rates(inertia_transverse_cm, inertia_axial, mass, g, arm, tilt, spin):
    """(slow, fast) steady-precession rates, rad/s."""
    raise NotImplementedError("your answer")


# %%
# TASK: sleeping_threshold_spin
def sleeping_threshold_spin(inertia_transverse_cm, inertia_axial, mass, g, arm):
    """Least spin at which the upright top is stable, rad/s."""
    raise NotImplementedError("your answer")


# %%
# TASK: gyroscopic_precession
def gyroscopic_precession(inertia_axial, mass, g, arm, spin):
    """Precession rate of a fast gyroscope: torque over spin momentum, rad/s."""
    raise NotImplementedError("your answer")


# %%
import labs.exercises

labs.exercises.check("tops", globals())

# %% [markdown]
# ## 2. Simulate
# Start the top exactly on the slow root (`root=0`) and on the fast one (`root=1`).

# %%
for root in (0.0, 1.0):
    result = compare.run(steady, {"root": root})
    for q in result.quantities[:2]:
        print(
            f"root {root:g}: {q.name:16s} simulated {q.simulated:.8g} "
            f"predicted {q.predicted:.8g} error {q.error:.2g}"
        )

# %% [markdown]
# ## 3. Compare: where the gyroscopic approximation fails
# The slow root against $m g l/(I_3\omega_3)$ as the spin falls toward the least spin.

# %%
import matplotlib.pyplot as plt

spins = np.linspace(45, 400, 30)  # the least spin here is 41.2 rad/s
point = {
    k: steady.params().__dict__[k]
    for k in ("inertia_transverse_cm", "inertia_axial", "mass", "g", "arm", "tilt")
}
try:
    slow = [steady_precession_rates(spin=s, **point)[0] for s in spins]
    approx = [
        gyroscopic_precession(point["inertia_axial"], point["mass"], point["g"], point["arm"], s)
        for s in spins
    ]
    plt.plot(spins, np.array(approx) / np.array(slow) - 1)
    plt.xlabel("spin [rad/s]")
    plt.ylabel("gyroscopic approximation / slow root - 1")
    plt.show()
except NotImplementedError:
    print("write the functions first")

# %%
import labs.view

labs.view.notebook(steady, compare.run(steady))

# %% [markdown]
# ## 4. Explain
# 1. Below what spin does the gyroscopic approximation err by more than 1 %? Why does it
#    always underestimate (or overestimate) the slow root?
# 2. Run `dynlab run heavy_top_steady --integrator implicit`. How far off is the precession,
#    and why does only RK4 keep a fast-spinning ball joint accurate?
# 3. `dynlab run sleeping_top`: how sharply does the upright top lose stability at the
#    threshold? What does the tilt do just below it?
