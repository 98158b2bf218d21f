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
# # Lab 7: Lagrange's equations (Housner & Hudson, sections 9.1-9.5)
#
# **The bead on a spinning hoop.** A bead slides without friction on a hoop of radius $R$
# turning at the constant rate $\omega$ about its vertical diameter; $\theta$ is measured
# from the bottom. With $T = \tfrac12 m R^2(\dot\theta^2 + \omega^2\sin^2\theta)$ and
# $V = -mgR\cos\theta$, Lagrange's equation is
#
# $$\ddot\theta = \sin\theta\,(\omega^2\cos\theta - g/R).$$
#
# Its equilibria are $\theta = 0$, $\theta = \pi$ and, **only when** $\omega^2 R > g$, the pair
# $\cos\theta_0 = g/(\omega^2 R)$. The critical rate $\omega_c = \sqrt{g/R}$ is where the
# bottom gives its stability to the off-axis pair. Linearize about each stable equilibrium
# to find the small-oscillation frequency.
#
# **Coupled pendulums.** Two equal pendulums (length $L$, bob $m$) joined by a spring $k$
# at a distance $a$ below the pivots. Linearized, the mass and stiffness matrices give two
# principal modes: in phase ($\theta_1 = \theta_2$, the spring idle) and in opposition
# ($\theta_1 = -\theta_2$, the spring stretched by $2a\theta$). Released with one pendulum
# displaced, each mode carries half the motion: the energy passes to the other pendulum and
# back with the *beat period* set by the difference of the two frequencies.

# %%
import math

from labs.catalog import registry
from labs.engine import compare

hoop = registry().get("spinning_hoop")
coupled = registry().get("coupled_pendulums")
print([(p.name, p.default, p.unit) for p in coupled.parameters()])

# %% [markdown]
# ## 1. Predict
#
# Write the four functions. The checker calls them on both sides of the critical rate and
# at couplings the worksheet never shows.


# %%
# TASK: hoop_equilibrium
def hoop_equilibrium(radius, g, spin):
    """Angle from the bottom (rad) of the bead's stable equilibrium at spin rate `spin`."""
    raise NotImplementedError("your answer")


# %%
# TASK: hoop_frequency
def hoop_frequency(radius, g, spin):
    """Angular frequency (rad/s) of small oscillations about the stable equilibrium."""
    raise NotImplementedError("your answer")


# %%
# TASK: mode_frequencies
def mode_frequencies(length, mass, g, spring_stiffness, spring_height):
    """(in-phase, in-opposition) principal angular frequencies, rad/s."""
    raise NotImplementedError("your answer")


# %%
# TASK: beat_period
def beat_period(length, mass, g, spring_stiffness, spring_height):
    """Time for the energy to pass to the other pendulum and back, s."""
    raise NotImplementedError("your answer")


# %%
try:
    critical = math.sqrt(9.81 / 0.2)
    for ratio in (0.5, 1.5):
        spin = ratio * critical
        print(
            f"w/w_c = {ratio}: theta = {hoop_equilibrium(0.2, 9.81, spin):.6f} rad, "
            f"Omega = {hoop_frequency(0.2, 9.81, spin):.6f} rad/s"
        )
    print("modes:", mode_frequencies(1.0, 1.0, 9.81, 2.0, 0.5))
    print("beat period:", beat_period(1.0, 1.0, 9.81, 2.0, 0.5))
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.exercises

labs.exercises.check("lagrange", globals())

# %% [markdown]
# ## 2. Simulate
#
# The hoop lab runs a fast spin (the bead released near $\theta_0$), a slow spin (released
# near the bottom) and the fast spin released near the bottom (it runs away to $\theta_0$).
# The coupled pendulums run each mode alone and the beat.

# %%
hoop_run = compare.run(hoop, {"radius": 0.2, "spin_ratio": 1.5, "slow_spin_ratio": 0.5})
coupled_run = compare.run(coupled)
for label, result in (("hoop", hoop_run), ("coupled", coupled_run)):
    for q in result.quantities:
        print(f"{label:8s} {q.name:20s} simulated {q.simulated:.9g}  predicted {q.predicted:.9g}")

# %% [markdown]
# ## 3. Compare

# %%
try:
    spin = 1.5 * math.sqrt(9.81 / 0.2)
    measured = {q.name: q.simulated for q in hoop_run.quantities}
    print("theta0:", measured["equilibrium_angle"], "yours:", hoop_equilibrium(0.2, 9.81, spin))
    print("Omega :", measured["off_axis_frequency"], "yours:", hoop_frequency(0.2, 9.81, spin))
    beat = next(q.simulated for q in coupled_run.quantities if q.name == "beat_period")
    print("beat  :", beat, "yours:", beat_period(1.0, 1.0, 9.81, 2.0, 0.5))
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.view

labs.view.notebook(coupled, coupled_run)

# %% [markdown]
# ## 4. Explain
#
# 1. Why does $\cos\theta_0 = g/(\omega^2 R)$ give no equilibrium below $\omega_c$? What does
#    the bead do there, and what happens to the small-oscillation frequency as
#    $\omega \to \omega_c$ from either side?
# 2. Above $\omega_c$ a bead released near the bottom leaves it as $\cosh\lambda t$. Find
#    $\lambda$ from the linearized equation and compare with the lab's `bottom_growth_rate`.
# 3. Weak coupling: how does the beat period grow as $k a^2/(m g L) \to 0$? Why does the lab
#    measure the beat from $W_1 - W_2$ rather than from one pendulum's energy?
# 4. The normal modes are $\theta_1 = \pm\theta_2$ for *equal* pendulums. What changes when
#    the bobs differ?
