"""The Whipple benchmark bicycle: the closed form against an independent peer and the
paper's table, the measurement helpers on known signals, and the simulation at the
stiffest contact the labs run, with its extrapolated limit against the paper.

The generic tier (tests/test_registry.py -k bicycle) validates every bicycle system at
its defaults, with its convergence study in the contact time constant (order 1).
"""

from __future__ import annotations

import numpy as np
import pytest
from sampling import random_points
from scipy import integrate

from analytic import bicycle as theory
from labs.bicycle import common, eigenvalues, free_runs, spectrum, stable_range
from labs.engine import compare
from labs.engine.errors import InputError

#: the stiffest contact the labs' ladders reach (s): 2 ms / 8
STIFFEST = 0.00025


def test_matrices_match_the_bicycleparameters_package():
    """bicycleparameters' benchmark_par_to_canonical (written from the same appendix by
    other hands) from its own copy of Table 1 (dtk.bicycle.benchmark_parameters)."""
    from bicycleparameters.bicycle import benchmark_par_to_canonical
    from dtk.bicycle import benchmark_parameters

    peer_parameters = benchmark_parameters()
    for name, value in vars(theory.BENCHMARK).items():
        assert peer_parameters[name] == pytest.approx(value, rel=1e-15), name
    peer_matrices = benchmark_par_to_canonical(peer_parameters)
    for ours, peer in zip(theory.matrices(), peer_matrices, strict=True):
        np.testing.assert_allclose(ours, np.asarray(peer, dtype=float), rtol=1e-13, atol=1e-13)


def test_closed_form_reproduces_the_papers_table():
    """Table 2 prints 14 digits: the formulas reproduce them to float64 round-off
    (an eigenvalue of a 4x4 matrix, a root found to xtol 1e-12)."""
    modes = theory.modes(5.0)
    for name in ("weave_real", "weave_imag", "capsize", "castering"):
        assert modes[name] == pytest.approx(theory.PUBLISHED[name], rel=1e-12), name
    assert theory.weave_speed() == pytest.approx(theory.PUBLISHED["weave_speed"], rel=1e-11)
    assert theory.capsize_speed() == pytest.approx(theory.PUBLISHED["capsize_speed"], rel=1e-11)
    # at rest: an inverted pendulum pair, +-3.1316 and +-5.5331 (the paper's figure 3)
    np.testing.assert_allclose(
        np.abs(theory.eigenvalues(0.0).real), [5.5331, 3.1316, 3.1316, 5.5331], atol=2e-2
    )


def test_lean_response_solves_the_linear_equations():
    """The modal lean response against an ODE integration (rtol 1e-10)."""
    speed, rate = 3.0, 0.01
    A = theory.state_matrix(speed)
    t = np.linspace(0, 3, 31)
    solution = integrate.solve_ivp(
        lambda _, x: A @ x, (0, 3), [0, 0, rate, 0], t_eval=t, rtol=1e-11, atol=1e-14
    )
    np.testing.assert_allclose(
        theory.lean_response(speed, rate, t), solution.y[0], rtol=1e-8, atol=1e-12
    )


def test_fit_recovers_known_exponents():
    """Two signals sharing a damped cosine and two exponentials: the fit returns the
    exponents to 1e-8 (noise-free data; the start comes from the matrix pencil)."""
    t = np.arange(0.1, 2.5, 0.002)
    weave, frequency, capsize, castering = -0.7, 4.4, -0.3, -14.0
    decay = np.exp(weave * t)
    lean = 0.02 * decay * np.cos(frequency * t + 0.3) + 0.01 * np.exp(capsize * t)
    lean += 0.005 * np.exp(castering * t)
    steer = -0.03 * decay * np.cos(frequency * t - 1.1) + 0.002 * np.exp(capsize * t)
    steer += 0.04 * np.exp(castering * t)
    fitted = common.fit_modes(t, lean, steer)
    expected = {"weave_real": weave, "weave_imag": frequency, "capsize": capsize}
    for name, value in {**expected, "castering": castering}.items():
        assert fitted[name] == pytest.approx(value, rel=1e-8), name


@pytest.fixture(scope="module")
def eigen_ladder(registry):
    """bicycle_eigenvalues at tc = 0.5 ms and the stiffest, 0.25 ms (1.5 s runs)."""
    system = registry.get("bicycle_eigenvalues")
    return {
        tc: compare.run(system, {"contact_timeconst": tc, "duration_s": 1.5})
        for tc in (2 * STIFFEST, STIFFEST)
    }


@pytest.fixture(scope="module")
def speed_ladder(registry):
    system = registry.get("bicycle_stable_range")
    return {tc: compare.run(system, {"contact_timeconst": tc}) for tc in (2 * STIFFEST, STIFFEST)}


def _relative(result, name: str) -> float:
    q = next(q for q in result.quantities if q.name == name)
    return abs(q.simulated - q.predicted) / abs(q.predicted)


def test_stiffest_contact_meets_the_targets(eigen_ladder, speed_ladder):
    """At tc = 0.25 ms: every 5 m/s eigenvalue within 0.5 % of the paper, both ends
    of the stable range within 0.2 %, each inside its derived tolerance."""
    eigen, speeds = eigen_ladder[STIFFEST], speed_ladder[STIFFEST]
    assert eigen.passed and speeds.passed, [q for q in eigen.quantities + speeds.quantities]
    for q in eigen.quantities:
        assert _relative(eigen, q.name) < 5e-3, q
    for q in speeds.quantities:
        assert _relative(speeds, q.name) < 2e-3, q


def test_extrapolated_limit_is_the_benchmark(eigen_ladder, speed_ladder):
    """First order in tc: x(tc) = x* + a tc + e_0, so 2 x(tc/2) - x(tc) = x* + e_0 (to
    O(tc^2)). The floor e_0 (the rim's, at most 1e-4 1/s, 5.2e-5 of v_c) bounds its gap
    to the paper; the linearization's values, not the fit's."""
    coarse, fine = eigen_ladder[2 * STIFFEST], eigen_ladder[STIFFEST]
    for name in ("weave_real", "weave_imag", "capsize", "castering"):
        a = next(q for q in coarse.quantities if q.name == name)
        b = next(q for q in fine.quantities if q.name == name)
        limit = 2 * b.simulated - a.simulated
        bound = common.CONTACT_MARGIN * common.CONTACT_FLOOR["capsize"]
        assert abs(limit - theory.PUBLISHED[name]) < bound, (name, limit)
    floor = stable_range.SPEED_FLOOR["capsize_speed"]
    for name in ("weave_speed", "capsize_speed"):
        a = next(q for q in speed_ladder[2 * STIFFEST].quantities if q.name == name)
        b = next(q for q in speed_ladder[STIFFEST].quantities if q.name == name)
        limit = 2 * b.simulated - a.simulated
        assert limit == pytest.approx(theory.PUBLISHED[name], rel=common.CONTACT_MARGIN * floor)


def test_bicycle_steers_into_its_fall(registry):
    """Started leaning right (positive, the paper's sign), the front wheel steers right
    first: the steer's largest excursion in the first 0.6 s has the lean's sign. The signs
    are checked against the geometry: leaning right moves the rear hub to the right (-y in
    MuJoCo's axes), steering right turns the front frame's heading to the right of the
    rear frame's."""
    system = registry.get("bicycle_eigenvalues")
    result = compare.run(system, {"duration_s": 1.5})
    leaning = result.trajectories[1]
    lean, steer = common.lean_and_steer(leaning)
    early = slice(0, int(np.searchsorted(leaning.time, 0.6)))
    first = np.argmax(np.abs(steer[early]))
    assert lean[early][first] > 0 and steer[early][first] > 0
    assert leaning.sensor("rear_hub_pos")[first, 1] < 0
    rear, front = leaning.sensor("rear_frame_forward"), leaning.sensor("front_frame_forward")
    assert np.cross(rear[first], front[first])[2] < 0  # turned clockwise seen from above


def test_free_runs_fall_recover_and_capsize(registry):
    """The measured outcomes themselves: 3 m/s falls, 5 m/s does not, 8 m/s leans over
    slowly (growing, not fallen) in 12 s."""
    result = compare.run(registry.get("bicycle_free_runs"))
    measured = {q.name: q.simulated for q in result.quantities}
    assert measured["slow_fell"] == 1.0
    assert measured["stable_fell"] == 0.0 and measured["stable_decay_rate"] < 0
    assert measured["fast_fell"] == 0.0 and measured["fast_growth_rate"] > 0
    assert result.passed


def test_fast_growth_rate_is_read_in_the_linear_range_or_refused(registry):
    """The capsize lean grows past the linear range within a long run: its rate is read
    over the second half while |lean| < LINEAR_LEAN (here the run's end reached 0.033 rad
    and the window ends near 12.9 s); where too little of the run stays linear (the
    all-maximum corner: 0.32 rad by 30 s) the point is refused naming lean_rate."""
    system = registry.get("bicycle_free_runs")
    values = {"fast_speed": 10.0, "lean_rate": 0.05, "duration_s": 16.0}
    result = compare.run(system, values)
    fast = {q.name: q for q in result.quantities}["fast_growth_rate"]
    assert fast.passed, (fast.error, fast.tolerance)
    lean, _ = common.lean_and_steer(result.trajectories[2])
    assert np.max(np.abs(lean)) > free_runs.LINEAR_LEAN  # the window was cut
    with pytest.raises(InputError, match="lean_rate"):
        compare.run(system, {**values, "duration_s": 30.0})


BICYCLE_IMPORTS = """
import numpy as np
from scipy import optimize
from analytic.bicycle import matrices

M, C1, K0, K2 = matrices()

def _growth(speed, g, power):
    stiffness = np.linalg.solve(M, g * K0 + speed**power * K2)
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-stiffness, -np.linalg.solve(M, speed * C1)]])
    return np.linalg.eigvals(A).real.max()
"""


@pytest.mark.parametrize(
    "source,task,hint",
    [
        (
            "def steer_acceleration(lean, g):\n"
            "    return -np.linalg.solve(M, -g * K0 @ np.array([lean, 0.0]))[1]",
            "steer_acceleration",
            "into its fall",
        ),
        (
            "def steer_acceleration(lean, g):\n    return -g * K0[1, 0] * lean / M[1, 1]",
            "steer_acceleration",
            "M is not diagonal",
        ),
        (
            "def growth_rate(speed):\n    return _growth(speed, 9.81, 1)",
            "growth_rate",
            "K2 multiplies v^2",
        ),
        ("def weave_speed(g):\n    return 4.292382536341086", "weave_speed", "sqrt(g)"),
        (
            "def weave_speed_for_trail(trail):\n    return 4.292382536341086",
            "weave_speed_for_trail",
            "the trail is missing",
        ),
        (
            "def weave_speed(g):\n"
            "    v = np.arange(0.05, 60, 0.05)\n"
            "    r = [_growth(x, g, 1) for x in v]\n"
            "    i = next(k for k in range(len(v) - 1) if r[k] > 0 >= r[k + 1])\n"
            "    return optimize.brentq(lambda x: _growth(x, g, 1), v[i], v[i + 1], xtol=1e-12)",
            "weave_speed",
            "K2 multiplies v^2",
        ),
    ],
)
def test_typical_wrong_answers_get_their_hint(source, task, hint):
    """Graded at hidden points (other leans, speeds and gravities): each typical mistake
    gets its hint. In process, as a notebook grades (the file checker runs the same
    grading in one child process a task)."""
    from labs.exercises import get
    from labs.exercises.checker import check_namespace

    namespace: dict = {}
    exec(compile(BICYCLE_IMPORTS + "\n\n" + source + "\n", "student.py", "exec"), namespace)
    report = {r.task: r for r in check_namespace(get("bicycle"), namespace)}[task]
    assert report.status == "wrong", report.message
    assert hint in report.hint, report.hint


def test_figure_3_diagram(dynlab, tmp_path):
    """`dynlab diagram bicycle_spectrum`: the paper's figure 3 written as SVG, its
    simulated points each within the spectrum lab's tolerance of the closed form."""
    target = tmp_path / "figure3.svg"
    result = dynlab("diagram", "bicycle_spectrum", "--out", str(target), "--json")
    assert result.code == 0, result.stderr
    document = result.json()
    assert target.is_file() and target.read_text().lstrip().startswith("<?xml")
    assert len(document["speeds"]) == 21
    lab = spectrum.BicycleSpectrum
    for k, name in enumerate(spectrum.NAMES[:4]):
        for v, sim, pred in zip(
            document["speeds"],
            document["simulated_real"][k],
            document["predicted_real"][k],
            strict=True,
        ):
            tolerance = lab.quantity(lab, name).tolerance_at(lab.Params(speed=v), 0.0)
            assert abs(sim - pred) <= tolerance, (name, v, sim, pred)
    assert document["weave_speed"] == pytest.approx(theory.PUBLISHED["weave_speed"], rel=1e-10)
    bad = dynlab("diagram", "bicycle_spectrum", "--out", str(tmp_path / "figure3.txt"))
    assert bad.code == 2 and ".png or .svg" in bad.stderr


def test_free_runs_study_is_refused_where_the_rim_floor_hides_its_order(registry):
    """At a seeded point (5.39 m/s, tc 0.56 ms) the stable decay rate's errors over the
    ladder were 1.55e-4, 1.37e-4, 1.23e-4 (order 0.34 of 1): the rims' floor, about 1e-4
    1/s, against a contact part that falls steeply with the speed. The study is refused
    there naming both parameters (the run is not); at 5 m/s and the default tc it runs."""
    system = registry.get("bicycle_free_runs")
    values = {"stable_speed": 5.39, "contact_timeconst": 5.6e-4, "duration_s": 14.2}
    p = system.params(values)
    system.check(p)
    with pytest.raises(InputError, match="stable_speed = 5.39.*contact_timeconst >= "):
        system.convergence_at(p)
    assert system.convergence_at(system.params()) == system.convergence
    # a longer run at 5 m/s: the weave has died (its remnant carried most of k), k t_c 2e-4
    # against the floor, measured order 0.67 (errors 5.53e-4, 4.40e-4, 3.47e-4)
    longer = system.params({"stable_speed": 5.01, "contact_timeconst": 1.69e-3, "duration_s": 19.7})
    with pytest.raises(InputError, match="duration_s = 19.7"):
        system.convergence_at(longer)
    # past 2 ms the ladder leaves the first-order range (order 0.45 at 2.9 ms)
    with pytest.raises(InputError, match="contact_timeconst = 0.0029 s"):
        system.convergence_at(system.params({"contact_timeconst": 2.9e-3}))


def test_free_runs_study_where_its_rule_accepts_reads_order_one(registry):
    """A seeded point the rule accepts (4.99 m/s, t_c 0.9 ms, 10.2 s: the weave's remnant
    carries k, 5x the floor): order 1.05. One it refuses (4.91 m/s, 1.6 ms, 19.9 s: the
    weave's part 3.6x the floor) read 0.41."""
    system = registry.get("bicycle_free_runs")
    values = {
        "slow_speed": 2.19,
        "stable_speed": 4.988,
        "fast_speed": 6.83,
        "lean_rate": 0.00127,
        "contact_timeconst": 9.05e-4,
        "duration_s": 10.19,
    }
    result = compare.convergence(system, values)
    assert result.passed and abs(result.observed_order - 1) < 0.1, result
    refused = {"stable_speed": 4.906, "contact_timeconst": 1.6e-3, "duration_s": 19.88}
    with pytest.raises(InputError, match="stable_speed = 4.906"):
        system.convergence_at(system.params(refused))


#: the lead's hunt, random_points(bicycle_eigenvalues, 2, seed=910)[1]: fit_capsize
#: 9.362e-4 against 9.305e-4. The fit kept the lean amplitude's a^2 bias (6.2e-4 1/s of
#: the capsize root at 0.043 rad/s, 1.66 s), 57x the fit gap its tolerance allowed
HUNT_910 = {
    "speed": 5.257142647150294,
    "contact_timeconst": 0.0032634409464280304,
    "lean_rate": 0.04277716403549236,
    "duration_s": 1.6643724521692038,
}


def _fit_gaps(result) -> dict[str, float]:
    q = {x.name: x.simulated for x in result.quantities}
    return {m: abs(q[f"fit_{m}"] - q[m]) for m in eigenvalues.MODES}


def test_the_hunts_point_passes_with_the_fit_at_zero_amplitude(registry):
    """At the hunt's point every quantity passes, and the fit carried to zero amplitude
    agrees with the linearization to 2e-6 (capsize; 6.2e-4 from the run at 0.043 rad/s
    alone, the a^2 bias)."""
    result = compare.run(registry.get("bicycle_eigenvalues"), HUNT_910)
    assert result.passed, [q for q in result.quantities if not q.passed]
    assert _fit_gaps(result)["capsize"] < 2e-6


def test_the_fits_amplitude_bias_is_even_and_quadratic():
    """The extrapolation's premise, on the lab's own fits of runs at a, a/2, a/4 (4.48 m/s,
    a = 0.05 rad/s, 1.5 s, beside the refused speeds where the a^4 term peaks): each
    halving of the rate divides the extrapolated gap by 16 +- 40 % (a^4 left, the a^2
    part removed; measured 16.2 and 12.4: 5.4e-4, 3.4e-5, 2.7e-6)."""
    system = eigenvalues.BicycleEigenvalues()
    gaps = [
        _fit_gaps(compare.run(system, {"speed": 4.48, "lean_rate": rate, "duration_s": 1.5}))
        for rate in (0.05, 0.025, 0.0125)
    ]
    for coarse, fine in zip(gaps, gaps[1:], strict=False):
        assert 16 / 1.4 < coarse["capsize"] / fine["capsize"] < 16 * 1.4, gaps


#: the lead's hunt, accepted_points(bicycle_eigenvalues, 2, seed=956)[0]: fit_capsize
#: 1.92e-3 against 8.93e-4. At 4.5213 m/s the leaning start holds almost no capsize mode
#: (its lean 0.0021 of the weave's): the fit's gap 1.44e-3 there, 0.074 at tc = 2 ms
HUNT_956 = {
    "speed": 4.521284506831286,
    "contact_timeconst": 0.0004153395086428279,
    "lean_rate": 0.01955090348180985,
    "duration_s": 1.6918665300893503,
}


def test_a_speed_whose_start_hardly_excites_the_capsize_mode_is_refused(registry):
    """The hunt's point is refused, naming the speed and the accepted speeds; just
    outside them the worst corner (0.05 rad/s, 1.5 s, tc = 4 ms) passes, its capsize
    margin 2.8 and 2.6 (errors 4.4e-3 and 4.3e-3 where the ratio 0.010 left 1.13)."""
    system = registry.get("bicycle_eigenvalues")
    with pytest.raises(InputError, match=r"speed = 4.52128 m/s: .* 0.0021 of the weave"):
        compare.run(system, HUNT_956)
    low, high = eigenvalues.unexcited_speeds()
    assert 4.48 < low < HUNT_956["speed"] < high < 4.56, (low, high)
    worst_corner = {"lean_rate": 0.05, "duration_s": 1.5, "contact_timeconst": 0.004}
    for speed in (low - 1e-4, high + 1e-4):
        result = compare.run(system, {"speed": speed, **worst_corner})
        assert result.passed, (speed, [q for q in result.quantities if not q.passed])


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_seeded_points_pass(registry, seed):
    """random_points(bicycle_eigenvalues, 4, seed) for seeds 0-3: 16 points, each passing."""
    system = registry.get("bicycle_eigenvalues")
    for values in random_points(system, 4, seed=seed):
        result = compare.run(system, values)
        assert result.passed, (values, [q for q in result.quantities if not q.passed])


def test_a_long_run_below_the_weave_speed(registry):
    """Below v_w the weave grows (+0.41 1/s at 4 m/s) and the decaying roots fade under
    it: a 6 s window read the capsize root 4.5e-3 off the linearization and a 20 s one
    found no weave. The fit's window ends FIT_LENGTH after its start: both pass and read
    the 2.5 s run's values."""
    system = registry.get("bicycle_eigenvalues")
    default = _fit_gaps(compare.run(system, {"speed": 4.0}))
    for duration in (6.0, 20.0):
        result = compare.run(system, {"speed": 4.0, "duration_s": duration})
        assert result.passed, (duration, [q for q in result.quantities if not q.passed])
        assert _fit_gaps(result) == default


#: the lead's hunt (random_points(bicycle_free_runs, 4, 937)[1]): the fast run just above
#: v_c (6.97 m/s) with a large lean_rate over a long run, its window's lean 0.0094 to
#: 0.02 rad, where the capsize rate's shift with the lean, c phi^2 (c 0.206), is 4.1e-5
FREE_RUNS_HUNT_937 = {
    "slow_speed": 2.4001025488664114,
    "stable_speed": 5.491032553151697,
    "fast_speed": 6.968855852186045,
    "lean_rate": 0.032401909954894566,
    "contact_timeconst": 0.0005311867734474553,
    "duration_s": 29.43493927072619,
}


@pytest.mark.slow
def test_free_runs_fast_rate_carries_the_leans_shift_at_the_hunted_point(registry):
    """The fast growth rate errs by 7.59e-5 there, more than the contact's terms alone
    allow (6.79e-5: e0 3.9e-5 from its table): the lean's c <phi^2> (4.1e-5) is in the
    tolerance now (1.38e-4), and every quantity passes (4.7 s CPU)."""
    system = registry.get("bicycle_free_runs")
    p = system.params(FREE_RUNS_HUNT_937)
    result = compare.run(system, FREE_RUNS_HUNT_937)
    fast = {q.name: q for q in result.quantities}["fast_growth_rate"]
    contact_only = common.CONTACT_MARGIN * free_runs.fast_growth_error(
        p.fast_speed, p.contact_timeconst
    )
    assert fast.error > contact_only
    assert [q.name for q in result.graded if not q.passed] == []
