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
# # Lab 4: Impacts (Housner & Hudson, section 4.4)
#
# In the book two bodies collide instantaneously; the *coefficient of restitution* $e$ is the
# ratio of the separating to the approaching speed, and momentum is kept:
#
# $$v_1' = \frac{m_1 v_1 + m_2 v_2 - m_2 e (v_1 - v_2)}{m_1 + m_2},\qquad
#   v_2' = \frac{m_1 v_1 + m_2 v_2 + m_1 e (v_1 - v_2)}{m_1 + m_2}.$$
#
# MuJoCo's contact is soft: a linear spring and dashpot that can only push. Its restitution
# follows from the damping ratio $\zeta$ alone, but **not** by the formula often quoted for a
# spring-dashpot: the contact ends when the force reaches zero, before the spring is back at
# its free length.

# %%
from labs.catalog import registry
from labs.engine import compare

ball = registry().get("bouncing_ball")
spheres = registry().get("two_spheres")

# %% [markdown]
# ## 1. Predict
# For `mujoco_restitution`: integrate $\ddot x + 2\zeta\omega\dot x + \omega^2 x = 0$ from
# $x = 0$, $\dot x = -v$ until the force $-(2\zeta\omega\dot x + \omega^2 x)$ returns to zero,
# on paper or numerically, and return the speed ratio.


# %%
# TASK: mujoco_restitution
def mujoco_restitution(zeta):
    """Coefficient of restitution of MuJoCo's force-limited spring-dashpot contact."""
    raise NotImplementedError("your answer")


# %%
# TASK: final_velocities
def final_velocities(mass1, mass2, velocity1, velocity2, restitution):
    """(velocity1, velocity2) after a direct central impact, m/s."""
    raise NotImplementedError("your answer")


# %%
# TASK: bounce_height
def bounce_height(drop_height, restitution, bounce):
    """Apex height after bounce number `bounce` of a ball dropped from `drop_height`, m."""
    raise NotImplementedError("your answer")


# %%
import labs.exercises

labs.exercises.check("impacts", globals())

# %% [markdown]
# ## 2. Simulate, and 3. Compare

# %%
for system in (ball, spheres):
    result = compare.run(system)
    for q in result.quantities:
        print(
            f"{system.name:14s} {q.name:22s} simulated {q.simulated:.8g} "
            f"predicted {q.predicted:.8g}"
        )

# %%
import labs.view

labs.view.notebook(ball, compare.run(ball))

# %% [markdown]
# ## 4. Explain
# 1. How far is the textbook's $e^{-\zeta\pi/\sqrt{1-\zeta^2}}$ from MuJoCo's restitution at
#    $\zeta = 0.1$? Which physical assumption makes the difference?
# 2. `dynlab run newtons_cradle`: why does a touching row of soft balls not send exactly one
#    ball out at the far end?
# 3. `dynlab run bouncing_ball --set steps_per_contact=...`: what goes wrong when a contact
#    lasts only a few steps?
