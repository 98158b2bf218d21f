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
# # Lab 8: The projectile (Housner & Hudson, section 4.2; the resisting medium of 4.1)
#
# A particle leaves level ground at the speed $v_0$ and the angle $\alpha$ above the
# horizontal (in **radians** everywhere in this lab: $\pi/4$ is 45 degrees). Without drag the
# two components are independent: $x = v_0\cos\alpha\,t$, $z = v_0\sin\alpha\,t - gt^2/2$.
# Setting $z = 0$ gives the time of flight, setting $\dot z = 0$ the greatest height, and the
# range is $x$ at the landing.
#
# With a *linear* drag $\mathbf F = -c\,\mathbf v$ (along $-\mathbf v$, opposite to the
# velocity, $c$ in N s/m) on the mass $m$, each component still moves on its own:
# $m\dot v_x = -c v_x$ and $m\dot v_z = -mg - c v_z$. Each velocity component relaxes at the
# rate $k = c/m$ (1/s; the time constant is $m/c$) towards its terminal value ($0$ and
# $-g/k$). Integrate once for $x(t)$; integrate $v_z$ up to $v_z = 0$ for the height. The
# landing time with drag solves a transcendental equation ($\beta(1 - e^{-kT}) = kT$,
# $\beta = 1 + k v_0\sin\alpha/g$); you are given it in the tasks that need it.

# %%
import math

from labs.catalog import registry
from labs.engine import compare

projectile = registry().get("projectile")
print([(p.name, p.default, p.unit) for p in projectile.parameters()])

# %% [markdown]
# ## 1. Predict
#
# Write the five functions. The checker calls them at many more launches than the examples
# printed below (steep and flat, strong and light drag, other planets' gravity) and compares
# with the book's formulas and with the simulation.


# %%
# TASK: range_free
def range_free(speed, angle, g):
    """Drag-free range on level ground, m; angle in radians above the horizontal."""
    raise NotImplementedError("your answer")


# %%
# TASK: flight_time_free
def flight_time_free(speed, angle, g):
    """Drag-free time of flight from launch to landing on level ground, s."""
    raise NotImplementedError("your answer")


# %%
# TASK: apex_free
def apex_free(speed, angle, g):
    """Drag-free greatest height above the ground, m."""
    raise NotImplementedError("your answer")


# %%
# TASK: apex_drag
def apex_drag(speed, angle, g, drag, mass):
    """Greatest height with the linear drag -drag * v on `mass` (drag > 0), m."""
    raise NotImplementedError("your answer")


# %%
# TASK: horizontal_distance
def horizontal_distance(speed, angle, drag, mass, time):
    """Horizontal distance x at `time` s with the linear drag -drag * v (drag > 0), m."""
    raise NotImplementedError("your answer")


# %%
try:
    print("drag-free at 20 m/s, 45 degrees:")
    print("  range", range_free(20.0, math.pi / 4, 9.81), "m")
    print("  time of flight", flight_time_free(20.0, math.pi / 4, 9.81), "s")
    print("  apex", apex_free(20.0, math.pi / 4, 9.81), "m")
    print("with c = 0.5 N s/m on 1 kg:")
    print("  apex", apex_drag(20.0, math.pi / 4, 9.81, 0.5, 1.0), "m")
    print("  x after 1 s", horizontal_distance(20.0, math.pi / 4, 0.5, 1.0, 1.0), "m")
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.exercises

labs.exercises.check("projectile", globals())

# %% [markdown]
# ## 2. Simulate
#
# The lab adds the drag at every stage of its RK4 step and measures each number from the
# trajectory alone: the landing is the crossing of $z = 0$ on the interpolated path, the
# range the $x$ there, the height the greatest $z$.

# %%
runs = {
    "no drag": compare.run(projectile, {"drag": 0.0}),
    "drag": compare.run(projectile, {"drag": 0.5}),
}
measured = {label: {q.name: q.simulated for q in r.quantities} for label, r in runs.items()}
for label, result in runs.items():
    for q in result.quantities:
        print(f"{label:8s} {q.name:15s} simulated {q.simulated:.9g}  predicted {q.predicted:.9g}")

# %% [markdown]
# ## 3. Compare
#
# Your numbers against the simulation. With drag, the range is your `horizontal_distance` at
# the measured landing time.

# %%
try:
    free, drag = measured["no drag"], measured["drag"]
    ours = range_free(20, math.pi / 4, 9.81)
    print(f"range, no drag: simulated {free['range']:.9g}, yours {ours:.9g}")
    print(
        f"apex with drag: simulated {drag['apex_height']:.9g}, "
        f"yours {apex_drag(20, math.pi / 4, 9.81, 0.5, 1.0):.9g}"
    )
    landing = drag["time_of_flight"]
    print(
        f"range with drag: simulated {drag['range']:.9g}, yours at the measured landing "
        f"{horizontal_distance(20, math.pi / 4, 0.5, 1.0, landing):.9g}"
    )
except NotImplementedError:
    print("write the functions above first")

# %% [markdown]
# The range against the angle (`dynlab sweep projectile --vary angle=0.1:1.5:29 --plot
# range.png` draws the whole curve from one batched run):

# %%
sweep = [0.45, 0.55, 0.62, 0.7, 0.785398]
ranges = [
    next(q.simulated for q in compare.run(projectile, {"angle": a}).quantities if q.name == "range")
    for a in sweep
]
for a, r in zip(sweep, ranges, strict=True):
    print(f"angle {a:.3f} rad = {math.degrees(a):5.1f} degrees: range {r:.4f} m")

# %%
import labs.view

labs.view.notebook(projectile, runs["drag"])

# %% [markdown]
# ## 4. Explain
#
# 1. Without drag, why do the launches at $\alpha$ and $\pi/2 - \alpha$ land at the same
#    place? Which one is in the air longer?
# 2. With drag the best angle is below 45 degrees (the sweep above peaks near 0.62 rad,
#    35.5 degrees, at the lab's defaults). Explain why: what does the drag take from a
#    steep, long flight that it takes less of from a flat, short one? (Hint: $x(T) =
#    (v_{x0}/k)(1 - e^{-kT})$ can never exceed $v_{x0}/k$, however long the flight.)
# 3. The apex with drag comes *before* half the time of flight. Why is the descent slower
#    than the climb?
# 4. As $c \to 0$ your `apex_drag` should tend to `apex_free`. Try $c = 10^{-6}$: how many
#    digits are left, and why (which two large terms cancel)?
