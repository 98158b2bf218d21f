"""The benchmark bicycle's eigenvalues at one speed, measured two ways.

Meijaard et al. (2007), Table 2: at 5 m/s the weave pair -0.7753 +- 4.4649i, the capsize
root -0.3229 and the castering root -14.078 (1/s). The book's nearest system is the
rolling disk (Housner & Hudson 7.15-7.16).

* The linearization: MuJoCo's finite-difference transition matrix (mjd_transitionFD)
  about steady upright rolling (an upright run's state once the contact has settled),
  its eigenvalues log(mu)/dt, the lateral block's four slowest (labs.bicycle.common).
* The time-domain fit: two more runs, started leaning at the lean rate a and at a/2;
  the lean and steer of each after the start fitted together to a damped cosine and two
  exponentials, and the two fits carried to zero amplitude (the nonlinear terms bias a
  fitted exponent by c2 a^2 + c4 a^4: 6.2e-4 1/s of the capsize root at 0.043 rad/s).

Both measure the same soft-contact bicycle: at 5 m/s they agree with each other to
5.4e-7 of the capsize root and 3e-7 of the weave's real part at the default lean rate
(:data:`FIT_GAP`); at the range's largest lean rate the extrapolation leaves an a^4 term,
largest near 4.5 m/s (:data:`FIT_QUARTIC`). The fit's window is 2.4 s at most
(:data:`FIT_LENGTH`): below v_w (4.29 m/s) the growing weave buries the decaying roots in
a longer one (at 4 m/s, 6 s the capsize fit was 4.5e-3 off). Between 4.4859 and
4.5511 m/s the leaning start holds almost no capsize mode (zero at 4.521 m/s) and the
fit cannot read it: those speeds are refused (:data:`CAPSIZE_SHARE_MIN`). Both differ
from the rigid-contact benchmark by the tyre-like compliance of the soft contact, an
error proportional to its time constant tc (the convergence study, order 1).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import bicycle as theory
from labs.bicycle import common
from labs.engine.errors import InputError
from labs.engine.system import Convergence, Quantity, System, param, register

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the fit starts after the start's contact transient (the wheels settle into the floor
#: at 0.65/tc or faster: e^-32 by 0.1 s at tc = 2 ms, e^-16 at 4 ms); the castering
#: root (-14/s) is then at e^-1.4 and is fitted with the rest
FIT_START = 0.1
#: the fit's samples are this far apart (s): 500 per second resolve the 14/s castering
FIT_SPACING = 0.002
#: the fit ends this long after its start at the latest (s): the default run's window.
#: Below v_w (4.29 m/s) the weave grows (+0.41 1/s at 4 m/s) while the capsize and
#: castering roots decay (-1.43, -12.2 1/s), and a longer window read them off: 4 m/s,
#: 6 s, 0.01 rad/s gave capsize 4.5e-3 and castering 0.11 1/s off the linearization
#: (the lean only 0.028 rad, against 0.039 in a 2.5 s run at 0.05 rad/s that reads
#: 2.9e-4), and 20 s no weave at all. Above 4.5 m/s the gaps are the same over 1.5,
#: 2.5 and 6 s (5.4e-7, capsize, 5 m/s): a longer run adds nothing the fit needs
FIT_LENGTH = 2.4
#: |fit - linearization| (1/s) of each eigenvalue at the speeds of
#: common.TABLE_SPEEDS, the fit extrapolated to zero amplitude (:func:`zero_amplitude`):
#: the largest at the default lean rate 0.01 rad/s over runs of 1.5, 2.5 and 6 s at
#: tc = 2 ms (it does not depend on tc: 1.63e-4 and 1.52e-4 at 2 and 0.5 ms, 4 m/s,
#: 0.05 rad/s). Before the extrapolation the fit kept the amplitude's a^2 bias:
#: 3.5e-5 (capsize) at the default rate and 6.2e-4 at 0.043 rad/s, 5.26 m/s, 1.66 s,
#: growing as a^2 (1.6e-6, 3.5e-5, 1.4e-4, 6.2e-4 at 0.001, 0.01, 0.02, 0.043 rad/s)
FIT_GAP = {
    "weave_real": (3.2e-7, 3.3e-7, 2.7e-7, 2.2e-7, 1.8e-7, 1.6e-7, 1.4e-7, 1.2e-7, 1.0e-7, 9.0e-8),
    "weave_imag": (2.1e-7, 6.5e-8, 1.1e-8, 3.3e-8, 3.9e-8, 4.0e-8, 3.9e-8, 3.7e-8, 3.4e-8, 3.1e-8),
    "capsize": (1.1e-6, 3.8e-6, 5.4e-7, 4.4e-7, 3.7e-7, 3.3e-7, 2.9e-7, 2.4e-7, 2.1e-7, 1.9e-7),
    "castering": (1.4e-5, 3.0e-6, 2.0e-7, 5.0e-8, 2.2e-8, 1.4e-8, 7.7e-9, 5.3e-9, 4.3e-9, 4.1e-9),
}
#: the same gap at the range's largest lean rate, :data:`QUARTIC_RATE`, over runs of 1.5,
#: 2.0, 2.5 and 6 s: what the extrapolation leaves, the amplitude's a^4 term (at 4.5 m/s,
#: 1.5 s the capsize gap is 2.12e-3, 1.25e-4, 8.3e-6 at 0.05, 0.025, 0.0125 rad/s: 17x
#: and 15x a halving). It peaks at 4.5 m/s (capsize 1.9e-4, 2.1e-3, 9.5e-4, 1.3e-4 at
#: 4.45, 4.5, 4.55, 4.6 m/s; 4.9e-5 at 4.25 and 1.6e-5 at 4.75), falls off with the
#: run's length, and is scaled by (a / QUARTIC_RATE)^4 (:func:`_fit_tolerance`)
FIT_QUARTIC = {
    "weave_real": (1.2e-5, 2.0e-6, 3.3e-7, 2.3e-7, 2.0e-7, 1.7e-7, 1.5e-7, 1.2e-7, 1.0e-7, 9.0e-8),
    "weave_imag": (1.0e-5, 2.0e-6, 3.1e-7, 1.1e-7, 2.5e-8, 3.9e-8, 4.2e-8, 4.0e-8, 3.6e-8, 3.3e-8),
    "capsize": (2.9e-4, 2.1e-3, 2.9e-6, 6.1e-7, 3.9e-7, 3.3e-7, 2.9e-7, 2.4e-7, 2.1e-7, 1.9e-7),
    "castering": (8.4e-3, 1.9e-3, 1.3e-4, 2.4e-5, 1.2e-5, 8.6e-6, 6.1e-6, 3.5e-6, 2.8e-6, 2.1e-6),
}
#: the capsize mode's share of the leaning start (analytic.bicycle.capsize_share: its
#: lean over the weave's) below which the speed is refused (:func:`unexcited_speeds`).
#: It falls through zero at 4.521 m/s, and the fit's capsize root with it: the run
#: holds no capsize mode for the fit to read, and the fit's unmodelled terms (the
#: nonlinear a^4 left after :func:`zero_amplitude`) land in it, growing as the share
#: falls (the peak of :data:`FIT_QUARTIC` at 4.5 m/s). At the largest lean rate, the
#: shortest run (0.05 rad/s, 1.5 s), tc = 2 ms: gap 7.1e-4, 1.37e-3, 2.6e-3 at 4.485,
#: 4.495, 4.5017 m/s (share 0.020, 0.014, 0.010); at 4.5213 m/s, 0.0196 rad/s, 1.69 s
#: (share 0.0021) 1.44e-3 at tc = 0.415 ms and 0.074 at 2 ms, against tolerances 8.9e-4
#: and 3.2e-3. The soft contact moves the zero up with tc: at share 0.010 the margin
#: (tolerance / error) fell to 1.13 at 4.5344 m/s, tc = 4 ms; at 0.020 (refused
#: between 4.4859 and 4.5511 m/s) it is 2.6 or more at both edges, tc = 0.2 to 4 ms
#: (5.5, 4.1, 2.8 at 4.4858 m/s and 6.0, 4.2, 2.6 at 4.5511 m/s, tc = 0.2, 1, 4 ms)
CAPSIZE_SHARE_MIN = 0.02
#: the speeds (m/s) the zero of the capsize share is sought between
UNEXCITED_BRACKET = (4.3, 4.8)
#: the lean rate (rad/s) :data:`FIT_QUARTIC` was measured at: the range's largest
QUARTIC_RATE = 0.05
FIT_MARGIN = 3.0
#: the second leaning run starts at the lean rate / this: the fit's amplitude bias is
#: even in the amplitude (:func:`zero_amplitude`), so two runs remove its a^2 part
AMPLITUDE_RATIO = 2.0
MODES = ("weave_real", "weave_imag", "capsize", "castering")
DESCRIPTIONS = {
    "weave_real": "weave: real part of the lean-steer oscillation's eigenvalue",
    "weave_imag": "weave: imaginary part (angular frequency of the oscillation)",
    "capsize": "capsize: the slow real root (lean over)",
    "castering": "castering: the fast real root (the front wheel aligning)",
}


@dataclass(frozen=True)
class EigenvalueParams:
    speed: float = param(
        5.0, unit="m/s", min=4.0, max=10.0, description="forward speed v of the rear contact"
    )
    contact_timeconst: float = param(
        0.002, unit="s", min=2e-4, max=0.004, description="contact time constant tc (solref[0])"
    )
    lean_rate: float = param(
        0.01,
        unit="rad/s",
        min=0.001,
        max=0.05,
        description="initial lean rate of the free run (small: the run stays linear)",
        state=True,
    )
    duration_s: float = param(
        2.5, unit="s", min=1.5, max=20.0, description="time simulated", state=True, run_length=True
    )


def zero_amplitude(at_rate: float, at_half_rate: float) -> float:
    """An exponent fitted at the lean rate a and at a / 2 carried to a -> 0:
    s(a) = s0 + c2 a^2 + c4 a^4 + ... (even in a: the symmetric bicycle's lateral
    equations are odd in the lateral variables, so a run at -a mirrors the run at a and
    fits the same exponents), so (4 s(a/2) - s(a)) / 3 = s0 - c4 a^4 / 4 + ...

    At 5.26 m/s, a = 0.05 rad/s, 1.5 s: the fit's gap to the linearization falls from
    1.2e-3 (capsize) and 6.1e-2 (castering) to 4.7e-7 and 3.2e-5 1/s."""
    ratio = AMPLITUDE_RATIO**2
    return (ratio * at_half_rate - at_rate) / (ratio - 1)


def unexcited_speeds() -> tuple[float, float]:
    """The speeds (m/s) between which :func:`analytic.bicycle.capsize_share` is under
    :data:`CAPSIZE_SHARE_MIN`, either side of its zero near 4.52 m/s (4.4859, 4.5511)."""
    from scipy import optimize

    def short(speed: float) -> float:
        return theory.capsize_share(speed) - CAPSIZE_SHARE_MIN

    zero = optimize.minimize_scalar(theory.capsize_share, bounds=UNEXCITED_BRACKET).x
    low, high = UNEXCITED_BRACKET
    return optimize.brentq(short, low, zero), optimize.brentq(short, zero, high)


def _fit(leaning: Trajectory) -> dict[str, float]:
    """The four exponents (1/s) fitted to one leaning run from :data:`FIT_START` for
    :data:`FIT_LENGTH` at most, every :data:`FIT_SPACING` (common.fit_modes)."""
    lean, steer = common.lean_and_steer(leaning)
    stride = max(1, round(FIT_SPACING / leaning.timestep))
    first, last = np.searchsorted(leaning.time, [FIT_START, FIT_START + FIT_LENGTH], "right")
    window = slice(int(first), int(last), stride)
    return common.fit_modes(leaning.time[window], lean[window], steer[window])


def _linearization_tolerance(name: str):
    return lambda p, dt: common.contact_tolerance(name, p.speed, p.contact_timeconst)


def _fit_tolerance(name: str):
    def tolerance(p: EigenvalueParams, dt: float) -> float:
        gap = float(np.interp(p.speed, common.TABLE_SPEEDS, FIT_GAP[name]))
        quartic = float(np.interp(p.speed, common.TABLE_SPEEDS, FIT_QUARTIC[name]))
        gap += quartic * (p.lean_rate / QUARTIC_RATE) ** 4
        return common.contact_tolerance(name, p.speed, p.contact_timeconst) + FIT_MARGIN * gap

    return tolerance


CONTACT_REASON = (
    "soft contact is a compliant tyre: the error is first order in the contact time "
    "constant, $k(v)\\,t_c + e_0$, the slope $k(v)$ (about $v^2$) measured at "
    "$t_c$ = 2 and 0.5 ms over 4-10 m/s, $e_0$ the capsize root's rim floor "
    "($10^{-4}$/s); tolerance $1.5\\,(k(v)\\,t_c + e_0)$"
)


@register
class BicycleEigenvalues(System):
    name = "bicycle_eigenvalues"
    title = "Whipple bicycle: weave, capsize and castering eigenvalues at one speed"
    section = "7.16"
    tags = ("bicycle", "rolling", "contact", "stability", "linearization")
    model_file = "bicycle/eigenvalues.xml"
    Params = EigenvalueParams
    integrator = "implicitfast"
    overlays = common.OVERLAYS
    named_elements = (
        "rear_frame",
        "front_frame",
        "rear_wheel",
        "front_wheel",
        "steer",
        "floor",
        "rear_frame_forward",
        "rear_frame_up",
        "steer_angle",
        "rear_contact",
        "front_contact",
    )
    notes = (
        "Benchmark (Meijaard et al. 2007, rigid knife-edge wheels, no slip): at 5 m/s "
        "weave -0.7753 +- 4.4649i, capsize -0.3229, castering -14.078 1/s. MuJoCo's "
        "contact is soft and acts like a compliant tyre: at tc = 2 ms (the default) the "
        "linearization gives weave -0.7612 +- 4.4788i (real part -1.8 %, imaginary "
        "+0.3 %), capsize -0.3224 (-0.2 %), castering -14.198 (+0.8 %); the errors "
        "halve with tc (order 1 in tc, the convergence study), and the extrapolation "
        "2 x(tc/2) - x(tc) from tc = 0.5 and 0.25 ms lands within 1e-4 1/s of the "
        "benchmark: weave -0.77540 +- 4.46488i, capsize -0.32279, castering -14.0783 "
        "(models/bicycle/README.md). The free runs' fit, carried to zero lean amplitude "
        "from runs at the lean rate and half of it, agrees with the linearization to "
        "5.4e-7 at 5 m/s. Signs: lean and steer are the paper's (positive to the right)."
    )
    quantities = (
        *(
            Quantity(
                name,
                "1/s",
                f"{DESCRIPTIONS[name]}, from the linearization (mjd_transitionFD)",
                "absolute",
                _linearization_tolerance(name),
                CONTACT_REASON,
            )
            for name in MODES
        ),
        *(
            Quantity(
                f"fit_{name}",
                "1/s",
                f"{DESCRIPTIONS[name]}, fitted to the free run's lean and steer",
                "absolute",
                _fit_tolerance(name),
                CONTACT_REASON + ", plus 3x the fit's measured gap to the linearization: "
                "the fit at the lean rate $a$ and at $a/2$ carried to zero amplitude, "
                "$(4 s(a/2) - s(a))/3$ (the bias is even in $a$), leaves a floor and the "
                "$a^4$ term, measured at $a$ = 0.05 rad/s and scaled by $(a/0.05)^4$",
            )
            for name in MODES
        ),
    )
    #: tc = 4 (the range's top), 2 (the run) and 1 ms: order 1.012, local slopes 1.01, 1.01
    #: (errors 0.0286, 0.0142, 0.0070 of the weave's real part; 1.01 at a seeded in-range
    #: point), as over 2 to 0.25 ms (1.015) at a fifth of the steps: the rungs at 0.5 and
    #: 0.25 ms took 20 k and 40 k steps a case, the run 5 k. Coarser still stays linear
    #: (1.04 from 16 to 8 ms) but leaves the declared range of tc
    convergence = Convergence(
        "weave_real",
        factors=(2.0, 1.0, 0.5),
        expected_order=1.0,
        parameter="contact_timeconst",
    )

    def check(self, p: EigenvalueParams) -> None:
        """Refuse the speeds where the leaning start hardly excites the capsize mode
        (:data:`CAPSIZE_SHARE_MIN`): the fit cannot read a root that is not in the run."""
        share = theory.capsize_share(p.speed)
        if share < CAPSIZE_SHARE_MIN:
            low, high = unexcited_speeds()
            raise InputError(
                f"speed = {p.speed:g} m/s: the leaning start hardly excites the capsize "
                f"mode there (its lean {share:.2g} of the weave's, under "
                f"{CAPSIZE_SHARE_MIN:g}), so the free run's fit cannot read the capsize "
                f"root; a speed below {low:.4f} or above {high:.4f} m/s is accepted"
            )

    def edit(self, spec: mujoco.MjSpec, p: EigenvalueParams) -> None:
        common.set_contact(spec, p.contact_timeconst)

    def timestep(self, p: EigenvalueParams) -> float:
        return common.timestep(p.contact_timeconst)

    def duration(self, p: EigenvalueParams) -> float:
        return p.duration_s

    def initial_states(self, data: mujoco.MjData, p: EigenvalueParams) -> Iterator[None]:
        """Case 0 upright (the linearization's steady state), case 1 leaning at the lean
        rate, case 2 at half of it (the fit, extrapolated to zero amplitude)."""
        common.start_rolling(data, p.speed, 0.0)
        yield
        common.start_rolling(data, p.speed, p.lean_rate)
        yield
        common.start_rolling(data, p.speed, p.lean_rate / AMPLITUDE_RATIO)
        yield

    def measure(self, trajectories: list[Trajectory], p: EigenvalueParams) -> dict[str, float]:
        upright, leaning, half = trajectories
        steady = common.settled_index(upright, p.contact_timeconst)
        values = common.lateral_eigenvalues(
            upright.model, upright.qpos[steady], upright.qvel[steady]
        )
        result = common.named_modes(values)
        full, smaller = _fit(leaning), _fit(half)
        result.update({f"fit_{name}": zero_amplitude(full[name], smaller[name]) for name in MODES})
        return result

    def predict(self, p: EigenvalueParams) -> dict[str, float]:
        modes = theory.modes(p.speed)
        return {**modes, **{f"fit_{name}": modes[name] for name in MODES}}
