"""What `show`, the run and `--accuracy` say of a lab's accuracy agree with its default step.

A lab whose default step is chosen to meet a target declares it (``System.accuracy``):
``default_accuracy`` is then that target, and the convergence quantity's estimate at the
default step (the step-bought part of its tolerance, over SAFETY) is it: not above it, and
not SAFETY^(1/4) finer than it needs (one meaning of "target 1e-6": the estimate meets it,
the tolerance is SAFETY x it), unless the lab is listed with the requirement that binds.
A lab without one states an estimate, and `show` says so. Everywhere ``--accuracy``
applies, asking for the lab's own accuracy gives back its default step: the error model
that scales the step is the one that set it.
"""

from __future__ import annotations

import math

import pytest
from sampling import random_points

from labs.catalog import show_document
from labs.engine.errors import InputError
from labs.engine.tolerance import SAFETY

#: seeded in-range points per system, beside its defaults (no run: steps only)
POINTS = 3
#: how closely a step solved for a target meets it: the vibration labs' iteration stops
#: within 1e-3 of it (labs/vibration/common.py STEP_MISS), the others solve it to rounding
MISS = 1e-3


def _points(system):
    """The defaults and seeded in-range points the lab accepts (its check refuses some)."""
    for values in [{}, *random_points(system, POINTS, seed=11)]:
        try:
            p = system.params(values)
            system.check(p)
        except InputError:
            continue
        yield values, p


#: the labs whose default step meets the target on another estimate than their
#: convergence quantity's, or is capped by a requirement with no error model: the
#: convergence quantity's estimate there reads below LOWEST of the target
SET_ELSEWHERE = {
    "double_pendulum": "1/100 of the large release's fastest period binds (the chaotic "
    "energy case has no error model to choose a step from); the modes read 3e-4 of it",
    "thrown_pair": "the step meets it on the fastest rate's phase (the radial vibration's, "
    "or the turning's at the closest approach); spin_momentum_drift, H's drift, reads 3.3e-3",
    "pendulum_similarity": "the step meets it on the fastest copy's period (prototype_period "
    "and group_spread read it); period_group, the mean of five copies, reads 0.24 of it",
    "phase_portrait": "the libration's energy-loss share (LIBRATION_DECAY_SHARE) binds",
    "heavy_top_nutation": "the step is set on the older mean-rate estimate, which "
    "overstates the error (labs/top/heavy_top_nutation.py _step_estimate)",
    "torque_free_symmetric": "LARGEST_WH over the fastest rate binds",
}


def _steady_top_response(p) -> float:
    """max(1, K), K = a |a - 2 Omega cos(theta)|/w_n^2 of the steady top (7.13)."""
    from analytic import top as theory

    i1 = theory.pivot_inertia(p.inertia_transverse_cm, p.mass, p.arm)
    slow, _ = theory.steady_precession_rates(
        i1, p.inertia_axial, p.mass, p.g, p.arm, p.tilt, p.spin
    )
    a = p.inertia_axial * p.spin / i1
    nutation = theory.steady_nutation_frequency(i1, p.inertia_axial, p.tilt, p.spin, slow)
    return max(1.0, a * abs(a - 2 * slow * math.cos(p.tilt)) / nutation**2)


def _gyroscope_response(p) -> float:
    """The raised axle's rate estimate at the default step over the older estimate the
    step is set on (max(1, I1/I3) (W h)^4/120 = the target, kept so that every run keeps
    its step): 0.94 at the defaults (labs/top/gyroscope.py _rate_estimate)."""
    from labs.engine.tolerance import DEFAULT_ACCURACY
    from labs.top.gyroscope import _gyro_timestep, _rate_estimate

    step = _gyro_timestep(p, DEFAULT_ACCURACY)
    return _rate_estimate(p, step, 1) / DEFAULT_ACCURACY


#: the labs whose convergence tolerance multiplies the estimate their step meets by a
#: derived response: (the response at the defaults, from the closed forms, the share of
#: the target the tolerance's other step-bought terms add there)
RESPONSE = {
    # the balance's residual meets the target; the precession rate answers it through the
    # tilt at fixed p_phi, K = a |a - 2 Omega cos(theta)|/w_n^2 = 1.097 (a = I3 w3/I1),
    # and keeps (Omega sin(theta)/w_n)^2 = 7.9e-4 of H_z's drift, N (W h)^6/288 of it:
    # 6.6e-9, 0.0066 of the target (labs/top/heavy_top_steady.py _steady_tolerance)
    "heavy_top_steady": (_steady_top_response, 0.0066),
    # the older rate estimate meets the target; the tolerance reads the newer one, 0.94 of
    # it, and adds SAFETY x the steady precession's drift over the run (RK4 shrinking the
    # transverse momentum by (psi' h)^6/144 a step, half read by the slope:
    # labs/top/gyroscope.py _precession_drift), 2.85e-8 at the default run of the raised
    # axle, 0.0285 of the target
    "gyroscope": (_gyroscope_response, 0.0285),
}


#: the least share of the target a lab's own estimate may read at its default step: a
#: term the lab carries without SAFETY (already an upper estimate: the pendulums' decay
#: term) counts 1/SAFETY of itself in tolerance/SAFETY, and a step rounded to whole steps
#: of an event (the rocket's burn in multiples of 8) sits finer; measured 0.71 (rocket),
#: 0.81 (simple_pendulum), 0.95 (gyrocompass, physical_pendulum), 1.0 elsewhere. The
#: old meaning of rk4_timestep, SAFETY x estimate = target, read 0.2
LOWEST = 0.7
#: the step-free terms of a tolerance (an amplitude's shift, a floor) are read at this
#: fraction of the default step, where RK4's h^4 terms are 1e-8 of themselves
STEP_FREE = 1e-2


def _step_estimate(system, p) -> float:
    """The convergence quantity's estimated error at the default step that the step buys:
    its tolerance less the step-free terms (read at STEP_FREE of the step), over SAFETY."""
    quantity = system.quantity(system.convergence.quantity)
    step = system.timestep(p)
    bought = quantity.tolerance_at(p, step) - quantity.tolerance_at(p, STEP_FREE * step)
    return bought / SAFETY


def test_a_stated_target_is_the_estimate_at_the_default_step(registry):
    stated = [s for s in registry if s.accuracy is not None]
    assert len(stated) >= 30, [s.name for s in stated]
    assert set(SET_ELSEWHERE) <= {s.name for s in stated}
    for system in stated:
        for values, p in _points(system):
            assert system.default_accuracy(p) == system.accuracy, (system.name, values)
        p = system.params({})
        share = _step_estimate(system, p) / system.accuracy
        if system.name in SET_ELSEWHERE:
            # listed only while its own estimate really reads below the target
            assert share < LOWEST, (system.name, share, SET_ELSEWHERE[system.name])
        elif system.name in RESPONSE:
            # the target met on the estimate, times the response, plus the other terms
            response, others = RESPONSE[system.name]
            expected = response(p) + others
            assert abs(share / expected - 1) <= MISS, (system.name, share, expected)
        else:
            # the estimate meets the target: not above it, and not over-resolved
            assert LOWEST <= share <= 1 + MISS, (system.name, share)


def test_the_target_costs_the_steps_show_states(registry):
    """`show` states the default step and the steps it costs, as the run takes them; a
    target moved from SAFETY x estimate to the estimate takes SAFETY^(1/4) = 1.50 times
    fewer steps (charged_particle: 185 for its cyclotron period's 1e-6, was 274)."""
    for system in registry:
        p = system.params({})
        shown = show_document(system)["accuracy"]
        assert shown["timestep"] == system.timestep(p), system.name
        assert shown["steps"] == math.ceil(system.duration(p) / shown["timestep"] - 1e-9)
    charged = show_document(registry.get("charged_particle"))["accuracy"]
    assert charged["steps"] == 185 and charged["target"] == 1e-6


def test_the_default_step_is_the_step_for_its_own_accuracy(registry):
    checked = 0
    for system in registry:
        if system.convergence.parameter is not None:
            continue  # the step cannot buy accuracy: --accuracy is refused
        for values, p in _points(system):
            default = system.timestep(p)
            again = system.timestep_for(p, system.default_accuracy(p))
            assert again == pytest.approx(default, rel=1e-9), (system.name, values)
            checked += 1
    assert checked > 100


def test_show_says_which_accuracy_is_a_target_and_which_an_estimate(registry, dynlab):
    for system in registry:
        shown = show_document(system)["accuracy"]
        assert shown["stated"] is (system.accuracy is not None), system.name
        assert shown["target"] == system.default_accuracy(system.params({})), system.name
    rocket = dynlab("show", "rocket")
    assert rocket.code == 0 and "2e-09 relative error of free_burnout_speed (its target)" in (
        " ".join(rocket.stdout.split())
    )
    kepler = dynlab("show", "kepler")
    assert kepler.code == 0 and "(estimated at the default step)" in " ".join(kepler.stdout.split())


def test_the_report_says_an_estimate_as_show_does(registry):
    from labs.engine import compare
    from labs.report.writer import _accuracy_row

    kepler, pendulum = registry.get("kepler"), registry.get("simple_pendulum")
    label, text = _accuracy_row(compare.run(kepler), kepler)
    assert label == "accuracy" and "estimated at the default step" in text
    label, text = _accuracy_row(compare.run(kepler, accuracy=1e-7), kepler)
    assert label == "accuracy target" and text.startswith("1e-07 relative")
    label, text = _accuracy_row(compare.run(pendulum), pendulum)
    assert label == "accuracy target" and text.startswith("1e-06 relative")
