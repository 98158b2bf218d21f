"""Exercise: moments of inertia, the parallel-axis theorem and principal axes (Housner &
Hudson 7.3-7.7). Tasks, references and the typical mistakes of the topic: the moment about
the centre for the one about the end, the parallel-axis shift about the wrong point (or
left out), a product of inertia's sign and its sin 2 beta, tan 2 theta without the half."""

from __future__ import annotations

import math

import numpy as np

from analytic import inertia as theory
from labs.exercises.task import Exercise, Hypothesis, Point, SimulationCheck, Task
from labs.inertia.inertia import COMPOSITE_BOX, COMPOSITE_SPHERE_R

#: the lab's composite at its default density (steel): a box 0.4 x 0.1 x 0.05 m and a
#: sphere of radius 0.05 m
DENSITY = 7800.0
BOX_MASS = theory.box_mass(DENSITY, *COMPOSITE_BOX)
SPHERE_MASS = theory.sphere_mass(DENSITY, COMPOSITE_SPHERE_R)


def _rod_about_end(mass: float, length: float) -> float:
    return theory.thin_rod_moment(mass, length) + mass * (length / 2) ** 2


def _composite_parts(
    box_mass: float, a: float, b: float, sphere_mass: float, radius: float, offset: float
) -> list:
    box = np.diag(theory.box_moments(box_mass, a, b, 0.0))
    sphere = np.eye(3) * theory.solid_sphere_moment(sphere_mass, radius)
    return [(box_mass, np.zeros(3), box), (sphere_mass, np.array([offset, 0.0, 0.0]), sphere)]


def _composite_moment_z(box_mass, a, b, sphere_mass, radius, offset):  # noqa: ANN001, ANN202
    _, _, tensor = theory.composite(_composite_parts(box_mass, a, b, sphere_mass, radius, offset))
    return float(tensor[2, 2])


def _box_product(mass: float, a: float, b: float, angle: float) -> float:
    """P_xy = integral of x y dm of the box turned by ``angle`` about z (7.4-7.5)."""
    tensor = theory.rotated(np.diag(theory.box_moments(mass, a, b, 0.0)), theory.rotation_z(angle))
    return float(-tensor[0, 1])


def _principal_angle(moment_xx: float, moment_yy: float, product_xy: float) -> float:
    tensor = np.array(
        [
            [moment_xx, -product_xy, 0.0],
            [-product_xy, moment_yy, 0.0],
            [0.0, 0.0, moment_xx + moment_yy],
        ]
    )
    _, axes = theory.principal_axes(tensor)
    return theory.in_plane_angle(axes[:, 0])


def _lab_composite(offset: float, angle: float) -> tuple[float, float, float]:
    """(I_xx, I_yy, P_xy) of the lab's composite about its centre of mass, closed form."""
    box = theory.rotated(
        np.diag(theory.box_moments(BOX_MASS, *COMPOSITE_BOX)), theory.rotation_z(angle)
    )
    sphere = np.eye(3) * theory.solid_sphere_moment(SPHERE_MASS, COMPOSITE_SPHERE_R)
    _, _, tensor = theory.composite(
        [(BOX_MASS, np.zeros(3), box), (SPHERE_MASS, np.array([offset, 0.0, 0.0]), sphere)]
    )
    return float(tensor[0, 0]), float(tensor[1, 1]), float(-tensor[0, 1])


def _measure(quantity: str, convert) -> callable:  # noqa: ANN001
    def measure(point: Point) -> float:
        from labs.catalog import registry
        from labs.engine import compare

        result = compare.run(registry().get("inertia"), convert(point))
        return next(q.simulated for q in result.quantities if q.name == quantity)

    return measure


ROD_POINTS = tuple({"mass": m, "length": L} for m, L in ((1.0, 1.0), (0.3, 2.5), (12.0, 0.4)))
COMPOSITE_POINTS = tuple(
    {
        "box_mass": mb,
        "a": a,
        "b": b,
        "sphere_mass": ms,
        "radius": r,
        "offset": d,
    }
    for mb, a, b, ms, r, d in (
        (BOX_MASS, 0.4, 0.1, SPHERE_MASS, 0.05, 0.3),
        (2.0, 1.0, 0.5, 1.0, 0.1, 0.8),
        (5.0, 0.3, 0.3, 10.0, 0.05, 0.2),
        (1.0, 0.6, 0.2, 0.2, 0.02, 0.0),
    )
)
PRODUCT_POINTS = tuple(
    {"mass": m, "a": a, "b": b, "angle": t}
    for m, a, b, t in ((BOX_MASS, 0.4, 0.1, 0.4), (2.0, 1.0, 0.5, -0.3), (1.0, 0.6, 0.2, 1.0))
)
#: the lab's composite at two turns and offsets, and two made-up tensors
ANGLE_POINTS = tuple(
    dict(zip(("moment_xx", "moment_yy", "product_xy"), values, strict=True))
    for values in (
        _lab_composite(0.3, 0.4),
        _lab_composite(0.1, -0.5),
        (2.0, 5.0, 0.7),
        (4.0, 1.0, -0.4),
    )
)

EXERCISE = Exercise(
    name="inertia",
    title="Moments of inertia: parallel axes, a composite body, principal axes",
    section="7.3-7.7",
    worksheet="inertia.py",
    tasks=(
        Task(
            function="rod_moment_about_end",
            arguments=("mass", "length"),
            unit="kg m^2",
            description="a thin rod's moment about a perpendicular axis through one end",
            reference=_rod_about_end,
            points=ROD_POINTS,
            tolerance=1e-9,
            reason="a closed form: only roundoff separates right answers",
            hypotheses=(
                Hypothesis(
                    "about the centre",
                    lambda mass, length: mass * length**2 / 12,
                    "m L^2/12 is the moment about the centre; the end is L/2 away: add "
                    "m (L/2)^2 (the parallel-axis theorem, 7.4)",
                ),
                Hypothesis(
                    "shift only",
                    lambda mass, length: mass * length**2 / 4,
                    "m (L/2)^2 is only the shift; the parallel-axis theorem adds it to the "
                    "moment about the centre of mass, m L^2/12",
                ),
                Hypothesis(
                    "point mass at the end",
                    lambda mass, length: mass * length**2,
                    "m L^2 puts the whole mass at the far end; integrate x^2 dm along the rod",
                ),
            ),
        ),
        Task(
            function="composite_moment_z",
            arguments=("box_mass", "a", "b", "sphere_mass", "radius", "offset"),
            unit="kg m^2",
            description="moment about z through the centre of mass of a box (a by b in x-y) "
            "and a sphere whose centre is offset along x from the box's",
            reference=_composite_moment_z,
            points=COMPOSITE_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "no shift",
                    lambda box_mass, a, b, sphere_mass, radius, offset: (
                        box_mass * (a * a + b * b) / 12 + 0.4 * sphere_mass * radius**2
                    ),
                    "each part's moment is about its own centre; about the composite's centre "
                    "of mass each adds m_i d_i^2 (the parallel-axis theorem, 7.4)",
                ),
                Hypothesis(
                    "about the box's centre",
                    lambda box_mass, a, b, sphere_mass, radius, offset: (
                        box_mass * (a * a + b * b) / 12
                        + 0.4 * sphere_mass * radius**2
                        + sphere_mass * offset**2
                    ),
                    "that is the moment about the box's centre; the axis asked for passes "
                    "through the composite's centre of mass, x = m_s d/(m_b + m_s)",
                ),
                Hypothesis(
                    "shell",
                    lambda box_mass, a, b, sphere_mass, radius, offset: (
                        _composite_moment_z(box_mass, a, b, sphere_mass, radius, offset)
                        + (2 / 3 - 0.4) * sphere_mass * radius**2
                    ),
                    "(2/3) m r^2 is a thin shell's; a solid sphere's is (2/5) m r^2",
                ),
            ),
            simulation=SimulationCheck(
                measure=_measure(
                    "composite_moment_greatest",
                    lambda p: {"box_angle": 0.0, "sphere_offset": p["offset"]},
                ),
                points=(
                    {
                        "box_mass": BOX_MASS,
                        "a": 0.4,
                        "b": 0.1,
                        "sphere_mass": SPHERE_MASS,
                        "radius": 0.05,
                        "offset": 0.3,
                    },
                ),
                tolerance=1e-9,
                reason="MuJoCo's compiled greatest principal moment of the lab's composite "
                "(the z axis with the box unturned), to a few ulps (the lab's tolerance "
                "$6 \\epsilon$, x10), plus the task's",
            ),
        ),
        Task(
            function="box_product_xy",
            arguments=("mass", "a", "b", "angle"),
            unit="kg m^2",
            description="product of inertia P_xy (integral of x y dm) about the centre of a "
            "box of sides a, b turned by angle about z",
            reference=_box_product,
            points=PRODUCT_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            angles=("angle",),
            hypotheses=(
                Hypothesis(
                    "the tensor's entry",
                    lambda mass, a, b, angle: -_box_product(mass, a, b, angle),
                    "that is the tensor's off-diagonal entry I_xy = -P_xy; the product of "
                    "inertia is P_xy = integral of x y dm",
                ),
                Hypothesis(
                    "sin instead of sin 2 beta / 2",
                    lambda mass, a, b, angle: mass * (a * a - b * b) / 12 * math.sin(angle),
                    "turning the axes by beta mixes moments with cos beta sin beta = "
                    "sin(2 beta)/2 (7.5): P_xy = m (a^2 - b^2) sin(2 beta)/24",
                ),
            ),
        ),
        Task(
            function="principal_angle",
            arguments=("moment_xx", "moment_yy", "product_xy"),
            unit="rad",
            description="angle from x of the principal axis of least moment in the x-y "
            "plane, in (-pi/2, pi/2]",
            reference=_principal_angle,
            points=ANGLE_POINTS,
            tolerance=1e-9,
            reason="a closed form",
            hypotheses=(
                Hypothesis(
                    "without the half",
                    lambda moment_xx, moment_yy, product_xy: math.atan(
                        2 * product_xy / (moment_yy - moment_xx)
                    ),
                    "that is 2 theta: tan(2 theta) = 2 P_xy/(I_yy - I_xx) (7.6); halve it",
                ),
                Hypothesis(
                    "the greatest moment's axis",
                    lambda moment_xx, moment_yy, product_xy: theory.in_plane_angle(
                        np.array(
                            [
                                -math.sin(_principal_angle(moment_xx, moment_yy, product_xy)),
                                math.cos(_principal_angle(moment_xx, moment_yy, product_xy)),
                                0.0,
                            ]
                        )
                    ),
                    "tan(2 theta) has two roots a right angle apart: that one is the axis of "
                    "greatest moment; the least moment's axis is the other",
                ),
            ),
            simulation=SimulationCheck(
                measure=_measure(
                    "composite_principal_angle",
                    lambda p: {"box_angle": 0.4, "sphere_offset": 0.3},
                ),
                points=(ANGLE_POINTS[0],),
                tolerance=1e-9,
                reason="the angle of MuJoCo's compiled principal axis of least moment of the "
                "lab's composite (box turned 0.4 rad, sphere 0.3 m along x), to the round-off "
                "over the gap between moments ($2 \\epsilon \\lVert I \\rVert/(I_2 - I_1)$, "
                "x10, 1e-14), plus the task's",
            ),
        ),
    ),
)
