"""Reference solution of the bicycle worksheet (M, C1, K0, K2 as the worksheet gives them)."""

import numpy as np
from scipy import optimize

from analytic.bicycle import Benchmark, matrices

M, C1, K0, K2 = matrices()


def steer_acceleration(lean, g):
    return np.linalg.solve(M, -g * K0 @ np.array([lean, 0.0]))[1]


def growth_rate(speed, g=9.81):
    stiffness = np.linalg.solve(M, g * K0 + speed**2 * K2)
    damping = np.linalg.solve(M, speed * C1)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-stiffness, -damping]])
    return np.linalg.eigvals(A).real.max()


def weave_speed(g):
    # every time scales as 1/sqrt(g), so every speed as sqrt(g)
    scale = np.sqrt(g / 9.81)
    return optimize.brentq(lambda v: growth_rate(v, g), 2 * scale, 5 * scale, xtol=1e-12)


def capsize_speed(g):
    scale = np.sqrt(g / 9.81)
    return optimize.brentq(lambda v: growth_rate(v, g), 5 * scale, 8 * scale, xtol=1e-12)


def weave_speed_for_trail(trail):
    m, c1, k0, k2 = matrices(Benchmark(c=trail))

    def growth(v):
        stiffness = np.linalg.solve(m, 9.81 * k0 + v**2 * k2)
        A = np.block([[np.zeros((2, 2)), np.eye(2)], [-stiffness, -np.linalg.solve(m, v * c1)]])
        return np.linalg.eigvals(A).real.max()

    speeds = np.arange(0.25, 40.0, 0.25)
    rates = [growth(v) for v in speeds]
    i = next(k for k in range(len(speeds) - 1) if rates[k] > 0 >= rates[k + 1])
    return optimize.brentq(growth, speeds[i], speeds[i + 1], xtol=1e-12)
