"""Bounded memory: the tops read their records a block at a time (labs/engine/blocks.py,
``scan_top`` and ``tilt_crossings`` in labs/top/common.py), to the numbers of the whole
run's signals, and a run 10x longer does not hold 10x the measurement's memory.

The reference measurements below are the tops' measurements as they were, over the whole
run's signals at once (``top_signals`` of the whole trajectory): the blocked ones must give
the same numbers bit for bit, except the precession rates, a least-squares slope whose
sums are now accumulated block by block (not ``np.polyfit``'s LAPACK rounding).

The long-record labs likewise: ``double_pendulum`` (its energy bit for bit, its modes fit
on a stride of the record, within a tenth of its tolerances), ``bicycle_free_runs`` (its
outcomes bit for bit, its log-slopes in round-off) and ``sleeping_top`` (its fit a
streamed QR least squares, in round-off; its threshold refinement's runs streamed).
"""

from __future__ import annotations

import dataclasses
import functools
import tracemalloc

import numpy as np
import pytest

from labs.engine import blocks, compare, measure
from labs.engine.extrema import extrema, hermite_at
from labs.top import common

#: the blocked slope against np.polyfit's: both are the least-squares line, rounded
#: differently, each within a few eps (the centred problem is well conditioned: t and phi
#: centred on their means); the gaps measured on the tops' rates (997- and 8192-sample
#: blocks, 1 and 10 default runs) and the synthetic line below were 0 to 4.4e-16 (2 eps):
#: about 10x that, 18 eps
SLOPE_ROUNDING = 4e-15


def _rng() -> np.random.Generator:
    return np.random.default_rng(20)


@pytest.mark.parametrize("size", [1, 7, 100, 1000, 1001])
def test_unwrapping_continued_across_blocks_is_numpys_bit_for_bit(size):
    # an angle wrapped into (-pi, pi] that turns many times either way, with steps up to
    # 3 rad (near pi numpy's corrections pick the nearer way round), then differences of
    # exactly +pi and -pi (numpy's boundary rule)
    steps = _rng().uniform(-3.0, 3.0, 5000)
    raw = np.concatenate(
        [np.angle(np.exp(1j * np.cumsum(steps))), [0.0, np.pi, 0.0, -np.pi, 0.0, np.pi]]
    )
    unwrap = blocks.Unwrapping()
    pieces = [unwrap(raw[k : k + size]) for k in range(0, raw.size, size)]
    whole = np.unwrap(raw)
    assert np.array_equal(np.concatenate(pieces), whole)
    assert np.abs(whole).max() > 20 * np.pi  # ten turns and more corrected
    assert np.any(np.abs(np.diff(raw)) == np.pi)


def test_slope_accumulated_over_blocks_is_the_least_squares_line():
    t = np.linspace(3.0, 40.0, 20_001)
    y = 2.05 * t + 1e-6 * np.sin(70.0 * t) + 5.0
    slope = blocks.Slope()
    for k in range(0, t.size, 999):
        slope.add(t[k : k + 999], y[k : k + 999])
    reference = np.polyfit(t, y, 1)[0]
    assert slope.count == t.size
    assert slope.slope == pytest.approx(reference, rel=SLOPE_ROUNDING, abs=0)
    # a wrong combination of the blocks (their slopes averaged) is off by far more
    assert abs(np.mean(np.diff(y[::999]) / np.diff(t[::999])) / reference - 1) > 1e-9
    with pytest.raises(ValueError, match="two distinct"):
        blocks.Slope().slope  # noqa: B018


def _whole_run(name: str, trajectories: list, p) -> dict[str, float]:
    """The measurement of ``name`` from the whole run's signals (the code before blocks)."""
    if name == "heavy_top_steady":
        (traj,) = trajectories
        body = common.model_top(traj)
        s = common.top_signals(traj, *body)
        scale = common.initial_momentum(traj, body[0], body[1])
        return {
            "precession_rate": measure.rate(s.time, s.azimuth),
            "tilt_deviation": float(np.max(np.abs(s.tilt - p.tilt))),
            **common.invariant_drifts(s, 0.5 * p.inertia_axial * p.spin**2, scale),
        }
    if name == "heavy_top_nutation":
        (traj,) = trajectories
        body = common.model_top(traj)
        s = common.top_signals(traj, *body)
        _, highs = extrema(s.time, s.tilt, kind="max")
        _, lows = extrema(s.time, s.tilt, kind="min")
        if p.tilt_rate == 0.0 and p.precession_rate == 0.0:
            lows = np.append(lows, s.tilt[0])
        mid = 0.5 * (np.mean(highs) + np.mean(lows))
        ups = measure.crossings(s.time, s.tilt, s.tilt_rate, level=mid, direction=+1)
        phi = hermite_at(s.time, s.azimuth, s.azimuth_rate, ups[[0, -1]])
        # the ends refined on the four rows around each (read from the record, no blocks)
        ends, phi = common.refined_ends(traj, body, mid, ups, phi)
        mean_rate = float((phi[1] - phi[0]) / (ends[1] - ends[0]))
        scale = common.initial_momentum(traj, body[0], body[1])
        return {
            "theta_min": float(np.mean(lows)),
            "theta_max": float(np.mean(highs)),
            "nutation_period": measure.period(ups),
            "mean_precession_rate": mean_rate,
            "gyroscopic_error": mean_rate,
            **common.invariant_drifts(s, 0.5 * p.inertia_axial * p.spin**2, scale),
        }
    if name == "gyroscope":
        from labs.top.gyroscope import _gyro_cases

        rates, drifts = [], []
        for traj, (_, spin) in zip(trajectories, _gyro_cases(p), strict=True):
            body = common.model_top(traj, "gyro")
            s = common.top_signals(traj, *body)
            rates.append(measure.rate(s.time, s.azimuth))
            scale = common.initial_momentum(traj, *body[:2])
            drifts.append(common.invariant_drifts(s, 0.5 * body[1] * spin**2, scale))
        return {"rates": rates, **{key: max(d[key] for d in drifts) for key in drifts[0]}}
    if name == "sleeping_top":
        from labs.top.sleeping_top import _sleeping_spins

        n = int(p.sweep_points)
        signals = [common.top_signals(tr, *common.model_top(tr)) for tr in trajectories]
        peaks = [float(np.mean(extrema(s.time, s.tilt)[1])) for s in signals[n:]]
        drifts = [
            common.invariant_drifts(s, 0.5 * p.inertia_axial * w**2, p.inertia_axial * w)
            for s, w in zip(signals, _sleeping_spins(p), strict=True)
        ]
        return {
            "max_tilt_above": peaks[0],
            "max_tilt_below": peaks[1],
            **{key: max(d[key] for d in drifts) for key in drifts[0]},
        }
    if name == "double_pendulum":
        small, large = trajectories[:2]
        theta1 = small.named.qpos["shoulder"]
        omegas, amplitudes = measure.frequencies(
            small.time, np.stack([theta1, theta1 + small.named.qpos["elbow"]], 1), 2
        )
        energy = np.zeros(large.time.size)
        for body, mass in (("upper", p.upper_mass), ("lower", p.lower_mass)):
            pos, vel = large.sensor(f"{body}_pos"), large.sensor(f"{body}_vel")
            energy += 0.5 * mass * np.sum(vel**2, axis=1) + mass * p.g * pos[:, 2]
        rest = -(p.upper_mass + p.lower_mass) * p.g * p.upper_length - p.lower_mass * p.g * (
            p.upper_length + p.lower_length
        )
        return {
            "slow_mode_frequency": float(omegas[0]),
            "fast_mode_frequency": float(omegas[1]),
            "slow_mode_shape": float(amplitudes[0, 1] / amplitudes[0, 0]),
            "fast_mode_shape": float(amplitudes[1, 1] / amplitudes[1, 0]),
            "energy_drift": float(np.max(np.abs(energy - energy[0])) / abs(energy[0] - rest)),
        }
    if name == "bicycle_free_runs":
        from labs.bicycle import common as bicycle
        from labs.bicycle.free_runs import CASES, FALLEN_LEAN, _linear_part, _second_half

        result = {}
        for case, traj in zip(CASES, trajectories, strict=True):
            lean, _ = bicycle.lean_and_steer(traj)
            result[f"{case}_fell"] = float(np.any(np.abs(lean) > FALLEN_LEAN))
            late = _second_half(p.duration_s, traj.time)
            if case == "stable":
                result["stable_decay_rate"] = bicycle.log_slope(traj.time[late], lean[late])
            if case == "fast":
                linear = _linear_part(traj.time, lean, p.duration_s)
                result["fast_growth_rate"] = bicycle.log_slope(traj.time[linear], lean[linear])
        return result
    raise KeyError(name)


def _simulated(
    registry,
    name: str,
    values: dict | None = None,
    longer: dict | None = None,
    lengthened: float = 1.0,
):
    """The point's trajectories; ``longer`` sets parameters past their declared ranges
    (a run 10x the bicycle's longest), as the lab's own code would read them;
    ``lengthened`` multiplies the run's default duration."""
    system = registry.get(name)
    p = dataclasses.replace(system.params(values or {}), **(longer or {}))
    duration = None if lengthened == 1.0 else lengthened * system.duration(p)
    point = compare._prepare(system, p, None, None, duration, own=True)
    return system, p, compare.simulate_points(system, [point])[0]


#: the rates each top measures by the blocked least-squares slope
_RATES = {
    "heavy_top_steady": ("precession_rate",),
    "gyroscope": ("precession_horizontal", "precession_elevated"),
}


@pytest.mark.parametrize(
    "name, values",
    [
        ("heavy_top_steady", {}),
        ("heavy_top_nutation", {}),
        # thrown: no turning point at the start; a wide nutation, the azimuth turning
        ("heavy_top_nutation", {"spin": 60.0, "tilt": 1.0, "tilt_rate": 1.5}),
        ("gyroscope", {}),
        ("sleeping_top", {"sweep_points": 4.0}),
    ],
)
def test_tops_read_in_blocks_give_the_whole_runs_numbers(registry, monkeypatch, name, values):
    # 997 samples a block: every default run is several blocks (the sleeping top's 1.6 k
    # samples two), and the blocks' edges fall at no round index
    system, p, trajectories = _simulated(registry, name, values)
    monkeypatch.setattr(blocks, "READ_SAMPLES", 997)
    assert trajectories[0].time.size > 997
    blocked = system.measure(trajectories, p)
    whole = _whole_run(name, trajectories, p)
    if name == "gyroscope":
        rates = whole.pop("rates")
        assert blocked["precession_horizontal"] == pytest.approx(rates[0], rel=SLOPE_ROUNDING)
        assert blocked["precession_elevated"] == pytest.approx(rates[1], rel=SLOPE_ROUNDING)
    for key in _RATES.get(name, ()):
        if key in whole:
            assert blocked[key] == pytest.approx(whole.pop(key), rel=SLOPE_ROUNDING, abs=0)
    assert {key: blocked[key] for key in whole} == whole


#: the double pendulum's modes fit reads every 16th sample (labs.pendulum.double_pendulum
#: FIT_STRIDE): its numbers moved from the fit of every sample by at most 3.9e-3 of their
#: tolerances at the defaults (the fast mode's shape), 8.8e-2 at the convergence study's
#: 8h rung; a tenth of the tolerance bounds the change
DECIMATION_SHARE = 0.1


def test_double_pendulum_read_in_blocks_gives_the_whole_runs_numbers(registry, monkeypatch):
    system, p, trajectories = _simulated(registry, "double_pendulum")
    whole = _whole_run("double_pendulum", trajectories, p)
    default = system.measure(trajectories, p)
    # 997 samples a block: the stride's rows continue across the blocks' edges, so the
    # fit is given the same samples, and the energy the same values, as in 8192's
    monkeypatch.setattr(blocks, "READ_SAMPLES", 997)
    assert trajectories[0].time.size > 20 * 997
    assert system.measure(trajectories, p) == default
    assert default["energy_drift"] == whole.pop("energy_drift")
    tolerances = {q.name: q.tolerance(p, trajectories[0].timestep) for q in system.quantities}
    changes = {key: abs(default[key] / value - 1) / tolerances[key] for key, value in whole.items()}
    assert max(changes.values()) < DECIMATION_SHARE, changes
    # and the decimation is not nothing: the fit of every sample differs
    assert max(changes.values()) > 0.0


def test_bicycle_free_runs_read_in_blocks_give_the_whole_runs_numbers(registry, monkeypatch):
    # 997 samples a block: each run of 24 k samples is 25 blocks, the second half's start
    # and the fast run's linear window's end inside blocks
    monkeypatch.setattr(blocks, "READ_SAMPLES", 997)
    system, p, trajectories = _simulated(registry, "bicycle_free_runs")
    blocked = system.measure(trajectories, p)
    whole = _whole_run("bicycle_free_runs", trajectories, p)
    for key in ("stable_decay_rate", "fast_growth_rate"):
        # the slope of log|lean| (about -6 to -3) over a window of 3 to 6 s: the blocked
        # sums' rounding is a few eps of max|log lean| / window (measured 1.7e-16 and
        # 3.9e-15 relative, 5.6e-16 1/s at most); SLOPE_ROUNDING (18 eps) of 6 / 3 s
        assert blocked[key] == pytest.approx(whole.pop(key), rel=0, abs=SLOPE_ROUNDING * 2.0)
    assert blocked == {**blocked, **whole}
    assert whole == {"slow_fell": 1.0, "stable_fell": 0.0, "fast_fell": 0.0}


def _discriminant_whole(traj) -> float:
    """sleeping_top's fitted discriminant as it was: the whole run's signals, lstsq."""
    from labs.top.sleeping_top import LINEAR_TILT

    e3 = traj.sensor("axis3")
    rate = np.cross(traj.sensor("omega_world"), e3)
    xi = e3[:, 0] + 1j * e3[:, 1]
    xi_rate = rate[:, 0] + 1j * rate[:, 1]
    large = np.flatnonzero(np.abs(xi) >= LINEAR_TILT)
    end = int(large[0]) if large.size else xi.size
    second = (xi_rate[2:end] - xi_rate[: end - 2]) / (2 * traj.timestep)
    design = np.stack([xi_rate[1 : end - 1], xi[1 : end - 1]], axis=1)
    (a, b), *_ = np.linalg.lstsq(design, second, rcond=None)
    return float((a * a + 4 * b).real)


#: the streamed QR least squares against lstsq's SVD: both backward stable, so the
#: discriminant a^2 + 4 b (1/s^2) is rounded at a few eps of its terms' scale, the spin
#: squared (a ~ I3 w3/I1; near the threshold a^2 and 4 b cancel, the discriminant's own
#: cancellation); measured 2.6e-17 to 4.4e-16 of w3^2 over the sweep's 12 runs (997
#: samples a block): about 10x that, 4e-15
DISCRIMINANT_ROUNDING = 4e-15


def test_sleeping_tops_fit_read_in_blocks_is_the_whole_runs_least_squares(registry, monkeypatch):
    from labs.top.sleeping_top import _fitted_discriminant

    monkeypatch.setattr(blocks, "READ_SAMPLES", 997)
    system, p, trajectories = _simulated(registry, "sleeping_top")
    sweep = trajectories[: int(p.sweep_points)]
    gaps, signs = [], []
    for traj in sweep:
        whole = _discriminant_whole(traj)
        blocked = _fitted_discriminant(traj)
        omega = traj.sensor("omega_world")[0, 2]  # the spin: a ~ I3 w3/I1 scales with it
        gaps.append(abs(blocked - whole) / omega**2)
        signs.append((blocked > 0, whole > 0))
    assert max(gaps) < DISCRIMINANT_ROUNDING, gaps
    # falls below the threshold, nutates above: both readings see the same sign change
    assert all(a == b for a, b in signs) and len({a for a, _ in signs}) == 2


def _measurement_peak(measured) -> int:
    """Python's peak allocation (tracemalloc: numpy's arrays included) while ``measured()``
    runs, in bytes."""
    tracemalloc.start()
    try:
        measured()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize(
    "name, run_length, values",
    [
        ("heavy_top_steady", "periods", {}),
        ("heavy_top_nutation", "nutations", {}),
        ("gyroscope", "periods", {}),
        # its duration (no parameter sets it): the sweep's fits (blocked QR least
        # squares) and the threshold refinement's 12 runs, made inside the measurement
        # and streamed (labs.engine.threshold, stream=True), read a block at a time; its
        # 2041 samples a case read 800 at a time, streamed 800 steps at a time
        ("sleeping_top", None, {}),
        # the modes fit holds at most FIT_SAMPLES (2048) samples of the small release,
        # more only to keep 8 a turning period: 1428 at the defaults, 3873 at 10x (the
        # 1/59 of the run's samples that the fit and its spectrum then hold: 4.2 B a
        # sample of the run measured); the energy a block's
        ("double_pendulum", "slow_periods", {}),
        # 120 s, four times its range's longest (30 s): there the default's fast run
        # (capsize root 0.143 1/s) leans past the linear range before the second half,
        # which leaves its growth rate nothing to be read on; just above v_c (6.1 m/s:
        # 0.012 1/s, below the range's 6.5) with half the lean rate it stays in it
        ("bicycle_free_runs", "duration_s", {"fast_speed": 6.1, "lean_rate": 0.005}),
    ],
)
def test_a_run_ten_times_longer_does_not_hold_ten_times_the_memory(
    registry, monkeypatch, name, run_length, values
):
    # the default run and one 10x longer, read 1500 samples a block (so that both are at
    # least two whole blocks: 3.4 k to 7.5 k samples at the defaults; the blocks after
    # the first are copied with the samples before them in front, see
    # labs.engine.blocks.Stitcher): the measurement then holds one block's signals
    # whatever the length, where the whole run's signals (the reference) grow with it.
    # The criterion is the slope of the peak in bytes per sample: any signal the length
    # of the run, held whole, adds at least 8 (one float64 a sample), where the
    # interpreter's and numpy's free lists, filled by the run's later blocks, move the
    # peak by tens of kB at most (0.5 kB a block measured, up to their bounds): 0.2 to
    # 0.6 B a sample here (the peaks 1.08x to 1.13x at 10x the steps). Each reading is
    # made once before its peak is taken (a model's first reading keeps 0.8 kB a block)
    from labs.engine import simulate

    block = 1500 if run_length else 800
    monkeypatch.setattr(blocks, "READ_SAMPLES", block)
    monkeypatch.setattr(simulate, "STREAM_STEPS", block)
    peaks, samples = {}, {}
    for factor in (1, 10):
        if run_length is None:
            system, p, trajectories = _simulated(registry, name, values, lengthened=factor)
        else:
            default = getattr(registry.get(name).params(), run_length)
            longer = {**values, run_length: factor * default}
            system, p, trajectories = _simulated(registry, name, longer=longer)
        samples[factor] = trajectories[0].time.size
        assert samples[factor] > 2 * block
        readings = (
            functools.partial(system.measure, trajectories, p),
            functools.partial(_whole_run, name, trajectories, p),
        )
        for measured in readings:
            measured()
        peaks[factor] = [_measurement_peak(measured) for measured in readings]
    more = samples[10] - samples[1]
    blocked, whole = ((peaks[10][k] - peaks[1][k]) / more for k in (0, 1))
    # the blocked measurement holds nothing the length of the run
    assert blocked < 8.0, peaks
    # the criterion can fail: the whole run's signals held 12 to 18 float64 a sample
    assert whole > 50.0, peaks


def _mapped_kib() -> int:
    """This process's resident pages of mapped files (a streamed record's), kB."""
    with open("/proc/self/status") as status:
        fields = dict(line.split(":", 1) for line in status)
    return sum(int(fields[key].split()[0]) for key in ("RssFile", "RssShmem"))


def test_a_streamed_record_read_in_blocks_holds_one_blocks_pages(registry, monkeypatch):
    # the steady top at 20 periods (75 k samples, 184 B each: 13.8 MB) streamed into a
    # temporary file (STREAM_BYTES 0) and measured 5000 samples a block (0.9 MB): the
    # measurement lets go of each block's pages after it (record_blocks calls
    # traj.release), where reading without it maps the whole record back
    from labs.engine import simulate

    monkeypatch.setattr(simulate, "STREAM_BYTES", 0)
    monkeypatch.setattr(blocks, "READ_SAMPLES", 5000)
    system, p, (traj,) = _simulated(registry, "heavy_top_steady", {"periods": 20.0})
    assert traj.release is not None
    record_kib = 8 * traj.time.size * (traj.qpos.shape[1] + traj.qvel.shape[1] + 1) / 1024
    record_kib += 8 * traj.sensordata.size / 1024
    held = {}
    for release in (traj.release, None):
        traj.release()
        before = _mapped_kib()
        traj.release = release
        measured = system.measure([traj], p)
        held[release is not None] = _mapped_kib() - before
    assert measured["precession_rate"] == pytest.approx(2.053, rel=1e-3)
    # released: less than one block's pages (each is let go of after it is read; measured
    # 140 kB, of other mapped files); without: the whole record (measured 13 488 kB of
    # its 13 484)
    block_kib = record_kib * 5000 / traj.time.size
    assert held[True] < block_kib, (held, record_kib)
    assert held[False] > 0.9 * record_kib, (held, record_kib)
