"""The benchmark bicycle's eigenvalues at one speed, measured two ways.

Meijaard et al. (2007), Table 2: at 5 m/s the weave pair -0.7753 +- 4.4649i, the capsize
root -0.3229 and the castering root -14.078 (1/s). The book's nearest system is the
rolling disk (Housner & Hudson 7.15-7.16).

* The linearization: MuJoCo's finite-difference transition matrix (mjd_transitionFD)
  about steady upright rolling (an upright run's state once the contact has settled),
  its eigenvalues log(mu)/dt, the lateral block's four slowest (labs.bicycle.common).
* The time-domain fit: a second run, started leaning at a small rate; its lean and
  steer after the start, fitted together to a damped cosine and two exponentials.

Both measure the same soft-contact bicycle: at 5 m/s they agree with each other to
2e-5 of the weave's real part and 1e-4 of the castering root (which has decayed by
e^-1.4 at the fit's start), less closely at 4 m/s, where the weave grows and the run
leaves the linear range (:data:`FIT_GAP`), and both differ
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
#: |fit - linearization| (1/s) of each eigenvalue at the speeds of
#: common.TABLE_SPEEDS, the larger at tc = 2 and 0.5 ms (it does not depend on tc):
#: the fit's own error. It is largest at 4 m/s, where the weave grows (+0.41 1/s) and
#: the run leaves the linear range most; the castering root is fitted over its last
#: 1.4 decay times. The fit's tolerance adds 3x this to the contact model's error
FIT_GAP = {
    "weave_real": (3.1e-4, 4.8e-5, 1.5e-5, 1.0e-5, 8.5e-6, 8.0e-6, 6.0e-6, 4.5e-6, 4.0e-6, 4.0e-6),
    "weave_imag": (4.2e-5, 2.6e-5, 1.8e-5, 1.4e-5, 1.2e-5, 1.2e-5, 1.0e-5, 8.0e-6, 6.5e-6, 5.5e-6),
    "capsize": (1.2e-3, 2.3e-4, 1.7e-5, 5.0e-6, 2.0e-6, 2.0e-6, 2.0e-6, 1e-6, 1e-6, 1e-6),
    "castering": (2.6e-2, 1.5e-3, 8.0e-4, 9.1e-4, 7.9e-4, 6.7e-4, 5.8e-4, 4.9e-4, 4.3e-4, 4.0e-4),
}
FIT_MARGIN = 3.0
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


def _linearization_tolerance(name: str):
    return lambda p, dt: common.contact_tolerance(name, p.speed, p.contact_timeconst)


def _fit_tolerance(name: str):
    def tolerance(p: EigenvalueParams, dt: float) -> float:
        gap = float(np.interp(p.speed, common.TABLE_SPEEDS, FIT_GAP[name]))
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
        "(models/bicycle/README.md). The free run's fit agrees with the linearization "
        "to 2e-5 at 5 m/s. Signs: lean and steer are the paper's (positive to the right)."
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
                CONTACT_REASON + ", plus 3x the fit's measured gap to the linearization "
                "(largest at 4 m/s, where the weave grows)",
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

    def edit(self, spec: mujoco.MjSpec, p: EigenvalueParams) -> None:
        common.set_contact(spec, p.contact_timeconst)

    def timestep(self, p: EigenvalueParams) -> float:
        return common.timestep(p.contact_timeconst)

    def duration(self, p: EigenvalueParams) -> float:
        return p.duration_s

    def initial_states(self, data: mujoco.MjData, p: EigenvalueParams) -> Iterator[None]:
        """Case 0 upright (the linearization's steady state), case 1 leaning (the fit)."""
        common.start_rolling(data, p.speed, 0.0)
        yield
        common.start_rolling(data, p.speed, p.lean_rate)
        yield

    def measure(self, trajectories: list[Trajectory], p: EigenvalueParams) -> dict[str, float]:
        upright, leaning = trajectories
        steady = common.settled_index(upright, p.contact_timeconst)
        values = common.lateral_eigenvalues(
            upright.model, upright.qpos[steady], upright.qvel[steady]
        )
        result = common.named_modes(values)
        lean, steer = common.lean_and_steer(leaning)
        stride = max(1, round(FIT_SPACING / leaning.timestep))
        window = slice(int(np.searchsorted(leaning.time, FIT_START)), None, stride)
        fitted = common.fit_modes(leaning.time[window], lean[window], steer[window])
        result.update({f"fit_{name}": fitted[name] for name in MODES})
        return result

    def predict(self, p: EigenvalueParams) -> dict[str, float]:
        modes = theory.modes(p.speed)
        return {**modes, **{f"fit_{name}": modes[name] for name in MODES}}
