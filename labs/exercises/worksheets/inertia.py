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
# # Moments of inertia, parallel axes, principal axes (Housner & Hudson, sections 7.3-7.7)
#
# A body's moment of inertia about an axis is $I = \int r^2\,dm$, $r$ the distance from the
# axis; its products of inertia are $P_{xy} = \int xy\,dm$ (7.3-7.4). About a parallel axis
# a distance $d$ from the centre of mass, $I = I_G + m d^2$ (the *parallel-axis theorem*),
# and for a composite body each part's moment about its own centre is shifted to the
# composite's centre of mass, $\bar x = \sum m_i x_i / \sum m_i$. Turning the axes by
# $\beta$ about $z$ mixes moments and products with $\cos\beta\sin\beta = \tfrac12\sin
# 2\beta$ (7.5); the axes with no product of inertia are the *principal axes*, at
# $\tan 2\theta = 2P_{xy}/(I_{yy} - I_{xx})$ in the plane (7.6), and the *ellipsoid of
# inertia* $\mathbf x^T I\,\mathbf x = 1$ has its semi-axes along them, in proportion to
# $1/\sqrt{I}$ (7.7).
#
# The lab `inertia` reads MuJoCo's compiled model: its compiler integrates each geom's mass
# from its density, shifts and turns the parts' tensors and diagonalizes the sum.

# %%
import math

from labs.catalog import registry
from labs.engine import compare

lab = registry().get("inertia")
print([(p.name, p.default, p.unit) for p in lab.parameters()])

# %% [markdown]
# ## 1. Predict
#
# Write the four functions. The checker calls them at more points than shown here and
# compares with the book's formulas and with MuJoCo's compiled inertia of the lab's
# composite (a steel box 0.4 x 0.1 x 0.05 m, 15.6 kg, and a steel sphere of radius 0.05 m,
# 4.08 kg, its centre `sphere_offset` along x from the box's).


# %%
# TASK: rod_moment_about_end
def rod_moment_about_end(mass, length):
    """A thin rod's moment of inertia about a perpendicular axis through one end, kg m^2."""
    raise NotImplementedError("your answer")


# %%
# TASK: composite_moment_z
def composite_moment_z(box_mass, a, b, sphere_mass, radius, offset):
    """Moment about z through the composite's centre of mass: a box with sides a (along x)
    and b (along y) centred at the origin, and a solid sphere centred at (offset, 0, 0)."""
    raise NotImplementedError("your answer")


# %%
# TASK: box_product_xy
def box_product_xy(mass, a, b, angle):
    """P_xy = integral of x y dm about the centre of a box of sides a, b (along its own x and
    y) turned by angle (rad) about z."""
    raise NotImplementedError("your answer")


# %%
# TASK: principal_angle
def principal_angle(moment_xx, moment_yy, product_xy):
    """Angle (rad, in (-pi/2, pi/2]) from x of the principal axis of least moment in the x-y
    plane, for the in-plane moments I_xx, I_yy and the product P_xy."""
    raise NotImplementedError("your answer")


# %%
box_mass, sphere_mass = 7800 * 0.4 * 0.1 * 0.05, 7800 * 4 / 3 * math.pi * 0.05**3
try:
    print("rod about its end, 1 kg, 1 m:", rod_moment_about_end(1.0, 1.0))
    print("composite about z:", composite_moment_z(box_mass, 0.4, 0.1, sphere_mass, 0.05, 0.3))
    print("box turned 0.4 rad, P_xy:", box_product_xy(box_mass, 0.4, 0.1, 0.4))
    print("principal angle of I_xx = 2, I_yy = 5, P_xy = 0.7:", principal_angle(2.0, 5.0, 0.7))
except NotImplementedError:
    print("write the functions above first")

# %%
import labs.exercises

labs.exercises.check("inertia", globals())

# %% [markdown]
# ## 2. Simulate
#
# The lab compiles the model and reads `body_inertia` (the principal moments) and
# `body_iquat` (the principal axes) of each body.

# %%
result = compare.run(lab, {"box_angle": 0.4, "sphere_offset": 0.3})
for q in result.quantities:
    if q.name.startswith("composite"):
        print(f"{q.name:28s} compiled {q.simulated:.12g}  predicted {q.predicted:.12g}")

# %% [markdown]
# ## 3. Compare
#
# Turn the box and watch the principal axis follow (`dynlab sweep inertia --vary
# box_angle=-0.6:0.6:13` does it in one batch), and see the ellipsoid of inertia in 3-D.

# %%
for angle in (-0.6, -0.3, 0.0, 0.3, 0.6):
    run = compare.run(lab, {"box_angle": angle, "sphere_offset": 0.3})
    measured = next(q.simulated for q in run.quantities if q.name == "composite_principal_angle")
    print(f"box turned {angle:+.1f} rad: principal axis at {measured:+.6f} rad")

# %%
import labs.view

labs.view.notebook(lab, result)

# %% [markdown]
# ## 4. Explain
#
# 1. Why is the principal axis of least moment turned *less* than the box (0.4 rad) when
#    the sphere sits on the x axis?
# 2. The ellipsoid of inertia in the view is longest along the axis of least moment. Why?
#    Which of its semi-axes does the sphere's offset lengthen?
# 3. With `sphere_offset = 0` the composite's principal axes are the box's own for every
#    turn: why does a sphere at the centre change no product of inertia?
