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
# # Lab 5: Rolling (Housner & Hudson, sections 7.11, 7.15, 7.16)
#
# A body rolling without slip down an incline of angle $\alpha$ accelerates at
# $a = g\sin\alpha/(1 + k^2/r^2)$: part of gravity's work spins it up. A solid ball launched
# sliding at $v_0$ with no spin slides until friction has spun it up to $v = \omega r$; it
# then rolls at $\tfrac57 v_0$ from $t = 2v_0/(7\mu g)$. A thin disk rolling upright is
# stable only above the critical spin $\omega^2 > g/(3a)$; above it, a small tilt wobbles.
# MuJoCo's contact is soft: the body sinks a little, rolls on a slightly smaller radius and
# creeps; the lab shows both the contact-aware and the textbook numbers.

# %%

from labs.catalog import registry
from labs.engine import compare

incline = registry().get("rolling_incline")
ball = registry().get("struck_ball")
disk = registry().get("rolling_disk_stability")

# %% [markdown]
# ## 1. Predict


# %%
# TASK: incline_acceleration
def incline_acceleration(g, alpha, inertia_ratio):
    """Acceleration rolling without slip down an incline; inertia_ratio = k^2/r^2, m/s^2."""
    raise NotImplementedError("your answer")


# %%
# TASK: roll_start_time
def roll_start_time(v0, mu, g):
    """Time at which a solid ball launched sliding with no spin starts rolling, s."""
    raise NotImplementedError("your answer")


# %%
# TASK: rolling_speed
def rolling_speed(v0):
    """Speed of that ball once it rolls, m/s."""
    raise NotImplementedError("your answer")


# %%
# TASK: critical_spin
def critical_spin(radius, g):
    """Least spin at which a thin uniform disk rolls upright stably, rad/s."""
    raise NotImplementedError("your answer")


# %%
import labs.exercises

labs.exercises.check("rolling_disk", globals())

# %% [markdown]
# ## 2. Simulate, and 3. Compare

# %%
for system in (incline, ball, disk):
    result = compare.run(system)
    for q in result.quantities[:3]:
        print(
            f"{system.name:22s} {q.name:22s} simulated {q.simulated:.8g} "
            f"predicted {q.predicted:.8g}"
        )

# %%
import labs.view

labs.view.notebook(disk, compare.run(disk))

# %% [markdown]
# ## 4. Explain
# 1. The simulated sphere accelerates slightly less than $g\sin\alpha/1.4$. Which two effects
#    of the soft contact cause it, and which way does each push?
# 2. Draw the stability diagram (`dynlab diagram rolling_disk_stability --out disk.png`). How
#    sharp is the threshold, and what does a disk just below it do?
# 3. Why must the struck ball's friction coefficient be small in this lab? (Read the lab's
#    notes: `dynlab show struck_ball`.)
