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
# # Lab 6: The bicycle (Meijaard et al. 2007; beside Housner & Hudson 7.16)
#
# The rolling disk of section 7.16 stays upright above a critical spin. A bicycle with no
# rider control does better: between two speeds it rights itself. Linearized about
# upright straight rolling at speed $v$, the lean $\phi$ and the steer $\delta$ (both
# positive to the right) obey
#
# $$M\ddot q + v\,C_1\dot q + (g\,K_0 + v^2 K_2)\,q = 0,\qquad q = (\phi, \delta),$$
#
# with the benchmark bicycle's matrices below (kg m^2, kg m, kg m, kg). Solutions
# $e^{st}$ have $\det(M s^2 + v C_1 s + g K_0 + v^2 K_2) = 0$: four eigenvalues, the
# weave pair, the capsize root and the castering root. The bicycle is self-stable where
# all four have negative real parts.

# %%

from analytic.bicycle import Benchmark, matrices
from labs.catalog import registry
from labs.engine import compare

M, C1, K0, K2 = matrices()
print("M =", M, "\nC1 =", C1, "\nK0 =", K0, "\nK2 =", K2, sep="\n")
print("trail c =", Benchmark().c, "m")

eigen = registry().get("bicycle_eigenvalues")
speed_range = registry().get("bicycle_stable_range")

# %% [markdown]
# ## 1. Predict
#
# Why does a bicycle steer into its fall? Release it at rest ($v = 0$), leaning by a small
# $\phi$ with the handlebar straight: the first instant's accelerations are
# $\ddot q = -M^{-1} g K_0\, q$.


# %%
# TASK: steer_acceleration
def steer_acceleration(lean, g):
    """The steer's angular acceleration at release (rad/s^2), lean in rad, positive right."""
    raise NotImplementedError("your answer")


# %% [markdown]
# Now the stable range: write the first-order system $x' = A x$ of
# $x = (\phi, \delta, \dot\phi, \dot\delta)$ and find where its largest real part changes
# sign. The checker also grades your functions at speeds and gravities not shown here.


# %%
# TASK: growth_rate
def growth_rate(speed):
    """Largest real part of the four eigenvalues at speed v (m/s), g = 9.81, 1/s."""
    raise NotImplementedError("your answer")


# %%
# TASK: weave_speed
def weave_speed(g):
    """v_w (m/s): below it the weave grows, for gravity g (m/s^2)."""
    raise NotImplementedError("your answer")


# %%
# TASK: capsize_speed
def capsize_speed(g):
    """v_c (m/s): above it the capsize root is positive, for gravity g (m/s^2)."""
    raise NotImplementedError("your answer")


# %% [markdown]
# The trail $c$ (0.08 m: how far the steer axis meets the ground ahead of the front
# contact) makes the front wheel castor. `Benchmark(c=...)` is the benchmark bicycle with
# another trail, and `matrices(Benchmark(c=...))` its four matrices.


# %%
# TASK: weave_speed_for_trail
def weave_speed_for_trail(trail):
    """v_w (m/s) of the benchmark bicycle with trail c (m), g = 9.81."""
    raise NotImplementedError("your answer")


# %%
import labs.exercises

labs.exercises.check("bicycle", globals())

# %% [markdown]
# ## 2. Simulate, and 3. Compare

# %%
for system in (eigen, speed_range):
    result = compare.run(system)
    for q in result.quantities[:5]:
        print(
            f"{system.name:22s} {q.name:18s} simulated {q.simulated:.6g} "
            f"predicted {q.predicted:.6g}"
        )

# %%
import labs.view

labs.view.notebook(eigen, compare.run(eigen))

# %% [markdown]
# ## 4. Explain
# 1. Your `steer_acceleration` is positive for a lean to the right. Which terms of $K_0$
#    and $M$ make the front frame turn into the lean? (The front frame's centre of mass sits
#    ahead of the steer axis, and the contact force acts the trail behind it.)
# 2. Set the trail to zero (`Benchmark(c=0.0)`): what is left of the stable range? And at
#    c = 0.04 m?
# 3. Watch the free runs (`dynlab view bicycle_free_runs`): at 3 m/s the bicycle falls, at
#    5 m/s it recovers, at 8 m/s it leans over slowly. Which eigenvalue decides each?
# 4. The simulated weave is slightly less damped than the benchmark's. Read
#    `dynlab show bicycle_eigenvalues`: what in the soft contact acts like a tyre, and how
#    does the error change with the contact time constant?
