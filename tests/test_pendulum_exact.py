"""The exact large-amplitude swing theta(t) (Jacobi elliptic functions) against
independent checks: a scipy solve_ivp of theta'' = -(g/L) sin theta, the small-angle limit,
the exact period, and energy conservation."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analytic import pendulum as theory


@pytest.mark.parametrize("amplitude", [0.1, 1.0, 2.5, 3.0])
def test_exact_angle_matches_ode_solution(amplitude):
    length, g = 0.8, 9.81
    period = theory.period(length, g, amplitude)
    t = np.linspace(0, 2 * period, 401)
    sol = solve_ivp(
        lambda _, y: [y[1], -(g / length) * np.sin(y[0])],
        (0, t[-1]),
        [amplitude, 0.0],
        t_eval=t,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    # DOP853 at rtol 1e-12 over two periods: global error about 1e-10 rad; 1e-8 leaves
    # room for the growth of a phase error near pi, where the motion is stiffest
    np.testing.assert_allclose(theory.exact_angle(length, g, amplitude, t), sol.y[0], atol=1e-8)


def test_exact_angle_is_periodic_with_the_exact_period():
    length, g, amplitude = 1.0, 9.81, 2.0
    period = theory.period(length, g, amplitude)
    t = np.linspace(0, period, 50)
    np.testing.assert_allclose(
        theory.exact_angle(length, g, amplitude, t + period),
        theory.exact_angle(length, g, amplitude, t),
        atol=1e-12,
    )
    # a quarter period after release the bob passes the bottom
    assert abs(theory.exact_angle(length, g, amplitude, period / 4)) < 1e-12


def test_exact_angle_tends_to_small_angle_solution():
    # the exact swing differs from theta0 cos(w0 t) at O(theta0^3) (the period's
    # theta0^2/16 shift accumulated over a period, times theta0): at 1e-3 rad, < 1e-8
    length, g, amplitude = 1.0, 9.81, 1e-3
    t = np.linspace(0, theory.small_angle_period(length, g), 100)
    np.testing.assert_allclose(
        theory.exact_angle(length, g, amplitude, t),
        theory.small_angle_angle(length, g, amplitude, t),
        atol=1e-8,
    )


def test_exact_angle_conserves_energy():
    # the rate from differentiating sin(theta/2) = k sn(K - w0 t): theta' = -2 k w0 cn dn
    # / cos(theta/2); energy is then constant to float64 roundoff (1e-12 of m g L)
    from scipy import special

    length, g, amplitude = 1.0, 9.81, 2.8
    k, w0 = np.sin(amplitude / 2), np.sqrt(g / length)
    t = np.linspace(0, theory.period(length, g, amplitude), 2001)
    theta = theory.exact_angle(length, g, amplitude, t)
    _, cn, dn, _ = special.ellipj(special.ellipk(k * k) - w0 * t, k * k)
    rate = -2 * k * w0 * cn * dn / np.cos(theta / 2)
    energy = theory.energy(1.0, length, g, theta, rate)
    assert np.max(np.abs(energy - energy[0])) < 1e-11 * g * length


def test_exact_angle_refuses_amplitude_at_or_above_pi():
    with pytest.raises(ValueError, match="amplitude"):
        theory.exact_angle(1.0, 9.81, np.pi, np.zeros(1))
