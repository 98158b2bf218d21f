"""Theory of models: the period group T sqrt(g/L) of scaled simple pendulums.

Housner & Hudson 1.7-1.8. Dimensional analysis says a simple pendulum's period obeys
T sqrt(g/L) = Pi(theta0): the mass cannot enter (nothing else carries the kilogram), and at
a finite amplitude the group depends on the release angle alone. The lab runs five
pendulums side by side in one rollout, a prototype (L, g, m) and four scaled copies: its
length times ``length_scale``, its gravity times ``gravity_scale``, its mass times
``mass_scale``, and all three at once (the "model", whose period the model law maps back
to the prototype's). Each copy's period is measured from its own swing (the crossings of
theta = 0); the groups Pi_k = T_k sqrt(g_k/L_k) are compared with each other (their
spread) and with Pi(theta0) = 4 K(sin^2(theta0/2)).

How each copy gets its own gravity in one model: the world's gravity is the largest
copy's, and every other copy's body carries MuJoCo's gravcomp 1 - g_k/g_max (a passive
force at its centre of mass, evaluated at every RK4 stage), so it feels g_k. The scaled
gyrocompass (``gyrocompass_scaled``) scales its models' gravity the same way.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from analytic import closed_form_cache
from analytic import pendulum_similarity as theory
from labs.engine import measure
from labs.engine.overlays import Ghost, Plot, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    DEFAULT_ACCURACY,
    FLOOR,
    SAFETY,
    rk4_energy_drift,
    rk4_phase_error,
    rk4_timestep,
)

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


@dataclass(frozen=True)
class SimilarityParams:
    length: float = param(1.0, unit="m", min=0.1, max=10.0, description="prototype length L")
    g: float = param(9.81, unit="m/s^2", min=1.0, max=30.0, description="prototype gravity g")
    mass: float = param(1.0, unit="kg", min=0.1, max=100.0, description="prototype bob mass m")
    length_scale: float = param(
        0.25, unit="1", min=0.1, max=10.0, description="a copy's length over the prototype's"
    )
    gravity_scale: float = param(
        4.0, unit="1", min=0.1, max=10.0, description="a copy's gravity over the prototype's"
    )
    mass_scale: float = param(
        10.0, unit="1", min=0.1, max=100.0, description="a copy's mass over the prototype's"
    )
    amplitude: float = param(
        1.0,
        unit="rad",
        min=0.01,
        max=2.0,
        description="release angle $\\theta_0$ of every copy, at rest",
        state=True,
    )
    periods: float = param(
        4,
        unit="1",
        min=2,
        max=40,
        description="periods of the slowest copy simulated",
        state=True,
        integer=True,
    )


class Copy(NamedTuple):
    """One pendulum of the set: its name prefix and its length (m), gravity (m/s^2), mass (kg)."""

    name: str
    length: float
    g: float
    mass: float


#: the copies in models/similarity/pendulum_similarity.xml, in order
COPY_NAMES = ("prototype", "length", "gravity", "mass", "model")


@closed_form_cache(maxsize=256)
def copies(p: SimilarityParams) -> tuple[Copy, ...]:
    """The prototype and its four scaled copies (each scale alone, then all three); made
    once a point (a run asks for them 8 times: its groups, spread and full scale)."""
    sl, sg, sm = p.length_scale, p.gravity_scale, p.mass_scale
    factors = ((1, 1, 1), (sl, 1, 1), (1, sg, 1), (1, 1, sm), (sl, sg, sm))
    return tuple(
        Copy(name, p.length * fl, p.g * fg, p.mass * fm)
        for name, (fl, fg, fm) in zip(COPY_NAMES, factors, strict=True)
    )


def _omega(c: Copy) -> float:
    return math.sqrt(c.g / c.length)


def _fastest(p: SimilarityParams) -> float:
    return max(_omega(c) for c in copies(p))


def _slowest_period(p: SimilarityParams) -> float:
    return max(theory.period(c.length, c.g, p.amplitude) for c in copies(p))


def _nstep(p: SimilarityParams, c: Copy, dt: float) -> int:
    """The steps over which copy ``c``'s period is measured: its first ``periods`` swings."""
    return max(1, math.ceil(p.periods * theory.period(c.length, c.g, p.amplitude) / dt))


def _copy_period_terms(p: SimilarityParams, c: Copy, dt: float) -> tuple[float, float]:
    """RK4's two effects on copy ``c``'s measured period, relative, as estimates:

    * phase: the frequency error $(\\omega h)^4/120$, $\\omega = \\sqrt{g_k/L_k}$;
    * decay: RK4's energy loss $N (\\omega h)^6/72$ over the N steps of the copy's
      measured swings lowers the amplitude by
      $(1 - \\cos\\theta_0)/\\sin\\theta_0$ times it, and the period follows by
      $|d \\ln T/d\\theta_0|$ (an upper estimate: the loss counted as lasting from the
      start). Below 2 rad it stays under the phase term at the default step.
    """
    omega = _omega(c)
    step = 1e-6 * max(1.0, p.amplitude)
    slope = (
        math.log(theory.period_group(p.amplitude + step))
        - math.log(theory.period_group(p.amplitude - step))
    ) / (2 * step)
    lost = (1 - math.cos(p.amplitude)) / math.sin(p.amplitude)
    decay = abs(slope) * lost * rk4_energy_drift(omega, dt, _nstep(p, c, dt))
    return rk4_phase_error(omega, dt), decay


def _copy_tolerance(p: SimilarityParams, c: Copy, dt: float) -> float:
    phase, decay = _copy_period_terms(p, c, dt)
    return SAFETY * phase + decay + FLOOR


def _worst_tolerance(p: SimilarityParams, dt: float) -> float:
    """The largest copy tolerance: the fastest copy's (the same step serves all)."""
    return max(_copy_tolerance(p, c, dt) for c in copies(p))


def _mean_tolerance(p: SimilarityParams, dt: float) -> float:
    """The mean of the copies' tolerances: the mean group's error is the mean of theirs."""
    return float(np.mean([_copy_tolerance(p, c, dt) for c in copies(p)]))


def _spread_tolerance(p: SimilarityParams, dt: float) -> float:
    """The largest plus the smallest copy tolerance: the two ends of the spread may err
    apart (in fact RK4 lengthens every period, so the spread is the fastest copy's error
    less the slowest's)."""
    each = [_copy_tolerance(p, c, dt) for c in copies(p)]
    return max(each) + min(each)


def _groups(p: SimilarityParams, periods: tuple[float, ...]) -> np.ndarray:
    """Pi_k = T_k sqrt(g_k/L_k) of each copy from its measured period (the copy's own
    length and gravity are parameters, not a closed form)."""
    return np.array(
        [t * math.sqrt(c.g / c.length) for t, c in zip(periods, copies(p), strict=True)]
    )


def _mean_group(p: SimilarityParams, periods: tuple[float, ...]) -> float:
    return float(np.mean(_groups(p, periods)))


def _spread(p: SimilarityParams, periods: tuple[float, ...]) -> float:
    groups = _groups(p, periods)
    return float(np.ptp(groups) / np.mean(groups))


def _full_scale(p: SimilarityParams, model_period: float) -> float:
    """The prototype's period read from the model's by the model law (1.8)."""
    proto, model = copies(p)[0], copies(p)[-1]
    return theory.prototype_period(model_period, model.length, model.g, proto.length, proto.g)


def _small_amplitude_gap(p: SimilarityParams, dt: float) -> float:
    """The expected gap of Pi(theta0) to 2 pi: the elliptic integral's own, plus the
    period tolerance."""
    exact = theory.period_group(p.amplitude) / theory.small_amplitude_group()
    return exact - 1 + _worst_tolerance(p, dt)


def _bob_radius(p: SimilarityParams, c: Copy) -> float:
    longest = max(k.length for k in copies(p))
    heaviest = max(k.mass for k in copies(p))
    return longest * (0.03 + 0.03 * (c.mass / heaviest) ** (1 / 3))


@register
class PendulumSimilarity(System):
    name = "pendulum_similarity"
    title = "Theory of models: the pendulum's period group over scaled copies"
    section = "1.7-1.8"
    tags = ("dimensional analysis", "pendulum", "course")
    #: each copy's period is read over its first ``periods`` swings (measure), so a run
    #: lengthened with --duration would add nothing to it: --duration is refused
    length_parameter = "periods"
    model_file = "similarity/pendulum_similarity.xml"
    Params = SimilarityParams
    related = ("gyrocompass_scaled",)
    named_elements = ("support",) + tuple(
        f"{c}_{part}"
        for c in COPY_NAMES
        for part in ("pendulum", "pivot", "rod", "bob", "theta", "theta_rate")
    )
    notes = (
        "Five simple pendulums swing side by side from the same release angle $\\theta_0$: "
        "a prototype (L, g, m) and copies with its length, its gravity, its mass, and all "
        "three scaled (the model). Dimensional analysis (1.7) leaves one group, "
        "$\\Pi = T\\sqrt{g/L}$, a function of $\\theta_0$ alone: the five measured periods "
        "differ (by the factor $\\sqrt{L/g}$), their groups do not, and the mass changes "
        "nothing. The model law (1.8) maps the model's period to the prototype's. At "
        "finite amplitude $\\Pi = 4 K(\\sin^2(\\theta_0/2))$, not the small-swing $2\\pi$: "
        "the report's sweep over $\\theta_0$ draws it. One model holds one gravity: the "
        "world's is the largest copy's, and each other copy feels $g_k$ through MuJoCo's "
        "gravcomp $1 - g_k/g_{max}$ (a force at its centre of mass at every RK4 stage)."
    )
    quantities = (
        Quantity(
            "period_group",
            "1",
            "mean over the five copies of $T_k \\sqrt{g_k/L_k}$: $4 K(\\sin^2(\\theta_0/2))$",
            "relative",
            _mean_tolerance,
            "the mean of the copies' period tolerances: RK4's frequency error "
            "$(\\omega h)^4/120$ at each copy's $\\omega = \\sqrt{g_k/L_k}$, x5, plus its "
            "energy loss's period shift",
            presented=_mean_group,
        ),
        Quantity(
            "group_spread",
            "1",
            "(max - min)/mean of the five $T_k \\sqrt{g_k/L_k}$: 0, the group is the same",
            "absolute",
            _spread_tolerance,
            "the largest plus the smallest copy's period tolerance (the two ends may err apart)",
            presented=_spread,
        ),
        Quantity(
            "prototype_period",
            "s",
            "the prototype's period read from the model's by the model law, "
            "$T_p = T_m \\sqrt{(L_p/g_p)/(L_m/g_m)}$",
            "relative",
            lambda p, dt: _copy_tolerance(p, copies(p)[-1], dt),
            "the model copy's period tolerance ($(\\omega h)^4/120$ at its "
            "$\\omega = \\sqrt{g_m/L_m}$, x5, plus the decay term); the law only rescales",
            presented=_full_scale,
        ),
        Quantity(
            "small_swing_group",
            "1",
            "the same mean group against the small-swing $2\\pi$",
            "relative",
            _small_amplitude_gap,
            "informational: a finite swing is slower, "
            "$\\Pi/2\\pi - 1 = \\theta_0^2/16 + 11\\theta_0^4/3072 + \\dots$; the expected "
            "gap is that plus the period tolerance",
            graded=False,
            presented=_mean_group,
        ),
    )
    #: a 2x ladder from the coarsest power of 2 at which every copy's decay term (order 5,
    #: of the opposite sign: the period shortens as the swing decays) stays under its
    #: phase term (order 4), _copy_period_terms: 0.68 of it at 2 default steps, 1.37 at 4,
    #: where the two cancel and the fitted slope read 3.49 (tests/test_pendulum_similarity.py)
    convergence = Convergence("period_group", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)
    overlays = (
        Trail(
            "prototype_bob", name="prototype_path", role="bob", description="the prototype's bob"
        ),
        Trail(
            "model_bob",
            name="model_path",
            role="bob_secondary",
            description="the model's bob: all three scales at once",
        ),
        Ghost(
            "same_group",
            role="marker",
            opacity=0.3,
            description="each copy at the closed form's angle, θ_k(t) with period Π(θ₀) √(L_k/g_k)",
        ),
    )
    view_plot = Plot(
        "joint", ("prototype_pivot", "model_pivot"), "the prototype's and the model's angle"
    )
    #: the report's sweep: the group against the release angle, Pi(theta0)
    report_sweep = ("amplitude", 0.1, 2.0, 12)
    accuracy = DEFAULT_ACCURACY

    def edit(self, spec: mujoco.MjSpec, p: SimilarityParams) -> None:
        the_copies = copies(p)
        g_max = max(c.g for c in the_copies)
        spacing = 1.2 * max(c.length for c in the_copies)
        spec.option.gravity = [0.0, 0.0, -g_max]
        for k, c in enumerate(the_copies):
            body = spec.body(f"{c.name}_pendulum")
            body.pos = [k * spacing, 0.0, 0.0]
            body.ipos = [0.0, 0.0, -c.length]
            body.mass = c.mass
            # a point mass: the inertia floor scaled with m L^2, so that it lengthens
            # every copy's period alike, by 5e-13 (a fixed 1e-12 kg m^2 lengthened the
            # quarter-length copy's by 8e-12 and the prototype's by 5e-13: measured);
            # at least 1e-14 kg m^2 (MuJoCo refuses below 1e-15): at the smallest
            # m L^2 = 1e-6 kg m^2 that shifts a period by 5e-9, under every tolerance
            body.inertia = [max(1e-12 * c.mass * c.length**2, 1e-14)] * 3
            body.gravcomp = 1.0 - c.g / g_max
            spec.geom(f"{c.name}_rod").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, -c.length]
            bob = spec.geom(f"{c.name}_bob")
            bob.pos = [0.0, 0.0, -c.length]
            bob.size = [_bob_radius(p, c), 0.0, 0.0]
            spec.site(f"{c.name}_bob").pos = [0.0, 0.0, -c.length]
        support = spec.geom("support")
        support.pos = [2 * spacing, 0.0, 0.03]
        support.size = [2 * spacing + 0.2 * spacing, 0.03, 0.02]

    def timestep(self, p: SimilarityParams) -> float:
        return rk4_timestep(_fastest(p), DEFAULT_ACCURACY)

    def duration(self, p: SimilarityParams) -> float:
        return p.periods * _slowest_period(p)

    def initial_states(self, data: mujoco.MjData, p: SimilarityParams) -> Iterator[None]:
        for name in COPY_NAMES:
            data.joint(f"{name}_pivot").qpos = p.amplitude
        yield

    def measure(self, trajectories: list[Trajectory], p: SimilarityParams) -> dict[str, object]:
        traj = trajectories[0]
        periods = []
        for name in COPY_NAMES:
            theta, rate = traj.sensor(f"{name}_theta"), traj.sensor(f"{name}_theta_rate")
            # crossings of theta = 0 in both directions are half a period apart
            # over the same number of swings for every copy (the slowest copy's run holds
            # 2 x periods crossings): the faster copies' later swings would add RK4's
            # energy loss, which shortens a period, to the phase error, which lengthens it
            # (found for those swings alone: the same numbers as the first of all)
            count = 2 * round(p.periods)
            times = measure.crossings(traj.time, theta, rate, first=count)[:count]
            periods.append(measure.period(times, per_crossing=0.5))
        periods = tuple(periods)
        return {
            "period_group": periods,
            "group_spread": periods,
            "prototype_period": periods[-1],  # the model's; presented through the law
            "small_swing_group": periods,
        }

    def predict(self, p: SimilarityParams) -> dict[str, float]:
        proto = copies(p)[0]
        return {
            "period_group": theory.period_group(p.amplitude),
            "group_spread": 0.0,
            "prototype_period": theory.period(proto.length, proto.g, p.amplitude),
            "small_swing_group": theory.small_amplitude_group(),
        }

    def analytic_qpos(self, p: SimilarityParams, t: np.ndarray) -> np.ndarray:
        """Each copy at the exact swing of its own length and gravity: (n, 5)."""
        from analytic import pendulum

        return np.column_stack(
            [pendulum.exact_angle(c.length, c.g, p.amplitude, t) for c in copies(p)]
        )
