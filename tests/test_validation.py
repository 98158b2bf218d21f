"""Validation over a process pool (labs/engine/validation.py) gives the serial results,
number for number, and fails as the serial loop would.

The systems: a plain RK4 ladder (simple_pendulum, whose run is its ladder's first rung),
a passive force simulated on one thread (charged_particle), a contact (struck_rod), and
a ladder that scales a model parameter instead of the step (rolling_disk_circle).
"""

from __future__ import annotations

import json

import pytest

from labs.engine import compare, validation
from labs.engine.errors import MeasurementFailed
from labs.engine.system import System

SYSTEMS = ("simple_pendulum", "charged_particle", "struck_rod", "rolling_disk_circle")


def _documents(validations) -> str:
    return json.dumps([v.to_json() for v in validations], sort_keys=True)


def test_the_pool_gives_the_serial_numbers(registry, default_validations):
    systems = [registry.get(name) for name in SYSTEMS]
    # compare.validate in one process, made once a session (tests/default_runs.py)
    serial = [default_validations(name) for name in SYSTEMS]
    pooled = validation.validate_all(systems, processes=2)
    assert [t.validation.run.system for t in pooled] == list(SYSTEMS)
    assert _documents(t.validation for t in pooled) == _documents(serial)
    # the runs' trajectories come back from the workers with their models
    for timed, alone in zip(pooled, serial, strict=True):
        assert timed.seconds > 0
        got, want = timed.validation.run.trajectories, alone.run.trajectories
        assert len(got) == len(want)
        assert (got[0].qpos == want[0].qpos).all()
        assert got[0].model.nq == want[0].model.nq


def test_the_shared_rung_is_the_rung_simulated_again(registry):
    # validate takes the default step's rung from the run; a study that simulates every
    # rung must find the same error there, and the same order
    # (rolling_disk_stability's rungs are narrowed to its wobble case: the run's error
    # there must be the narrowed rung's, simulated again)
    for name in ("simple_pendulum", "rolling_disk_circle", "rolling_disk_stability"):
        system = registry.get(name)
        ladder = compare.convergence_ladder(system)
        assert compare.shared_rung(compare.prepare_default(system), ladder) is not None
        assert compare.validate(system).convergence == compare.convergence(system)


def test_without_trajectories_only_numbers_come_back(registry, default_validations):
    system = registry.get("simple_pendulum")
    (timed,) = validation.validate_all([system], keep_trajectories=False, processes=2)
    assert timed.validation.run.trajectories == []
    assert _documents([timed.validation]) == _documents([default_validations(system.name)])


def test_the_first_failure_in_registry_order_is_raised(registry):
    pendulum = registry.get("simple_pendulum")
    shortest = min(compare.convergence_ladder(pendulum).rungs, key=lambda r: r.timestep)

    class FailsOnTheFinestRung(type(pendulum)):
        name = "failing_pendulum"

        def measure(self, trajectories, p):
            if trajectories[0].timestep == shortest.timestep:
                raise ValueError("no crossing on the finest rung")
            return super().measure(trajectories, p)

        def measure_study(self, trajectories, p):  # what a rung reads (the period alone)
            if trajectories[0].timestep == shortest.timestep:
                raise ValueError("no crossing on the finest rung")
            return super().measure_study(trajectories, p)

    failing = FailsOnTheFinestRung()
    systems = [registry.get("physical_pendulum"), failing, registry.get("struck_rod")]
    with pytest.raises(MeasurementFailed) as serial:
        for system in systems:
            compare.validate(system)
    with pytest.raises(MeasurementFailed) as pooled:
        validation.validate_all(systems, processes=2)
    assert str(pooled.value) == str(serial.value)
    assert "failing_pendulum" in str(pooled.value)


class _Samples:
    """A follow-up that reports where it ran and what it read of the run."""

    def cost(self, system, steps: int) -> int:
        return steps

    def part(self, system, run) -> tuple[int, str, int, float]:
        import os

        first = run.trajectories[0]
        return os.getpid(), run.system, first.time.size, float(first.qpos[-1].sum())


def test_a_follow_up_runs_in_the_worker_on_the_runs_trajectories(registry, default_validations):
    import os

    systems = [registry.get(name) for name in SYSTEMS[:2]]
    serial = [default_validations(name) for name in SYSTEMS[:2]]
    pooled = validation.validate_all(systems, processes=2, follow_up=_Samples())
    assert _documents(t.validation for t in pooled) == _documents(serial)
    for timed, alone in zip(pooled, serial, strict=True):
        pid, name, samples, last = timed.follow_up
        assert pid != os.getpid() and name == alone.run.system  # made in a worker
        # on the run's own trajectories, which stay there (only the result comes back)
        assert samples == alone.run.trajectories[0].time.size
        assert last == float(alone.run.trajectories[0].qpos[-1].sum())
        assert timed.validation.run.trajectories == []
        assert timed.follow_up_seconds > 0


def test_the_tasks_are_ordered_by_each_models_measured_cost_of_a_step(registry):
    # a 100-mass bar's step costs about 11 times a pendulum's (105 against 9 us, measured
    # at planning): steps times cases alone would rank the bar's 3 200-step rung (0.8 s)
    # with a pendulum's 3 200 steps (30 ms)
    pendulum, bar = (
        validation._plan(registry.get(name), None) for name in ("simple_pendulum", "bar_waves")
    )
    for plan in (pendulum, bar):
        validation._measure_step_costs(plan)
        assert set(plan.step_seconds) == {"run"} | {str(k) for k in range(len(plan.ladder.rungs))}
    assert bar.step_seconds["run"] > 3 * pendulum.step_seconds["run"]
    plans = [pendulum, bar]
    same_steps = (0, -1), (1, -1)
    costs = [validation._cost(plans, task) / validation._steps(plans, task) for task in same_steps]
    assert costs == [pendulum.step_seconds["run"], bar.step_seconds["run"]]


#: the hooks that narrow a convergence rung to the study's quantity (labs/engine/system.py)
STUDY_HOOKS = ("study_cases", "measure_study", "predict_study")

#: labs whose other quantities cost far more than the study's one (a threshold refined by
#: more runs, a soft contact's closed form integrated per rung; the simple pendulum's energy
#: drift beside its period, 1209 -> 955 us over its four rungs): they narrow their rungs
NARROWED = {
    "rolling_disk_stability",
    "struck_ball",
    "newtons_cradle",
    "sleeping_top",
    "simple_pendulum",
}


def _narrows(system) -> bool:
    return any(getattr(type(system), hook) is not getattr(System, hook) for hook in STUDY_HOOKS)


def test_a_narrowed_rung_reads_the_runs_own_numbers(registry, default_validations):
    # a rung measures and predicts the convergence quantity alone: from the run's
    # trajectories (the cases the rung keeps), both must be the full run's, bit for bit,
    # or the shared rung (the run) and the other rungs would be different measurements
    narrowed = [system for system in registry if _narrows(system)]
    assert {system.name for system in narrowed} == NARROWED
    for system in narrowed:
        point = compare.prepare_default(system)
        run = default_validations(system.name).run
        quantity = system.convergence.quantity
        full = compare._measure(system, run.trajectories, point)
        cases = system.study_cases(point.p)
        kept = run.trajectories if cases is None else run.trajectories[cases]
        study = compare._measure(system, kept, point, study=True)
        assert study[quantity] == full[quantity], system.name
        predicted = system.predict_measured(point.p, full)[quantity]
        assert system.predict_study(point.p, study) == predicted, system.name
        ladder = compare.convergence_ladder(system)
        shared = compare.shared_rung(point, ladder)
        assert shared is not None, system.name
        if cases is not None:  # the rungs simulate those cases only
            assert all(r.states.shape[0] == len(kept) < len(run.trajectories) for r in ladder.rungs)
            assert (ladder.rungs[shared].states == point.states[cases]).all()


def test_each_rung_starts_from_its_own_step(registry):
    # the base-driven start and the hard-sphere approach read the step from data.model:
    # a rung's initial states are those a fresh MjData of its own model gives (the
    # planning's reused one had carried the run's step into every rung)
    from labs.engine.build import initial_states

    for name in ("vibration_isolation", "hard_sphere_scattering"):
        system = registry.get(name)
        plan = validation._plan(system, None)
        steps = {rung.timestep for rung in plan.ladder.rungs}
        assert len(steps) > 1, name
        for rung in [plan.run, *plan.ladder.rungs]:
            fresh = initial_states(system, rung.model, rung.p)
            assert (rung.states == fresh).all(), (name, rung.timestep)
        assert plan.shared is not None


def test_a_run_after_another_labs_controls_on_the_same_model_file(registry):
    # step_response drives the oscillator through ctrl; free_vibration, on the same model
    # file and sizes, gives none: on the worker's kept MjData its run had kept the last
    # step force of step_response's finest rung (no crossings: exit 4 in a pooled
    # validate where one ran after the other)
    free, driven = registry.get("free_vibration"), registry.get("step_response")
    assert free.model_file == driven.model_file
    plan_free, plan_driven = validation._plan(free, None), validation._plan(driven, None)
    before = compare.run(free).to_json()
    compare.rung_error(plan_driven.ladder, len(plan_driven.ladder.rungs) - 1)
    after = compare.simulate_points(free, [plan_free.run])[0]
    assert compare.run_result(free, plan_free.run, after, None).to_json() == before


def _failing_plan(registry, name: str):
    """The pendulum, its run's length refused by its own hook (a planning failure)."""
    pendulum = registry.get("simple_pendulum")

    class FailsToPlan(type(pendulum)):
        def duration_for(self, p, dt):
            raise ValueError(f"{self.name} has no length")

    FailsToPlan.name = name
    return FailsToPlan()


def test_a_planning_in_a_worker_fails_before_any_task_as_the_serial_loop(registry):
    # processes given: every system is planned in the workers; the first refusal in
    # registry order is raised after the planning, before any system is simulated
    first, second = _failing_plan(registry, "unplanned_a"), _failing_plan(registry, "unplanned_b")
    systems = [registry.get("physical_pendulum"), first, registry.get("struck_rod"), second]
    with pytest.raises(MeasurementFailed) as serial:
        compare.validate(first)
    done: list[int] = []
    with pytest.raises(MeasurementFailed) as pooled:
        validation.validate_all(systems, processes=2, finished=lambda i, _: done.append(i))
    assert str(pooled.value) == str(serial.value)
    assert "unplanned_a" in str(pooled.value) and done == []


class _EveryoneElsewhere(validation._Schedule):
    """Every system given to a worker that holds no plan of it (it plans it again)."""

    def _assign(self) -> dict[int, int]:
        return {i: (min(self.holders[i]) + 1) % self.count for i in self.tasks}


def test_a_task_on_a_worker_without_its_plan_gives_the_serial_numbers(
    registry, default_validations, monkeypatch
):
    # a system moves to the worker that did not plan it (the schedule balances the loads
    # so): that worker plans it again and its numbers are the serial ones
    monkeypatch.setattr(validation, "_Schedule", _EveryoneElsewhere)
    systems = [registry.get(name) for name in SYSTEMS]
    serial = [default_validations(name) for name in SYSTEMS]
    pooled = validation.validate_all(systems, processes=2, keep_trajectories=False)
    assert _documents(t.validation for t in pooled) == _documents(serial)


def _schedule(totals_by_worker: list[list[float]], plan_seconds: float) -> validation._Schedule:
    """A schedule of systems of one task each, planned by the workers as listed."""
    costs, holders, index = {}, {}, 0
    for worker, totals in enumerate(totals_by_worker):
        for total in totals:
            costs[(index, -1)], holders[index] = total, {worker}
            index += 1
    seconds = dict.fromkeys(holders, plan_seconds)
    return validation._Schedule(costs, holders, seconds, len(totals_by_worker))


def test_the_schedule_moves_systems_only_where_the_longest_load_shortens():
    # planned 5, 1, 1, 1 s by worker 0 and 1 s by worker 1: the 5 s system moves to
    # worker 1, then worker 1's own 1 s system to worker 0: loads 4 and 5 s (and a
    # planning each)
    schedule = _schedule([[5, 1, 1, 1], [1]], plan_seconds=0.01)
    assert schedule.owner == {0: 1, 1: 0, 2: 0, 3: 0, 4: 0}
    # planning a system again dearer than what moving it saves: nothing moves
    assert _schedule([[5, 1], [1]], plan_seconds=10).owner == {0: 0, 1: 0, 2: 1}


def test_a_worker_out_of_tasks_takes_over_a_system_only_if_that_ends_sooner():
    schedule = _schedule([[3, 3], [0.5]], plan_seconds=0.1)
    # one 3 s system moves to worker 1: loads 3 and 3.6 s
    assert schedule.owner == {0: 1, 1: 0, 2: 1}
    assert [schedule.next(1, now=0), schedule.next(1, now=0)] == [(0, -1), (2, -1)]
    assert schedule.next(0, now=0) == (1, -1)
    assert schedule.next(0, now=1) is None and schedule.next(1, now=1) is None
    # worker 1 done early while worker 0 runs its 1 s system, 0.4 s queued behind it:
    # planning it (0.1 s) and running it ends sooner than leaving it; not once worker 0's
    # task is (by its estimate) over: it takes its own system at once
    for now, taken in ((0.1, (1, -1)), (5.0, None)):
        schedule = _schedule([[1.0, 0.4], [1.4]], plan_seconds=0.1)
        assert [schedule.next(0, now=0), schedule.next(1, now=0)] == [(0, -1), (2, -1)]
        assert schedule.next(1, now=now) == taken


def test_a_fault_in_a_worker_is_raised_in_the_parent_with_its_traceback(registry):
    # not a refusal: an exception the engine does not turn into a DynlabError (a lab's
    # controls hook is called bare) comes back as itself, its worker's traceback its cause
    pendulum = registry.get("simple_pendulum")

    class FaultyControls(type(pendulum)):
        name = "faulty_controls"

        def controls(self, model, p, nstep):
            raise RuntimeError("no controls here")

    with pytest.raises(RuntimeError, match="no controls here") as raised:
        validation.validate_all([FaultyControls()], processes=2)
    assert isinstance(raised.value.__cause__, validation._Crash)
    assert ", in controls" in str(raised.value.__cause__)  # the frame that raised, there
