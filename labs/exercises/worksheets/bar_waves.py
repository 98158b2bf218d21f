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
# # Waves in an elastic bar (Housner & Hudson, sections 8.1-8.3)
#
# A bar of Young's modulus $E$ and density $\rho$ carries longitudinal waves $u(x, t)$ that
# obey $u_{tt} = c^2 u_{xx}$ with $c = \sqrt{E/\rho}$ (8.1): any shape travels along it at
# $c$ unchanged. Clamped at $x = 0$ ($u = 0$) and free at $x = L$ (no stress, $u_x = 0$),
# the bar vibrates in odd quarter waves, $\sin((2n-1)\pi x/2L)$ at
# $\omega_n = (2n-1)\pi c/2L$ (8.2). Striking a rigid wall end-on, a free bar is stopped by
# a compression wave that runs to its far end and back: it stays in contact for $2L/c$ and
# leaves at its striking speed (8.3).
#
# The labs lump the bar into $N$ masses joined by springs ($m = \rho A L/N$,
# $k = EAN/L$): `bar_waves` measures the wave speed from a pulse and the natural
# frequencies, `bar_impact` the contact with a wall. The lumped bar is the continuum's
# central difference: its long waves travel at exactly $c$, its short ones slower.

# %%
from labs.catalog import registry
from labs.engine import compare

waves = registry().get("bar_waves")
impact = registry().get("bar_impact")
print([(p.name, p.default, p.unit) for p in waves.parameters()])

# %% [markdown]
# ## 1. Predict
#
# Write the three functions for the continuous bar. The checker calls them at several
# materials and lengths (steel, aluminium, wood, rubber) and compares with the book's
# formulas and with the lumped bar's measurements.


# %%
# TASK: wave_speed
def wave_speed(youngs_modulus, density):
    """Speed c of longitudinal waves, m/s (E in Pa, rho in kg/m^3)."""
    raise NotImplementedError("your answer")


# %%
# TASK: natural_frequency
def natural_frequency(youngs_modulus, density, length, mode):
    """Angular frequency (rad/s) of mode n = 1, 2, 3, ... of a bar clamped at one end and
    free at the other."""
    raise NotImplementedError("your answer")


# %%
# TASK: contact_time
def contact_time(youngs_modulus, density, length):
    """Time (s) a free bar striking a rigid wall end-on stays in contact with it."""
    raise NotImplementedError("your answer")


# %%
try:
    print("c in steel:", wave_speed(2.0e11, 7800.0))
    print(
        "first three modes of a 1 m steel bar:",
        [natural_frequency(2.0e11, 7800.0, 1.0, n) for n in (1, 2, 3)],
    )
    print("contact time of a 1 m steel bar:", contact_time(2.0e11, 7800.0, 1.0))
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.exercises

labs.exercises.check("bar_waves", globals())

# %% [markdown]
# ## 2. Simulate
#
# `bar_waves` releases a Gaussian bump from rest (it splits into two halves running at
# $\pm c$) and times the right half between two stations; a second run starts in the three
# lowest mode shapes and fits their frequencies. `bar_impact` starts the bar touching a
# wall spring at 1 m/s and times the contact.

# %%
runs = {"waves": compare.run(waves), "impact": compare.run(impact)}
for label, result in runs.items():
    for q in result.quantities:
        print(
            f"{label:7s} {q.name:24s} simulated {q.simulated:.9g}  predicted {q.predicted:.9g}"
            f"  ({q.verdict})"
        )

# %% [markdown]
# ## 3. Compare
#
# The lumped bar against the continuum as the lumps multiply: the frequencies' gap falls as
# $1/N^2$ (the convergence study of `dynlab validate bar_waves`); the pulse's slowdown as
# $(\Delta x/\sigma)^2$.

# %%
for lumps in (50, 100, 200):
    result = compare.run(waves, {"lumps": lumps})
    q = {x.name: x for x in result.quantities}
    print(
        f"N = {lumps:3d}: fundamental {q['omega_1_continuum'].error:.2e} below the "
        f"continuum, pulse {q['wave_speed'].error:.2e} slow"
    )

# %%
import labs.view

labs.view.notebook(impact, runs["impact"])

# %% [markdown]
# ## 4. Explain
#
# 1. The pulse in the lumped bar arrives late by $\Delta x^2/(8\sigma^2)$ of its travel
#    time. Why does a narrower pulse (smaller $\sigma$) suffer more?
# 2. The wall force in the view rings about the continuum's plateau $Z v$ ($Z = EA/c$).
#    What rings, and at about what frequency?
# 3. Why does a stiffer wall spring (`wall_stiffness` above 2) not bring the lumped bar's
#    contact closer to $2L/c$, but end it almost at once?
