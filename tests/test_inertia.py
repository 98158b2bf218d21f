"""Moments and products of inertia: the closed forms against independent integrations,
MuJoCo's compiled inertia against them, principal axes of a composite body, refusals.

Tiers: analytic (scipy quadratures of r^2 dm over each solid, the square pyramid's
textbook m s^2/10, the pyramid on a polygon against its tetrahedra in exact rational
arithmetic, the parallel-axis theorem against point masses, rotation invariants);
compiled model (several parameter points within their derived tolerances, the mesh cone
graded against its float32 vertices' own pyramid and its margins over the facet range,
its 1/n^2 approach to the smooth cone, the principal axis of a box alone is its own
turn); refusals.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from sampling import random_points
from scipy import integrate

from analytic import inertia as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.build import build_model
from labs.engine.errors import InputError
from labs.engine.tolerance import EPS, SAFETY
from labs.inertia.inertia import (
    CONE_FIXED_ULPS,
    CONE_H,
    CONE_R,
    MJ_NORM_SLACK,
    PRODUCT_REST_ULPS,
    _composite_parts,
    _tensor,
    body_tensor,
    cone_vertices,
    stored_cone,
)

SYSTEM = registry().get("inertia")


# ---- analytic ---------------------------------------------------------------------------
def test_solid_and_shell_sphere_against_quadrature():
    r, rho = 0.3, 2.0
    # solid: slices at height z carry disks of radius a(z) = sqrt(r^2 - z^2), I = a^2/2 dm
    moment = integrate.quad(lambda z: rho * math.pi * (r * r - z * z) ** 2 / 2, -r, r)[0]
    mass = integrate.quad(lambda z: rho * math.pi * (r * r - z * z), -r, r)[0]
    assert mass == pytest.approx(theory.sphere_mass(rho, r), rel=1e-13)
    assert moment == pytest.approx(theory.solid_sphere_moment(mass, r), rel=1e-13)
    # shell: rings at polar angle t, distance r sin t from the axis
    shell = integrate.quad(
        lambda t: rho * 2 * math.pi * r * r * math.sin(t) * (r * math.sin(t)) ** 2, 0, math.pi
    )[0]
    m_shell = theory.shell_mass(rho, r)
    assert shell == pytest.approx(theory.shell_sphere_moment(m_shell, r), rel=1e-13)


def test_box_cylinder_and_cone_against_triple_quadrature():
    a, b, c, rho = 0.4, 0.2, 0.1, 3.0
    izz = integrate.tplquad(
        lambda z, y, x: rho * (x * x + y * y), -a / 2, a / 2, -b / 2, b / 2, -c / 2, c / 2
    )[0]
    box = theory.box_moments(theory.box_mass(rho, a, b, c), a, b, c)
    assert izz == pytest.approx(box[2], rel=1e-12)
    r, length = 0.05, 0.3
    # cylinder about a diameter (x) through its centre, cylindrical coordinates (s, phi, z)
    ixx = integrate.tplquad(
        lambda z, phi, s: rho * s * ((s * math.sin(phi)) ** 2 + z * z),
        0,
        r,
        0,
        2 * math.pi,
        -length / 2,
        length / 2,
    )[0]
    m_cyl = theory.cylinder_mass(rho, r, length)
    assert ixx == pytest.approx(theory.cylinder_moments(m_cyl, r, length)[1], rel=1e-12)
    # cone, base on z = 0, apex at h: radius r (1 - z/h); centre of mass, then both moments
    r, h = 0.1, 0.3

    def cone(f):
        return integrate.tplquad(
            lambda s, phi, z: rho * s * f(s, phi, z),
            0,
            h,
            0,
            2 * math.pi,
            0,
            lambda z, phi: r * (1 - z / h),
        )[0]

    mass = cone(lambda s, phi, z: 1.0)
    centre = cone(lambda s, phi, z: z) / mass
    axial = cone(lambda s, phi, z: s * s)
    transverse = cone(lambda s, phi, z: (s * math.sin(phi)) ** 2 + (z - centre) ** 2)
    assert mass == pytest.approx(theory.cone_mass(rho, r, h), rel=1e-12)
    assert centre == pytest.approx(h / 4, rel=1e-12)
    expected = theory.cone_moments(mass, r, h)
    assert axial == pytest.approx(expected[0], rel=1e-12)
    assert transverse == pytest.approx(expected[1], rel=1e-12)


def test_the_square_pyramid_is_the_textbook_s2_over_10():
    # n = 4, circumradius r: side s = r sqrt 2, I_axis = m s^2/10, I_transverse about the
    # centre of mass = m (s^2/20 + 3 h^2/80)
    r, h, m = 0.1, 0.3, 2.0
    s = r * math.sqrt(2)
    axial, transverse = theory.pyramid_moments(m, r, h, 4)
    assert axial == pytest.approx(m * s * s / 10, rel=1e-14)
    assert transverse == pytest.approx(m * (s * s / 20 + 3 * h * h / 80), rel=1e-14)
    assert theory.pyramid_mass(1.0, r, h, 4) == pytest.approx(s * s * h / 3, rel=1e-14)
    # and the pyramid tends to the cone as 1/n^2
    gaps = [
        1 - theory.pyramid_moments(m, r, h, n)[0] / theory.cone_moments(m, r, h)[0]
        for n in (64, 128)
    ]
    assert gaps[0] / gaps[1] == pytest.approx(4.0, rel=1e-3)


def _exact_pyramid(ring: np.ndarray, height: float, density: float):
    """(mass, centre, tensor about it) of the pyramid with apex (0, 0, h) on the convex
    polygon ``ring`` in z = 0, in exact rational arithmetic from the floats given: the
    union of the tetrahedra (apex, v_0, v_k, v_k+1), each of volume |det|/6 with
    integral r r^T dV = V/20 (sum_i v_i v_i^T + s s^T), s the sum of its four corners."""
    apex = (Fraction(0), Fraction(0), Fraction(height))
    corners = [(Fraction(x), Fraction(y), Fraction(0)) for x, y in ring]
    volume, first = Fraction(0), [Fraction(0)] * 3
    second = [[Fraction(0)] * 3 for _ in range(3)]
    for b, c in zip(corners[1:-1], corners[2:], strict=True):
        tetra = (apex, corners[0], b, c)
        e = [[p[i] - apex[i] for i in range(3)] for p in tetra[1:]]
        det = (
            e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1])
            - e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0])
            + e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0])
        )
        v = abs(det) / 6
        s = [sum(p[i] for p in tetra) for i in range(3)]
        volume += v
        for i in range(3):
            first[i] += v * s[i] / 4
            for j in range(3):
                second[i][j] += v / 20 * (sum(p[i] * p[j] for p in tetra) + s[i] * s[j])
    centre = [f / volume for f in first]
    covariance = [
        [second[i][j] - volume * centre[i] * centre[j] for j in range(3)] for i in range(3)
    ]
    trace = sum(covariance[i][i] for i in range(3))
    tensor = [[(trace if i == j else 0) - covariance[i][j] for j in range(3)] for i in range(3)]
    rho = Fraction(density)
    return (
        float(rho * volume),
        np.array([float(c) for c in centre]),
        np.array([[float(rho * t) for t in row] for row in tensor]),
    )


#: the pyramid's closed forms against exact rational arithmetic: a few roundings a term
#: (the sine and cosine, the products, the float64 ring's own half-ulps) and numpy's
#: pairwise sums, at most 3 eps measured over n = 3 to 39, 64 ... 1024; 9 eps
PYRAMID_REL = 2e-15


@pytest.mark.parametrize("facets", [3, 8, 37, 256])
def test_the_regular_pyramid_against_its_tetrahedra(facets):
    # the regular n-gon's closed forms against the exact integral of the same solid
    vertices = np.array(cone_vertices(facets)).reshape(-1, 3)
    mass, centre, tensor = _exact_pyramid(vertices[1:, :2], CONE_H, 7800.0)
    assert theory.pyramid_mass(7800.0, CONE_R, CONE_H, facets) == pytest.approx(
        mass, rel=PYRAMID_REL
    )
    axial, transverse = theory.pyramid_moments(mass, CONE_R, CONE_H, facets)
    assert axial == pytest.approx(tensor[2, 2], rel=PYRAMID_REL)
    assert transverse == pytest.approx(tensor[0, 0], rel=PYRAMID_REL)
    assert transverse == pytest.approx(tensor[1, 1], rel=PYRAMID_REL)
    assert centre[2] == pytest.approx(CONE_H / 4, rel=PYRAMID_REL)


@pytest.mark.parametrize("facets", [3, 8, 37, 256, 1024])
def test_the_pyramid_on_the_stored_vertices_against_its_tetrahedra(facets):
    # the float32 ring is no longer regular: at odd n its centre leaves the axis (4e-10 m
    # at 37) and its tensor has products; every entry against the exact integral
    ring, height = stored_cone(facets)
    mass, centre, tensor = _exact_pyramid(ring, height, 7800.0)
    got_mass, got_centre, got_tensor = theory.polygon_pyramid(7800.0, ring, height)
    assert got_mass == pytest.approx(mass, rel=PYRAMID_REL)
    np.testing.assert_allclose(got_centre, centre, rtol=0, atol=PYRAMID_REL * CONE_H)
    np.testing.assert_allclose(got_tensor, tensor, rtol=0, atol=PYRAMID_REL * abs(tensor).max())
    np.testing.assert_allclose(np.diag(got_tensor), np.diag(tensor), rtol=PYRAMID_REL)


def test_parallel_axis_and_composite_against_point_masses():
    masses = [1.0, 3.0]
    points = [np.array([0.2, -0.1, 0.05]), np.array([-0.3, 0.4, 0.1])]
    mass, centre, tensor = theory.composite(
        [(m, c, np.zeros((3, 3))) for m, c in zip(masses, points, strict=True)]
    )
    direct = np.zeros((3, 3))
    for m, c in zip(masses, points, strict=True):
        d = c - centre
        direct += m * (d @ d * np.eye(3) - np.outer(d, d))
    np.testing.assert_allclose(tensor, direct, rtol=1e-14, atol=1e-16)
    assert mass == 4.0
    # the product of inertia P_xy = sum m x y about the centre of mass
    pxy = sum(m * (c - centre)[0] * (c - centre)[1] for m, c in zip(masses, points, strict=True))
    assert -tensor[0, 1] == pytest.approx(pxy, rel=1e-14)


def test_rotation_keeps_the_principal_moments_and_turns_the_axes():
    tensor = np.diag(theory.box_moments(2.0, 0.4, 0.1, 0.05))
    turned = theory.rotated(tensor, theory.rotation_z(0.3))
    moments, axes = theory.principal_axes(turned)
    np.testing.assert_allclose(moments, np.sort(np.diag(tensor)), rtol=1e-14)
    assert theory.in_plane_angle(axes[:, 0]) == pytest.approx(0.3, abs=1e-14)
    # P_xy of a body turned by t about z: (I_yy - I_xx) sin t cos t
    assert -turned[0, 1] == pytest.approx(
        (tensor[1, 1] - tensor[0, 0]) * math.sin(0.3) * math.cos(0.3), rel=1e-13
    )


# ---- MuJoCo's compiled model ------------------------------------------------------------
POINTS = [
    {},
    {"density": 100.0, "box_angle": -0.6, "sphere_offset": 0.0, "cone_facets": 8},
    {"density": 25000.0, "box_angle": 0.6, "sphere_offset": 0.5, "cone_facets": 1024},
    {"density": 1000.0, "box_angle": 0.0, "sphere_offset": 0.1, "cone_facets": 37},
]


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_compiled_inertia_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed


CONE_QUANTITIES = ("cone_mass", "cone_centre_height", "cone_moment_axis", "cone_moment_transverse")


@pytest.mark.parametrize("facets", [8, 64, 1024])
def test_the_cone_is_graded_against_its_stored_mesh_not_an_ideal(facets):
    # MuJoCo integrates the mesh exactly (tetrahedra) from its float32 vertices: the
    # unrounded pyramid is 4e-8 to 2e-7 off (float32's share), the smooth cone 1/n^2;
    # both lie far outside the graded tolerance (round-off), which the stored mesh meets
    result = compare.run(SYSTEM, {"cone_facets": facets})
    graded = {q.name: q for q in result.quantities if q.name in CONE_QUANTITIES}
    assert all(q.graded and q.passed for q in graded.values())
    model = build_model(SYSTEM, SYSTEM.params({"cone_facets": facets}))
    mass = theory.pyramid_mass(7800.0, CONE_R, CONE_H, facets)
    axial, transverse = theory.pyramid_moments(mass, CONE_R, CONE_H, facets)
    ideal = {
        "cone_mass": mass,
        "cone_centre_height": CONE_H / 4,
        "cone_moment_axis": axial,
        "cone_moment_transverse": transverse,
    }
    tensor = body_tensor(model, "cone")
    assert model.body("cone").mass[0] == pytest.approx(mass, rel=3e-7)
    assert tensor[2, 2] == pytest.approx(axial, rel=6e-7)
    assert tensor[0, 0] == pytest.approx(transverse, rel=6e-7)
    for name, q in graded.items():
        float32_gap = abs(q.simulated / ideal[name] - 1)
        assert float32_gap > 1e3 * q.tolerance, name
    smooth = {q.name: q for q in result.quantities if q.name.startswith("cone_smooth_")}
    assert sorted(smooth) == [
        "cone_smooth_mass",
        "cone_smooth_moment_axis",
        "cone_smooth_moment_transverse",
    ]
    for q in smooth.values():
        assert not q.graded and q.passed  # the gap within its expected size
        assert q.simulated == graded[q.name.replace("_smooth", "")].simulated
        assert q.error > 1e3 * graded[q.name.replace("_smooth", "")].tolerance


def test_the_cone_margins_over_the_facet_range():
    """The round-off walk the cone's tolerance models (labs/inertia/inertia.py
    cone_roundoff): over 64 facet counts from 8 to 1016 and four densities every cone
    quantity passes, its median margin (tolerance over error) stays within reach (5.7 for
    the centre, 8.6, 12.0 and 10.1 for the mass and moments; at least 2.07 everywhere), and
    the walk's term is needed: over n >= 520 the largest errors (12 to 27 eps) exceed the
    tolerance of the fixed ulp alone, SAFETY x CONE_FIXED_ULPS eps = 5 eps. No margin
    exceeds 100 (tests/test_tolerance_ratio.py's limit for a reason without a ``bound:``
    marker; an error of exactly 0, both sides rounding alike, is no margin and is left
    out there as here): the least error a reading can show is one ulp, eps/2 to eps of
    it, so a margin is at most 2/eps times the relative tolerance: 85 at n = 1024 for the
    mass and moments (81.6 at worst over 3000 random points, 71.0 here), 70 for the centre,
    whose h/4 = 0.075 m sits 1.2 x 2^-4 up its binade (70.0 over those points, 46.4 here)."""
    densities = (100.0, 1234.5, 7800.0, 25000.0)
    errors = {name: [] for name in CONE_QUANTITIES}
    margins = {name: [] for name in CONE_QUANTITIES}
    counts = list(range(8, 1017, 16))
    for k, facets in enumerate(counts):
        values = {"cone_facets": facets, "density": densities[k % 4]}
        for q in compare.run(SYSTEM, values).quantities:
            if q.name in CONE_QUANTITIES:
                assert q.passed, (q.name, values, q.error, q.tolerance)
                errors[q.name].append(q.error)
                margins[q.name].append(q.tolerance / q.error if q.error else math.inf)
    large = np.array(counts) >= 520
    for name in CONE_QUANTITIES:
        finite = [m for m in margins[name] if math.isfinite(m)]
        assert np.median(finite) < 20, (name, np.median(finite))
        assert max(finite) < 100, (name, max(finite))
        fixed_only = SAFETY * CONE_FIXED_ULPS * EPS
        assert np.array(errors[name])[large].max() > fixed_only, name


def test_the_cone_approaches_the_smooth_cone_as_one_over_n_squared():
    study = compare.convergence(SYSTEM)
    assert study.quantity == "cone_smooth_moment_axis"
    assert study.parameter == "cone_facets"
    assert study.parameter_values == [16.0, 32.0, 64.0, 128.0]
    assert study.observed_order == pytest.approx(-2.0, abs=0.05)


def test_a_box_alone_has_its_turn_as_principal_axis():
    # the sphere at the box's centre adds the same moment about every axis: the least
    # principal axis is the box's long axis, turned by box_angle
    for angle in (-0.5, 0.2):
        result = compare.run(SYSTEM, {"box_angle": angle, "sphere_offset": 0.0})
        measured = {q.name: q.simulated for q in result.quantities}
        assert measured["composite_principal_angle"] == pytest.approx(angle, abs=1e-13)
        assert measured["composite_centre_x"] == pytest.approx(0.0, abs=1e-16)


def test_moments_scale_with_density():
    light, heavy = (
        {q.name: q.simulated for q in compare.run(SYSTEM, {"density": d}).quantities}
        for d in (1000.0, 3000.0)
    )
    for name in ("solid_sphere_moment", "shell_sphere_moment", "box_moment_z", "cone_mass"):
        assert heavy[name] == pytest.approx(3 * light[name], rel=1e-14)
    assert heavy["composite_principal_angle"] == pytest.approx(
        light["composite_principal_angle"], abs=1e-14
    )


# ---- refusals ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"cone_facets": 10.5}, "whole number"),
        ({"cone_facets": 4}, "cone_facets"),
        ({"density": 0.0}, "density"),
        ({"box_angle": 1.0}, "box_angle"),
    ],
)
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)


def test_the_command_line_runs_it_and_refuses_a_fractional_facet_count(dynlab):
    out = dynlab("run", "inertia", "--set", "box_angle=0.2", "--json")
    assert out.code == 0, out.stderr
    document = out.json()
    angle = next(q for q in document["quantities"] if q["name"] == "composite_principal_angle")
    assert angle["passed"]
    bad = dynlab("run", "inertia", "--set", "cone_facets=10.5")
    assert bad.code == 2 and "whole number" in bad.stderr and "Traceback" not in bad.stderr


# ---- the view's ellipsoid of inertia (7.7) ----------------------------------------------


def _principal_axes_in_mujoco_order(model, p):
    """The closed-form composite's principal moments and axes, matched to MuJoCo's order
    of body_inertia (each MuJoCo moment with the closed-form moment nearest it)."""
    parts = [
        (
            theory.box_mass(p.density, 0.4, 0.1, 0.05),
            np.zeros(3),
            theory.rotated(
                np.diag(
                    theory.box_moments(theory.box_mass(p.density, 0.4, 0.1, 0.05), 0.4, 0.1, 0.05)
                ),
                theory.rotation_z(p.box_angle),
            ),
        ),
        (
            theory.sphere_mass(p.density, 0.05),
            np.array([p.sphere_offset, 0.0, 0.0]),
            np.eye(3) * theory.solid_sphere_moment(theory.sphere_mass(p.density, 0.05), 0.05),
        ),
    ]
    _, centre, tensor = theory.composite(parts)
    moments, axes = theory.principal_axes(tensor)
    order = [int(np.argmin(abs(moments - m))) for m in model.body("composite").inertia]
    return centre, moments[order], axes[:, order]


def test_the_ellipsoid_of_inertia_is_the_composites_principal_form():
    from labs.view import kinematics

    p = SYSTEM.params({"box_angle": 0.3, "sphere_offset": 0.25})
    model = build_model(SYSTEM, p)
    local, semi_axes = kinematics.inertia_ellipsoid(model, "composite")
    centre, moments, axes = _principal_axes_in_mujoco_order(model, p)
    np.testing.assert_allclose(local[:3, 3], centre, atol=1e-15)
    # each drawn axis is a principal axis (either sign), each semi-axis 1/sqrt(I)
    np.testing.assert_allclose(np.abs(np.sum(local[:3, :3] * axes, axis=0)), 1.0, atol=1e-12)
    np.testing.assert_allclose(
        semi_axes / semi_axes.max(), np.sqrt(moments.min() / moments), rtol=1e-12
    )
    # the longest along the least moment's axis, the body's extent from its centre
    # the farther of the box's bounding sphere (its half-diagonal, about the body origin)
    # and the sphere, from the centre of mass
    extent = max(abs(centre[0]) + math.sqrt(0.2**2 + 0.05**2 + 0.025**2), 0.3 - centre[0])
    assert semi_axes.max() == pytest.approx(extent, rel=1e-12)
    assert int(np.argmax(semi_axes)) == int(np.argmin(moments))


@pytest.mark.skipif(not __import__("os").path.exists("/usr/bin/chromium"), reason="no chromium")
def test_the_page_poses_the_ellipsoid_on_the_principal_axes(tmp_path):
    """In the real page (headless Chromium), the ellipsoid's shell relative to the
    composite body's node is R diag(a) at the centre of mass: three.js's own matrices."""
    pytest.importorskip("playwright.sync_api")
    from playwright.sync_api import sync_playwright

    import labs.view as view
    from labs.view.page import offline_page

    result = compare.run(SYSTEM)
    recorder, recording = view.record(SYSTEM, result)
    path = tmp_path / "inertia.html"
    path.write_text(offline_page(recording.caption, recording.system_path, recorder.messages()))
    root = recording.system_path
    with sync_playwright() as pw:
        browser = pw.chromium.launch(
            executable_path="/usr/bin/chromium", args=["--no-sandbox", "--disable-gpu"]
        )
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        page.goto(path.as_uri())
        page.wait_for_function("window.dynlab_loaded === true", polling=50, timeout=60000)
        relative = page.evaluate(
            """(p) => {
              const find = q => viewer.scene_tree.find(q.split('/').filter(x => x.length));
              const body = find(p.body).object, shell = find(p.shell).object;
              body.updateMatrixWorld(true);
              const inverse = body.matrixWorld.clone().invert();
              // the shell's object is a child of its path's node: its own matrix included
              const world = shell.children[0].matrixWorld.clone();
              return inverse.multiply(world).elements;
            }""",
            {
                "body": f"{root}/bodies/composite",
                "shell": f"{root}/overlays/inertia_ellipsoid/shell",
            },
        )
        browser.close()
    matrix = np.array(relative).reshape(4, 4).T  # three.js stores column-major
    p = SYSTEM.params()
    model = build_model(SYSTEM, p)
    centre, moments, axes = _principal_axes_in_mujoco_order(model, p)
    from labs.view import kinematics

    _, semi_axes = kinematics.inertia_ellipsoid(model, "composite")
    # float32 matrices in the page
    np.testing.assert_allclose(matrix[:3, 3], centre, atol=1e-6)
    lengths = np.linalg.norm(matrix[:3, :3], axis=0)
    np.testing.assert_allclose(lengths, semi_axes, rtol=1e-5)
    directions = matrix[:3, :3] / lengths
    np.testing.assert_allclose(np.abs(np.sum(directions * axes, axis=0)), 1.0, atol=1e-5)


# ---- the composite's product and principal angle: the quaternion's length ---------------
#: random points for the composite's margins (200 of them, 2.3 s CPU)
COMPOSITE_POINTS = random_points(SYSTEM, 200, seed=12)


def _composite_reading(values):
    p = SYSTEM.params(values)
    body = build_model(SYSTEM, p).body("composite")
    _, _, tensor = theory.composite(_composite_parts(p))
    return p, body, tensor


def test_the_compiled_quaternion_is_long_by_three_sorting_swaps():
    """MuJoCo's compiler sorts the composite's moments by three products with
    (c, 0, 0, c), c = 0.707106781186548 (2 c^2 = 1 + 6.27 eps), and leaves a length within
    mjEPS = 1e-14 of 1 as it is: |q|^2 - 1 is 18.8 eps give or take the Jacobi's own walk
    (15.2 to 22.4 eps over 6000 random points), and the product rebuilt from it reads
    2 (|q|^2 - 1) of itself long; once that is taken out, the rest is within
    PRODUCT_REST_ULPS eps ||I|| x SAFETY (2.33 eps ||I|| at worst over 6000 points). Fails
    if the compiler normalized its quaternion (|q|^2 - 1 a few eps) or the reading's
    error had another cause (the rest would be the whole error, up to 18 eps ||I||)."""
    swap = float(2 * Fraction(0.707106781186548) ** 2 - 1)
    assert swap == pytest.approx(6.27 * EPS, rel=1e-3)
    for values in COMPOSITE_POINTS[:50]:
        p, body, tensor = _composite_reading(values)
        excess = float(sum(Fraction(float(v)) ** 2 for v in body.iquat) - 1)
        assert 3 * swap - 4 * EPS < excess < 3 * swap + 4 * EPS, excess / EPS
        assert excess < 2 * MJ_NORM_SLACK
        rebuilt = -_tensor(body.inertia, body.iquat)[0, 1]
        product = -float(tensor[0, 1])
        rest = abs(rebuilt - product - 2 * excess * product)
        assert rest < SAFETY * PRODUCT_REST_ULPS * EPS * np.linalg.norm(tensor, 2), values


def test_the_composite_margins_over_random_points():
    """labs/inertia/inertia.py product_roundoff and _angle_tolerance over 200 random points:
    every product and angle passes; the median margin (tolerance over error) is at most 10
    (5.9 and 7.6 over 6000 points); margins above 100 (tests/test_tolerance_ratio.py's
    limit; both reasons say ``bound:``) are rare (0.8 % and 0.7 % of 6000 points) and only
    at small values, whose ulp lets an error fall far below the round-off's bound:
    |P_xy| < 0.05 ||I|| (0.033 measured) and |phi| < 2^-3 rad (0.062 measured; an ulp of
    phi there is at most eps/16, and SAFETY eps ||I||/gap is 5.2 to 6.6 eps); and the
    length's term is needed: the largest product errors exceed the rest's tolerance
    alone, SAFETY eps ||I|| (errors up to 18 eps ||I|| where |sin 2 phi| is near 1)."""
    margins = {"composite_product_xy": [], "composite_principal_angle": []}
    beyond_the_rest = 0
    for values in COMPOSITE_POINTS:
        result = compare.run(SYSTEM, values)
        p = SYSTEM.params(values)
        _, _, tensor = theory.composite(_composite_parts(p))
        norm = float(np.linalg.norm(tensor, 2))
        for q in result.quantities:
            if q.name not in margins:
                continue
            assert q.passed, (q.name, values, q.error, q.tolerance)
            if q.error == 0:
                continue
            margin = q.tolerance / q.error
            margins[q.name].append(margin)
            if margin > 100 and q.name == "composite_product_xy":
                assert abs(q.predicted) < 0.05 * norm, values
            if margin > 100 and q.name == "composite_principal_angle":
                assert abs(q.predicted) < 2**-3, values
            if q.name == "composite_product_xy" and q.error > SAFETY * EPS * norm:
                beyond_the_rest += 1
    for name, found in margins.items():
        assert np.median(found) <= 10, (name, np.median(found))
        assert min(found) > 1, name
        assert sum(m > 100 for m in found) <= 0.05 * len(found), name
    assert beyond_the_rest > 0
