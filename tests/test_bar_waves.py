"""Longitudinal waves in a lumped bar (8.1-8.2): wave speed and natural frequencies.

Tiers: analytic (the chain's frequencies against scipy's eigensolver of the lumped bar's
own K and M; the continuum limit; d'Alembert's pulse against its boundary conditions);
instantaneous (MuJoCo's mass matrix and spring forces against the lumped bar's M and K);
simulation (the defaults and other points within their derived tolerances, the pulse's
slowdown against its leading-order estimate, the lumping's order -2 in N); refusals.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import linalg

from analytic import bar_waves as theory
from labs.catalog import registry
from labs.engine import compare
from labs.engine.build import build_model
from labs.engine.errors import InputError
from labs.waves.bar_waves import AREA

SYSTEM = registry().get("bar_waves")


def _lumped_matrices(n: int, k: float, m: float) -> tuple[np.ndarray, np.ndarray]:
    """K and M of the clamped-free chain: N springs, interior masses m, the end's m/2."""
    stiffness = 2 * k * np.eye(n) - k * np.eye(n, k=1) - k * np.eye(n, k=-1)
    stiffness[-1, -1] = k
    mass = m * np.eye(n)
    mass[-1, -1] = m / 2
    return stiffness, mass


def test_chain_frequencies_are_the_lumped_bars_eigenvalues():
    n, k, m = 20, 3.0e4, 0.2
    stiffness, mass = _lumped_matrices(n, k, m)
    eigen, vectors = linalg.eigh(stiffness, mass)
    np.testing.assert_allclose(
        theory.clamped_free_chain_frequencies(k, m, n, 5), np.sqrt(eigen[:5]), rtol=1e-12
    )
    # the modes are the continuum's shapes sampled at the nodes
    x = np.arange(1, n + 1) / n
    for j in range(3):
        shape = theory.clamped_free_mode_shape(x, 1.0, j + 1)
        vector = vectors[:, j] / vectors[-1, j] * shape[-1]
        np.testing.assert_allclose(vector, shape, atol=1e-12)


def test_the_continuum_limit_and_its_gap():
    c, length = 5000.0, 2.0
    continuum = theory.clamped_free_continuum_frequencies(c, length, 3)
    np.testing.assert_allclose(continuum / continuum[0], [1, 3, 5], rtol=1e-15)
    for n in (10, 100, 1000):
        k = theory.lump_stiffness(2e11, 1e-4, length, n)
        m = theory.lump_mass(8000.0, 1e-4, length, n)
        chain = theory.clamped_free_chain_frequencies(k, m, n, 3)
        for j in range(3):
            gap = (
                1
                - chain[j]
                / theory.clamped_free_continuum_frequencies(math.sqrt(2e11 / 8000.0), length, 3)[j]
            )
            assert gap == pytest.approx(theory.lumping_frequency_gap(j + 1, n), rel=1e-9)
            phi = (2 * j + 1) * math.pi / (4 * n)
            assert 0 < gap < phi**2 / 6


def test_dalembert_pulse_keeps_its_ends_and_starts_as_the_bump():
    length, c, sigma = 1.0, 100.0, 0.05
    kwargs = dict(centre=0.3, width=sigma, amplitude=1e-3, length=length, speed=c)
    x = np.linspace(0, length, 401)
    start = theory.clamped_free_pulse(x, 0.0, **kwargs)
    bump = 1e-3 * np.exp(-((x - 0.3) ** 2) / (2 * sigma**2))
    np.testing.assert_allclose(start, bump, atol=1e-3 * 2e-4)  # the clamp's image, 3.7 sigma
    for t in np.linspace(0, 4 * length / c, 9):
        assert theory.clamped_free_pulse(0.0, t, **kwargs) == pytest.approx(0.0, abs=1e-18)
        h = 1e-6
        slope = (
            theory.clamped_free_pulse(length + h, t, **kwargs)
            - theory.clamped_free_pulse(length - h, t, **kwargs)
        ) / (2 * h)
        assert abs(slope) < 1e-9
    # after 4 L/c (a clamped-free bar's period) the bar is where it started
    np.testing.assert_allclose(
        theory.clamped_free_pulse(x, 4 * length / c, **kwargs), start, atol=1e-15
    )


def test_mujoco_mass_and_stiffness_are_the_lumped_bars():
    p = SYSTEM.params({"lumps": 60})
    model = build_model(SYSTEM, p)
    data = mujoco.MjData(model)
    n = 60
    k = theory.lump_stiffness(p.youngs_modulus, AREA, p.length, n)
    m = theory.lump_mass(p.density, AREA, p.length, n)
    stiffness, mass = _lumped_matrices(n, k, m)
    rng = np.random.default_rng(3)
    data.qpos[:] = rng.normal(scale=1e-4, size=n)
    mujoco.mj_forward(model, data)
    full = np.zeros((n, n))
    mujoco.mj_fullM(model, data, full)
    np.testing.assert_allclose(full, mass, rtol=1e-14, atol=0)
    np.testing.assert_allclose(
        data.qfrc_passive, -stiffness @ data.qpos, rtol=0, atol=1e-12 * k * 1e-4
    )


POINTS = [
    {},
    {"lumps": 50, "pulse_width": 0.05},
    {"lumps": 160, "pulse_width": 0.03, "length": 3.0, "youngs_modulus": 7e10, "density": 2700},
]


@pytest.mark.parametrize(
    "values", POINTS, ids=lambda v: ",".join(f"{k}={x:g}" for k, x in v.items()) or "defaults"
)
def test_simulation_within_the_derived_tolerances(values):
    result = compare.run(SYSTEM, values)
    failed = [(q.name, q.error, q.tolerance) for q in result.graded if not q.passed]
    assert not failed
    # the pulse's slowdown is the chain's dispersion: near its leading-order estimate
    p = SYSTEM.params(values)
    speed = next(q for q in result.quantities if q.name == "wave_speed")
    estimate = theory.pulse_peak_speed_gap(p.length / p.lumps, p.pulse_width * p.length)
    assert speed.simulated < speed.predicted
    assert 0.8 < speed.error / estimate < 1.1


def test_the_lumping_gap_falls_as_one_over_n_squared():
    study = compare.convergence(SYSTEM)
    assert study.parameter == "lumps"
    assert study.observed_order == pytest.approx(-2.0, abs=0.05)


@pytest.mark.parametrize(
    ("values", "match"),
    [({"lumps": 50, "pulse_width": 0.03}, "pulse_width"), ({"lumps": 10}, "lumps")],
)
def test_refusals(values, match):
    with pytest.raises(InputError, match=match):
        SYSTEM.params(values)


def test_a_sweep_over_the_lumps_runs_each_model_size_as_alone():
    """Points whose models differ in size (50 and 100 nodes) run in one sweep, each in a
    rollout of its own size, and measure what they measure alone."""
    swept = compare.run_many(SYSTEM, [{"lumps": 50}, {"lumps": 100}, {"lumps": 50}])
    for values, result in zip(({"lumps": 50}, {"lumps": 100}, {"lumps": 50}), swept, strict=True):
        alone = compare.run(SYSTEM, values)
        assert [q.simulated for q in result.quantities] == [q.simulated for q in alone.quantities]
