"""Exercises: each worksheet runs headless with the reference solutions and passes its
checks; typical wrong answers fail with the right hint; misbehaving student code is
contained to its task."""

from __future__ import annotations

import dataclasses
import inspect
import textwrap

import pytest
from checkout import SOLUTIONS

import labs.exercises as exercises
from labs.exercises.checker import check_file


def worksheet_with_solutions(name: str):
    """The worksheet as a notebook, each `# TASK: f` cell replaced by the reference f."""
    import importlib.util

    import jupytext

    exercise = exercises.get(name)
    path = SOLUTIONS / f"{exercises.MODULES[name]}.py"
    spec = importlib.util.spec_from_file_location(f"solution_{name}", path)
    solution = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(solution)
    notebook = jupytext.read(exercises.WORKSHEETS / exercise.worksheet)
    replaced = set()
    for cell in notebook.cells:
        first = cell.source.splitlines()[0] if cell.source else ""
        if cell.cell_type == "code" and first.startswith("# TASK: "):
            function = first.removeprefix("# TASK: ").strip()
            module_source = inspect.getsource(solution)
            imports = "\n".join(
                line for line in module_source.splitlines() if line.startswith(("import ", "from "))
            )
            cell.source = imports + "\n\n" + inspect.getsource(getattr(solution, function))
            replaced.add(function)
    assert replaced == {t.function for t in exercise.tasks}, "a task without its cell"
    import nbformat

    notebook.cells.append(
        nbformat.v4.new_code_cell(f"assert labs.exercises.check({name!r}, globals())")
    )
    return notebook


@pytest.mark.parametrize("name", exercises.names())
def test_worksheet_runs_headless_with_the_reference_solutions(name, tmp_path):
    from nbclient import NotebookClient

    notebook = worksheet_with_solutions(name)
    NotebookClient(
        notebook,
        timeout=600,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    ).execute()
    outputs = "".join(o.get("text", "") for c in notebook.cells for o in c.get("outputs", []))
    assert "WRONG" not in outputs and "ERROR" not in outputs


@pytest.mark.parametrize("name", exercises.names())
def test_reference_solutions_pass_the_checker(name):
    exercise = exercises.get(name)
    path = SOLUTIONS / f"{exercises.MODULES[name]}.py"
    reports = check_file(exercise, path)
    assert all(r.passed for r in reports), [(r.task, r.message) for r in reports]


def student(tmp_path, source: str):
    path = tmp_path / "student.py"
    path.write_text(textwrap.dedent(source))
    return path


PENDULUM_RIGHT = """
    import math
    from scipy.special import ellipk

    def small_angle_period(length, g):
        return 2 * math.pi * math.sqrt(length / g)

    def bar_period(bar_length, mass, pivot_offset, g):
        return 2 * math.pi * math.sqrt((bar_length**2 / 12 + pivot_offset**2)
                                       / (g * pivot_offset))

    def center_of_percussion(bar_length, pivot_offset):
        return (bar_length**2 / 12 + pivot_offset**2) / pivot_offset
"""


@pytest.mark.parametrize(
    "period_body,hint",
    [
        ("return 2 * math.pi * math.sqrt(length / g)", "is it the small-angle formula?"),
        ("return 4 * math.sqrt(length / g) * ellipk(math.sin(amplitude / 2))", "parameter m = k^2"),
        (
            "return 4 * math.sqrt(length / g) * ellipk(math.sin(amplitude) ** 2)",
            "half the amplitude",
        ),
        (
            "return 4 * math.sqrt(length / g) * ellipk(math.sin(math.radians(amplitude) / 2) ** 2)",
            "radians",
        ),
        (
            "return 2 * math.pi * 4 * math.sqrt(length / g) * ellipk(math.sin(amplitude / 2) ** 2)",
            "factor of 2 pi",
        ),
    ],
)
def test_typical_wrong_periods_get_their_hint(tmp_path, period_body, hint):
    path = student(
        tmp_path,
        PENDULUM_RIGHT
        + f"""
    def period(length, g, amplitude):
        {period_body}
    """,
    )
    reports = {r.task: r for r in check_file(exercises.get("pendulum"), path)}
    assert reports["period"].status == "wrong"
    assert hint in reports["period"].hint, reports["period"].hint
    assert reports["bar_period"].passed and reports["center_of_percussion"].passed


def test_inertia_about_the_centre_instead_of_the_pivot(tmp_path):
    path = student(
        tmp_path,
        """
        import math
        def bar_period(bar_length, mass, pivot_offset, g):
            return 2 * math.pi * math.sqrt(bar_length**2 / 12 / (g * pivot_offset))
    """,
    )
    report = {r.task: r for r in check_file(exercises.get("pendulum"), path)}["bar_period"]
    assert report.status == "wrong" and "about the pivot" in report.hint


@pytest.mark.parametrize(
    "body,message",
    [
        ("raise ValueError('oops')", "ValueError: oops"),
        ("return float('nan')", "NaN"),
        ("return (1.0, 2.0)", "must return one number"),
        ("return 'two seconds'", "must return one number"),
        ("while True: pass", "time limit"),
    ],
)
def test_misbehaving_code_is_contained_to_its_task(tmp_path, body, message):
    path = student(
        tmp_path,
        PENDULUM_RIGHT
        + f"""
    def period(length, g, amplitude):
        {body}
    """,
    )
    reports = {r.task: r for r in check_file(exercises.get("pendulum"), path, time_limit=3)}
    assert reports["period"].status == "error"
    assert message in reports["period"].message, reports["period"].message
    assert reports["small_angle_period"].passed and reports["bar_period"].passed


def test_wrong_signature_and_missing_function(tmp_path):
    path = student(
        tmp_path,
        """
        import math
        def small_angle_period(L):
            return 2 * math.pi * math.sqrt(L / 9.81)
    """,
    )
    reports = {r.task: r for r in check_file(exercises.get("pendulum"), path)}
    assert "wrong arguments" in reports["small_angle_period"].message
    assert "defines no function period()" in reports["period"].message


def test_a_file_that_does_not_run(tmp_path):
    path = student(tmp_path, "import math\nthis is not python\n")
    reports = check_file(exercises.get("pendulum"), path)
    assert all(r.status == "error" and "does not run" in r.message for r in reports)


def test_the_check_command(dynlab, tmp_path):
    path = student(tmp_path, PENDULUM_RIGHT)
    text = dynlab("check", "pendulum", str(path))
    assert text.code == 1 and "hint" not in text.stdout.split("period(")[0]
    document = dynlab("check", "pendulum", str(path), "--json").json()
    assert document["exercise"] == "pendulum" and document["passed"] is False
    assert {t["task"] for t in document["tasks"]} == {
        "small_angle_period",
        "period",
        "bar_period",
        "center_of_percussion",
    }
    good = dynlab("check", "pendulum", str(SOLUTIONS / "pendulum.py"), "--json")
    assert good.code == 0 and good.json()["passed"] is True
    bad = dynlab("check", "no_such", str(path))
    assert bad.code == 2 and "valid: pendulum" in bad.stderr and bad.stdout == ""
    missing = dynlab("check", "pendulum", str(tmp_path / "nope.py"))
    assert missing.code == 2 and "no such file" in missing.stderr


TOPIC_MISTAKES = [
    (
        "vibration",
        "natural_frequency",
        "def natural_frequency(stiffness, mass):\n"
        "    return math.sqrt(stiffness / mass) / (2 * math.pi)",
        "frequency f in Hz",
    ),
    (
        "vibration",
        "damped_frequency",
        "def damped_frequency(stiffness, mass, damping_constant):\n"
        "    return math.sqrt(stiffness / mass) * math.sqrt(1 - damping_constant**2)",
        "not the damping ratio",
    ),
    (
        "vibration",
        "damped_frequency",
        "def damped_frequency(stiffness, mass, damping_constant):\n"
        "    return math.sqrt(stiffness / mass)",
        "damping slows the vibration",
    ),
    (
        "vibration",
        "log_decrement",
        "def log_decrement(damping_ratio):\n    return 2 * math.pi * damping_ratio",
        "light-damping form",
    ),
    (
        "vibration",
        "amplitude_ratio",
        "def amplitude_ratio(frequency_ratio, damping_ratio):\n"
        "    return 1 / abs(1 - frequency_ratio**2)",
        "infinite at resonance",
    ),
    (
        "vibration",
        "transmissibility",
        "def transmissibility(frequency_ratio, damping_ratio):\n"
        "    r, z = frequency_ratio, damping_ratio\n"
        "    return math.sqrt(1 + (2 * z * r) ** 2) / math.sqrt((1 - r) ** 2 + (2 * z * r) ** 2)",
        "r squared inside the first bracket",
    ),
    (
        "vibration",
        "transmissibility",
        "def transmissibility(frequency_ratio, damping_ratio):\n"
        "    r, z = frequency_ratio, damping_ratio\n"
        "    return 1 / math.sqrt((1 - r**2) ** 2 + (2 * z * r) ** 2)",
        "through the dashpot as well as the spring",
    ),
    (
        "lagrange",
        "hoop_equilibrium",
        "def hoop_equilibrium(radius, g, spin):\n    return math.acos(g / (spin**2 * radius))",
        "only above the critical rate",
    ),
    (
        "lagrange",
        "hoop_equilibrium",
        "def hoop_equilibrium(radius, g, spin):\n"
        "    ratio = g / (spin**2 * radius)\n"
        "    return math.asin(ratio) if ratio < 1 else 0.0",
        "not sin",
    ),
    (
        "lagrange",
        "hoop_frequency",
        "def hoop_frequency(radius, g, spin):\n    return math.sqrt(g / radius - spin**2)",
        "bottom is unstable",
    ),
    (
        "lagrange",
        "mode_frequencies",
        "def mode_frequencies(length, mass, g, spring_stiffness, spring_height):\n"
        "    return math.sqrt(g / length), math.sqrt(g / length + 2 * spring_stiffness / mass)",
        "not at the bob",
    ),
    (
        "lagrange",
        "beat_period",
        "def beat_period(length, mass, g, spring_stiffness, spring_height):\n"
        "    w1 = math.sqrt(g / length)\n"
        "    w2 = math.sqrt(g / length + 2 * spring_stiffness * spring_height**2"
        " / (mass * length**2))\n"
        "    return math.pi / (w2 - w1)",
        "reach the other pendulum",
    ),
]


@pytest.mark.parametrize("name,task,source,hint", TOPIC_MISTAKES)
def test_typical_mistakes_of_vibration_and_lagrange_get_their_hint(name, task, source, hint):
    from labs.exercises.checker import check_namespace

    namespace = {"math": __import__("math")}
    exec(source, namespace)
    exercise = exercises.get(name)
    only = dataclasses.replace(exercise, tasks=(exercise.task(task),))
    (report,) = check_namespace(only, namespace)
    assert report.status in ("wrong", "error"), report.message
    assert hint in report.hint, (report.message, report.hint)


PARTICLE_MISTAKES = [
    (
        "projectile",
        "range_free",
        "def range_free(speed, angle, g):\n"
        "    return speed**2 * math.sin(2 * math.radians(angle)) / g",
        "converted as if it were degrees",
    ),
    (
        "projectile",
        "range_free",
        "def range_free(speed, angle, g):\n    return speed**2 * math.sin(angle) / g",
        "= sin(2 alpha)",
    ),
    (
        "projectile",
        "horizontal_distance",
        "def horizontal_distance(speed, angle, drag, mass, time):\n"
        "    return speed * math.cos(angle) * time",
        "it acts along -v",
    ),
    (
        "projectile",
        "horizontal_distance",
        "def horizontal_distance(speed, angle, drag, mass, time):\n"
        "    tau = drag / mass\n"
        "    return speed * math.cos(angle) * tau * (1 - math.exp(-time / tau))",
        "time constant m/c",
    ),
    (
        "projectile",
        "apex_drag",
        "def apex_drag(speed, angle, g, drag, mass):\n"
        "    k = mass / drag\n"
        "    vz = speed * math.sin(angle)\n"
        "    return vz / k - g / k**2 * math.log(1 + k * vz / g)",
        "k = c/m",
    ),
    (
        "kepler",
        "orbit_period",
        "def orbit_period(mu, radius, speed):\n    return 2 * math.pi * math.sqrt(radius**3 / mu)",
        "not the radius at the start",
    ),
    (
        "kepler",
        "period",
        "def period(mu, semi_major_axis):\n"
        "    G = 6.674e-11\n"
        "    return 2 * math.pi * math.sqrt(semi_major_axis**3 / (G * mu))",
        "mu is already G M",
    ),
    (
        "kepler",
        "period",
        "def period(mu, semi_major_axis):\n    return math.sqrt(semi_major_axis**3 / mu)",
        "a whole orbit is 2 pi",
    ),
    (
        "kepler",
        "orbit_period",
        "def orbit_period(mu, radius, speed):\n"
        "    a = mu / (2 * mu / radius - speed**2)\n"
        "    return math.sqrt(a**3 / mu)",
        "2 pi radians",
    ),
    (
        "kepler",
        "perihelion",
        "def perihelion(semi_major_axis, eccentricity):\n"
        "    return semi_major_axis * (1 + eccentricity)",
        "that is the aphelion",
    ),
    (
        "kepler",
        "aphelion",
        "def aphelion(semi_major_axis, eccentricity):\n"
        "    return semi_major_axis * (1 - eccentricity)",
        "that is the perihelion",
    ),
    (
        "charged_particle",
        "cyclotron_radius",
        "def cyclotron_radius(charge, mass, field, speed, angle_to_field):\n"
        "    return speed * math.sin(angle_to_field) * charge * field / mass",
        "r = v/omega with omega = q B/m",
    ),
    (
        "charged_particle",
        "cyclotron_radius",
        "def cyclotron_radius(charge, mass, field, speed, angle_to_field):\n"
        "    return mass * speed / (charge * field)",
        "v x B turns just the component across the field",
    ),
    (
        "charged_particle",
        "cyclotron_period",
        "def cyclotron_period(charge, mass, field):\n    return mass / (charge * field)",
        "a whole turn is 2 pi",
    ),
    (
        "charged_particle",
        "cyclotron_period",
        "def cyclotron_period(charge, mass, field):\n"
        "    return 2 * math.pi * charge * field / mass",
        "a heavier particle turns more slowly",
    ),
    (
        "charged_particle",
        "drift_speed",
        "def drift_speed(electric, field):\n    return electric * field",
        "E B is not a speed",
    ),
]


@pytest.mark.parametrize("name,task,source,hint", PARTICLE_MISTAKES)
def test_typical_mistakes_of_the_particle_labs_get_their_hint(name, task, source, hint):
    from labs.exercises.checker import check_namespace

    namespace = {"math": __import__("math")}
    exec(source, namespace)
    exercise = exercises.get(name)
    only = dataclasses.replace(exercise, tasks=(exercise.task(task),))
    (report,) = check_namespace(only, namespace)
    assert report.status in ("wrong", "error"), report.message
    assert hint in report.hint, (report.message, report.hint)


#: inertia, bar waves, brachistochrone: each typical mistake gets its own hint
CHAPTER_7_8_9_MISTAKES = [
    (
        "inertia",
        "rod_moment_about_end",
        "def rod_moment_about_end(mass, length):\n    return mass * length**2 / 12",
        "the moment about the centre",
    ),
    (
        "inertia",
        "rod_moment_about_end",
        "def rod_moment_about_end(mass, length):\n    return mass * length**2 / 4",
        "only the shift",
    ),
    (
        "inertia",
        "composite_moment_z",
        "def composite_moment_z(box_mass, a, b, sphere_mass, radius, offset):\n"
        "    return box_mass * (a**2 + b**2) / 12 + 0.4 * sphere_mass * radius**2",
        "each adds m_i d_i^2",
    ),
    (
        "inertia",
        "composite_moment_z",
        "def composite_moment_z(box_mass, a, b, sphere_mass, radius, offset):\n"
        "    return (box_mass * (a**2 + b**2) / 12 + 0.4 * sphere_mass * radius**2\n"
        "            + sphere_mass * offset**2)",
        "the moment about the box's centre",
    ),
    (
        "inertia",
        "box_product_xy",
        "def box_product_xy(mass, a, b, angle):\n"
        "    return -mass * (a**2 - b**2) * math.sin(2 * angle) / 24",
        "I_xy = -P_xy",
    ),
    (
        "inertia",
        "box_product_xy",
        "def box_product_xy(mass, a, b, angle):\n"
        "    return mass * (a**2 - b**2) * math.sin(angle) / 12",
        "sin(2 beta)/2",
    ),
    (
        "inertia",
        "principal_angle",
        "def principal_angle(moment_xx, moment_yy, product_xy):\n"
        "    return math.atan(2 * product_xy / (moment_yy - moment_xx))",
        "that is 2 theta",
    ),
    (
        "bar_waves",
        "wave_speed",
        "def wave_speed(youngs_modulus, density):\n    return youngs_modulus / density",
        "E/rho is c squared",
    ),
    (
        "bar_waves",
        "natural_frequency",
        "def natural_frequency(youngs_modulus, density, length, mode):\n"
        "    return mode * math.pi * math.sqrt(youngs_modulus / density) / length",
        "odd quarter waves: (2n - 1) pi c/(2L)",
    ),
    (
        "bar_waves",
        "natural_frequency",
        "def natural_frequency(youngs_modulus, density, length, mode):\n"
        "    return mode * math.pi * math.sqrt(youngs_modulus / density) / (2 * length)",
        "right for the fundamental",
    ),
    (
        "bar_waves",
        "natural_frequency",
        "def natural_frequency(youngs_modulus, density, length, mode):\n"
        "    return (2 * mode - 1) * math.sqrt(youngs_modulus / density) / (4 * length)",
        "frequency f in Hz",
    ),
    (
        "bar_waves",
        "contact_time",
        "def contact_time(youngs_modulus, density, length):\n"
        "    return length / math.sqrt(youngs_modulus / density)",
        "relief wave has come back",
    ),
    (
        "brachistochrone",
        "cycloid_time",
        "def cycloid_time(a, g):\n    return 4 * math.pi * math.sqrt(a / g)",
        "whole oscillation",
    ),
    (
        "brachistochrone",
        "cycloid_time",
        "def cycloid_time(a, g):\n    return math.sqrt(4 * a / g)",
        "free fall of the height 2a",
    ),
    (
        "brachistochrone",
        "chute_time",
        "def chute_time(a, g):\n    return math.sqrt(2 * a * math.sqrt(math.pi**2 + 4) / g)",
        "only g sin(beta)",
    ),
    (
        "brachistochrone",
        "tautochrone_time",
        "def tautochrone_time(a, g, start_fraction):\n"
        "    return (1 - start_fraction) * math.pi * math.sqrt(a / g)",
        "does not depend on the amplitude",
    ),
]


@pytest.mark.parametrize("name,task,source,hint", CHAPTER_7_8_9_MISTAKES)
def test_typical_mistakes_of_inertia_waves_and_curves_get_their_hint(name, task, source, hint):
    from labs.exercises.checker import check_namespace

    namespace = {"math": __import__("math")}
    exec(source, namespace)
    exercise = exercises.get(name)
    only = dataclasses.replace(exercise, tasks=(exercise.task(task),))
    (report,) = check_namespace(only, namespace)
    assert report.status in ("wrong", "error"), report.message
    assert hint in report.hint, (report.message, report.hint)


def test_the_vibration_checks_take_the_labs_tolerance_at_its_point(registry, monkeypatch):
    """The worksheet's simulation checks were the lab's tolerances at its old step written
    as literals (3e-7, 1.1e-6): a lab whose default step moved (free_vibration at T/61)
    failed its own reference solutions. Now each check is the lab's tolerance at the
    point, at the step it takes there, plus the task's share; and it follows the step."""
    from labs.engine import compare
    from labs.exercises.vibration import EXERCISE, TASK_SHARE

    checks = [t.simulation for t in EXERCISE.tasks if t.simulation is not None]
    assert checks and all(c.lab_tolerance for c in checks)
    natural = next(t for t in EXERCISE.tasks if t.function == "natural_frequency").simulation
    measure, point = natural.measure, natural.points[0]
    system = registry.get(measure.system)
    lab = compare.run(system, dict(measure.convert(point)))
    q = next(q for q in lab.quantities if q.name == "natural_frequency")
    assert natural.measured(point) == (q.simulated, q.tolerance + TASK_SHARE)
    # twice the step: RK4's h^4 error model gives 16 times the lab's share
    step = system.timestep
    monkeypatch.setattr(system, "timestep", lambda p: 2 * step(p))
    coarse = natural.measured(point)[1] - TASK_SHARE
    assert coarse == pytest.approx(16 * q.tolerance, rel=0.05)
