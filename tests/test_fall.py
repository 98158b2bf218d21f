"""Fall through a resisting medium: the closed forms against independent checks, the error
envelopes the tolerances use, the simulation against the closed forms.

Tiers: analytic (scipy DOP853 on m dv/dt = m g - c v and m g - k v^2 at rtol 1e-12, the
limits); the tolerance's own ingredients (RK4's error on w' = 1 - w^2 under its envelope,
the derivative bounds); instantaneous (the accelerometer reads the drag per mass at every
sample); trajectory (several points, a timestep off the reading time's grid); refusals.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from analytic import fall as theory
from labs.engine import compare
from labs.engine.errors import InputError

G = 9.81


def integrate_fall(mass, linear, quadratic, times):
    """(speed, distance) at ``times`` for each law, DOP853 at rtol 1e-12."""

    def rhs(t, y):
        return [y[1], G - linear / mass * y[1], y[3], G - quadratic / mass * y[3] * abs(y[3])]

    solution = integrate.solve_ivp(
        rhs, (0, max(times)), [0.0] * 4, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=times
    )
    x1, v1, x2, v2 = solution.y
    return (v1, x1), (v2, x2)


@pytest.mark.parametrize(("mass", "linear", "quadratic"), [(1.0, 1.0, 0.1), (0.2, 3.0, 0.05)])
def test_closed_forms_match_an_integration(mass, linear, quadratic):
    times = np.array([0.01, 0.3, 1.0, 2.5, 6.0])
    (v1, x1), (v2, x2) = integrate_fall(mass, linear, quadratic, times)
    np.testing.assert_allclose(theory.linear_speed(mass, linear, G, times), v1, rtol=1e-10)
    np.testing.assert_allclose(theory.linear_distance(mass, linear, G, times), x1, rtol=1e-10)
    np.testing.assert_allclose(theory.quadratic_speed(mass, quadratic, G, times), v2, rtol=1e-10)
    np.testing.assert_allclose(theory.quadratic_distance(mass, quadratic, G, times), x2, rtol=1e-10)


def test_limits_free_fall_early_and_terminal_speed_late():
    early = np.array([1e-7, 1e-5])
    for speed, distance in (
        (theory.linear_speed, theory.linear_distance),
        (theory.quadratic_speed, theory.quadratic_distance),
    ):
        # the first correction is of order t/scale: below 1e-4 here
        np.testing.assert_allclose(speed(1.0, 1.0, G, early), G * early, rtol=1e-4)
        np.testing.assert_allclose(distance(1.0, 1.0, G, early), G * early**2 / 2, rtol=1e-4)
    assert theory.linear_speed(2.0, 0.5, G, 200.0) == pytest.approx(2.0 * G / 0.5, rel=1e-15)
    assert theory.quadratic_speed(2.0, 0.5, G, 200.0) == pytest.approx(
        math.sqrt(2.0 * G / 0.5), rel=1e-15
    )
    # far beyond terminal the quadratic distance grows as v_t t - (v_t^2/g) ln 2, finitely
    vt = math.sqrt(G / 0.1)
    assert theory.quadratic_distance(1.0, 0.1, G, 1e3) == pytest.approx(
        vt * 1e3 - vt**2 / G * math.log(2), rel=1e-14
    )


def test_the_derivative_bounds_used_for_the_interpolation_error():
    """|tanh''''| <= 16 tanh sech^2 and |tanh'''| <= 4 sech^2, on a fine grid of s."""
    s = np.linspace(1e-4, 30, 200001)
    t, sech2 = np.tanh(s), 1 / np.cosh(s) ** 2
    third = 2 * sech2 * (2 * t**2 - sech2)
    fourth = 8 * sech2 * t * (2 * sech2 - t**2)  # d/ds of third
    assert np.all(np.abs(fourth) <= 16 * t * sech2 * (1 + 1e-12))
    assert np.all(np.abs(third) <= 4 * sech2 * (1 + 1e-12))
    # the derivative formulas are tanh's: their finite differences agree
    np.testing.assert_allclose(
        (third[2:] - third[:-2])[::1000] / (2 * (s[1] - s[0])),
        fourth[1:-1][::1000],
        atol=1e-6,
    )
    step = s[1] - s[0]
    for lower, higher in ((t, sech2), (sech2, -2 * sech2 * t), (-2 * sech2 * t, third)):
        difference = (lower[2:] - lower[:-2]) / (2 * step)
        np.testing.assert_allclose(difference[::1000], higher[1:-1][::1000], atol=1e-6)


def _rk4_scaled(eta, steps):
    """RK4 on w' = 1 - w^2, x' = w from rest: (w, x) at every step."""
    w, x = 0.0, 0.0
    out = [(w, x)]
    for _ in range(steps):
        k1w, k1x = 1 - w * w, w
        w2 = w + eta / 2 * k1w
        k2w, k2x = 1 - w2 * w2, w2
        w3 = w + eta / 2 * k2w
        k3w, k3x = 1 - w3 * w3, w3
        w4 = w + eta * k3w
        k4w, k4x = 1 - w4 * w4, w4
        w += eta / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
        x += eta / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        out.append((w, x))
    return np.array(out)


@pytest.mark.parametrize("eta", [0.05, 0.1])
def test_rk4_error_on_the_scaled_quadratic_fall_stays_under_its_envelope(eta):
    steps = int(round(10 / eta))
    s = eta * np.arange(steps + 1)
    w, x = _rk4_scaled(eta, steps).T
    inside = s >= 0.1
    speed_error = np.abs(w - np.tanh(s))[inside] / np.tanh(s[inside]) / eta**4
    distance_error = np.abs(x - np.log(np.cosh(s)))[inside] / np.log(np.cosh(s[inside])) / eta**4
    si = s[inside]
    assert np.all(speed_error <= (0.01 + 0.15 * si) / np.cosh(si) ** 2)
    assert np.all(distance_error <= 0.015 * np.minimum(1, 1.5 / si))
    # and within 6x of it where the error is largest (the envelope is not loose there)
    peak = np.argmax(speed_error)
    assert speed_error[peak] > (0.01 + 0.15 * si[peak]) / np.cosh(si[peak]) ** 2 / 6


# ---- simulation ----------------------------------------------------------------------------


def test_the_accelerometer_reads_the_drag_over_the_mass(registry):
    """framelinacc = a - g: c v/m and k v^2/m upward at every sample."""
    system = registry.get("fall")
    values = {"mass": 2.0, "linear_drag": 1.5, "quadratic_drag": 0.2}
    result = compare.run(system, values)
    traj = result.trajectories[0]
    for law, coefficient, power in (("linear", 1.5, 1), ("quadratic", 0.2, 2)):
        speed = -traj.sensor(f"{law}_vel")[:, 2]
        np.testing.assert_allclose(
            traj.sensor(f"{law}_acc")[:, 2],
            coefficient * speed**power / 2.0,
            rtol=1e-12,
            atol=1e-13,
        )


POINTS = [
    {},
    {"at_time": 0.05},
    {"at_time": 3.0},
    {"at_time": 25.0},
    {"mass": 0.01, "linear_drag": 0.01, "quadratic_drag": 0.01},
    {"linear_drag": 5.0, "quadratic_drag": 20.0},
    {"mass": 50.0, "linear_drag": 20.0, "quadratic_drag": 2.0, "g": 1.62, "at_time": 4.0},
]


def test_fall_at_several_points(registry):
    system = registry.get("fall")
    for values in POINTS:
        result = compare.run(system, values)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (values, failed)


def test_a_timestep_off_the_reading_time_is_refused_naming_one_on_it(registry):
    """The reading at ``at_time`` needs a sample there (off it, the interpolation's error
    reached 6.5x the tolerance at at_time 4.1-5 s): a --timestep that does not put it on a
    step boundary is refused with the nearest finer step that does, and that one passes."""
    system = registry.get("fall")
    for at_time in (0.13, 1.0, 2.7):
        with pytest.raises(InputError, match="nearest finer step that does is") as refusal:
            compare.run(system, {"at_time": at_time}, timestep=0.023)
        finer = float(str(refusal.value).rsplit(" is ", 1)[1].split()[0])
        assert finer < 0.023
        result = compare.run(system, {"at_time": at_time}, timestep=finer)
        failed = [(q.name, q.error, q.tolerance) for q in result.quantities if not q.passed]
        assert not failed, (at_time, finer, failed)


def test_quadratic_drag_gets_nearer_its_terminal_speed_first(registry):
    result = compare.run(registry.get("fall"))
    sim = {q.name: q.simulated for q in result.quantities}
    assert (
        sim["speed_quadratic"] / sim["terminal_speed_quadratic"]
        > sim["speed_linear"] / sim["terminal_speed_linear"]
    )


def test_bad_combinations_are_refused(registry):
    system = registry.get("fall")
    with pytest.raises(InputError, match="time scales"):
        system.params({"linear_drag": 100.0, "quadratic_drag": 0.001})
    with pytest.raises(InputError, match="at_time"):
        system.params({"at_time": 500.0})


def test_the_view_of_the_whole_fall_is_inside_the_cameras_reach(registry):
    """meshcat's camera clips beyond 100 m, and the fall spans about 290 m: the view sets the
    far plane beyond the camera's distance plus the scene's radius (test_view, which pages
    one system a family, caught the empty canvas when fall was its family's first)."""
    import umsgpack

    from labs.view.scene import FAR_PLANE, SceneRecorder, set_camera

    result = compare.run(registry.get("fall"))
    depth = -result.trajectories[0].sensor("linear_pos")[:, 2]
    radius = float(np.ptp(depth)) / 2
    assert radius > FAR_PLANE / 4
    recorder = SceneRecorder()
    set_camera(recorder, np.zeros(3), radius)
    key = ("property", "/Cameras/default/rotated/<object>", "far")
    far = umsgpack.unpackb(recorder.messages()[list(recorder._commands).index(key)])["value"]
    assert far > 1.7 * radius + radius
