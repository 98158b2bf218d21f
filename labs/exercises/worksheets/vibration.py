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
# # Lab 6: Vibration (Housner & Hudson, sections 5.4-5.9)
#
# A mass $m$ on a spring $k$ with a dashpot $c$ obeys $m\ddot x + c\dot x + kx = F(t)$. Free,
# it vibrates at the natural angular frequency $\omega_n = \sqrt{k/m}$ (rad/s; the frequency
# in Hz is $f = \omega_n/2\pi$, the period $T = 1/f$). The dashpot is measured against the
# critical damping $c_c = 2\sqrt{km}$ by the *damping ratio* $\zeta = c/c_c$ (a pure number;
# $c$ itself is in N s/m). Below critical the motion is a decaying oscillation at
# $\omega_d = \omega_n\sqrt{1-\zeta^2}$, and successive maxima shrink by the same factor: the
# *logarithmic decrement* $\delta = \ln(x_n/x_{n+1}) = 2\pi\zeta/\sqrt{1-\zeta^2}$.
#
# Driven by $F_0\sin\Omega t$, the steady amplitude is $X = (F_0/k)\,M(r,\zeta)$ with the
# frequency ratio $r = \Omega/\omega_n$:
#
# $$M = \frac{1}{\sqrt{(1-r^2)^2 + (2\zeta r)^2}}.$$
#
# Shaken through its base ($y = Y\sin\Omega t$, the spring *and* the dashpot acting on
# $x - y$), the mass moves with $X/Y = T(r,\zeta)$, the *transmissibility*: isolation
# ($T < 1$) only above $r = \sqrt 2$, where more damping makes it worse.

# %%
import math

from labs.catalog import registry
from labs.engine import compare

free = registry().get("free_vibration")
forced = registry().get("forced_vibration")
isolation = registry().get("vibration_isolation")
print([(p.name, p.default, p.unit) for p in free.parameters()])

# %% [markdown]
# ## 1. Predict
#
# Write the five functions. The checker calls them at many more parameters than the
# examples printed below (light and heavy damping, below and above resonance) and compares
# with the book's formulas and with the simulation.


# %%
# TASK: natural_frequency
def natural_frequency(stiffness, mass):
    """Undamped natural angular frequency omega_n, rad/s."""
    raise NotImplementedError("your answer")


# %%
# TASK: damped_frequency
def damped_frequency(stiffness, mass, damping_constant):
    """Damped natural angular frequency omega_d, rad/s; damping_constant c in N s/m."""
    raise NotImplementedError("your answer")


# %%
# TASK: log_decrement
def log_decrement(damping_ratio):
    """Logarithmic decrement delta = ln(x_n / x_n+1) of successive maxima."""
    raise NotImplementedError("your answer")


# %%
# TASK: amplitude_ratio
def amplitude_ratio(frequency_ratio, damping_ratio):
    """Steady amplitude X k / F0 under F0 sin(Omega t), r = Omega / omega_n."""
    raise NotImplementedError("your answer")


# %%
# TASK: transmissibility
def transmissibility(frequency_ratio, damping_ratio):
    """X / Y of a mass whose base moves as Y sin(Omega t)."""
    raise NotImplementedError("your answer")


# %%
try:
    print("omega_n at k = 4 pi^2 N/m, m = 1 kg:", natural_frequency(4 * math.pi**2, 1.0))
    print("omega_d with c = 0.2 pi N s/m:", damped_frequency(4 * math.pi**2, 1.0, 0.2 * math.pi))
    print("delta at zeta = 0.05:", log_decrement(0.05))
    print("M and T at r = 2, zeta = 0.1:", amplitude_ratio(2.0, 0.1), transmissibility(2.0, 0.1))
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.exercises

labs.exercises.check("vibration", globals())

# %% [markdown]
# ## 2. Simulate
#
# The labs measure each number from the trajectory alone: the damped frequency from the zero
# crossings, the decrement from the maxima, the steady amplitude and the transmissibility
# from a fit after the transient has died away.

# %%
runs = {
    "free": compare.run(free, {"damping_ratio": 0.05}),
    "forced": compare.run(forced, {"frequency_ratio": 1.0, "damping_ratio": 0.1}),
    "isolation": compare.run(isolation, {"frequency_ratio": 2.0, "damping_ratio": 0.1}),
}
for label, result in runs.items():
    for q in result.quantities:
        print(f"{label:9s} {q.name:18s} simulated {q.simulated:.9g}  predicted {q.predicted:.9g}")

# %% [markdown]
# ## 3. Compare
#
# Your functions against the simulation, and the resonance curve (`dynlab sweep
# forced_vibration --vary frequency_ratio=0.1:3:59 --plot resonance.png` draws the whole
# curve from one batched run).

# %%
try:
    measured = next(q.simulated for q in runs["forced"].quantities if q.name == "amplitude_ratio")
    print(
        f"amplitude ratio at resonance: simulated {measured:.6f}, "
        f"yours {amplitude_ratio(1.0, 0.1):.6f}"
    )
    for r in (0.5, 1.0, 1.41421356, 2.0, 3.0):
        print(
            f"r = {r:.3f}: M = {amplitude_ratio(r, 0.1):8.4f}  T = {transmissibility(r, 0.1):8.4f}"
        )
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.view

labs.view.notebook(free, runs["free"])

# %% [markdown]
# ## 4. Explain
#
# 1. A student's `natural_frequency` returns 1.0 for $k = 4\pi^2$ N/m, $m = 1$ kg. What did
#    they compute, and in which unit?
# 2. Why is the peak of $M$ a little below $r = 1$ (at $r = \sqrt{1 - 2\zeta^2}$), while the
#    phase is $\pi/2$ exactly at $r = 1$ for every damping?
# 3. Every curve $T(r, \zeta)$ passes through $T = 1$ at $r = \sqrt 2$. Show it from the
#    formula. Why does a stiffer isolator mount make isolation worse?
# 4. Measure $\delta$ from the free run's maxima yourself (`runs["free"]` holds the
#    trajectory) and recover $\zeta$. How many maxima do you need for three digits?
