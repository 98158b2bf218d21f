"""Free runs of the uncontrolled benchmark bicycle below, inside and above its
self-stable speed range (Meijaard et al. 2007, section 6 and figure 3).

Three runs, each started upright at its speed with a small lean rate, no rider:

* below v_w (3 m/s): the weave oscillation grows and the bicycle falls;
* inside (5 m/s): lean and steer die away, the bicycle recovers by itself;
* above v_c (8 m/s): the capsize root is positive, the bicycle leans over slowly.

Measured against the linear theory: whether each run falls (its lean passes
:data:`FALLEN_LEAN`), and the rate at which the lean grows or decays over the run's
second half, against the same rate read off the linearized bicycle's lean response.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import bicycle as theory
from labs.bicycle import common
from labs.engine.blocks import Slope, record_blocks
from labs.engine.errors import InputError
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: a lean (rad) past which the bicycle is down: 46 degrees, far outside the linear range
FALLEN_LEAN = 0.8
CASES = ("slow", "stable", "fast")
#: |measured - linear theory| of the stable run's decay rate per second of contact time
#: constant (1/s per s), measured at tc = 2, 1, 0.5 ms: 1.99e-3, 1.00e-3, 5.3e-4 (order 1)
DECAY_SLOPE = 1.07


@dataclass(frozen=True)
class FreeRunParams:
    slow_speed: float = param(
        3.0,
        unit="m/s",
        min=1.0,
        max=3.2,
        description="speed of the run below v_w (from 3.35 m/s up the weave saturates "
        "in a limit cycle instead of falling, a nonlinear limit the linear theory misses)",
    )
    stable_speed: float = param(
        5.0, unit="m/s", min=4.8, max=5.6, description="speed of the run inside v_w < v < v_c"
    )
    fast_speed: float = param(
        8.0, unit="m/s", min=6.5, max=10.0, description="speed of the run above v_c"
    )
    lean_rate: float = param(
        0.01,
        unit="rad/s",
        min=0.001,
        max=0.05,
        description="initial lean rate of each run",
        state=True,
    )
    contact_timeconst: float = param(
        0.002, unit="s", min=2e-4, max=0.004, description="contact time constant tc (solref[0])"
    )
    duration_s: float = param(
        12.0, unit="s", min=8.0, max=30.0, description="time simulated", state=True
    )


#: the stable decay rate's error is e0 + k t_c: the wheels' rim floor e0 that t_c does not
#: shrink (halving the rim's half-width from 1 to 0.5 mm lowered the error by 5.4e-5 at
#: 5 m/s and 4.7e-5 at 5.4 m/s, at t_c = 1 and 0.5 ms alike), and the contact's part k t_c.
#: The floor measured 0.9e-4 to 1.4e-4 1/s over 5 to 5.4 m/s and 12 to 30 s runs
STUDY_FLOOR = 1.4e-4
#: the contact's part over the floor, k t_c / e0, below which the contact_timeconst study
#: is refused (BicycleFreeRuns.convergence_at), k taken as the weave's remnant alone
#: (:func:`study_contact_slope`): over the ladder (2, sqrt 2, 1) x t_c errors e0 + k t_c f
#: read an order of at least 0.85 at 4 (log(2.25/1.25)/log 2), inside ORDER_SLACK of 1.
#: k measured over ladders up to 2 t_c: 1.05 (5 m/s, 12 s), 0.78 (4.87 m/s, 22.6 s), 0.2
#: (5 m/s, 30 s), 0.12 to 0.15 (5 m/s, 17 to 20 s), 0.04 to 0.07 (5.4 m/s). Over a short
#: run most of it is the weave's remnant: the weave's contact slope (common.CONTACT_SLOPE,
#: 7.1 at 5 m/s, 28x the capsize root's) times its share e^-K of the window (K:
#: weave_lead); where the weave has died the capsize root's part is 0.26 to 1.15 of its
#: table's, so it is not counted. At 13 studied points the weave's part over STUDY_FLOOR
#: reads 4.97 to 9.69 at the 6 that read order 1 (1.02 to 1.22), 3.63 at one that read
#: 0.99 (refused), 0.04 to 3.55 at the 6 that failed (0.34 to 0.71: the two seeded points
#: at 5.38 and 5.39 m/s, t_c 0.56 and 0.77 ms, errors 1.55e-4, 1.37e-4, 1.23e-4 and 2.22e-4,
#: 1.88e-4, 1.62e-4, read 0.34 and 0.45; 4.91 m/s, 1.6 ms, 19.9 s read 0.41)
STUDY_FLOOR_SHARE = 4.0
#: the largest contact time constant (s) whose study's ladder, up to twice it, stays where
#: the decay rate's error is first order in t_c: the tables of labs/bicycle/common.py are
#: measured over 0.25 to 2 ms, and the default's ladder (4 to 2 ms) reads 1.022. Past it
#: the error bends: at two seeded points (5.17 m/s, t_c 2.9 ms, 21 s; 4.97 m/s, 3.7 ms,
#: 29 s) the rungs up to 5.8 and 7.4 ms read 5.29e-4, 4.67e-4, 3.87e-4 (order 0.45) and
#: 1.26e-3, 1.03e-3, 8.15e-4 (0.63)
STUDY_MAX_TIMECONST = 2e-3


def _speeds(p: FreeRunParams) -> dict[str, float]:
    return {"slow": p.slow_speed, "stable": p.stable_speed, "fast": p.fast_speed}


def _second_half(duration: float, t: np.ndarray) -> np.ndarray:
    return t >= duration / 2


#: the largest lean (rad) the fast run's growth rate is read at: the capsize's rate
#: shifts with the lean reached as c phi^2 (:data:`FAST_LEAN_SHIFT`, carried in the
#: tolerance: at 6.5 m/s c is 0.395, 1.6e-4 1/s at 0.02 rad); beyond it, at the
#: all-maximum corner (lean 0.32 rad by the run's end), the rate over the whole second
#: half erred by 7.0e-4 against 1.9e-4
LINEAR_LEAN = 0.02


#: the fast run's linear part must reach past this share of the run (so that at least a
#: quarter of it, the second half's first half, is read)
LINEAR_SHARE = 0.75


def linear_lean_time(speed: float, lean_rate: float, duration: float) -> float:
    """The time (s) at which the linear theory's lean response at ``speed`` first reaches
    LINEAR_LEAN (``duration`` if it does not within it): for the refusal only, the window
    itself is read from the run's lean."""
    t = np.linspace(0.0, duration, 4001)
    lean = np.abs(theory.lean_response(speed, lean_rate, t))
    past = np.flatnonzero(lean >= LINEAR_LEAN)
    return float(t[past[0]]) if past.size else duration


def _linear_part(t: np.ndarray, lean: np.ndarray, duration: float) -> np.ndarray:
    """The second half of the run up to the first sample whose |lean| reaches
    LINEAR_LEAN (the run's own lean sets the window's end)."""
    late = _second_half(duration, t)
    past = np.flatnonzero(late & (np.abs(lean) >= LINEAR_LEAN))
    if past.size:
        late &= np.arange(t.size) < past[0]
    return late


#: the fast run's growth-rate error e(v, tc) = e0 + a tc + c tc^2 (1/s; tc in s, the step
#: tc/4 with it) at each of these speeds (m/s): the three terms solved from the runs at
#: tc = 0.5, 1, 2, 4 ms (the all-default run otherwise). e0 does not shrink with tc (nor
#: with the step): the model's departure from the benchmark's knife-edge wheels and point
#: contacts; the contact's part is second order in tc, not first. The terms have opposite
#: signs and cancel near tc = 2 ms (8 m/s: +2.72e-5, +2.11e-5, +1.0e-6, -7.09e-5 1/s at
#: tc = 0.5, 1, 2, 4 ms), so the default's small error is a cancellation: the tolerance
#: takes each term's size. The same at lean_rate 0.003 (+2.70e-5, +7.8e-7, -7.12e-5: the
#: linear range) and at duration_s = 20; the linear theory's own lean read over the
#: same window is off the capsize root by at most 4e-7 1/s (6.5 m/s, 12 s).
FAST_ERROR_SPEEDS = (6.5, 7.25, 8.0, 9.0, 10.0)
FAST_ERROR_E0 = (4.33e-5, 3.60e-5, 3.07e-5, 2.57e-5, 2.23e-5)
FAST_ERROR_A = (-9.53e-3, -8.60e-3, -4.22e-3, 4.8e-4, 3.27e-3)
FAST_ERROR_C = (-7.03, -6.02, -5.29, -4.59, -4.06)


def fast_growth_error(speed: float, timeconst: float) -> float:
    """|e0| + |a| tc + |c| tc^2 (1/s) at ``speed``: the fast run's growth-rate error terms'
    sizes (:data:`FAST_ERROR_E0` etc., interpolated linearly in speed)."""
    terms = (
        np.interp(speed, FAST_ERROR_SPEEDS, np.abs(table)) * timeconst**power
        for power, table in enumerate((FAST_ERROR_E0, FAST_ERROR_A, FAST_ERROR_C))
    )
    return float(sum(terms))


#: c (1/s per rad^2) of the capsize rate's shift with the lean, sigma(phi) = sigma +
#: e0 + c phi^2, at each of FAST_ERROR_SPEEDS: the slopes of log|phi| over 2 s windows
#: of one run (30 s, t_c 0.53 ms, the lean reaching 0.02 rad at 23 s) from 15 to 29 s,
#: against phi^2 over each window: the line's residuals 0.4e-8 to 5e-8 1/s, so the
#: shift is c phi^2 (at 6.97 m/s: 0.206 from a run at lean_rate 0.032 and one at a third
#: of it, the same map of phi to the rate at different times: not the run's age). It
#: grows toward v_c (6.06 m/s) and changes sign between 8 and 9 m/s
FAST_LEAN_SHIFT = (0.395, 0.138, 0.0312, -0.0248, -0.0436)


def _fast_window_lean_square(p: FreeRunParams) -> float:
    """<phi^2> (rad^2) the fast run's window weighs: the least-squares slope of
    int phi^2 dt over the window, the linear theory's lean read as :func:`_linear_part`
    reads the run's (a rate shifted by c phi^2 shifts the fitted log-slope by c x this)."""
    t = np.linspace(0.0, p.duration_s, 4001)
    lean = theory.lean_response(p.fast_speed, p.lean_rate, t)
    window = _linear_part(t, lean, p.duration_s)
    square = lean**2
    integral = np.concatenate(([0.0], np.cumsum((square[1:] + square[:-1]) / 2 * np.diff(t))))
    return float(np.polyfit(t[window], integral[window], 1)[0])


def _fast_tolerance(p: FreeRunParams, dt: float) -> float:
    """CONTACT_MARGIN x (:func:`fast_growth_error` + |c| <phi^2>), c the lean's shift of
    the rate (:data:`FAST_LEAN_SHIFT`, interpolated in speed) and <phi^2> the window's
    (:func:`_fast_window_lean_square`). Without the lean's part the lead's hunted point
    (random_points(bicycle_free_runs, 4, 937)[1]: 6.97 m/s, lean_rate 0.032, 29.4 s,
    the window's lean 0.0094 to 0.02 rad, <phi^2> 1.98e-4) erred by 7.59e-5 against
    6.79e-5: e0 3.1e-5 and c phi^2 4.1e-5 (c 0.206 there)."""
    lean_part = abs(float(np.interp(p.fast_speed, FAST_ERROR_SPEEDS, FAST_LEAN_SHIFT)))
    return common.CONTACT_MARGIN * (
        fast_growth_error(p.fast_speed, p.contact_timeconst)
        + lean_part * _fast_window_lean_square(p)
    )


def _stable_tolerance(p: FreeRunParams, dt: float) -> float:
    """The stable run's late decay is the capsize root's: its contact error, k t_c
    (DECAY_SLOPE), and the capsize root's rim floor that does not shrink with t_c
    (common.CONTACT_FLOOR: 0.88e-4 1/s at 5 m/s), times CONTACT_MARGIN."""
    floor = common.CONTACT_FLOOR["capsize"]
    return common.CONTACT_MARGIN * (DECAY_SLOPE * p.contact_timeconst + floor)


#: the weave's share of the lean at the start of the stable run's window, e^{-K} with
#: K = (capsize - weave real part) x duration/2 (the linear theory's eigenvalues): below
#: this K the window's log-slope is not the capsize root's decay but its beat with a
#: weave not yet died away, and the soft contact's slightly shifted weave moves it by
#: 4.8e-3 to 1.3e-2 1/s (measured at K = 1.94 and 1.82, against tolerances of 1.3e-3 and
#: 2.3e-3); at K = 2.54 and 2.71 the error is the contact's alone. The limit sits between
#: the two (measured, not derived: checked at seeded random points)
WEAVE_DECAYS = 2.2


def weave_lead(speed: float, duration: float) -> float:
    """K = (capsize root - weave's real part) x duration/2 at ``speed`` (m/s), from the
    linear theory: how far the weave has died against the capsize mode by the window."""
    modes = theory.modes(speed)
    return (modes["capsize"] - modes["weave_real"]) * duration / 2


def study_contact_slope(speed: float, duration: float) -> float:
    """k (1/s per s), the stable decay rate's error per unit contact time constant, as the
    weave's remnant gives it: the weave's slope (common.CONTACT_SLOPE at ``speed``) times
    e^-K (K = :func:`weave_lead`), its share of the lean at the window's start."""
    weave = float(np.interp(speed, common.TABLE_SPEEDS, common.CONTACT_SLOPE["weave_real"]))
    return weave * math.exp(-weave_lead(speed, duration))


@dataclass
class _Scan:
    """What a run's lean gives, read a block at a time (:func:`_scan`)."""

    #: whether |lean| passed FALLEN_LEAN
    fell: bool
    #: log|lean| against t over the second half (:func:`_second_half`)
    late: Slope
    #: the same while |lean| < LINEAR_LEAN (:func:`_linear_part`)
    linear: Slope


def _scan(trajectory: Trajectory, duration: float, case: str) -> _Scan:
    """A run's lean phi (common.lean, rad) read a block at a time
    (labs.engine.blocks.record_blocks): whether it fell, and the least-squares slope
    (1/s) of log|phi| against t the ``case`` reads: the stable run's over the second half,
    the fast run's over its linear part; their sums accumulated block by block
    (labs.engine.blocks.Slope: the line ``np.polyfit`` fits, rounded differently, a few
    eps apart), so that nothing the length of the run is held."""
    scan = _Scan(False, Slope(), Slope())
    crossed = case != "fast"
    for block in record_blocks(trajectory):
        t = block.time
        lean = common.lean(block)
        magnitude = np.abs(lean)
        scan.fell |= bool(np.any(magnitude > FALLEN_LEAN))
        if case == "stable":
            late = _second_half(duration, t)
            scan.late.add(t[late], np.log(magnitude[late]))
        if not crossed:
            linear = _linear_part(t, lean, duration)
            crossed = bool(np.any(_second_half(duration, t) & ~linear))
            scan.linear.add(t[linear], np.log(magnitude[linear]))
    return scan


@register
class BicycleFreeRuns(System):
    name = "bicycle_free_runs"
    title = "Whipple bicycle: free runs below, inside and above the stable speed range"
    section = "7.16"
    tags = ("bicycle", "rolling", "contact", "stability")
    model_file = "bicycle/free_runs.xml"
    Params = FreeRunParams
    #: the page offers the three runs, in the order of CASES
    view_cases = (
        "slow run, below v_w: the weave grows",
        "stable run, inside v_w < v < v_c: the lean dies out",
        "fast run, above v_c: the slow capsize",
    )
    integrator = "implicitfast"
    #: its windows (the second half) and check() read duration_s: --duration is refused
    #: (at 10x the default the stable run's window was 6-120 s against the prediction's
    #: 6-12 s: 0.108 1/s off against 3.4e-3; the fast run fell)
    length_parameter = "duration_s"
    overlays = common.OVERLAYS
    named_elements = ("rear_frame", "steer", "rear_contact", "front_contact", "handlebar_tip")
    notes = (
        "No rider control. At 3 m/s the weave grows (+1.71 1/s) and the bicycle falls "
        "within seconds; at 5 m/s every mode decays and the slowest, the capsize root "
        "(-0.323 1/s), sets the lean's late decay; at 8 m/s the capsize root is +0.143 "
        "1/s and the lean grows slowly (e-folding in 7 s), without a fall in 12 s. "
        "Between 3.35 m/s and v_w the weave grows but saturates (at about 0.19 rad at "
        "4 m/s: a limit cycle, no fall in 15 s): the linear theory predicts a fall there, "
        "so the slow run is held at or below 3.2 m/s (measured: falls at 3.2, not at "
        "3.35). No motor holds the speed: the soft contact dissipates only where it "
        "slips, and the stable run's rear wheel keeps its spin rate to 1e-5 over 12 s."
    )
    quantities = (
        *(
            Quantity(
                f"{case}_fell",
                "1",
                f"{case} run: 1 if the lean passed {FALLEN_LEAN} rad, else 0 "
                "(predicted: the linear theory's lean response passes it within the run)",
                "absolute",
                0.5,
                f"an outcome, 0 or 1; {BOUND} a yes-or-no outcome's error is 0 (the run and "
                "the linear theory agree) or 1 (fell against stayed up): the tolerance 0.5 "
                "passes the first and fails the second, so its margin is infinite or 0.5 "
                "by construction, and a 3 % error has no meaning here",
            )
            for case in CASES
        ),
        Quantity(
            "stable_decay_rate",
            "1/s",
            "stable run: slope of log|lean| over the second half (capsize-dominated decay)",
            "absolute",
            _stable_tolerance,
            "first order in the contact time constant, $k\\,t_c$ with $k$ = 1.07 "
            "measured at $t_c$ = 2 to 0.5 ms, and the capsize root's rim floor "
            "$e_0 = 10^{-4}$/s; tolerance $1.5\\,(k\\,t_c + e_0)$",
        ),
        Quantity(
            "fast_growth_rate",
            "1/s",
            "fast run: slope of log|lean| over the second half while $|\\varphi|$ < "
            f"{LINEAR_LEAN} rad, the linear range (the capsize root)",
            "absolute",
            _fast_tolerance,
            "the error measured as $e_0(v) + a(v)\\, t_c + c(v)\\, t_c^2$ at 6.5 to 10 m/s "
            "($e_0$ = 3.1e-5/s, $c$ = -5.3/s$^3$ at 8 m/s: the model's wheels against the "
            "benchmark's, and the contact's second-order part); its terms cancel near "
            "$t_c$ = 2 ms, so the tolerance is $1.5\\,(|e_0| + |a|\\, t_c + |c|\\, t_c^2 "
            "+ |c_\\varphi| \\langle\\varphi^2\\rangle)$, the last the rate's shift with "
            "the lean over the window ($c_\\varphi$ = 0.40 at 6.5 m/s, 0.03 at 8 m/s)",
        ),
    )
    #: tc at 2, sqrt 2 and 1 times its default (the last rung is the run): order 1.022,
    #: local slopes 1.04, 1.00 (errors 4.19e-3, 2.92e-3, 2.06e-3). Over 2, 1, 1/2 it was
    #: 0.989, but the 1/2 rung took 48 k steps a case, twice the run; at 4 the slope to 2
    #: is 1.21, past the linear range
    convergence = Convergence(
        "stable_decay_rate",
        factors=(2.0, 2.0**0.5, 1.0),
        expected_order=1.0,
        parameter="contact_timeconst",
    )

    def convergence_at(self, p: FreeRunParams) -> Convergence:
        """The study, or a refusal where the rim's floor hides its order: refused where
        t_c exceeds STUDY_MAX_TIMECONST (the ladder beyond the error's first-order range)
        and where the contact's part k t_c, k from :func:`study_contact_slope`, is under
        STUDY_FLOOR_SHARE x the floor STUDY_FLOOR."""
        if p.contact_timeconst > STUDY_MAX_TIMECONST:
            raise InputError(
                f"contact_timeconst = {p.contact_timeconst:g} s: the convergence study's "
                f"rungs, up to twice it, leave the range where the stable decay rate's "
                f"error is first order in it (measured up to {STUDY_MAX_TIMECONST:g} s, "
                "twice that on the coarsest rung); study at contact_timeconst <= "
                f"{STUDY_MAX_TIMECONST:g} s"
            )
        slope = study_contact_slope(p.stable_speed, p.duration_s)
        if slope * p.contact_timeconst < STUDY_FLOOR_SHARE * STUDY_FLOOR:
            needed = STUDY_FLOOR_SHARE * STUDY_FLOOR / slope
            raise InputError(
                f"stable_speed = {p.stable_speed:g} m/s, duration_s = {p.duration_s:g} s, "
                f"contact_timeconst = {p.contact_timeconst:g} s: the stable run's decay "
                f"rate errs by the wheels' rim floor, up to {STUDY_FLOOR:.2g} 1/s, which the "
                "contact_timeconst study does not shrink, plus the contact's part, "
                f"about {slope:.3g} x tc = {slope * p.contact_timeconst:.3g} 1/s here (the "
                "weave's remnant, dying over the run); order 1 shows only "
                f"where that part is {STUDY_FLOOR_SHARE:g}x the floor: contact_timeconst >= "
                f"{needed:.3g} s (at most {STUDY_MAX_TIMECONST:g} s), a lower stable_speed "
                "or a shorter duration_s"
            )
        return self.convergence

    def check(self, p: FreeRunParams) -> None:
        reach = linear_lean_time(p.fast_speed, p.lean_rate, p.duration_s)
        if reach < LINEAR_SHARE * p.duration_s:
            raise InputError(
                f"fast_speed = {p.fast_speed:g} m/s with lean_rate = {p.lean_rate:g} rad/s: "
                f"the capsize lean grows past {LINEAR_LEAN} rad (the linear range its growth "
                f"rate is read in) at {reach:.3g} s by the linear theory, before "
                f"{LINEAR_SHARE:g} of duration_s = {p.duration_s:g} s, leaving too little of "
                "the run's second half (where the weave has died) to read it; lower "
                "lean_rate or duration_s"
            )
        lead = weave_lead(p.stable_speed, p.duration_s)
        if lead < WEAVE_DECAYS:
            modes = theory.modes(p.stable_speed)
            gap = modes["capsize"] - modes["weave_real"]
            raise InputError(
                f"stable_speed = {p.stable_speed:g} m/s: the weave ({modes['weave_real']:.3g} "
                f"1/s) dies barely faster than the capsize mode ({modes['capsize']:.3g} 1/s), "
                f"so over the second half of duration_s = {p.duration_s:g} s it is still "
                f"e^-{lead:.3g} of the lean and the late decay is not the capsize root's; "
                f"needs duration_s >= {2 * WEAVE_DECAYS / gap:.3g} s at this speed, or a "
                "higher stable_speed"
            )

    def edit(self, spec: mujoco.MjSpec, p: FreeRunParams) -> None:
        common.set_contact(spec, p.contact_timeconst)

    def timestep(self, p: FreeRunParams) -> float:
        return common.timestep(p.contact_timeconst)

    def duration(self, p: FreeRunParams) -> float:
        return p.duration_s

    def initial_states(self, data: mujoco.MjData, p: FreeRunParams) -> Iterator[None]:
        for case in CASES:
            common.start_rolling(data, _speeds(p)[case], p.lean_rate)
            yield

    def measure(self, trajectories: list[Trajectory], p: FreeRunParams) -> dict[str, float]:
        result = {}
        for case, trajectory in zip(CASES, trajectories, strict=True):
            scan = _scan(trajectory, p.duration_s, case)
            result[f"{case}_fell"] = float(scan.fell)
            if case == "stable":
                result["stable_decay_rate"] = scan.late.slope
            if case == "fast":
                result["fast_growth_rate"] = scan.linear.slope
        return result

    def predict(self, p: FreeRunParams) -> dict[str, float]:
        t = np.linspace(0.0, p.duration_s, 4001)
        late = _second_half(p.duration_s, t)
        result, leans = {}, {}
        for case, speed in _speeds(p).items():
            leans[case] = theory.lean_response(speed, p.lean_rate, t)
            result[f"{case}_fell"] = float(np.any(np.abs(leans[case]) > FALLEN_LEAN))
        # the stable run's response over the second half: its samples of the whole run's
        stable = leans["stable"][late]
        result["stable_decay_rate"] = common.log_slope(t[late], stable)
        result["fast_growth_rate"] = theory.max_growth_rate(p.fast_speed)
        return result

    def time_history(self, trajectories: list[Trajectory], p: FreeRunParams) -> dict | None:
        """Lean against the linear theory's lean response, each run."""
        curves = {}
        for case, trajectory in zip(CASES, trajectories, strict=True):
            lean, _ = common.lean_and_steer(trajectory)
            speed = _speeds(p)[case]
            predicted = theory.lean_response(speed, p.lean_rate, trajectory.time)
            keep = np.abs(predicted) < 2 * FALLEN_LEAN
            curves[f"lean, {case} run ({speed:g} m/s)"] = {
                "time": trajectory.time[keep],
                "simulated": lean[keep],
                "predicted": predicted[keep],
                "unit": "rad",
            }
        return curves
