"""Moments and products of inertia, parallel and rotated axes, principal axes.

Housner & Hudson 7.3-7.7: MuJoCo's compiler integrates each geom's mass distribution from
its density (a closed form per primitive, a sum over tetrahedra for a mesh, the surface for
``shellinertia``), moves the parts' tensors to the body's centre of mass (parallel axes),
turns them into the body's frame (rotated axes) and diagonalizes the sum: ``body_inertia``
holds the principal moments and ``body_iquat`` the principal axes. The lab reads those
arrays only and compares them with the textbook's formulas.

Tolerances. A primitive's moment is a few floating-point operations: its error is a few
ulps of its size, and a composite's eigen-decomposition adds a few ulps of the tensor's
norm (over the gap between moments, for an axis); the product of inertia, rebuilt from
the principal form, carries the compiled quaternion's length, which MuJoCo leaves up to
1e-14 from 1 (:func:`product_roundoff`). The cone is a mesh: a pyramid on a
regular n-gon, whose moments differ from the cone's by O(1/n^2) (``analytic.inertia.
pyramid_moments``), and whose vertices MuJoCo stores in float32 (the spec's ``uservert``).
The cone's graded quantities (``cone_mass``, ``cone_centre_height``, ``cone_moment_axis``,
``cone_moment_transverse``; until this lab graded them against the smooth cone at SAFETY x
that gap, a gap to an idealization, now ``cone_smooth_*``, informational) compare MuJoCo's
values with the exact mass properties of the mesh as stored: the pyramid on the
float32-rounded vertices (``analytic.inertia.polygon_pyramid``), so what is left is
double round-off (:func:`cone_roundoff`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import inertia as theory
from labs.engine.overlays import InertiaEllipsoid
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, SAFETY

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: double precision's unit round-off
EPS = float(np.finfo(float).eps)
#: float32's: MuJoCo stores a mesh's vertices in single precision
EPS32 = float(np.finfo(np.float32).eps)
#: ulps between MuJoCo's and the closed form's moment of a primitive, at worst: each side
#: is a product and quotient of at most six rounded factors (density, pi, powers of the
#: sizes, the fraction), each rounding within half an ulp, 3 eps relative a side, 6
#: between the two (2.3 measured at worst over 180 parameter points; 0 at many, where
#: both round alike: 13 % to 43 % of 3000 random points, the box's moments the most). A
#: nonzero error is at least one ulp, eps/2 of the value, so the margin (tolerance over
#: error) is at most 12 (12.0 measured over those points)
PRIMITIVE_ULPS = 6
#: the shell's wall thickness (m): its surface density is the density times this
SHELL_WALL = 0.001

# the model's sizes (m): full lengths, radii (models/inertia/README.md)
SPHERE_R = 0.1
BOX = (0.4, 0.2, 0.1)
CYLINDER_R, CYLINDER_L = 0.05, 0.3
ROD_R, ROD_L = 0.005, 0.5
DISK_R, DISK_T = 0.1, 0.004
CONE_R, CONE_H = 0.1, 0.3
COMPOSITE_BOX = (0.4, 0.1, 0.05)
COMPOSITE_SPHERE_R = 0.05


@dataclass(frozen=True)
class InertiaParams:
    density: float = param(
        7800.0, unit="kg/m^3", min=100.0, max=25000.0, description="density of every solid"
    )
    box_angle: float = param(
        0.4,
        unit="rad",
        min=-0.6,
        max=0.6,
        description="the composite's box turned about z by this angle",
    )
    sphere_offset: float = param(
        0.3,
        unit="m",
        min=0.0,
        max=0.5,
        description="the composite's sphere: its centre this far along x from the box's",
    )
    cone_facets: float = param(
        256,
        unit="1",
        min=8,
        max=1024,
        description="side facets of the cone's mesh (a pyramid on a regular n-gon)",
        integer=True,
    )


def _primitive_tolerance(p: InertiaParams, dt: float) -> float:
    return PRIMITIVE_ULPS * EPS


_PRIMITIVE_REASON = (
    "a closed form per primitive in double precision; each side is a product "
    "and quotient of at most six rounded factors, each within half an ulp: "
    "$3 \\epsilon$ a side, $6 \\epsilon$ between MuJoCo's compiler and the closed form, "
    "$\\epsilon = 2.2 \\times 10^{-16}$ (often both round alike: error 0)"
)


def cone_error_estimates(p: InertiaParams) -> dict[str, float]:
    """The mesh's relative gap to the smooth cone, per quantity, and float32's share: the
    expected size of the informational ``cone_smooth_*`` gaps (no SAFETY: a gap is shown,
    not graded), keyed by the mesh quantity's name.

    The mesh is a right pyramid on a regular n-gon inscribed in the base circle: its mass
    is low by 1 - sin(2 pi/n)/(2 pi/n) ~ (2 pi/n)^2/6 and its r^2 terms by
    (2/3) sin^2(pi/n) (``analytic.inertia.pyramid_moments``); the centre of mass stays at
    h/4. The vertices in float32 move each coordinate by up to half an ulp, 6e-8 of it:
    h = 0.3 m rounds up by 4.0e-8 of itself (mass and axial moment in proportion, the
    transverse moment's h^2 term by three times that), the ring's roundings move the area
    and moments by less (a vertex moves them only across its neighbours' chord): 1.5
    float32 ulps measured at worst against the exact pyramid over n = 8, 37, 256, 1024;
    5 float32 ulps cover it.
    """
    n = int(p.cone_facets)
    smooth_mass = theory.cone_mass(p.density, CONE_R, CONE_H)
    mesh_mass = theory.pyramid_mass(p.density, CONE_R, CONE_H, n)
    smooth = theory.cone_moments(smooth_mass, CONE_R, CONE_H)
    mesh = theory.pyramid_moments(mesh_mass, CONE_R, CONE_H, n)
    float32 = 5 * EPS32
    return {
        "cone_mass": abs(mesh_mass / smooth_mass - 1) + float32,
        "cone_moment_axis": abs(mesh[0] / smooth[0] - 1) + float32,
        "cone_moment_transverse": abs(mesh[1] / smooth[1] - 1) + float32,
    }


def _cone_gap(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: InertiaParams, dt: float) -> float:
        return cone_error_estimates(p)[name]

    return tolerance


_CONE_GAP_REASON = (
    "the mesh is a pyramid on a regular n-gon: mass low by $(2\\pi/n)^2/6$, the $r^2$ "
    "terms by $(2/3)\\sin^2(\\pi/n)$ (exact gap from the pyramid's closed form), plus "
    "float32 vertices ($5 \\epsilon_{32}$); falls as $1/n^2$ (the convergence study)"
)

#: ulps of a cone quantity outside the compiler's running sums: each side's last
#: products and quotient, MuJoCo's eigen-decomposition and R diag R^T (the closed form
#: alone is within 2 eps of exact rational arithmetic over n = 3 to 1024; at n <= 16,
#: where the sums' walk is under an ulp, 3 eps measured at worst between the two sides)
CONE_FIXED_ULPS = 1
#: the running sums a cone quantity carries: a mass or a moment one (its own), the
#: centre of mass two (a first moment over the volume)
CONE_SUMS = {
    "cone_mass": 1,
    "cone_centre_height": 2,
    "cone_moment_axis": 1,
    "cone_moment_transverse": 1,
}


def cone_roundoff(p: InertiaParams, sums: int) -> float:
    """The relative round-off, without SAFETY, between MuJoCo's compiled mass properties of
    the stored mesh and ``analytic.inertia.polygon_pyramid`` of the same float32 vertices:
    eps (CONE_FIXED_ULPS + sqrt(2 n s)/6), s the running sums the quantity carries.

    MuJoCo's compiler adds each of the hull's N = 2n - 2 triangles (n sides, n - 2 in the
    base) into one running double sum a property (the volume, the centre, the second
    moments). Each addition rounds by up to half an ulp of the partial sum, which grows
    about linearly to the total S; the roundings, of random size and sign (uniform:
    variance ulp^2/12), walk: rms eps S sqrt(sum_k (k/N)^2/12) = eps S sqrt(N/36), so
    eps sqrt(2n)/6 relative, and sqrt(2) more for a ratio of two sums (the centre). The
    closed form's sums add terms of one sign from float32 factors, whose products are
    exact in double precision: a few ulps, flat in n. Measured against it over n = 8 to
    1024 at densities 100, 1234.5, 7800 and 25000 kg/m^3 (4068 points), in units of the
    walk: rms 0.92 (mass), 0.94 (centre), 0.79 (axial), 0.83 (transverse), at most 3.3,
    3.2, 3.5, 3.4, the rms growing as sqrt(n) (the mass's rms over sqrt(n) flat at 0.17 to
    0.19 eps from n = 16 to 1024) and the sign at random with n; error 0 at 6-9 % of the
    points (both sides round alike). SAFETY x this leaves margins (tolerance over error)
    of at least 1.8 and a median of 9-11 over those points. At most 2/eps times the
    relative tolerance (the least error a reading shows is one ulp, eps/2 to eps of it):
    85 at n = 1024, 81.6 at worst over 3000 random points (70.0 for the centre, h/4 sitting
    1.2 x 2^-4 up its binade), so the tolerance is no worst-case bound far above its error
    (tests/test_tolerance_ratio.py leaves a reading of exactly 0 out of the margins).
    """
    n = int(p.cone_facets)
    return EPS * (CONE_FIXED_ULPS + math.sqrt(2 * n * sums) / 6)


def _cone_tolerance(name: str):  # noqa: ANN202 - a tolerance function for Quantity
    def tolerance(p: InertiaParams, dt: float) -> float:
        return SAFETY * cone_roundoff(p, CONE_SUMS[name])

    return tolerance


_CONE_REASON = (
    "the exact pyramid on the mesh's float32 vertices, as MuJoCo stores them; "
    "MuJoCo's compiler adds the hull's $2n - 2$ triangles into one running sum a "
    "property, each addition rounding by up to half an ulp of the partial sum: a walk of "
    "rms $\\epsilon \\sqrt{2n}/6$ ($\\sqrt{2}$ more for the centre, a ratio of two sums), "
    "plus $1 \\epsilon$ outside the sums; " + f"x{SAFETY:g} (often both round alike: error 0)"
)


def _composite_parts(p: InertiaParams) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """The composite's box and sphere as (mass, centre, tensor about the centre)."""
    box_mass = theory.box_mass(p.density, *COMPOSITE_BOX)
    box = theory.rotated(
        np.diag(theory.box_moments(box_mass, *COMPOSITE_BOX)), theory.rotation_z(p.box_angle)
    )
    sphere_mass = theory.sphere_mass(p.density, COMPOSITE_SPHERE_R)
    sphere = np.eye(3) * theory.solid_sphere_moment(sphere_mass, COMPOSITE_SPHERE_R)
    return [
        (box_mass, np.zeros(3), box),
        (sphere_mass, np.array([p.sphere_offset, 0.0, 0.0]), sphere),
    ]


def _composite(p: InertiaParams) -> tuple[float, np.ndarray, np.ndarray]:
    return theory.composite(_composite_parts(p))


#: MuJoCo's compiler's mjuu_normvec leaves a vector whose length is within mjEPS = 1e-14 of 1
#: as it is (user_util.cc): the length of a quaternion it has "normalized" is 1 to within this
MJ_NORM_SLACK = 1e-14
#: ulps of the tensor's norm a rebuilt product of inertia carries besides the quaternion's
#: length (:func:`product_roundoff`): 0.60 rms, 2.33 at worst over 6000 random points
PRODUCT_REST_ULPS = 1
#: Jacobi rotations (MuJoCo's eigen-decomposition) find the eigenvalues of a positive
#: definite matrix to a few ulps of each (high relative accuracy, Demmel and Veselic
#: 1992): 5 ulps measured at worst; SAFETY x 6
EIGENVALUE_ULPS = SAFETY * 6
#: an eigenvector turns by the round-off over the gap to the next eigenvalue, eps |I|/gap:
#: the principal angle's error in those units 0.92 rms, 3.28 at worst over 6000 random
#: points (:func:`_angle_tolerance`); SAFETY x 1
EIGENVECTOR_ULPS = SAFETY * 1


def product_roundoff(p: InertiaParams) -> float:
    """The composite's product of inertia's round-off (kg m^2) between the lab's reading
    of MuJoCo's principal form and the closed form: 4 mjEPS |P_xy| + SAFETY eps ||I||.

    The reading rebuilds the tensor R diag(I_k) R^T from ``body_inertia`` and
    ``body_iquat``; ``mju_quat2Mat``'s entries are quadratic in q and assume |q| = 1, so R is
    |q|^2 times a rotation and the rebuilt tensor |q|^4 times the tensor: every entry, P_xy
    included, is off by (|q|^4 - 1) ~ 2 (|q|^2 - 1) of itself. MuJoCo's compiler (mjuu_eig3)
    sorts the moments into decreasing order by quaternion products with (c, 0, 0, c),
    c = 0.707106781186548, 4.4e-16 above 1/sqrt(2): each swap multiplies |q|^2 by
    2 c^2 = 1 + 6.27 eps, and mjuu_normvec leaves a length within mjEPS = 1e-14 of 1 as it
    is. The composite's Jacobi leaves its moments ascending (least about x, greatest
    about z): three swaps, |q|^2 - 1 = 18.8 eps, measured 15.2 to 22.4 eps (median 18.9)
    over 6000 random points, so the product reads 38 eps of itself long, the error's
    eps ||I|| (2 + 20 |sin 2 phi|) envelope (|P_xy| = (I_2 - I_1) |sin 2 phi|/2, phi the
    principal angle, I_2 - I_1 = 0.76 to 0.97 ||I|| here). MuJoCo's principal form
    itself is within 1.8 eps ||I|| of the exact closed form (600 points, exact rational
    arithmetic). The length's term is bounded by the code, |q| - 1 <= mjEPS:
    4 mjEPS |P_xy| = 180 eps of it, 4.8x the three swaps'. The rest, R's entries
    rounding (sums of four products of the quaternion's ~0.7 components: about an ulp
    each, met by moments up to ||I||), the rebuild's and the closed form's products:
    0.60 rms, 2.33 at worst eps ||I|| once 2 (|q|^2 - 1) P_xy is taken out; SAFETY x 1 ulp
    of it. Margins (tolerance over error) over 6000 random points: median 5.9, at least
    3.7; 49 above 100 (at most 1.07e3), all at |P_xy| < 0.033 ||I|| with errors under
    0.1 eps ||I||: the rest's round-off is random below its bound, and where P_xy is
    small its ulp, the least error a reading shows, is far below eps ||I||.
    """
    _, _, tensor = _composite(p)
    product = abs(float(tensor[0, 1]))
    norm = float(np.linalg.norm(tensor, 2))
    return 4 * MJ_NORM_SLACK * product + SAFETY * PRODUCT_REST_ULPS * EPS * norm


def _tensor_tolerance(p: InertiaParams, dt: float) -> float:
    return product_roundoff(p)


def _moment_tolerance(p: InertiaParams, dt: float) -> float:
    return EIGENVALUE_ULPS * EPS


def _angle_tolerance(p: InertiaParams, dt: float) -> float:
    """SAFETY eps ||I||/(I_2 - I_1) (rad): the tensor's round-off, about an ulp of its norm on
    either side (MuJoCo's rounded R, the closed form's eigh), turns the axis by that over
    the gap to the next moment. The quaternion's length (:func:`product_roundoff`) scales
    both entries of an axis alike and leaves its angle. Over 6000 random points the error
    is 0.92 rms, 3.28 at worst of eps ||I||/gap (flat in phi: 0.75 eps median, 4 eps at
    worst, ||I||/gap = 1.03 to 1.31 here); margins median 7.6, at least 1.5; 44 above 100
    (at most 368), all at |phi| < 0.062 rad with errors under 0.05 eps: the round-off is
    random below its bound, and one ulp of a small phi is far below eps."""
    moments = np.linalg.eigvalsh(_composite(p)[2])
    gap = float(moments[1] - moments[0])
    return EIGENVECTOR_ULPS * EPS * float(moments[-1]) / gap


_TENSOR_REASON = (
    f"{BOUND} rebuilt from MuJoCo's principal form, whose quaternion the compiler leaves "
    "within $10^{-14}$ of unit length (its three sorting swaps lengthen $|q|^2$ by "
    "$18.8 \\epsilon$): $4 \\times 10^{-14} |P_{xy}|$ bounds that, plus "
    f"x{SAFETY:g} an ulp of $\\lVert I \\rVert$ for the rest (measured at most "
    "$2.3 \\epsilon \\lVert I \\rVert$); the rest's round-off is random below it, and a "
    "small $P_{xy}$'s ulp is far below $\\epsilon \\lVert I \\rVert$: margins above 100 "
    "where $|P_{xy}| < 0.033 \\lVert I \\rVert$ (49 of 6000 random points)"
)
_EIGEN_REASON = (
    "Jacobi rotations give a positive definite tensor's eigenvalues to a few ulps of "
    "each: $6 \\epsilon$, " + f"x{SAFETY:g}"
)
_ANGLE_REASON = (
    f"{BOUND} an eigenvector turns by the tensor's round-off (an ulp of its norm) over the "
    "gap between its moment and the next: $\\epsilon \\lVert I \\rVert / (I_2 - I_1)$, "
    f"x{SAFETY:g} (measured at most 3.3 of that); the round-off is random below it, and one "
    "ulp of a small angle is far below $\\epsilon$: margins above 100 where "
    "$|\\phi| < 0.062$ rad (44 of 6000 random points)"
)


#: ulps of x_c = m_s d/(m_b + m_s) between MuJoCo's compiler and the closed form, at
#: worst: each side rounds the sphere's mass rho (4/3) pi r^3 (five roundings, 2.5 eps),
#: the box's rho (2a)(2b)(2c) (2 eps), their sum (3 eps with its parts') and the product
#: and quotient (1 eps): 6.5 eps of x_c a side, 13 between the two (2.2 measured at worst
#: over 300 random points; 0 at 33 % of 3000, the margin at most 26, one ulp's: 26.0)
CENTRE_ULPS = 13


def _centre_tolerance(p: InertiaParams, dt: float) -> float:
    return CENTRE_ULPS * EPS * abs(float(_composite(p)[1][0]))


_CENTRE_REASON = (
    "a mass-weighted mean of the two parts' centres, $m_s d/(m_b + m_s)$; each "
    "side rounds the sphere's mass (five roundings, $2.5 \\epsilon$), the box's "
    "($2 \\epsilon$), their sum and the quotient: $6.5 \\epsilon$ of $x_c$ a side at "
    "worst, $13 \\epsilon |x_c|$ between MuJoCo's compiler and the closed form"
)


def _q(name: str, unit: str, description: str, tolerance, reason: str, **kw) -> Quantity:  # noqa: ANN001
    return Quantity(
        name, unit, description, kw.pop("error_kind", "relative"), tolerance, reason, **kw
    )


SOLIDS = (
    "solid_sphere",
    "box",
    "cylinder",
    "rod",
    "disk",
    "cone",
    "composite_box",
    "composite_sphere",
)


@closed_form_cache(maxsize=64)
def cone_vertices(facets: int) -> tuple[float, ...]:
    """The cone's mesh: its apex and ``facets`` points on the base circle, flattened (m);
    a function of the facets alone, kept for the last 64 counts asked (each model's edit
    and the prediction ask for it: 2 x 257 sines and cosines, 65 us at 256 facets, load
    13, where the spec's copy of it is 13 us), immutable."""
    vertices = [0.0, 0.0, CONE_H]
    for k in range(facets):
        angle = 2.0 * math.pi * k / facets
        vertices += [CONE_R * math.cos(angle), CONE_R * math.sin(angle), 0.0]
    return tuple(vertices)


def stored_cone(facets: int) -> tuple[np.ndarray, float]:
    """The cone's mesh as MuJoCo stores it, its vertices rounded to float32 (the spec's
    ``uservert``): the base's (n, 2) ring in z = 0 and the apex's height over the origin
    (0.3 m rounds to 0.30000001192 m). Each float32 coordinate moves by at most half an
    ulp, 3.7e-9 m on the ring, far inside the ring's sagitta between neighbours
    r (1 - cos(2 pi/n)) = 1.9e-6 m at n = 1024: the ring stays convex and the mesh is the
    pyramid on it (MuJoCo integrates the convex hull)."""
    vertices = np.asarray(cone_vertices(facets), dtype=np.float32).astype(float).reshape(-1, 3)
    return vertices[1:, :2], float(vertices[0, 2])


def body_tensor(model: mujoco.MjModel, body: str) -> np.ndarray:
    """The compiled inertia tensor about the body's centre of mass, in the body's frame:
    R diag(body_inertia) R^T, R the rotation of ``body_iquat``."""
    import mujoco

    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
    return _tensor(model.body_inertia[index], model.body_iquat[index])


def _tensor(inertia: np.ndarray, iquat: np.ndarray) -> np.ndarray:
    """R diag(inertia) R^T, R the rotation of the unit quaternion ``iquat``."""
    import mujoco

    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, iquat)
    rotation = rotation.reshape(3, 3)
    return rotation @ np.diag(inertia) @ rotation.T


#: the bodies :meth:`Inertia.measure` reads
_BODIES = (
    "solid_sphere",
    "shell_sphere",
    "box",
    "cylinder",
    "rod",
    "disk",
    "cone",
    "composite",
)


@register
class Inertia(System):
    name = "inertia"
    title = "Moments and products of inertia, principal axes"
    section = "7.3-7.7"
    tags = ("rigid body", "inertia", "compiled model")
    model_file = "inertia/inertia.xml"
    Params = InertiaParams
    named_elements = (
        *SOLIDS,
        "shell_sphere",
        "composite",
        "cone",
    )
    notes = (
        "Nothing moves: every value is read from MuJoCo's compiled model (body_mass, "
        "body_ipos, body_inertia, body_iquat), which the compiler integrates from the geoms' "
        "density. The rod and the disk are MuJoCo cylinders: the thin-rod $m L^2/12$ and "
        "thin-disk $m r^2/4$ are their limits and are shown as gaps, not graded. The shell "
        f"uses MuJoCo's shellinertia, whose density is per unit area: a {SHELL_WALL * 1000:g} "
        "mm wall of the solid's density. The cone is a mesh, a pyramid on a regular n-gon "
        "whose vertices MuJoCo keeps in float32: its mass, centre and moments are graded "
        "against that pyramid's exact ones (from the rounded vertices; round-off is left), "
        "and its gaps to the smooth cone (cone_smooth_*) are shown, not graded: they fall "
        "as $1/n^2$ (the convergence study doubles $n$). The composite (a box turned about "
        "z and a sphere along x, one body) shows the parallel-axis theorem, rotated axes "
        "and its principal axes."
    )
    quantities = (
        _q(
            "solid_sphere_moment",
            "kg m^2",
            "solid sphere about a diameter, $(2/5) m r^2$",
            _primitive_tolerance,
            _PRIMITIVE_REASON,
        ),
        _q(
            "shell_sphere_moment",
            "kg m^2",
            "thin shell about a diameter, $(2/3) m r^2$",
            _primitive_tolerance,
            _PRIMITIVE_REASON,
        ),
        _q(
            "box_moment_x",
            "kg m^2",
            "box about its x axis, $m (b^2 + c^2)/12$",
            _primitive_tolerance,
            _PRIMITIVE_REASON,
        ),
        _q(
            "box_moment_z",
            "kg m^2",
            "box about its z axis, $m (a^2 + b^2)/12$",
            _primitive_tolerance,
            _PRIMITIVE_REASON,
        ),
        _q(
            "cylinder_moment_axis",
            "kg m^2",
            "cylinder about its axis, $m r^2/2$",
            _primitive_tolerance,
            _PRIMITIVE_REASON,
        ),
        _q(
            "cylinder_moment_diameter",
            "kg m^2",
            "cylinder about a diameter through its centre, $m (3 r^2 + L^2)/12$",
            _primitive_tolerance,
            _PRIMITIVE_REASON,
        ),
        _q(
            "rod_thin_moment",
            "kg m^2",
            "rod (a cylinder, r/L = 0.01) against the thin rod's $m L^2/12$",
            lambda p, dt: 3 * ROD_R**2 / ROD_L**2,
            "the cylinder's $m r^2/4$ beyond the thin rod: $3 r^2/L^2$",
            graded=False,
        ),
        _q(
            "disk_thin_moment",
            "kg m^2",
            "disk (a cylinder, t/r = 0.04) about a diameter against the thin disk's $m r^2/4$",
            lambda p, dt: DISK_T**2 / (3 * DISK_R**2),
            "the cylinder's $m t^2/12$ beyond the thin disk: $t^2/(3 r^2)$",
            graded=False,
        ),
        _q(
            "cone_mass",
            "kg",
            "mesh cone's mass against its pyramid's, $\\rho A h/3$ (A the float32 n-gon's area)",
            _cone_tolerance("cone_mass"),
            _CONE_REASON,
        ),
        _q(
            "cone_centre_height",
            "m",
            "mesh cone's centre of mass above its base against its pyramid's, h/4",
            _cone_tolerance("cone_centre_height"),
            _CONE_REASON,
        ),
        _q(
            "cone_moment_axis",
            "kg m^2",
            "mesh cone about its axis against its pyramid's, $\\rho J_{zz} h/5$ "
            "($J_{zz}$ the n-gon's polar moment of area; $3 m r^2/10$ for the smooth cone)",
            _cone_tolerance("cone_moment_axis"),
            _CONE_REASON,
        ),
        _q(
            "cone_moment_transverse",
            "kg m^2",
            "mesh cone about a transverse axis through its centre of mass against its "
            "pyramid's, $\\rho (J_{yy}/5 + A h^2/80) h$ ($3 m r^2/20 + 3 m h^2/80$ for the "
            "smooth cone)",
            _cone_tolerance("cone_moment_transverse"),
            _CONE_REASON,
        ),
        _q(
            "cone_smooth_mass",
            "kg",
            "mesh cone's mass against the smooth cone's $\\rho \\pi r^2 h/3$",
            _cone_gap("cone_mass"),
            _CONE_GAP_REASON,
            graded=False,
        ),
        _q(
            "cone_smooth_moment_axis",
            "kg m^2",
            "mesh cone about its axis against the smooth cone's $3 m r^2/10$",
            _cone_gap("cone_moment_axis"),
            _CONE_GAP_REASON,
            graded=False,
        ),
        _q(
            "cone_smooth_moment_transverse",
            "kg m^2",
            "mesh cone about a transverse axis through its centre of mass against the smooth "
            "cone's $3 m r^2/20 + 3 m h^2/80$",
            _cone_gap("cone_moment_transverse"),
            _CONE_GAP_REASON,
            graded=False,
        ),
        _q(
            "composite_centre_x",
            "m",
            "composite's centre of mass along x, $m_s d/(m_b + m_s)$",
            _centre_tolerance,
            _CENTRE_REASON,
            error_kind="absolute",
        ),
        _q(
            "composite_product_xy",
            "kg m^2",
            "composite's product of inertia $P_{xy} = \\sum x y\\, dm$ about its centre of mass "
            "(rotated box plus the parallel-axis shift of both parts)",
            _tensor_tolerance,
            _TENSOR_REASON,
            error_kind="absolute",
        ),
        _q(
            "composite_moment_least",
            "kg m^2",
            "composite's least principal moment",
            _moment_tolerance,
            _EIGEN_REASON,
        ),
        _q(
            "composite_moment_greatest",
            "kg m^2",
            "composite's greatest principal moment",
            _moment_tolerance,
            _EIGEN_REASON,
        ),
        _q(
            "composite_principal_angle",
            "rad",
            "angle from x of the composite's principal axis of least moment (in the x-y plane)",
            _angle_tolerance,
            _ANGLE_REASON,
            error_kind="absolute",
        ),
    )
    #: the composite's ellipsoid of inertia (7.7) with its principal axes: the least
    #: moment's axis, turned from x by composite_principal_angle, is its longest
    overlays = (
        InertiaEllipsoid(
            "inertia_ellipsoid",
            body="composite",
            role="marker",
            description="the composite's ellipsoid of inertia on its principal axes "
            "(semi-axes in proportion to 1/sqrt(I))",
        ),
    )
    #: the mesh cone's gap to the smooth cone against the facets: order -2 (1/n^2)
    convergence = Convergence(
        "cone_smooth_moment_axis",
        factors=(1 / 16, 1 / 8, 1 / 4, 1 / 2),
        expected_order=-2.0,
        parameter="cone_facets",
    )
    #: the report's sweep: the composite's principal angle and moments against the box's turn
    report_sweep = ("box_angle", -0.6, 0.6, 13)

    def convergence_at(self, p: InertiaParams) -> Convergence:
        """Rungs at whole counts m, 2m, 4m, 8m, m = max(16, floor(n/16)) (16 to 128 at the
        default 256): n/16 of a seeded 725 facets is 45.3 (the mesh built int() of it while
        the fit was told 45.3) and of 21 facets 1.3, a mesh that does not compile."""
        m = max(16, int(p.cone_facets) // 16)
        factors = tuple(k * m / p.cone_facets for k in (1, 2, 4, 8))
        return dataclasses.replace(self.convergence, factors=factors)

    def default_accuracy(self, p: InertiaParams) -> float:
        """The study's quantity's estimated error: the mesh's gap to the smooth cone's axial
        moment (its informational tolerance is that estimate itself, no SAFETY to take
        off); 2.0e-4 at the default 256 facets."""
        return cone_error_estimates(p)["cone_moment_axis"]

    def edit(self, spec: mujoco.MjSpec, p: InertiaParams) -> None:
        for name in SOLIDS:
            spec.geom(name).density = p.density
        spec.geom("shell_sphere").density = p.density * SHELL_WALL
        half = p.box_angle / 2
        spec.geom("composite_box").quat = [math.cos(half), 0.0, 0.0, math.sin(half)]
        spec.geom("composite_sphere").pos = [p.sphere_offset, 0.0, 0.0]
        spec.mesh("cone").uservert = cone_vertices(int(p.cone_facets))

    def timestep(self, p: InertiaParams) -> float:
        return 1e-3  # nothing moves; one step keeps the engine's run uniform

    def duration(self, p: InertiaParams) -> float:
        return 1e-3

    def measure(self, trajectories: list[Trajectory], p: InertiaParams) -> dict[str, float]:
        import mujoco

        model = trajectories[0].model
        # the compiled mass properties by body index, each array read once (a named view
        # ``model.body(name)`` is 4-8 us, and the measurement read 16: 0.1 ms of a run)
        index = {name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) for name in _BODIES}
        inertia, iquat = model.body_inertia, model.body_iquat
        ipos, mass = model.body_ipos, model.body_mass

        def tensor(name: str) -> np.ndarray:
            return _tensor(inertia[index[name]], iquat[index[name]])

        box, cylinder = tensor("box"), tensor("cylinder")
        composite = tensor("composite")
        principal = inertia[index["composite"]]
        moments = np.sort(principal)
        least = int(np.argmin(principal))
        rotation = np.empty(9)
        mujoco.mju_quat2Mat(rotation, iquat[index["composite"]])
        axis = rotation.reshape(3, 3)[:, least]
        cone = tensor("cone")
        return {
            "solid_sphere_moment": float(inertia[index["solid_sphere"]][0]),
            "shell_sphere_moment": float(inertia[index["shell_sphere"]][0]),
            "box_moment_x": float(box[0, 0]),
            "box_moment_z": float(box[2, 2]),
            "cylinder_moment_axis": float(cylinder[2, 2]),
            "cylinder_moment_diameter": float(cylinder[0, 0]),
            "rod_thin_moment": float(tensor("rod")[0, 0]),
            "disk_thin_moment": float(tensor("disk")[0, 0]),
            "cone_mass": float(mass[index["cone"]]),
            "cone_centre_height": float(ipos[index["cone"]][2]),
            "cone_moment_axis": float(cone[2, 2]),
            "cone_moment_transverse": float(cone[0, 0]),
            "cone_smooth_mass": float(mass[index["cone"]]),
            "cone_smooth_moment_axis": float(cone[2, 2]),
            "cone_smooth_moment_transverse": float(cone[0, 0]),
            "composite_centre_x": float(ipos[index["composite"]][0]),
            "composite_product_xy": float(-composite[0, 1]),
            "composite_moment_least": float(moments[0]),
            "composite_moment_greatest": float(moments[-1]),
            "composite_principal_angle": theory_free_angle(axis),
        }

    def predict(self, p: InertiaParams) -> dict[str, float]:
        rho = p.density
        sphere = theory.sphere_mass(rho, SPHERE_R)
        shell = theory.shell_mass(rho * SHELL_WALL, SPHERE_R)
        box = theory.box_moments(theory.box_mass(rho, *BOX), *BOX)
        cylinder = theory.cylinder_moments(
            theory.cylinder_mass(rho, CYLINDER_R, CYLINDER_L), CYLINDER_R, CYLINDER_L
        )
        smooth_mass = theory.cone_mass(rho, CONE_R, CONE_H)
        smooth = theory.cone_moments(smooth_mass, CONE_R, CONE_H)
        mesh_mass, mesh_centre, mesh = theory.polygon_pyramid(rho, *stored_cone(int(p.cone_facets)))
        mass, centre, tensor = _composite(p)
        moments, axes = theory.principal_axes(tensor)
        return {
            "solid_sphere_moment": theory.solid_sphere_moment(sphere, SPHERE_R),
            "shell_sphere_moment": theory.shell_sphere_moment(shell, SPHERE_R),
            "box_moment_x": box[0],
            "box_moment_z": box[2],
            "cylinder_moment_axis": cylinder[0],
            "cylinder_moment_diameter": cylinder[1],
            "rod_thin_moment": theory.thin_rod_moment(
                theory.cylinder_mass(rho, ROD_R, ROD_L), ROD_L
            ),
            "disk_thin_moment": theory.thin_disk_diameter_moment(
                theory.cylinder_mass(rho, DISK_R, DISK_T), DISK_R
            ),
            "cone_mass": mesh_mass,
            "cone_centre_height": float(mesh_centre[2]),
            "cone_moment_axis": float(mesh[2, 2]),
            "cone_moment_transverse": float(mesh[0, 0]),
            "cone_smooth_mass": smooth_mass,
            "cone_smooth_moment_axis": smooth[0],
            "cone_smooth_moment_transverse": smooth[1],
            "composite_centre_x": float(centre[0]),
            "composite_product_xy": float(-tensor[0, 1]),
            "composite_moment_least": float(moments[0]),
            "composite_moment_greatest": float(moments[-1]),
            "composite_principal_angle": theory.in_plane_angle(axes[:, 0]),
        }


def theory_free_angle(axis: np.ndarray) -> float:
    """The angle (rad) in (-pi/2, pi/2] of a measured axis's x-y projection from x (an axis
    has no sign). Written here, not taken from ``analytic/``: a measurement reads no closed
    form."""
    angle = math.atan2(float(axis[1]), float(axis[0]))
    if angle <= -math.pi / 2:
        angle += math.pi
    elif angle > math.pi / 2:
        angle -= math.pi
    return angle
