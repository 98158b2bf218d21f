"""The heavy top, the sleeping top and the gyroscope (7.13): closed forms against
independent checks, the simulation against them at several points (the hard ones: spin just
above the sleeping threshold, slow spins, the fast root), invariants, bad inputs refused."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analytic import top as theory
from labs.engine import compare
from labs.engine.errors import InputError

# the canonical top of FIDELITY.md: m = 1, l = 0.1, I1_cm = 0.0025, I3 = 0.005
M, G, L, I3 = 1.0, 9.81, 0.1, 0.005
I1 = theory.pivot_inertia(0.0025, M, L)


def euler_angle_rhs(i1, i3, m, g, l, spin):
    """theta, theta', phi, psi from Lagrange's equations in Euler angles, written without
    the cubic: I1 theta'' = I1 phi'^2 sin cos - I3 w3 phi' sin + m g l sin, with
    phi' from p_phi = I1 phi' sin^2 + I3 w3 cos held at its initial value."""

    def make(p_phi):
        def rhs(_, y):
            th, thd = y[0], y[1]
            s, c = math.sin(th), math.cos(th)
            phd = (p_phi - i3 * spin * c) / (i1 * s * s)
            thdd = phd**2 * s * c - (i3 * spin / i1) * phd * s + m * g * l / i1 * s
            return [thd, thdd, phd, spin - phd * c]

        return rhs

    return make


# ---- analytic: steady precession -------------------------------------------------------


def test_steady_precession_reproduces_the_fidelity_figure_and_solves_the_quadratic():
    tilt = math.radians(30)
    slow, fast = theory.steady_precession_rates(I1, I3, M, G, L, tilt, 100.0)
    assert slow == pytest.approx(2.0533, abs=5e-5)  # FIDELITY.md's measured case
    for rate in (slow, fast):
        residual = I1 * math.cos(tilt) * rate**2 - I3 * 100 * rate + M * G * L
        assert abs(residual) < 1e-12 * M * G * L * 100
    # fast top: slow -> m g l/(I3 w3) and fast -> I3 w3/(I1 cos theta), both with relative
    # error about I1 m g l cos(theta)/(I3 w3)^2
    slow, fast = theory.steady_precession_rates(I1, I3, M, G, L, tilt, 1e4)
    small = I1 * M * G * L * math.cos(tilt) / (I3 * 1e4) ** 2
    assert slow == pytest.approx(theory.gyroscopic_precession(I3, M, G, L, 1e4), rel=2 * small)
    assert fast == pytest.approx(I3 * 1e4 / (I1 * math.cos(tilt)), rel=2 * small)


def test_steady_precession_on_and_below_the_horizontal():
    slow, fast = theory.steady_precession_rates(I1, I3, M, G, L, math.pi / 2, 30.0)
    assert slow == pytest.approx(M * G * L / (I3 * 30.0), rel=1e-15) and fast == math.inf
    slow, fast = theory.steady_precession_rates(I1, I3, M, G, L, 2.0, 5.0)  # below
    assert slow > 0 > fast  # roots of opposite signs: any spin, the fast one retrograde
    assert theory.minimum_spin_for_steady_precession(I1, I3, M, G, L, 2.0) == 0.0


def test_no_steady_precession_below_the_minimum_spin():
    tilt = 0.4
    least = theory.minimum_spin_for_steady_precession(I1, I3, M, G, L, tilt)
    slow, fast = theory.steady_precession_rates(I1, I3, M, G, L, tilt, least * (1 + 1e-12))
    assert slow == pytest.approx(fast, rel=1e-5)  # the roots merge there
    with pytest.raises(ValueError, match="no steady precession"):
        theory.steady_precession_rates(I1, I3, M, G, L, tilt, least * 0.999)


# ---- analytic: nutation -------------------------------------------------------------------


@pytest.mark.parametrize(
    "spin, tilt, tilt_rate, precession_rate",
    [
        (100.0, math.radians(30), 0.0, 0.0),  # released from rest: the fast top
        (40.0, 0.8, 0.0, 0.0),  # slower: wide nutation
        (60.0, 1.0, 1.5, 0.0),  # with a tilt rate (no root known in advance)
        (60.0, 1.0, -0.5, 4.0),  # with a precession rate
        (30.0, 2.0, 0.0, -3.0),  # below the horizontal
    ],
)
def test_nutation_against_solve_ivp(spin, tilt, tilt_rate, precession_rate):
    n = theory.nutation(I1, I3, M, G, L, spin, tilt, tilt_rate, precession_rate)
    p_phi = I1 * precession_rate * math.sin(tilt) ** 2 + I3 * spin * math.cos(tilt)
    rhs = euler_angle_rhs(I1, I3, M, G, L, spin)(p_phi)
    span = 8 * n.period
    sol = solve_ivp(
        rhs,
        (0, span),
        [tilt, tilt_rate, 0.0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=True,
    )
    t = np.linspace(0, span, 80001)
    theta = sol.sol(t)[0]
    # dense sampling: 10^4 samples a period, the sample extremum within
    # (2 pi / 10^4)^2 * width / 8 of the true one
    width = n.theta_max - n.theta_min
    assert theta.min() == pytest.approx(n.theta_min, abs=1e-7 * max(width, 1e-3) + 1e-10)
    assert theta.max() == pytest.approx(n.theta_max, abs=1e-7 * max(width, 1e-3) + 1e-10)
    # period from the upward crossings of the mid-level; mean precession over 8 periods
    mid = 0.5 * (n.theta_min + n.theta_max)
    ups = t[1:][(theta[:-1] < mid) & (theta[1:] >= mid)]
    assert np.mean(np.diff(ups)) == pytest.approx(n.period, rel=1e-4)
    assert theory.nutation_period_quadrature(n) == pytest.approx(n.period, rel=1e-12)
    assert theory.mean_precession_quadrature(n) == pytest.approx(n.mean_precession_rate, rel=1e-10)
    phi = sol.sol([ups[0], ups[-1]])[2]
    assert (phi[1] - phi[0]) / (ups[-1] - ups[0]) == pytest.approx(n.mean_precession_rate, rel=1e-6)


def test_nutation_fast_top_limit():
    # u falls by beta sin^2/a^2, nutation frequency a, mean precession beta/(2a): each is
    # the leading term of a series in beta/a^2 (the u drop's next term is 2 beta cos/a^2),
    # so a tenfold spin divides every error by about 100
    tilt = 0.7
    errors = []
    for spin in (100.0, 1000.0):
        n = theory.nutation(I1, I3, M, G, L, spin, tilt)
        fast = theory.fast_top_nutation(I1, I3, M, G, L, spin, tilt)
        errors.append(
            np.array(
                [
                    (math.cos(tilt) - math.cos(n.theta_max)) / fast["u_drop"] - 1,
                    2 * math.pi / n.period / fast["frequency"] - 1,
                    n.mean_precession_rate / fast["mean_precession_rate"] - 1,
                ]
            )
        )
    assert np.all(np.abs(errors[0]) < 0.25)
    # at 100 rad/s the u drop's error (17 %) carries its own next term, (2 beta cos/a^2)^2
    # relative to 2 beta cos/a^2 = 15 %: the ratio is 100 to within that, 20 %
    np.testing.assert_allclose(errors[0] / errors[1], 100, rtol=0.2)


def _mean_precession_reference(spin, tilt, tilt_rate=0.0, precession_rate=0.0, body=None):
    """phi' averaged over a nutation period at 40 digits (mpmath): the roots of the cubic
    in u by mpmath's polyroots, then (2/T) int phi'(u) du/sqrt(f) by mpmath's quadrature
    after u = u1 + (u2 - u1) sin^2(chi): independent of the elliptic forms and of the
    depth expansion. ``body`` = (I1 about the tip, I3, m, g, l), the canonical top's by
    default."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 40
    i1, i3, m, g, l, w, th, th_rate, ph_rate = map(
        mp.mpf, (*(body or (I1, I3, M, G, L)), spin, tilt, tilt_rate, precession_rate)
    )
    u0, s2 = mp.cos(th), mp.sin(th) ** 2
    a, beta = i3 * w / i1, 2 * m * g * l / i1
    b = ph_rate * s2 + a * u0
    alpha = th_rate**2 + ph_rate**2 * s2 + beta * u0
    cubic = [beta, -(alpha + a * a), 2 * a * b - beta, alpha - b * b]
    try:  # mpmath >= 1.4 takes ascending coefficients (descending is deprecated)
        roots = mp.polyroots(cubic[::-1], maxsteps=200, extraprec=200, asc=True)
    except TypeError:
        roots = mp.polyroots(cubic, maxsteps=200, extraprec=200)
    u1, u2, u3 = sorted(mp.re(r) for r in roots)

    def u(chi):
        return u1 + (u2 - u1) * mp.sin(chi) ** 2

    def weight(chi):
        return 1 / mp.sqrt(u3 - u(chi))

    swept = mp.quad(lambda c: (b - a * u(c)) / (1 - u(c) ** 2) * weight(c), [0, mp.pi / 2])
    return float(swept / mp.quad(weight, [0, mp.pi / 2]))


@pytest.mark.parametrize(
    ("spin", "tilt", "tilt_rate", "precession_rate"),
    [
        (100.0, math.radians(30), 0.0, 0.0),
        (670.0, math.radians(30), 0.0, 0.0),  # I3 w3 / I1 = 268: the cubic in u lost 3.4e-10
        (2000.0, math.radians(30), 0.0, 0.0),  # I3 w3 / I1 = 800: it lost 7.3e-8
        (2000.0, 1.0, 0.5, 1.0),
        (670.0, 0.05, 0.0, 0.0),  # near the vertical
    ],
)
def test_mean_precession_to_full_precision_at_large_spin(spin, tilt, tilt_rate, precession_rate):
    """The depth expansion keeps the mean precession to 1e-13 relative at any spin (measured
    <= 5e-15); the gyroscopic error, mean / approximation - 1, inherits it."""
    n = theory.nutation(I1, I3, M, G, L, spin, tilt, tilt_rate, precession_rate)
    reference = _mean_precession_reference(spin, tilt, tilt_rate, precession_rate)
    assert n.mean_precession_rate == pytest.approx(reference, rel=1e-13, abs=0)


#: accepted_points(heavy_top_nutation, 5, seed=7)[0]: a thrown top (E 2.9e7 times the
#: spin's energy) whose axis comes within 0.022 rad of the downward vertical, where
#: 1 + u1 = (1 + u0) - x1 is a difference
THROWN_NEAR_VERTICAL = {
    "mass": 33.36468732105677,
    "arm": 1.0555497504103435,
    "inertia_transverse_cm": 0.010912294554996383,
    "inertia_axial": 6.7824560711117375e-06,
    "g": 0.12175585701130694,
    "spin": 18.496099719183693,
    "tilt": 0.16620676793549918,
    "tilt_rate": -42.24974197878032,
    "precession_rate": 34.76548290532028,
    "nutations": 43.06669507056559,
}


@pytest.mark.parametrize("name", ["near-vertical", "thrown-oblate", "kicked-oblate"])
def test_mean_precession_rounding_within_its_condition(name):
    """The float mean precession errs by at most about eps kappa, kappa
    :func:`analytic.top.mean_precession_condition` (the prediction's rounding that the
    lab's mean-rate tolerance carries): measured 0.46, 0.23 and 0.94 of it here
    (2.1e-13, 2.5e-11, 4.0e-8 relative; kappa 2.0e3, 5.1e5, 1.9e8), within 2; and not
    far below it (at least 0.05) where the closed form cancels this much."""
    values = {
        "near-vertical": THROWN_NEAR_VERTICAL,
        "thrown-oblate": THROWN_OBLATE,
        "kicked-oblate": KICKED_OBLATE,
    }[name]
    i1 = theory.pivot_inertia(values["inertia_transverse_cm"], values["mass"], values["arm"])
    body = (i1, values["inertia_axial"], values["mass"], values["g"], values["arm"])
    state = (values["spin"], values["tilt"], values["tilt_rate"], values["precession_rate"])
    rate = theory.nutation(*body, *state).mean_precession_rate
    error = abs(rate / _mean_precession_reference(*state, body=body) - 1)
    bound = 2.0**-52 * theory.mean_precession_condition(*body, *state)
    assert 0.05 * bound < error < 2 * bound, (error, bound)


def test_steady_start_gives_no_nutation_and_the_root():
    tilt, spin = 0.6, 80.0
    slow, _ = theory.steady_precession_rates(I1, I3, M, G, L, tilt, spin)
    n = theory.nutation(I1, I3, M, G, L, spin, tilt, 0.0, slow)
    assert n.theta_max - n.theta_min < 1e-6
    assert n.mean_precession_rate == pytest.approx(slow, rel=1e-8)


@pytest.mark.parametrize(
    ("tilt", "spin"),
    [
        (0.6, 80.0),  # a fast top: w_n near a = I3 w3/I1 on the slow root
        (0.6, "least"),  # 1.001 times the least spin: w_n near Omega sin(theta)
        (0.1, "least"),
        (2.2, 20.0),  # below the horizontal (the slow root only)
    ],
)
def test_small_nutation_about_steady_precession(tilt, spin):
    """steady_nutation_frequency against the period of the nutation (7.13, the elliptic
    form of :func:`analytic.top.nutation`) of a top started on the root with a tilt rate
    of 1e-6 w_n rad/s: an amplitude of 1e-6 rad, whose nonlinear shift of the frequency is
    of order 1e-12 relative (measured agreement 6e-15 at an oblate top near the least
    spin)."""
    if spin == "least":
        spin = 1.001 * theory.minimum_spin_for_steady_precession(I1, I3, M, G, L, tilt)
    roots = theory.steady_precession_rates(I1, I3, M, G, L, tilt, spin)
    for rate in roots if math.cos(tilt) > 0 else roots[:1]:
        frequency = theory.steady_nutation_frequency(I1, I3, tilt, spin, rate)
        n = theory.nutation(I1, I3, M, G, L, spin, tilt, 1e-6 * frequency, rate)
        assert 2 * math.pi / n.period == pytest.approx(frequency, rel=1e-9)


def test_sleeping_closed_forms():
    threshold = theory.sleeping_threshold_spin(I1, I3, M, G, L)
    assert (I3 * threshold) ** 2 == pytest.approx(4 * I1 * M * G * L, rel=1e-14)
    for ratio in (0.9, 0.99, 1.01, 1.3):
        spin = ratio * threshold
        closed = theory.sleeping_top_max_tilt(I1, I3, M, G, L, spin, 0.01)
        assert closed == pytest.approx(
            theory.nutation(I1, I3, M, G, L, spin, 0.01).theta_max, rel=1e-6
        )
    # above: the linear amplification x_max/x0 -> r^2/(r^2 - 1)
    r = 1.2
    tilt = 1e-4
    x = 1 - math.cos(theory.sleeping_top_max_tilt(I1, I3, M, G, L, r * threshold, tilt))
    assert x / (1 - math.cos(tilt)) == pytest.approx(r * r / (r * r - 1), rel=1e-6)
    # the inversion: a top's largest tilt gives back its threshold (no inertia needed)
    for ratio, tilt in ((1.02, 0.005), (1.3, 0.01), (0.9, 0.002)):
        spin = ratio * threshold
        largest = theory.sleeping_top_max_tilt(I1, I3, M, G, L, spin, tilt)
        assert theory.sleeping_threshold_from_tilt(spin, tilt, largest) == pytest.approx(
            threshold, rel=1e-9
        )
    with pytest.raises(ValueError, match="exceed"):
        theory.sleeping_threshold_from_tilt(50.0, 0.01, 0.01)
    low, high = theory.sleeping_frequencies(I1, I3, M, G, L, 1.1 * threshold)
    assert 0 < low < high
    with pytest.raises(ValueError):
        theory.sleeping_frequencies(I1, I3, M, G, L, 0.9 * threshold)
    n = theory.nutation(I1, I3, M, G, L, 1.05 * threshold, 0.01)
    assert theory.time_to_tilt(n, n.theta_max) == pytest.approx(n.period / 2, rel=1e-10)
    assert theory.time_to_tilt(n, n.theta_max + 0.01) == math.inf


# ---- simulation ---------------------------------------------------------------------------


def _assert_within(result):
    failed = [
        (q.name, q.simulated, q.predicted, q.error, q.tolerance)
        for q in result.quantities
        if not q.passed
    ]
    assert not failed, failed


def _value(result, name):
    return next(q.simulated for q in result.quantities if q.name == name)


def _predicted(result, name):
    return next(q.predicted for q in result.quantities if q.name == name)


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"root": 1.0},  # the fast root, 44 rad/s
        {"tilt": 1.3, "spin": 60.0},
        {"tilt": 2.2, "spin": 50.0},  # below the horizontal
        {"tilt": 0.3, "spin": 44.0},  # just above the least spin for steady precession (43.29)
        {"inertia_transverse_cm": 0.01, "inertia_axial": 0.002, "spin": 300.0, "tilt": 1.0},
    ],
)
def test_steady_precession_measured(registry, values):
    _assert_within(compare.run(registry.get("heavy_top_steady"), values))


#: the lead's hunt (seed 924, index 0): a slow (4.3 rad/s), nearly spherical top
#: (I1/I3 = 1.16 about the tip) on its fast root, Omega = 3.71 rad/s against
#: psi' = 0.63 rad/s: the tilt read 1.29e-8 against 8.7e-9 (its estimate at psi' alone)
NEARLY_SPHERICAL = {
    "mass": 0.02376297035925133,
    "arm": 0.034957826066456775,
    "inertia_transverse_cm": 0.0011349757766442763,
    "inertia_axial": 0.0010000230769353277,
    "g": 0.1127699788247417,
    "spin": 4.326218792203299,
    "tilt": 0.08840964407405945,
    "root": 1.0,
    "periods": 1.6763463746150316,
}


@pytest.mark.parametrize(
    "change",
    [
        {},
        # I1/I3 = 1.02 at 40 deg: Omega/psi' = 56, where the energy read 60x, the tilt
        # 3.6e4 / 120 / cos^2 x and the rate 1.7e3 x their psi' estimates
        {"tilt": 0.7, "inertia_axial": 0.0011411914756322},
        # an oblate top (I1/I3 = 0.8) near the horizontal: Omega/psi' = 19
        {"tilt": 1.3, "inertia_axial": 0.0014550191314310},
    ],
)
def test_fast_root_where_the_precession_outruns_the_body_rate(registry, change):
    """Where |Omega| > psi' RK4's errors carry both rates: the rate's as
    (psi' h)^2 (Omega h)^2, the tilt's about as (psi' h)^1.5 (Omega h)^2.5, the drifts' as
    (psi' h)^3 (Omega h)^3; each passes, the tilt within 10 times (7.2, 5.4 and 5.3 under
    RK4's own free coning, labs/top/heavy_top_steady.py _coning_tilt, which reads 1.03,
    1.01 and 1.001 of it; were 57, 4.1 and 4.9 under the fitted (psi' h)^1.5 (Omega h)^2.5),
    the rate within 200 (155 on the oblate top: its rate error is 0.032 of the estimate)."""
    result = compare.run(registry.get("heavy_top_steady"), {**NEARLY_SPHERICAL, **change})
    _assert_within(result)
    quantities = {q.name: q for q in result.quantities}
    for name, within in (("precession_rate", 200), ("tilt_deviation", 10)):
        assert quantities[name].tolerance < within * quantities[name].error, name


def _just_above_least_spin(body: dict, above: float) -> dict:
    """``body`` with the spin (1 + above) times the least spin for steady precession at its
    tilt, (I3 w3)^2 = 4 I1 m g l cos(theta), where the two roots merge."""
    i1 = theory.pivot_inertia(body["inertia_transverse_cm"], body["mass"], body["arm"])
    least = theory.minimum_spin_for_steady_precession(
        i1, body["inertia_axial"], body["mass"], body["g"], body["arm"], body["tilt"]
    )
    return {**body, "spin": least * (1 + above)}


#: steady tops just above their least spin, where the two roots merge (issue 12), found
#: failing on main 846d503: (body, spin over the least spin - 1, the quantities that
#: failed or nearly did); after: margins 11.1, 11.1, 8.9 (oblate slow), 6.7, 6.7, 6.0
#: (oblate fast), 2.3 and 8.3 (prolate)
NEAR_LEAST_SPIN = [
    # an oblate top (I3/I1 = 1.73) on its slow root, 1e-4 above: psi'/Omega = 0.072, where
    # the E and H_z drifts read 1.9 times their tolerances (psi'^2 Omega^2 for the k = 2
    # rate alone) and the precession rate 0.85 of its own
    pytest.param(
        {
            "mass": 0.0717466,
            "arm": 0.0233169,
            "inertia_transverse_cm": 0.000514854,
            "inertia_axial": 0.000955677,
            "g": 8.53681,
            "tilt": 1.14903,
            "root": 0.0,
            "periods": 2.07686,
        },
        1e-4,
        ("energy_drift", "vertical_momentum_drift", "precession_rate"),
        id="oblate-slow",
    ),
    # the same on the fast root (I3/I1 = 1.73, tilt 0.98, 1e-3 above): the rate 1.4 and the
    # drifts 3.7 times their tolerances
    pytest.param(
        {
            "mass": 0.491545,
            "arm": 0.0400812,
            "inertia_transverse_cm": 0.0444614,
            "inertia_axial": 0.0782804,
            "g": 87.5601,
            "tilt": 0.980846,
            "root": 1.0,
            "periods": 4.16864,
        },
        1e-3,
        ("energy_drift", "vertical_momentum_drift", "precession_rate"),
        id="oblate-fast",
    ),
    # a prolate top (I3/I1 = 0.31) nearly upright (tilt 0.108), 1e-3 above: the nutation
    # about the steady state, w_n = 1.81 rad/s, is 40 times slower than psi' = 73 rad/s,
    # which sets the step; the tilt read 2.8 and the rate 2.0 times their tolerances
    pytest.param(
        {
            "mass": 3.31588,
            "arm": 0.00567598,
            "inertia_transverse_cm": 2.58675e-05,
            "inertia_axial": 4.08265e-05,
            "g": 1.23937,
            "tilt": 0.107819,
            "root": 0.0,
            "periods": 4.95083,
        },
        1e-3,
        ("precession_rate", "tilt_deviation"),
        id="prolate-upright-slow",
    ),
]


@pytest.mark.parametrize(("body", "above", "found"), NEAR_LEAST_SPIN)
def test_steady_precession_just_above_the_least_spin(registry, body, above, found):
    """Where the roots merge the nutation about the steady state slows to
    w_n = Omega sin(theta), and gravity's share of the balance is 1/2: the tilt carries the
    steady state's quasi-static offset e a Omega sin(theta)/w_n^2, the rate its response
    through the tilt (K) and the gravity moment's psi' Omega^3 term (labs/top/
    heavy_top_steady.py _tilt_response, _rate_response, _outrun_rate). Each passes, and
    the quantities found failing pass within 20 times their errors: the errors did not grow
    as 1/sqrt(D) (the conditioning of the root), and are not held by loose bounds either
    (the fast root's tilt is held 218 times its error at oblate-fast, by its start term
    and the offset alike: left)."""
    result = compare.run(registry.get("heavy_top_steady"), _just_above_least_spin(body, above))
    _assert_within(result)
    quantities = {q.name: q for q in result.quantities}
    for name in found:
        assert quantities[name].tolerance < 20 * quantities[name].error, name


#: fast roots with almost no gravity (g = m g l/|I3 w3 Omega| ~ 1e-7), accepted_points(
#: heavy_top_steady, 40, seed)[index]: the free body's coning, whose transverse w turns in
#: the body at psi' alone; E and H_z read 1.00 of N (psi' h)^6 (the SAFETY x estimate held
#: them 625 and 71 times under (psi'^2 Omega^2)^(3/2), Omega^3/psi'^3 too much)
GRAVITY_FREE_FAST_ROOTS = [
    pytest.param(
        {
            "mass": 0.0785702077280242,
            "arm": 0.007216544251172913,
            "inertia_transverse_cm": 1.4182564304855603,
            "inertia_axial": 1.8160180785516242,
            "g": 0.18863484820606738,
            "spin": 19.69698157136799,
            "tilt": 0.420157474619224,
            "root": 1.0,
            "periods": 14.619957213564891,
        },
        id="8-24-oblate-psi-over-omega-0.20",
    ),
    pytest.param(
        {
            "mass": 0.04161270833490691,
            "arm": 0.028100611839901115,
            "inertia_transverse_cm": 0.3934634129201681,
            "inertia_axial": 0.6909233163392958,
            "g": 5.859440454075322,
            "spin": 118.51025167929677,
            "tilt": 0.28787121750549943,
            "root": 1.0,
            "periods": 5.265567596444358,
        },
        id="7-37-oblate-psi-over-omega-0.41",
    ),
]


@pytest.mark.parametrize("values", GRAVITY_FREE_FAST_ROOTS)
def test_gravity_free_fast_root_drifts_at_the_body_rate(registry, values):
    """Where |Omega| > psi' but gravity's share is ~1e-7 the drifts' W is psi' alone
    (labs/top/heavy_top_steady.py _drift_rate): each passes, and E and H_z are held within
    10 times their errors (5.0 at both; were 625 and 71)."""
    result = compare.run(registry.get("heavy_top_steady"), values)
    _assert_within(result)
    quantities = {q.name: q for q in result.quantities}
    for name in ("energy_drift", "vertical_momentum_drift"):
        assert quantities[name].tolerance < 10 * quantities[name].error, name


#: steady tops found failing by a last check (150 tops built at 1.001, 1.3 and 4 times the
#: least spin, I3/I1 0.02 to 2), each failing on main too, fixed: (values, the quantity
#: that failed, the least margin tolerance/error it is held to now)
STEADY_FOUND_FAILING = [
    # a slender top (I1/I3 = 7.6) on its slow root at 1.001 times the least spin,
    # psi'/Omega = 13.5: the rate 5.29e-6 against 5.00e-6 (26.7 times smaller at h/2). Its
    # H_z drift moves phi' by (Omega sin(theta)/w_n)^2 (0.96 here, 7.9e-4 at the
    # defaults) of its fixed-tilt route, the tilt following p_phi (_kept_drift_share):
    # 4.24e-6 of the 5.29e-6; now 5.29e-6 against 2.79e-5 (5.3)
    pytest.param(
        {
            "mass": 4.4115445622898015,
            "arm": 0.12318667608521294,
            "inertia_transverse_cm": 0.022078706555967262,
            "inertia_axial": 0.01169670287507773,
            "g": 0.211543641177694,
            "spin": 16.468722769502385,
            "tilt": 0.4403463082430846,
            "root": 0.0,
            "periods": 16.240246838560797,
        },
        ("precession_rate",),
        id="slender-slow-near-least-spin",
    ),
    # a nearly spherical oblate top (I3/I1 = 1.02) on its fast root at 4 times the least
    # spin, tilt 0.2, psi'/Omega = 0.0041, g = 0.016: the energy 4.80e-12 against 3.87e-12
    # (3.94x on main), 30.8 times smaller at h/2 (RK4's h^5, not round-off): the drifts
    # grow as g psi' Omega^5 cos(theta) at weak gravity (WEAK_GRAVITY_DRIFT); now the
    # energy 4.80e-12 against 2.90e-11 (6.0), H_z 2.30e-12 against 1.44e-11 (6.3)
    pytest.param(
        {
            "mass": 0.032281021440358194,
            "arm": 0.010317245337923954,
            "inertia_transverse_cm": 1.1496500992144385e-05,
            "inertia_axial": 1.523749232778658e-05,
            "g": 6.089062595649565,
            "spin": 90.44659731711444,
            "tilt": 0.20026200564661512,
            "root": 1.0,
            "periods": 17.696072258192338,
        },
        ("energy_drift", "vertical_momentum_drift"),
        id="spherical-fast-weak-gravity",
    ),
]


@pytest.mark.parametrize(("values", "found"), STEADY_FOUND_FAILING)
def test_a_steady_top_found_failing(registry, values, found):
    """Each passes, and the quantities found failing are held within 20 times their errors
    (5.3, 6.0 and 6.3 now): the terms added are not loose bounds either."""
    result = compare.run(registry.get("heavy_top_steady"), values)
    _assert_within(result)
    quantities = {q.name: q for q in result.quantities}
    for name in found:
        assert quantities[name].tolerance < 20 * quantities[name].error, name


def test_steady_precession_refuses_low_spin_and_bad_roots(registry):
    system = registry.get("heavy_top_steady")
    with pytest.raises(InputError, match=r"spin = 40 .*too low.*spin >= 43\.29"):
        system.params({"spin": 40.0, "tilt": 0.3})
    with pytest.raises(InputError, match="root"):
        system.params({"root": 0.5})
    with pytest.raises(InputError, match="horizontal"):
        system.params({"root": 1.0, "tilt": 2.0})
    with pytest.raises(InputError, match="inertia_axial"):
        system.params({"inertia_axial": 0.006})


def test_implicit_loses_the_precession_rate_where_rk4_keeps_it(registry):
    # FIDELITY.md: implicit -5.5 % at dt = 0.002, RK4 -0.002 %
    system = registry.get("heavy_top_steady")
    rk4 = compare.run(system, timestep=0.002)
    implicit = compare.run(system, timestep=0.002, integrator="implicit")
    err = {r.integrator: r.quantities[0].error for r in (rk4, implicit)}
    assert err["RK4"] < 1e-4 and err["implicit"] > 0.01


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"spin": 50.0, "tilt": 0.8},  # slower: wide nutation, the approximation 20 % off
        {"spin": 60.0, "tilt": 1.0, "tilt_rate": 1.5},
        {"spin": 60.0, "tilt": 1.0, "tilt_rate": -0.5, "precession_rate": 4.0},
        {"spin": 300.0, "nutations": 30.0},
        # hard: a slender top below its sleeping spin released near the vertical falls to
        # 125 deg and lingers near the unstable upright each cycle; its period is 25x more
        # sensitive to RK4's error than the plain estimate (the tolerance carries the slope
        # d ln T/d theta0 of the closed form)
        {"inertia_axial": 0.00114, "g": 12.3, "tilt": 0.11},
    ],
)
def test_nutation_measured(registry, values):
    _assert_within(compare.run(registry.get("heavy_top_nutation"), values))


#: the lead's hunt, seed 904 index 0 (random_points of 2): a thrown oblate top (I3 6.29 >
#: I1 3.66 kg m^2, spin 390 rad/s) whose mean precession, 1.2e-4 rad/s, is the remainder
#: of loops at 34-37 rad/s: the mean rate was 6.29e-3 off against 2.89e-4 at accuracy
#: 1e-4, 7.73e-5 against 9.45e-7 at the default 1e-6 (the loop gain, 4.8e4, missing).
#: Those errors were mostly the cubic reading of phi at the crossings; read on degree-7
#: interpolants, 1.32e-3, 4.18e-6 and 1.29e-8 at accuracies 1e-4, 1e-6, 1e-8, falling as
#: h^5: 5.45x under their tolerances (the loops' amplitude loss)
THROWN_OBLATE = {
    "mass": 48.46603855541011,
    "arm": 0.016187152532984743,
    "inertia_transverse_cm": 3.649464424564548,
    "inertia_axial": 6.2903273694420765,
    "g": 0.37787705687040196,
    "spin": 389.6087855630732,
    "tilt": 2.5015559823753666,
    "tilt_rate": 20.575550997722345,
    "precession_rate": -5.035621359877894,
    "nutations": 8.920750939366261,
}


@pytest.mark.parametrize("accuracy", [1e-4, None, 1e-8])
def test_nutation_mean_precession_a_remainder_of_loops(registry, accuracy):
    _assert_within(
        compare.run(registry.get("heavy_top_nutation"), THROWN_OBLATE, accuracy=accuracy)
    )


#: the lead's hunt, seed 920 index 0 (random_points of 2): a thrown oblate top (I3 5.53 >
#: I1 3.93 kg m^2, spin 1554 rad/s, kicked at 35 rad/s) whose axis loops 0.0165 rad about
#: H at 2186 rad/s (W h = 0.048) about a mean of 2.6e-7 rad/s: the mean rate read 0.311
#: off against 0.0348. The cubic Hermite reading of phi at the crossings erred by
#: (W h)^4/384 of the loop's swing (2.3e-10 rad); on degree-7 interpolants the error is
#: RK4's, 1.6e-4, the loops' amplitude loss L (T/h) (nu h)^6/144 (1.47e-4 estimated)
KICKED_OBLATE = {
    "mass": 0.964955197355519,
    "arm": 0.006671976370195812,
    "inertia_transverse_cm": 3.931273429475159,
    "inertia_axial": 5.528235725975211,
    "g": 0.3418958821733759,
    "spin": 1554.389003648821,
    "tilt": 1.6530997465642583,
    "tilt_rate": 35.2916282565683,
    "precession_rate": 6.02072260760815,
    "nutations": 2.852702372731418,
}


def _rigid_top_reference(values, periods=8.0):
    """(nutation, period, mean precession rate) of the top at ``values`` by DOP853 at rtol
    1e-12 of the body's own vector equations, no Euler angles and no cubic: the axis e3
    and the momentum H about the tip in space, e3' = H x e3 / I1 (w = H/I1 + c e3 for
    I1 = I2), H' = m g l (-e3 x z); started as the lab starts it (tilted about x, body-frame
    w = (theta0', phi0' sin theta0, w3)). The period is the mean spacing of theta's minima
    (events e3_z' = 0, falling), the mean rate the unwrapped azimuth's advance between the
    first and the last over the time between them."""
    m, arm, g = values["mass"], values["arm"], values["g"]
    i1 = theory.pivot_inertia(values["inertia_transverse_cm"], m, arm)
    i3, tilt = values["inertia_axial"], values["tilt"]
    e1 = np.array([1.0, 0.0, 0.0])
    e2 = np.array([0.0, math.cos(tilt), math.sin(tilt)])
    e3 = np.array([0.0, -math.sin(tilt), math.cos(tilt)])
    w_perp = values["tilt_rate"] * e1 + values["precession_rate"] * math.sin(tilt) * e2
    momentum = i1 * w_perp + i3 * values["spin"] * e3
    up = np.array([0.0, 0.0, 1.0])

    def rhs(_, y):
        return np.concatenate([np.cross(y[3:], y[:3]) / i1, -m * g * arm * np.cross(y[:3], up)])

    def least_tilt(_, y):
        return np.cross(y[3:], y[:3])[2]

    least_tilt.direction = -1
    n = theory.nutation(
        i1, i3, m, g, arm, values["spin"], tilt, values["tilt_rate"], values["precession_rate"]
    )
    sol = solve_ivp(
        rhs,
        (0, periods * n.period),
        np.concatenate([e3, momentum]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-15,
        events=least_tilt,
        dense_output=True,
    )
    times = sol.t_events[0]
    t = np.linspace(times[0], times[-1], 200001)
    axis = sol.sol(t)[:3]
    phi = np.unwrap(np.arctan2(axis[1], axis[0]))
    return n, float(np.mean(np.diff(times))), float((phi[-1] - phi[0]) / (t[-1] - t[0]))


def test_kicked_oblate_closed_form_against_a_rigid_body_integration():
    """The closed form at the hunt point of seed 920 agrees with the body's own equations:
    the period to 3e-13 (measured), the mean rate, 1e-8 of the loops' rate, to 6.4e-8
    (measured: the integration's rtol 1e-12 on loops 1e8 times the mean)."""
    n, period, rate = _rigid_top_reference(KICKED_OBLATE)
    assert period == pytest.approx(n.period, rel=1e-11)
    assert rate == pytest.approx(n.mean_precession_rate, rel=1e-6)


def test_kicked_oblate_mean_precession_read_beyond_the_cubic(registry):
    """The hunt point passes, the mean rate within 10x of its tolerance (4.8x), and at
    twice the step too (5.5x); the cubic Hermite reading alone had been 0.31 off."""
    system = registry.get("heavy_top_nutation")
    step = system.timestep(system.params(KICKED_OBLATE))
    for timestep in (None, 2 * step):
        result = compare.run(system, KICKED_OBLATE, timestep=timestep)
        _assert_within(result)
        (rate,) = (q for q in result.quantities if q.name == "mean_precession_rate")
        assert rate.tolerance < 10 * rate.error, (timestep, rate.error, rate.tolerance)


def test_kicked_oblate_azimuth_walk_spans_the_run_read(registry):
    """At a quarter of the step the mean rate's tolerance is the azimuth's round-off walk,
    eps sqrt(N) over the advance between the run's first and last crossings: at 10x the
    run (--duration) that span holds 27 nutations, not the default run's one, and the
    tolerance falls with the run (7.5e-6 against 7.5e-7; counted over the default run's
    span it grew to 1.8e-4, 246x the error)."""
    system = registry.get("heavy_top_nutation")
    p = system.params(KICKED_OBLATE)
    step = system.timestep(p) / 4
    default = compare.run(system, KICKED_OBLATE, timestep=step)
    long = compare.run(system, KICKED_OBLATE, timestep=step, duration=10 * system.duration(p))
    _assert_within(long)
    rates = [
        next(q for q in r.quantities if q.name == "mean_precession_rate") for r in (default, long)
    ]
    assert rates[1].tolerance < rates[0].tolerance / 5, rates
    assert rates[1].tolerance < 20 * rates[1].error, rates[1]


#: accepted_points(heavy_top_nutation, 5, seed=7)[1]: a thrown top (E 5.6e3 times the
#: spin's energy, 5.7e4 steps) whose period and mean rate RK4 leaves at round-off: 1e-14
#: to 1e-13, flat in h; the closed form's mean rate itself is 3.0e-14 off (kappa 707)
THROWN_AT_ROUNDOFF = {
    "mass": 0.05820747079489061,
    "arm": 0.5269981979584761,
    "inertia_transverse_cm": 0.005093593206065163,
    "inertia_axial": 3.8074878948550954e-05,
    "g": 0.7231348536163025,
    "spin": 3.3949112013239717,
    "tilt": 0.09944731189121031,
    "tilt_rate": 9.685319166235217,
    "precession_rate": -42.27104545836924,
    "nutations": 21.218716251833218,
}


def test_nutation_roundoff_from_the_integrals_walks_and_the_prediction(registry):
    """Where round-off rules, the period's and mean rate's tolerances are the closed
    form's change at E's and H_z's walks (eps sqrt(N), averaged over the run) plus, for
    the mean, the prediction's own rounding eps kappa: 1.3e-13 and 9.2e-13 here, where
    the worst case 4 eps N was 5.1e-11 (margins 3.5e3 and 1.2e3 over errors of 1.4e-14
    and 4.3e-14; now 9.3 and 21). Both pass, the mean rate's tolerance within 100x of its
    error (3.0e-14 of its 4.3e-14 is the prediction's rounding, 0.19 of eps kappa), and
    both below 1e-12."""
    result = compare.run(registry.get("heavy_top_nutation"), THROWN_AT_ROUNDOFF)
    _assert_within(result)
    q = {x.name: x for x in result.quantities}
    assert q["nutation_period"].tolerance < 1e-12, q["nutation_period"]
    assert q["mean_precession_rate"].tolerance < 1e-12, q["mean_precession_rate"]
    rate = q["mean_precession_rate"]
    assert rate.tolerance < 100 * rate.error, rate


def test_nutation_crossing_lag_over_the_run_read(registry):
    """The crossings' lag that the nutation centre's drift makes is divided by the run's
    length: at 10x the run (--duration) the defaults' period tolerance is 1.08e-6 against
    0.93e-6 at 1x (the error 2.4e-8 and 2.2e-8); over the default run's length it was
    2.35e-6 (98x the error), growing as N."""
    system = registry.get("heavy_top_nutation")
    p = system.params({})
    default = compare.run(system)
    long = compare.run(system, duration=10 * system.duration(p))
    _assert_within(long)
    periods = [
        next(q for q in r.quantities if q.name == "nutation_period") for r in (default, long)
    ]
    assert periods[1].tolerance < 1.3 * periods[0].tolerance, periods
    assert periods[1].tolerance < 60 * periods[1].error, periods[1]


#: the lead's hunt, seed 951 index 2 (random_points of 4): a needle (I3/I1 = 3.2e-6, I3 w3/|H|
#: = 2.2e-6) hanging at tilt 2.5 rad, 2.2e5 steps: H3 drifted 3.22e-16 of |H| against a
#: round-off walk's tolerance of 1.97e-16, at a steady rate (flat in h: 3.17, 3.22, 3.26,
#: 3.21e-16 at 2h to h/4; x 4.02 over 4x the run): the axial torque rounding's mean over
#: the orbit, 3.9e-3 eps |w| |H| (labs/top/common.py TOP_AXIAL_BIAS)
HANGING_NEEDLE = {
    "mass": 0.16250459060486178,
    "arm": 1.4780081061681367,
    "inertia_transverse_cm": 0.013148984603833602,
    "inertia_axial": 1.1756162307137384e-06,
    "g": 1.6807981351038512,
    "spin": 15.324774506939658,
    "tilt": 2.5033341302137724,
    "tilt_rate": -14.721628646061347,
    "precession_rate": 28.719129898544765,
    "nutations": 46.03190222462925,
}


def test_hanging_needle_axial_drift_is_a_steady_rate_within_its_bias(registry):
    """The hunt point passes, its axial drift within 10x of its tolerance (5.4x), and the
    drift is a rate, not a walk over the steps: at twice the step (half the steps) it is
    the same within 5% (a walk would fall by sqrt 2), so the tolerance's bias term, not
    the walk's, is what covers it."""
    system = registry.get("heavy_top_nutation")
    step = system.timestep(system.params(HANGING_NEEDLE))
    drifts = []
    for timestep in (None, 2 * step):
        result = compare.run(system, HANGING_NEEDLE, timestep=timestep)
        _assert_within(result)
        (axial,) = (q for q in result.quantities if q.name == "axial_momentum_drift")
        drifts.append(axial.error)
        assert axial.tolerance < 10 * axial.error, (timestep, axial.error, axial.tolerance)
    assert abs(drifts[1] / drifts[0] - 1) < 0.05, drifts


def test_gyroscopic_error_falls_as_one_over_spin_squared(registry):
    system = registry.get("heavy_top_nutation")
    results = compare.run_many(system, [{"spin": 100.0}, {"spin": 200.0}])
    errors = [_value(r, "gyroscopic_error") for r in results]
    # leading term I1 m g l/(I3 w3)^2 x (a constant of the tilt): 4x per doubling, to
    # O(1/w3^2) itself (0.045 -> 0.011)
    assert errors[0] / errors[1] == pytest.approx(4, rel=0.05)


def test_nutation_refuses_a_top_passing_the_vertical(registry):
    with pytest.raises(InputError, match="vertical"):
        registry.get("heavy_top_nutation").params({"tilt": 0.1, "spin": 20.0, "tilt_rate": -5.0})


def test_sleeping_top_threshold_and_the_spin_just_above(registry):
    """The threshold from the fitted discriminant, refined: within 1e-4 of the closed
    form (measured 6.6e-5), well inside 3 % (a prediction scaled by 1.03 fails); every
    sweep run's discriminant has the sign of the closed form's (I3 w)^2 < 4 I1 m g l."""
    from labs.top.sleeping_top import _fitted_discriminant, _sweep_spins

    system = registry.get("sleeping_top")
    result = compare.run(system)
    _assert_within(result)
    p = system.params()
    threshold = theory.sleeping_threshold_spin(I1, I3, M, G, L)
    assert _value(result, "threshold_spin") == pytest.approx(threshold, rel=1e-4)
    quantity = next(q for q in result.quantities if q.name == "threshold_spin")
    assert quantity.error_kind == "relative" and 0.03 > 10 * quantity.tolerance
    spins = _sweep_spins(p)
    assert not np.any(np.isclose(spins, threshold, rtol=1e-3))  # the grid ignores it
    for traj, spin in zip(result.trajectories[: spins.size], spins, strict=True):
        assert (_fitted_discriminant(traj) > 0) == (spin < threshold), spin
    # the refinement's bracket holds the closed form and is a 256th of the sweep's step
    found = system.threshold(p, result.trajectories)
    assert found.bracket[0] < threshold < found.bracket[1]
    assert found.bracket[1] - found.bracket[0] == pytest.approx((spins[1] - spins[0]) / 256)


def test_sleeping_top_threshold_whatever_the_sweep(registry):
    """An odd number of spins, a narrow and a wide range: the same threshold to 1e-4."""
    threshold = theory.sleeping_threshold_spin(I1, I3, M, G, L)
    for values in (
        {"sweep_points": 11.0},
        {"sweep_low": 3.0, "sweep_high": 3.5},
        {"sweep_low": 0.5, "sweep_high": 20.0, "sweep_points": 5.0},
    ):
        result = compare.run(registry.get("sleeping_top"), values)
        _assert_within(result)
        assert _value(result, "threshold_spin") == pytest.approx(threshold, rel=1e-4), values


#: accepted_points(sleeping_top, 4, seed=7)[2] (test_sleeping_top_hard_points' third):
#: a short run for its nutation (the fit's window tau = 10.5, not 20), whose threshold
#: erred 2.61e-5 against a tolerance of 3.5e-3 (margin 135) that carried the bracket's width
SHORT_WINDOW_SLEEPING_TOP = {
    "mass": 0.8283918292698789,
    "arm": 0.03379626531257535,
    "inertia_transverse_cm": 0.7263684369245097,
    "inertia_axial": 0.05043865763342922,
    "g": 0.201623661106715,
    "tilt": 0.003100322916566852,
    "sweep_low": 1.3247030312619894,
    "sweep_high": 64.23520925470746,
    "sweep_points": 16.0,
    "above_ratio": 1.0134274283332385,
    "below_ratio": 0.6323761997784996,
}


@pytest.mark.parametrize("values", [{}, SHORT_WINDOW_SLEEPING_TOP], ids=["defaults", "seed-7-2"])
def test_sleeping_top_threshold_error_is_the_fits_bias(registry, values):
    """The simulated threshold's relative error is the linear fit's two derived biases,
    -(theta0^2/40) (9 tau^2 + 30) (the nonlinear terms) + (Omega h)^2/12 (the central
    difference): measured 1.012 and 1.025 of their sum (-6.56e-5 at the defaults,
    -2.54e-5 at tau = 10.5); within 5 % of it, and the tolerance within 10x of the error.
    A wrong window, nonlinear coefficient or difference term misses by far more."""
    from labs.top.sleeping_top import _difference_fit_bias, _nonlinear_fit_bias

    system = registry.get("sleeping_top")
    p = system.params(values)
    result = compare.run(system, values)
    quantity = next(q for q in result.quantities if q.name == "threshold_spin")
    error = (quantity.simulated - quantity.predicted) / quantity.predicted
    biases = _nonlinear_fit_bias(p) + _difference_fit_bias(p, result.timestep)
    assert error == pytest.approx(biases, rel=0.05), (error, biases)
    assert quantity.passed and quantity.tolerance < 10 * abs(error), quantity


def test_sleeping_top_threshold_difference_bias_goes_as_h_squared(registry):
    """At twice the step the threshold moves up by 3 (Omega h)^2/12, the central
    difference's bias (1.90e-5 predicted, 1.93e-5 measured at the defaults): the
    nonlinear bias does not depend on the step."""
    from labs.top.sleeping_top import _difference_fit_bias

    system = registry.get("sleeping_top")
    step = system.timestep(system.params())
    values = [_value(compare.run(system, timestep=h), "threshold_spin") for h in (step, 2 * step)]
    moved = (values[1] - values[0]) / theory.sleeping_threshold_spin(I1, I3, M, G, L)
    assert moved == pytest.approx(3 * _difference_fit_bias(system.params(), step), rel=0.1)


def test_sleeping_top_sweep_that_misses_the_threshold_is_refused(registry):
    # the threshold is 2 sqrt(I1/I3) = 3.16 in the sweep's units: 4 to 6 misses it (it
    # was a measurement failure, exit 4, after the whole sweep ran; the all-minimum corner
    # of the ranges, 0.1 to 0.2, too)
    system = registry.get("sleeping_top")
    with pytest.raises(InputError, match=r"sweep_low = 4 to sweep_high = 6 .*3\.162"):
        system.params({"sweep_low": 4.0, "sweep_high": 6.0})
    system.params({"sweep_low": 3.0, "sweep_high": 3.5})  # straddles it: accepted


@pytest.mark.parametrize(
    "values",
    [
        {"above_ratio": 1.005, "below_ratio": 0.99},  # hard: just above (and below) threshold
        {
            "mass": 2.0,
            "arm": 0.05,
            "inertia_transverse_cm": 0.004,
            "tilt": 0.01,
            "sweep_points": 10.0,
        },
        # accepted_points(sleeping_top, 4, seed=7)[2]: the case just below (r = 0.63,
        # I1/I3 = 14.4) falls to 1.77 rad; RK4's reversible error of H_z's transverse
        # part, 4.5e-9, was 5.3x the energy's share that bounded it alone (tolerance
        # 4.3e-9); now 5.7x under the tolerance with the phase term
        # (sleeping_top._vertical_phase_drift)
        SHORT_WINDOW_SLEEPING_TOP,
        # accepted_points(sleeping_top, 4, seed=5)[3]: a sweep top at r = 0.115 falls to
        # 2.91 rad; RK4's reversible error of the energy it gains, 2.71e-11 (h^4: 16.3x
        # smaller at h/2), was 2000x the secular term that bounded it alone (tolerance
        # 2.14e-11); now 6.8x under the tolerance (sleeping_top._energy_phase_drift).
        # Its H_z, 4.0e-11, was 9.7x the energy's share (tolerance 2.4e-11); now 5.8x
        # under it
        {
            "mass": 0.026066676034483975,
            "arm": 0.23263577370357438,
            "inertia_transverse_cm": 0.0010223893770649592,
            "inertia_axial": 0.0011254014733255205,
            "g": 5.310054242638264,
            "tilt": 0.0035505226767058974,
            "sweep_low": 0.33937965980465346,
            "sweep_high": 28.121957580259625,
            "sweep_points": 19.0,
            "above_ratio": 1.4239961714553906,
            "below_ratio": 0.50375970357881,
        },
    ],
)
def test_sleeping_top_hard_points(registry, values):
    _assert_within(compare.run(registry.get("sleeping_top"), values))


@pytest.mark.slow
def test_sleeping_top_seed_940_falling_top_vertical_momentum(registry):
    """The lead's hunt, accepted_points(sleeping_top, 2, seed=940)[1] (197 sweep tops to
    89 times sqrt(m g l/I3), 1.97 M steps x cases, ~16 s CPU): the case just below the
    threshold (r = 0.68, I1/I3 = 4.92) falls to 1.65 rad, and H_z's error, RK4's
    reversible (h^4) error of its transverse part, 2.59e-11, was 11x the energy's share
    that bounded it alone (tolerance 2.04e-11, margin 0.79); with the phase term the
    tolerance is 1.84e-10, 7.1x the error."""
    values = {
        "mass": 9.33098366827513,
        "arm": 0.00574666411871756,
        "inertia_transverse_cm": 0.6021428770919222,
        "inertia_axial": 0.12253871288183345,
        "g": 7.243235023306054,
        "tilt": 0.0412974182774476,
        "sweep_low": 2.76487724859945,
        "sweep_high": 89.20403676491254,
        "sweep_points": 197.0,
        "above_ratio": 1.1302906975393625,
        "below_ratio": 0.6799289638135644,
    }
    result = compare.run(registry.get("sleeping_top"), values)
    _assert_within(result)
    vertical = next(q for q in result.quantities if q.name == "vertical_momentum_drift")
    # the phase term, not a loose bound, holds it: within reach of the error
    assert vertical.tolerance < 20 * vertical.error


def test_sleeping_top_cases_tilt_over_the_run_judged(registry):
    """Each case's tilt reached and mean drop cos(theta0) - cos(theta(t)) come from the
    same run, the one judged (--duration 3x here): the exact tilt history sampled over
    that run (theory.tilt_history, 40001 samples) gives both. The tilt reached had been
    the default run's while the mean followed --duration (issue 12): the defaults' fifth
    sweep top (r = 0.977) tilts to 0.0999 rad in the default 2.0 s and on to its turning
    point 0.426 rad in 6.0 s, where the tolerance still read 0.0999."""
    from labs.engine.tolerance import run_length
    from labs.top.sleeping_top import THRESHOLD_TILT, _case_tilts, _i1, _sleeping_spins

    system = registry.get("sleeping_top")
    p = system.params(None)
    judged = 3 * system.duration(p)
    with run_length(judged):
        cases = _case_tilts(p)
    times = np.linspace(0.0, judged, 40001)
    for k, (spin, tilt, reached, mean_drop) in enumerate(cases):
        assert spin == _sleeping_spins(p)[k]
        assert tilt == (THRESHOLD_TILT if k < int(p.sweep_points) else p.tilt)
        nutation = theory.nutation(
            _i1(p), p.inertia_axial, p.mass, p.g, p.arm, spin, tilt, with_precession=False
        )
        history = theory.tilt_history(nutation, times)
        assert reached == pytest.approx(np.max(history), rel=1e-6), k
        drop = math.cos(tilt) - np.cos(history)
        # the trapezoid's error on 40001 samples: under 1e-6 of the mean
        mean = np.sum((drop[1:] + drop[:-1]) / 2) / (times.size - 1)
        assert mean_drop == pytest.approx(mean, rel=1e-5, abs=1e-12), k
    # the case that sets the bug apart: still falling at the default run's end
    assert cases[4][2] > 4 * 0.0999


def test_sleeping_top_refuses_a_fractional_sweep(registry):
    with pytest.raises(InputError, match="sweep_points"):
        registry.get("sleeping_top").params({"sweep_points": 10.5})


#: in-range sleeping tops whose energy drift failed: the sweep's slowest top, far below
#: the threshold, falls through the bottom and back like an upright pendulum, its energy
#: error bounded and h^4 (m g l times RK4's phase error), which the oscillator's (psi'
#: h)^6/72 estimate missed where m g l is far above I3 w^2/2 (labs/top/sleeping_top.py
#: FALL_SHARE). Before: error against tolerance; after: margins (tolerance/error)
FALLING_SLEEPING_TOPS = [
    # accepted_points(sleeping_top, 2, seed=942)[0] (the lead's hunt): nearly spherical
    # (I3/I1 = 0.97), g = 0.21, its slowest top's m g l 89 times I3 w^2/2: 4.56e-11
    # against 4.53e-12; margin 7.7
    pytest.param(
        {
            "mass": 4.018951455277842,
            "arm": 0.006879180990328868,
            "inertia_transverse_cm": 0.8065754410157265,
            "inertia_axial": 0.7821953954792229,
            "g": 0.2073264238069778,
            "tilt": 0.0006558723425477327,
            "sweep_low": 0.14961097404926324,
            "sweep_high": 39.351358113684,
            "sweep_points": 6.0,
            "above_ratio": 1.306148779131845,
            "below_ratio": 0.5875688594330475,
        },
        id="942-0-nearly-spherical-weak-gravity",
    ),
    # accepted_points(sleeping_top, 2, seed=942)[1]: oblate (I3/I1 = 1.43), a tiny mass,
    # 162 cases: 6.40e-11 against 4.65e-11; margin 6.7
    pytest.param(
        {
            "mass": 0.012015629662407814,
            "arm": 0.060665143036360426,
            "inertia_transverse_cm": 3.8272515015425785,
            "inertia_axial": 5.481772947461665,
            "g": 54.87768453832119,
            "tilt": 0.0006383709787819793,
            "sweep_low": 0.9897006144169767,
            "sweep_high": 11.805575951294584,
            "sweep_points": 160.0,
            "above_ratio": 1.400550332650275,
            "below_ratio": 0.659594483102166,
        },
        id="942-1-oblate",
    ),
    # accepted_points(sleeping_top, 8, seed=3007)[7] (found surveying for this fix):
    # oblate (I3/I1 = 1.15), 2.14e-6 against 7.81e-8; margin 6.5
    pytest.param(
        {
            "mass": 0.04265258726166849,
            "arm": 0.1730095293962075,
            "inertia_transverse_cm": 6.885455457526417,
            "inertia_axial": 7.940797486654165,
            "g": 1.678496604382825,
            "tilt": 0.025939011697920917,
            "sweep_low": 0.1565552364528787,
            "sweep_high": 2.552954256738741,
            "sweep_points": 14.0,
            "above_ratio": 1.4556325781522186,
            "below_ratio": 0.5781507532960972,
        },
        id="3007-7-oblate",
    ),
    # accepted_points(sleeping_top, 8, seed=3003)[6]: oblate (I3/I1 = 1.13), a long arm,
    # 1.09e-7 against 2.32e-9; margin 7.1
    pytest.param(
        {
            "mass": 0.018185128598994772,
            "arm": 0.8913620487232446,
            "inertia_transverse_cm": 0.30666829304935345,
            "inertia_axial": 0.3621375834370751,
            "g": 5.22582425849205,
            "tilt": 0.013880300563732656,
            "sweep_low": 0.1350949016244535,
            "sweep_high": 6.0176366309307605,
            "sweep_points": 24.0,
            "above_ratio": 1.4279771746820267,
            "below_ratio": 0.832436828682154,
        },
        id="3003-6-oblate-long-arm",
    ),
]


@pytest.mark.parametrize("values", FALLING_SLEEPING_TOPS)
def test_sleeping_top_falling_tops_energy_drift(registry, values):
    """Every quantity passes, and the energy drift's tolerance stays within 10x of its
    error (margins 6.5 to 7.7: the fall's term, not a loose bound, covers it)."""
    result = compare.run(registry.get("sleeping_top"), values)
    _assert_within(result)
    energy = next(q for q in result.quantities if q.name == "energy_drift")
    assert energy.tolerance < 10 * abs(energy.simulated), (energy.simulated, energy.tolerance)


def test_sleeping_top_falling_energy_error_is_rk4s_h4(registry):
    """The falling top's energy error is RK4's truncation, not round-off: at twice the
    step it grows 16.2x (h^4: 16; the oscillator's h^5 would be 32, round-off 0.5x fewer
    steps), measured at the seed-942 point whose slowest top falls through the bottom."""
    values = FALLING_SLEEPING_TOPS[0].values[0]
    system = registry.get("sleeping_top")
    step = system.timestep(system.params(values))
    drifts = [
        _value(compare.run(system, values, timestep=h), "energy_drift") for h in (step, 2 * step)
    ]
    assert 12 < drifts[1] / drifts[0] < 22, drifts


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"elevation": 0.0},  # horizontal everywhere: the approximation exact
        {"elevation": -0.5, "low_spin": 20.0},  # below the horizontal: roots for any spin
        {"elevation": 0.8, "spin": 400.0, "low_spin": 150.0},  # low spin 8 % above the least
        # the hunt's seed 906 index 1: a slow wheel (spin 1.25 rad/s, g 0.106) precessing
        # at 401 rad/s with its axle horizontal; its energy drift, round-off on the
        # precession's energy (1.8e8 times the spin's), was 5.86e-6 against 5.0e-6
        {
            "wheel_mass": 1.1645163418795674,
            "wheel_radius": 0.012492385914899201,
            "wheel_thickness": 0.02124096884734416,
            "arm": 0.3673400039989388,
            "spin": 1.2482141310266257,
            "elevation": -0.12306264645647791,
            "low_spin": 3.5148325625041617,
            "g": 0.10640563401329742,
            "periods": 0.5363423224615413,
        },
    ],
)
def test_gyroscope_measured(registry, values):
    _assert_within(compare.run(registry.get("gyroscope"), values))


def test_gyroscope_approximation_fails_at_low_spin_and_is_refused_below_it(registry):
    system = registry.get("gyroscope")
    result = compare.run(system)
    # the approximation: 5 % off at 200 rad/s, 37 % at 100 rad/s (elevation 0.3 rad)
    assert (
        _value(result, "approximation_error") < 0.1 < _value(result, "approximation_error_low_spin")
    )
    with pytest.raises(InputError, match=r"low_spin = 50 .*too low.*low_spin >= 8"):
        system.params({"low_spin": 50.0})
    with pytest.raises(InputError, match="wheel_thickness"):
        system.params({"wheel_thickness": 0.2})


def _gyroscope_run(system, factor: float) -> compare.RunResult:
    return compare.run(system, duration=factor * system.duration(system.params(None)))


def test_gyroscope_rates_drift_linearly_with_the_run_as_rk4_shrinks_h_z(registry):
    """The three rates' errors grow with the run's length at 0.75 to 1 of
    _precession_drift's estimate per default run (measured 0.87 to 0.91 from 1x to 10x,
    0.89 to 0.92 from 1x to 62x; about 1.5 s of CPU): RK4 shrinking the transverse
    momentum moves H_z, and the top along its family of steady precessions. A rate
    tolerance with no such term failed at --duration 100."""
    from labs.engine.tolerance import run_length
    from labs.top.gyroscope import _precession_drift

    system = registry.get("gyroscope")
    p = system.params(None)
    short, long = _gyroscope_run(system, 1.0), _gyroscope_run(system, 10.0)
    with run_length(None):
        estimates = [_precession_drift(p, short.timestep, case) for case in range(3)]
    ratio = 1 + _value(short, "approximation_error_low_spin")
    for name, estimate in zip(
        ("precession_horizontal", "precession_elevated", "approximation_error_low_spin"),
        (estimates[0], estimates[1], estimates[2] * ratio),
        strict=True,
    ):
        # the rates relative to the prediction, the approximation's error absolute
        scale = 1.0 if name.startswith("approximation") else _predicted(short, name)
        grown = abs(_value(long, name) - _value(short, name)) / abs(scale) / 9
        assert 0.75 * estimate < grown < estimate, (name, grown, estimate)


@pytest.mark.slow
def test_gyroscope_at_a_hundred_seconds_passes(registry):
    """--duration 100 (62x the default run) read the low spin's approximation error
    7.32e-7 against 5.94e-7; with the drift's term its tolerance is 4.34e-6 (margin
    5.9; about 7 s of CPU)."""
    result = compare.run(registry.get("gyroscope"), duration=100.0)
    failing = [f"{q.name} {q.error:.3g} > {q.tolerance:.3g}" for q in result.graded if not q.passed]
    assert not failing, failing


#: slow wheels whose precession outruns the spin's body rate psi' (issue 12):
#: accepted_points(gyroscope, 5, seed)[index], the horizontal axle at Omega/psi' = 36, 31 and
#: 20, with (the largest margin tolerance/error on main a0db4ca, the margin now) of its
#: rate, energy and vertical momentum
_SLOW_WHEELS = {
    # seed 0 [1]: Omega = 267 rad/s over psi' = 7.4 rad/s; (2.4e6, 11.7), (120, 6.8),
    # (7.4e6, 6.8)
    (0, 1): {
        "wheel_mass": 0.49433575581379985,
        "wheel_radius": 0.04260999539550698,
        "wheel_thickness": 0.017652572359408095,
        "arm": 0.1443739368844408,
        "spin": 7.378729932193542,
        "elevation": -0.7451055214137008,
        "low_spin": 11.313100338917982,
        "g": 12.392833925467796,
        "periods": 2.3750275256864617,
    },
    # seed 21 [4]: (2.4e5, 18.1), (137, 7.1), (1.5e6, 7.1)
    (21, 4): {
        "wheel_mass": 0.21619997503716207,
        "wheel_radius": 0.10786196206226721,
        "wheel_thickness": 0.07590692177295646,
        "arm": 0.1716113991511122,
        "spin": 4.644704276517651,
        "elevation": -0.15984840262364353,
        "low_spin": 1.1381949794647952,
        "g": 22.642026580791608,
        "periods": 0.6410268519945717,
    },
    # seed 26 [2]: (6.0e4, 19.0), (97, 8.3), (3.3e5, 8.3)
    (26, 2): {
        "wheel_mass": 0.598218958960967,
        "wheel_radius": 0.025065958089394522,
        "wheel_thickness": 0.0016361054392864832,
        "arm": 0.03361820874288885,
        "spin": 16.978512269702012,
        "elevation": -0.13302827846374798,
        "low_spin": 2.6312095772717408,
        "g": 54.7144488460153,
        "periods": 1.2619427185292658,
    },
}


@pytest.mark.parametrize(
    "values", list(_SLOW_WHEELS.values()), ids=lambda v: f"spin{v['spin']:.3g}"
)
def test_gyroscope_slow_wheel_tolerances_are_within_reach(registry, values):
    """Where the precession outruns psi' the horizontal rate's tolerance counted it at the
    body's rate, max(1, I1/I3) ((w3 + Omega) h)^4/120, and the drifts were bounded by that
    rate tolerance per precession period: 6e4x to 7.4e6x over the errors. RK4's errors
    there fall as h^4 (the rate) and h^5 (the drifts) at rates psi' alone misses
    (labs/top/gyroscope.py _rate_estimate, _transverse_rate): each passes within 30x of its
    tolerance (the rate 11.7 to 19, the drifts 6.8 to 8.3), and the errors are RK4's (at
    h/2 the rate's falls 16.7x to 19.1x, the drifts' 28.7x to 32.1x; about 0.3 s of CPU)."""
    system = registry.get("gyroscope")
    result = compare.run(system, values)
    _assert_within(result)
    half = compare.run(system, values, timestep=result.timestep / 2)
    for name, order in (
        ("precession_horizontal", 4),
        ("energy_drift", 5),
        ("vertical_momentum_drift", 5),
    ):
        q = next(q for q in result.quantities if q.name == name)
        assert q.tolerance < 30 * q.error, (name, q.error, q.tolerance)
        fall = q.error / next(x.error for x in half.quantities if x.name == name)
        assert 0.75 * 2**order < fall < 1.25 * 2**order, (name, fall)


def test_gyroscope_at_the_least_spin_reads_the_frame_and_the_exact_root(registry):
    """Spin 1 rad/s, the range's least, with the axle level: every case precesses at
    785 rad/s, T = 5.2e6 spin energies. The energy and H_z drifts, 4.22e-8 and 6.17e-15,
    do not fall with h or the run (103 to 411 steps, and 2054 at 20 periods): the gyro's w
    read off a frame |q|^2 times a rotation, 2 and 1.5 quaternion_reading() of T and |H|
    (margins 8.0, 7.9), where the tolerances had been the rate's per precession period
    (5.05e-6: 120x and 8.2e8x over). The horizontal rate read 4.2e-13 at every step against
    m g l/(I3 w3): the exact root at the float tilt pi/2 (cos 6.1e-17) is 4.09e-13 above
    it; against that root, 1.5e-14 (margin 22)."""
    result = compare.run(
        registry.get("gyroscope"), {"spin": 1.0, "elevation": 0.0, "low_spin": 1.0}
    )
    _assert_within(result)
    quantities = {q.name: q for q in result.quantities}
    assert quantities["precession_horizontal"].error < 5e-14
    for name in ("energy_drift", "vertical_momentum_drift", "precession_horizontal"):
        q = quantities[name]
        assert q.tolerance < 30 * q.error, (name, q.error, q.tolerance)


def test_top_models_have_every_named_element(registry):
    from labs.engine.build import build_model

    for name in ("heavy_top_steady", "heavy_top_nutation", "sleeping_top", "gyroscope"):
        system = registry.get(name)
        model = build_model(system, system.params())
        for element in system.named_elements:
            found = False
            for kind in ("body", "joint", "geom", "site", "sensor"):
                try:
                    getattr(model, kind)(element)
                    found = True
                except KeyError:
                    pass
            assert found, (name, element)


@pytest.mark.parametrize("name, joint", [("heavy_top_steady", "tip"), ("gyroscope", "pivot")])
def test_simulated_attitude_follows_the_exact_steady_precession(registry, name, joint):
    # the ghost's closed form Rz(Omega t) Rx(theta) Rz(psi' t) against the simulated
    # quaternion (up to sign): |dq| ~ half the attitude error, at most the fastest phase's
    # relative error (the rate tolerance) times W t
    system = registry.get(name)
    p = system.params()
    result = compare.run(system)
    traj = result.trajectories[0]
    exact = system.analytic_qpos(p, traj.time)
    q = traj.named.qpos[joint]
    distance = np.minimum(np.linalg.norm(q - exact, axis=1), np.linalg.norm(q + exact, axis=1))
    tolerance = result.quantities[0].tolerance * (p.spin + 10) * traj.time
    assert distance[0] < 1e-12
    assert np.all(distance <= tolerance + 1e-12)


@pytest.mark.parametrize(
    "name", ["heavy_top_steady", "heavy_top_nutation", "sleeping_top", "gyroscope"]
)
def test_every_top_records_its_view_with_its_overlays(registry, name):
    # the 3-D view's recording (no browser): every overlay resolves for this system's
    # parameters (e.g. the sleeping top has no `spin` of its own)
    from labs.view.recording import record_run
    from labs.view.scene import SceneRecorder

    system = registry.get(name)
    recording = record_run(system, compare.run(system), SceneRecorder())
    assert set(recording.overlays) == {o.name for o in system.overlays}


def test_exact_tilt_against_solve_ivp_and_the_simulation(registry):
    # theta(t) = acos(u1 + (u2 - u1) cd^2(lambda (t + t0))) against the ODE (tight) and
    # against the simulation: a period error e (the rate tolerance) shifts the phase by
    # 2 pi e t/T, moving theta by at most (width/2) 2 pi e t/T, plus the bounds' own error
    system = registry.get("heavy_top_nutation")
    for values in ({}, {"spin": 60.0, "tilt": 1.0, "tilt_rate": 1.5}):
        p = system.params(values)
        n = theory.nutation(I1, I3, M, G, L, p.spin, p.tilt, p.tilt_rate, p.precession_rate)
        p_phi = I1 * p.precession_rate * math.sin(p.tilt) ** 2 + I3 * p.spin * math.cos(p.tilt)
        rhs = euler_angle_rhs(I1, I3, M, G, L, p.spin)(p_phi)
        t = np.linspace(0, 3 * n.period, 601)
        sol = solve_ivp(
            rhs,
            (0, t[-1]),
            [p.tilt, p.tilt_rate, 0, 0],
            t_eval=t,
            method="DOP853",
            rtol=1e-12,
            atol=1e-12,
        )
        np.testing.assert_allclose(system.exact_tilt(p, t), sol.y[0], atol=1e-8)
        result = compare.run(system, values)
        history = system.time_history(result.trajectories, p)["tilt theta"]
        rel = system.quantity("nutation_period").tolerance_at(p, result.timestep)
        width = n.theta_max - n.theta_min
        bound = width * (math.pi * rel * history["time"] / n.period + rel) + 1e-12
        assert np.all(np.abs(history["simulated"] - history["predicted"]) <= bound)


@pytest.mark.parametrize(
    "name, joint, body", [("heavy_top_steady", "tip", "top"), ("gyroscope", "pivot", "gyro")]
)
def test_angular_acceleration_at_an_instant_is_eulers(registry, name, joint, body):
    # instantaneous tier: for any state, MuJoCo's qacc (the body-frame angular acceleration
    # of the ball joint) solves I_O w' = -w x I_O w + r_c x m g_body, I_O about the fixed
    # point (the compiled centre-of-mass inertia plus m l^2 across the axis)
    import mujoco

    from labs.engine.build import build_model

    system = registry.get(name)
    model = build_model(system, system.params())
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    i_cm = model.body(body).inertia
    mass = float(model.body(body).mass[0])
    arm = float(model.body(body).ipos[2])
    inertia = i_cm + mass * arm**2 * np.array([1.0, 1.0, 0.0])
    for _ in range(5):
        quat = rng.normal(size=4)
        data.joint(joint).qpos = quat / np.linalg.norm(quat)
        data.joint(joint).qvel = rng.normal(size=3) * np.array([3.0, 3.0, 100.0])
        mujoco.mj_forward(model, data)
        w = data.joint(joint).qvel.copy()
        rotation = data.body(body).xmat.reshape(3, 3)
        gravity = rotation.T @ model.opt.gravity
        torque = np.cross([0.0, 0.0, arm], mass * gravity)
        expected = (-np.cross(w, inertia * w) + torque) / inertia
        np.testing.assert_allclose(
            data.joint(joint).qacc, expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max()
        )


def test_thrown_top_study_ladder_moves_above_round_off(registry):
    """A thrown top (I3 w3 = 3.2e-5 against I1 w_perp of 6.9 kg m^2/s, a seeded point):
    its step, from the overstating step bound, put every rung of the default ladder at
    round-off (9.8e-12, 3.0e-12, 8.5e-13, 1.05e-11: order 0.15). The ladder moves to
    (30, 15, 7.5) x h, the first whose finest rung's estimated error is 3x the round-off
    bound; there the errors fall from 7.8e-8 to 1.5e-10 (order 4.51, a higher order than
    RK4's 4 showing: see STUDY_FAILING). The defaults keep their ladder."""
    system = registry.get("heavy_top_nutation")
    values = {
        "mass": 0.121,
        "arm": 0.3579,
        "inertia_transverse_cm": 0.1266,
        "inertia_axial": 1.782e-6,
        "g": 0.1879,
        "spin": 18.08,
        "tilt": 0.1738,
        "tilt_rate": 38.42,
        "precession_rate": 48.17,
        "nutations": 118.0,
    }
    study = system.convergence_at(system.params(values))
    assert study.factors == (30.0, 15.0, 7.5)
    result = compare.convergence(system, values)
    assert min(result.errors) > 5e-11 and result.observed_order > 4.0, result
    assert system.convergence_at(system.params()) == system.convergence


@pytest.mark.parametrize("name", ["heavy_top_steady", "sleeping_top"])
def test_axial_momentum_drift_is_the_quaternion_norms_reading(registry, name):
    """On a fast top w3 itself never moves (each step's rounding of it is under half an
    ulp: the final add rounds it away), so H3's drift is the gyro's reading alone: the
    frame is |q|^2 times a rotation, |q| left within mjMINVAL = 1e-15 of 1, and w3 reads
    as |q|^4 w3. The state's w3 is bit-constant, every quaternion's norm is within
    MJ_MINVAL + 2 eps of 1, and the drift, 19.8 and 21.0 eps (4.4e-15, 4.7e-15) here, lies
    between 0.5 and 1.1 of quaternion_reading (4.9e-15: the band is filled over a run; the
    reading's other roundings are 1 to 3.5 eps rms), its tolerance SAFETY times that (5.9x
    and 5.5x the error)."""
    from labs.engine.tolerance import EPS, MJ_MINVAL, quaternion_reading

    result = compare.run(registry.get(name), {})
    for trajectory in result.trajectories:
        spin = trajectory.qvel[:, 2]
        assert np.all(spin == spin[0])
        norms = np.linalg.norm(trajectory.qpos[:, :4], axis=1)
        assert np.abs(norms - 1).max() <= MJ_MINVAL + 2 * EPS
    (drift,) = (q for q in result.quantities if q.name == "axial_momentum_drift")
    assert 0.5 * quaternion_reading() < drift.error < 1.1 * quaternion_reading(), drift.error
    assert drift.passed and drift.tolerance < 7 * drift.error


#: accepted_points(heavy_top_nutation, 10, seed=1)[3] (tests/sampling.py): a slender top
#: (I3/I1 = 1.7e-3 about the tip) precessing at 94 rad/s about a spin of 37 rad/s, 5.2 k
#: steps, whose w3 walks (|w| h |H|/(I3 w3) = 4.9: a step's rounding is more than half an
#: ulp of w3) while the spin holds 1.2e-3 of |H|
SLENDER_RELEASED = {
    "mass": 0.12533872323174067,
    "arm": 0.5738332319179793,
    "inertia_transverse_cm": 0.13904883935623055,
    "inertia_axial": 0.0003093494878296,
    "g": 0.33736455398730747,
    "spin": 37.04972700506161,
    "tilt": 0.617444450876156,
    "tilt_rate": -2.8399936845940132,
    "precession_rate": -94.44364630232891,
    "nutations": 3.9102976241752496,
}


def test_axial_momentum_drift_of_a_slender_top_is_its_spins_walk(registry):
    """Where w3 walks (here by about 100 ulps) the drift is the walk's, ball_axial_walk
    at TOP_AXIAL_ROUNDING over the lab's |w| bound (the reading's part is the spin's 1e-3
    share of H): 0.11 eps of |H|, and its tolerance within 15x of it (12.0x: 6.5x under
    the walk alone, the torque rounding's mean over the orbit, TOP_AXIAL_BIAS, a constant
    covering the largest of a 2000x spread, adds 1.6x here; under the old 4 eps N,
    1.1e3x)."""
    result = compare.run(registry.get("heavy_top_nutation"), SLENDER_RELEASED)
    spin = result.trajectories[0].qvel[:, 2]
    assert np.abs(spin - spin[0]).max() > 50 * np.spacing(spin[0])
    (drift,) = (q for q in result.quantities if q.name == "axial_momentum_drift")
    assert drift.passed and drift.tolerance < 15 * drift.error, (drift.error, drift.tolerance)


def test_sleeping_top_mean_drop_is_the_tilt_historys_mean(registry):
    """The transverse energy's mean over the run, m g l (cos theta0 - cos theta), from the
    incomplete elliptic integral (sleeping_top._mean_drop) is the mean of the exact tilt
    history over 2e5 samples, for the defaults' 14 cases (falling, sleeping, just above and
    below: m from 1e-7 to 1 - 7e-7), to 1e-4 (measured 1.4e-5, the samples' own)."""
    from labs.top.sleeping_top import THRESHOLD_TILT, _i1, _mean_drop, _sleeping_spins

    system = registry.get("sleeping_top")
    p = system.params()
    length = system.duration(p)
    time = np.linspace(0.0, length, 200_001)
    for k, spin in enumerate(_sleeping_spins(p)):
        tilt = THRESHOLD_TILT if k < int(p.sweep_points) else p.tilt
        nutation = theory.nutation(
            _i1(p), p.inertia_axial, p.mass, p.g, p.arm, float(spin), tilt, with_precession=False
        )
        sampled = np.mean(math.cos(tilt) - np.cos(theory.tilt_history(nutation, time)))
        assert _mean_drop(nutation, length) == pytest.approx(sampled, rel=1e-4), k


def test_sleeping_top_energy_tolerance_at_the_defaults_is_within_reach(registry):
    """The energy drift's tolerance with the transverse energy's mean over the run: 15.5x
    the error at the defaults (38.6x with half the fall over the whole run); under 20x."""
    result = compare.run(registry.get("sleeping_top"))
    energy = next(q for q in result.quantities if q.name == "energy_drift")
    assert energy.passed and energy.tolerance < 20 * energy.error, energy
