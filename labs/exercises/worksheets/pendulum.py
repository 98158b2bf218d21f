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
# # Lab 1: Pendulums (Housner & Hudson, section 7.10)
#
# A simple pendulum of length $L$ released at rest from $\theta_0$ swings with the period
#
# $$T = 4\sqrt{L/g}\;K(k), \qquad k = \sin(\theta_0/2),$$
#
# where $K$ is the complete elliptic integral of the first kind. For small swings
# $K \to \pi/2$ and $T \to T_0 = 2\pi\sqrt{L/g}$. A rigid body swinging about a fixed axis
# (the *physical* pendulum) moves like a simple pendulum of length $L_{eq} = I_O/(m d)$,
# where $I_O$ is its moment of inertia about the pivot and $d$ the distance from the pivot
# to its centre of mass. Struck at the distance $q = I_O/(m d)$ from the pivot, the *center of
# percussion*, the body starts turning without any blow at the pivot.
#
# In this lab you **predict** these numbers with functions you write, **simulate** the
# systems in MuJoCo through the lab engine, **compare** the two, and **explain** where and
# why they part. Run each cell in order. Angles are in radians, everything else in SI units.

# %%
import math

import numpy as np

from labs.catalog import registry
from labs.engine import compare

simple = registry().get("simple_pendulum")
print(simple.title, "- parameters:", [p.name for p in simple.parameters()])

# %% [markdown]
# ## 1. Predict
#
# Write the four functions below. `scipy.special.ellipk(m)` takes the *parameter*
# $m = k^2$. Do not look up the lab's own `analytic` module: the checker compares against
# it, and against the simulation.


# %%
# TASK: small_angle_period
def small_angle_period(length, g):
    """Period of small swings, s."""
    raise NotImplementedError("your answer")


# %%
# TASK: period
def period(length, g, amplitude):
    """Exact period of a simple pendulum released at rest from `amplitude` (rad), s."""
    raise NotImplementedError("your answer")


# %%
# TASK: bar_period
def bar_period(bar_length, mass, pivot_offset, g):
    """Small-swing period of a thin uniform bar pivoted `pivot_offset` from its centre, s."""
    raise NotImplementedError("your answer")


# %%
# TASK: center_of_percussion
def center_of_percussion(bar_length, pivot_offset):
    """Distance from the pivot to the center of percussion of that bar, m."""
    raise NotImplementedError("your answer")


# %% [markdown]
# Check your functions (the same checker as `dynlab check pendulum FILE`):

# %%
import labs.exercises

labs.exercises.check("pendulum", globals())

# %% [markdown]
# ## 2. Simulate
#
# Run the simple pendulum at an amplitude of your choice. The engine measures the period
# from interpolated zero crossings and compares it with the closed form.

# %%
result = compare.run(simple, {"amplitude": 2.6})
for q in result.quantities:
    print(
        f"{q.name:14s} simulated {q.simulated:.8g}  predicted {q.predicted:.8g}  "
        f"error {q.error:.2g} (tolerance {q.tolerance:.2g})"
    )

# %% [markdown]
# ## 3. Compare
#
# One batched run over 40 amplitudes: the simulated period against your prediction and
# against the small-angle formula.

# %%
import matplotlib.pyplot as plt

amplitudes = np.linspace(0.05, 3.05, 40)
runs = compare.run_many(simple, [{"amplitude": float(a)} for a in amplitudes])
simulated = [next(q.simulated for q in r.quantities if q.name == "period") for r in runs]
try:
    mine = [period(1.0, 9.81, a) for a in amplitudes]
except NotImplementedError:
    mine = [np.nan] * len(amplitudes)
plt.plot(amplitudes, simulated, "o", ms=4, label="MuJoCo")
plt.plot(amplitudes, mine, "-", label="your period()")
plt.axhline(2 * math.pi * math.sqrt(1.0 / 9.81), ls="--", c="gray", label="small-angle")
plt.xlabel("amplitude [rad]")
plt.ylabel("period [s]")
plt.legend()
plt.show()

# %% [markdown]
# Watch the run in 3-D (the translucent ghost follows the small-angle solution):

# %%
import labs.view

labs.view.notebook(simple, result)

# %% [markdown]
# Move the amplitude and watch the period (needs `ipywidgets`; skip otherwise):

# %%
try:
    import ipywidgets

    def show_period(amplitude=1.0):
        run = compare.run(simple, {"amplitude": amplitude})
        measured = next(q.simulated for q in run.quantities if q.name == "period")
        print(f"simulated {measured:.6f} s, small-angle {2 * math.pi / math.sqrt(9.81):.6f} s")

    ipywidgets.interact(show_period, amplitude=(0.05, 3.1, 0.05))
except ImportError:
    print("ipywidgets is not installed: pip install 'dynlab[exercises]'")

# %% [markdown]
# ## 4. Explain
#
# 1. At what amplitude is the small-angle period 1 % short? 10 %? Read it off the plot and
#    check it with your `period()`.
# 2. Run `dynlab run simple_pendulum --integrator Euler`. Which quantity fails, and why does
#    RK4 keep the energy so much better at the same step?
# 3. The physical pendulum's bar in the lab has a width of 2 cm. By how much does that change
#    its period compared with your thin-bar formula? (Hint: $I_{cm} = m(l^2 + w^2)/12$.)
# 4. Why does the pivot feel no blow when the bar is struck at the center of percussion?
#    Write the two impulse-momentum equations (linear and angular) and solve them.
