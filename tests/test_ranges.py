"""Every in-range point of every system passes or is refused (issue 12).

Each system's parameters are sampled over their declared ranges (tests/sampling.py:
seeded random points, log-uniform over ranges wider than a decade; the two corners; each
parameter alone at each end). At each point the run either passes every graded quantity,
or the lab refuses the point (InputError, exit 2) with a one-line reason naming one of
its parameters or the engine's budget; never a failing quantity, never a MuJoCo flag or
a traceback.

The default run takes one seeded random point per system (about 40 s on a quiet
machine); the corners, the one-at-a-time extremes and more random points are marked
``slow``: run them with ``pytest -m slow tests/test_ranges.py`` (several minutes).
"""

from __future__ import annotations

import pytest
from sampling import (
    accepted_points,
    accepts,
    corner_points,
    one_at_a_time,
    random_points,
    run_cost,
)

from labs.catalog import registry as load_registry
from labs.engine import compare
from labs.engine.errors import InputError

SYSTEMS = [s.name for s in load_registry()]

#: failures found by the slow points and not yet explained, by (system, quantity): they
#: are listed (not hidden) in the failure message of any other problem, and the lead
#: must not read the slow tests as "every point passes" while this is not empty
KNOWN_FAILING = {}

#: in-range points found failing by a wider search than the slow tests' seeds (random_points
#: of 4 at seeds 0-399 for the gyrocompasses): (system, seed, index in random_points(system,
#: 4, seed), the quantities that fail). Each runs as a strict xfail, so that it is listed
#: until fixed and the list must shrink when one is. Empty: the damped compass's period
#: at seeds 70, 169 and 325 (heavy damping, 1-8 slow periods, 1-12x its tolerance) was the
#: fit leaving out its d term on a one-period run (an error of order phi0) and the damped
#: swing's nonlinear shift, which the tilt damping makes 22x the undamped one; both are
#: now measured or modelled (labs/gyrocompass/common.py: _fit_bias), and the three
#: points are kept in tests/test_gyrocompass.py.
#: thrown_pair at (903, 1) (the lead's hunt, a swing of 1.12 r_e past the centrifugal
#: barrier at 0.021 m, turning at 264 rad/s: the energy 6.9x-12.6x and H 1.4x-1.55x over
#: their linear-vibration estimates) passes now: its tolerances sum RK4's local changes of
#: E and H along the exact orbit (labs/particle_systems/thrown_pair.py _drift_estimates),
#: and the point is kept in tests/test_thrown_pair.py.
#: pendulous_gyrocompass at (1110, 2) (tilt_damping 2.1 N m s/rad, sigma T = 5e-9, the
#: rest tilt 5.59e-5 rad): its settled tilt read the second-order mean Re(h11) phi0^2,
#: -5.155e-15 rad (an exact solve of the reduced equations fitted as the run is: the same
#: to 1.2e-20), which the prediction now carries (error 5.16e-15 -> 7.2e-18); what was left,
#: 7.2e-18 rad against a tolerance of 2.07e-18, is the weight couple's round-off on the
#: rest (eps m g l over the tilt's stiffness, a share of 0.03 to 0.21 of it measured), now
#: in the tolerance (2.8e-16). The damped decay rate at (1240, 0), 8.86e-13 against
#: 3.96e-13 1/s (+1.41e-12 at h/2), was the positions' round-off walk, and at
#: damped_gyrocompass (1016, 0), 6.88e-11 against 5.67e-11 (in proportion to w3 at fixed
#: H), the rotor's couple: both now in the damped decay rate's tolerance, the walk as the
#: period's, the couple as the slow mode's response to it (labs/gyrocompass/common.py
#: _rotor_couple_shift). The three points are kept in tests/test_gyrocompass.py.
#: projectile at (919, 0) (the lead's hunt: range and time of flight 6.2e-14 against 3.8e-14)
#: passes now: the closed forms' (e^{-u} - 1 + u)/u^2 lost eps/u just above its series'
#: end (u = k T = 1.1e-3), not the simulation, which is within 3e-16 of 40-digit values;
#: the point is kept in tests/test_projectile.py.
FOUND_FAILING: list = [
    # the undamped pendulous compass at (2052, 1) passes now (settled_azimuth 8.13e-13 against
    # 7.26e-15 rad; -2.45e-13 at h/2, -2.36e-13 to +1.22e-12 with the start 1-5 ulps off:
    # random, not growing with the steps): the random walk the rotor couple's round-off
    # (0.31-0.46 eps C w3^2 a stage) drives in a swing that the Earth rate's stiffness holds
    # (S = 129 against 1/H = 0.375), now in the centre's tolerance (5.26e-12;
    # labs/gyrocompass/common.py _rotor_couple_walk); kept in tests/test_gyrocompass.py
    # with two more found near it
    # rolling_disk_circle at (918, 0) is refused now (its wobble grows over its 9 turns,
    # 4.7e-12 to 8.7e-6 rad, r^2 = 9.2e-7 against the depth's 3.2e-7) and passes at 3 turns:
    # a slow test in tests/test_rolling.py,
    # test_disk_circle_point_918_wobble_grows_over_its_nine_turns
]


#: in-range points of the undamped pendulous compass found failing on main c654d45, when
#: random_points drew tilt_damping over (0, 100] N m s/rad and never its default 0 (it is 0
#: at every second point now): random_points of 4 at the seed, at the index, with
#: tilt_damping set to 0: (seed, index). Each passes now, each at its cause
#: (labs/gyrocompass/common.py): (17, 0), (20, 1), (22, 3), the slow period 2x-25x over its
#: tolerance (and at 17, 0 the spin momentum's drift): MuJoCo's round-off on a rotor whose
#: transverse moment is 14 to 1e4 times its axial one (the case carries it now,
#: _edit_compass; the spin momentum's bound counts the rotor's couple, eps w3 h a step);
#: (9, 2) and (11, 0), the nutation period 6.6e-6 against 5e-6: the positions' round-off
#: against a 2e-6 rad nutation (now 2e-5 rad, fitted over the whole run with the slow
#: swing in the model); (6, 2) at spin 719 rad/s, the slow fit locked on the nutation's
#: ripple of the azimuth rate (its start is now read from the rate averaged over one
#: measured nutation period). (6, 2) takes 2.9 M steps (a nutation 14 000 times faster
#: than the swing): about a minute of CPU, so it runs with ``-m slow``.
UNDAMPED_COMPASS_POINTS = [
    pytest.param(6, 2, marks=pytest.mark.slow, id="6-2"),
    pytest.param(9, 2, id="9-2"),
    pytest.param(11, 0, id="11-0"),
    pytest.param(17, 0, id="17-0"),
    pytest.param(20, 1, id="20-1"),
    pytest.param(22, 3, id="22-3"),
]

#: in-range points of the undamped compass at another amplitude: (seed, index, amplitude).
#: (20, 1) at 4e-4 rad, the slow period 3.4e-9 against 1.95e-9 with the station R = 36 m
#: from the Earth's axis: the positions' round-off eps R/(l phi0), 0.3 to 3.1 of it at
#: random with the step; with the pivot on the Earth's axis (labs/gyrocompass/common.py
#: _place_on_axis) 9.2e-13 against 5 eps/phi0. (0, 1) at 1e-4: the orbit's shift returned
#: as 0 (least_squares' absolute gtol met at the linear guess; analytic/gyrocompass.py
#: slow_orbit now solves in units of phi0), the period 6.2e-10 off, 2.7e-12 now. (2, 3) at
#: 1e-4: the fitted centres 3 to 5 eps rad, against 5 eps (labs/gyrocompass/common.py
#: _fit_noise). (3, 3) at 0.1 rad, the range's maximum (found by a wider search, every
#: index of seeds 0-5 at amplitudes 1e-4, 3e-3 and 0.1), a strict xfail until fixed: the
#: period 2.87e-9 against 1.08e-10 and settled_azimuth 1.21e-11 against 3.42e-12, growing
#: as phi0^4, the same on an exact solve of the reduced equations fitted as the run is.
#: The linear start lacked the orbit's second-order tilt (2.04e-4 rad), a nutation of that
#: size, whose square moved the swing's rate; the lab starts on the periodic orbit now
#: (labs/gyrocompass/common.py _write_orbit) and its fit's bias counts the orbit's 5th
#: harmonic (_omitted_harmonics: -6.97e-11 of period, -1.27e-11 rad of centre modelled;
#: 6.96e-11 against 3.5e-10 and 1.27e-11 against 6.5e-11 now). Found by sampling seeds
#: 1001-1060 (amplitudes 1e-4 to 0.1 in turn; 240 points: 201 refused, one of 2.3 M steps
#: not run, 38 run, 35 passed) and fixed: (1012, 1) at 1e-3 and (1031, 2) at 1e-4, the settled
#: azimuth -1.19e-12 against 3.96e-13 and 1.21e-14 against 1.24e-15, the rotor couple's
#: round-off held about the vertical (in proportion to w3 at a fixed H; now bounded,
#: _azimuth_rest_roundoff); (1009, 0) at 1e-4, the period 6.6e-11 against 4.3e-11, random
#: in sign with the step: the round-off walk of the case's weight couple m g l against
#: the swing's H w phi0 (now in the period's tolerance, 5.7e-10).
UNDAMPED_COMPASS_AMPLITUDE_POINTS = [
    pytest.param(20, 1, 4e-4, id="20-1-amplitude-4e-4"),
    pytest.param(0, 1, 1e-4, id="0-1-amplitude-1e-4"),
    pytest.param(2, 3, 1e-4, id="2-3-amplitude-1e-4"),
    pytest.param(3, 3, 0.1, id="3-3-amplitude-0.1"),
    pytest.param(1009, 0, 1e-4, id="1009-0-amplitude-1e-4"),
    pytest.param(1012, 1, 1e-3, id="1012-1-amplitude-1e-3"),
    pytest.param(1031, 2, 1e-4, id="1031-2-amplitude-1e-4"),
]


#: in-range points of the undamped pendulous compass found failing on this tree, strict
#: xfails (each must pass when fixed): (seed, index, amplitude). Empty: (3, 3) at 0.1 rad
#: passes now (UNDAMPED_COMPASS_AMPLITUDE_POINTS).
UNDAMPED_COMPASS_FOUND_FAILING: list = []


def outcome(system, values: dict[str, float], known: frozenset = frozenset()) -> str:
    """'' if the point passes or is refused with a reason; else what went wrong."""
    try:
        result = compare.run(system, values)
    except InputError as error:
        message = str(error)
        names = [q.name for q in system.parameters()] + ["budget", "timestep", "duration"]
        if "\n" in message or not any(name in message for name in names):
            return f"refused without naming a parameter: {message!r}"
        return ""
    except Exception as error:  # a MuJoCo flag or a traceback: never acceptable here
        if (system.name, type(error).__name__) in known:
            return ""
        return f"{type(error).__name__}: {error}"
    quantities = {q.name: q for q in system.quantities}
    failed = [
        f"{q.name} error {q.error:.3g} > tolerance {q.tolerance:.3g}"
        for q in result.quantities
        if getattr(quantities[q.name], "graded", True)
        and not q.passed
        and (system.name, q.name) not in known
    ]
    return "; ".join(failed)


def check(system, points: list[dict[str, float]], known: frozenset = frozenset()) -> None:
    problems = [
        f"{values}: {what}" for values in points if (what := outcome(system, values, known))
    ]
    assert not problems, "\n".join(problems)


#: accepted draws the default run's seeded point is chosen among (the cheapest to run):
#: the first accepted draw costs up to 1.9 M steps (gyroscope), the cheapest of four at
#: most 0.1 M on every system
AMONG = 4


def seeded_points(system, seed: int = 12) -> list[dict[str, float]]:
    """random_points(system, 1, seed), and if the lab refuses that draw (the asymmetric
    body accepts about 1 draw in 270, the pendulous compass 1 in 50) the cheapest to run
    of accepted_points(system, AMONG, seed) too: the refusal is tested, and so is a run."""
    points = random_points(system, 1, seed=seed)
    if not accepts(system, points[0]):
        points.append(
            min(accepted_points(system, AMONG, seed=seed), key=lambda v: run_cost(system, v))
        )
    return points


@pytest.mark.parametrize("name", SYSTEMS)
def test_a_seeded_random_point(registry, name):
    system = registry.get(name)
    points = seeded_points(system)
    assert any(accepts(system, values) for values in points), points
    check(system, points, frozenset(KNOWN_FAILING))


@pytest.mark.parametrize(("name", "seed", "index", "quantity"), FOUND_FAILING)
@pytest.mark.xfail(strict=True, reason="an in-range failure found and not yet fixed")
def test_a_point_found_failing(registry, name, seed, index, quantity):
    system = registry.get(name)
    what = outcome(system, random_points(system, 4, seed=seed)[index])
    assert quantity not in what, what


@pytest.mark.parametrize(("seed", "index"), UNDAMPED_COMPASS_POINTS)
def test_an_undamped_compass_point(registry, seed, index):
    system = registry.get("pendulous_gyrocompass")
    values = {**random_points(system, 4, seed=seed)[index], "tilt_damping": 0.0}
    check(system, [values])


def undamped_compass_point(system, seed: int, index: int, amplitude: float) -> dict:
    """random_points(system, 4, seed)[index] with tilt_damping 0 and the given amplitude."""
    return {
        **random_points(system, 4, seed=seed)[index],
        "tilt_damping": 0.0,
        "amplitude": amplitude,
    }


@pytest.mark.parametrize(("seed", "index", "amplitude"), UNDAMPED_COMPASS_AMPLITUDE_POINTS)
def test_an_undamped_compass_point_at_an_amplitude(registry, seed, index, amplitude):
    system = registry.get("pendulous_gyrocompass")
    check(system, [undamped_compass_point(system, seed, index, amplitude)])


@pytest.mark.parametrize(("seed", "index", "amplitude"), UNDAMPED_COMPASS_FOUND_FAILING)
@pytest.mark.xfail(strict=True, reason="an in-range failure found and not yet fixed")
def test_an_undamped_compass_point_found_failing(registry, seed, index, amplitude):
    system = registry.get("pendulous_gyrocompass")
    check(system, [undamped_compass_point(system, seed, index, amplitude)])


@pytest.mark.slow
@pytest.mark.parametrize("name", SYSTEMS)
def test_corners_and_extremes(registry, name):
    system = registry.get(name)
    check(system, corner_points(system) + one_at_a_time(system), frozenset(KNOWN_FAILING))


@pytest.mark.slow
@pytest.mark.parametrize("name", SYSTEMS)
def test_more_random_points(registry, name):
    system = registry.get(name)
    check(system, random_points(system, 3, seed=1), frozenset(KNOWN_FAILING))


@pytest.mark.slow
@pytest.mark.parametrize("name", SYSTEMS)
def test_accepted_random_points(registry, name):
    """Two points each lab accepts (tests/sampling.py accepted_points), whatever they cost:
    the raw draws of the other tests are mostly refused on some labs (the asymmetric body,
    the compasses, the tops), whose accepted ranges they then barely exercise."""
    system = registry.get(name)
    check(system, accepted_points(system, 2, seed=1), frozenset(KNOWN_FAILING))


#: in-range points found failing by a grid over tilt and speed (branch diskfloor and the
#: lead): slow, nearly upright steady circles next to the pivoting limit are unstable, and
#: the disk fell within the run (exit 4). The rigid thin disk's linear stability of its
#: steady circle (analytic.rolling.disk_circle_unstable_speeds) now refuses them before the
#: run, naming the speed they need; the next two sit just above the bound, stable but soft
#: in tilt: 0.565 is refused, its one-turn run shorter than its tilt's period (5.4 s against
#: 5.8 s; it was refused by a measured threshold, lambda^2 a/g < 0.05, before), 0.6 passes;
#: the last fell within its run, 7.4 turns (a seeded near-bound grid), and is refused before
#: it: the creep's drift carries it out of its steady circle
#: (labs/rolling/rolling_disk_circle.py _time_to_fall)
DISK_CIRCLE_FOUND_FAILING = [
    pytest.param({"tilt": 0.1, "speed": 0.5}, id="tilt-0.1-speed-0.5"),
    pytest.param({"tilt": 0.05, "speed": 0.35}, id="tilt-0.05-speed-0.35"),
    pytest.param({"tilt": 0.1, "speed": 0.565}, id="tilt-0.1-speed-0.565"),
    pytest.param({"tilt": 0.1, "speed": 0.6}, id="tilt-0.1-speed-0.6"),
    pytest.param(
        {"tilt": 0.1753, "speed": 0.5514, "turns": 7.37, "contact_timeconst": 0.0237},
        id="tilt-0.1753-speed-0.5514-turns-7.37",
    ),
]


@pytest.mark.parametrize("values", DISK_CIRCLE_FOUND_FAILING)
def test_a_falling_disk_point_found_failing(registry, values):
    check(registry.get("rolling_disk_circle"), [values])


def test_a_falling_disk_is_refused_before_the_run(registry):
    with pytest.raises(InputError, match="this steady circle is unstable.*speed >= 0.5606"):
        compare.run(registry.get("rolling_disk_circle"), {"tilt": 0.1, "speed": 0.5})
