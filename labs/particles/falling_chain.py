"""The falling chain: the table's force 3 rho g x, a variable-mass system.

Housner & Hudson 4.8. A chain of length L and mass M hangs with its lower end on a table
and is let go. Its hanging part falls freely, losing mass to the table; the table carries
the weight of the fallen part rho g x and stops the momentum arriving at the rate
rho v^2 = 2 rho g x: F = 3 rho g x, three times the weight lying on it.

The lumped chain. N point links of mass m = M/N, each on its own vertical slide released
at the centre of its segment, (k + 1/2) L/N above the table. No rope joins them: the
hanging part of the book's chain falls freely (nothing above a link pulls it, and the
links that land do not tug on those still falling), which is what N free links do
exactly; a rope that only pulls would stay slack throughout. The lumping makes the
force a train of impulses m v_k, one a landing, on the weight of the links lying on the
table: only its mean over whole landing periods has the book's value, and the mean
force over the weight lying on the table tends to 3 as 3 + O(N^-4) over windows bounded
at the midpoints between landings (``analytic/falling_chain.py``: -2.2e-4 at N = 5,
-7.5e-7 at N = 20, -5.0e-8 at N = 40). The convergence study follows that gap as N grows.

The table. A MuJoCo joint limit (or contact) cannot pull, so a soft one releases a link
whose damper would pull it back. Measured (tests/test_falling_chain.py): one link dropped
0.5 m (3.1 m/s) onto a joint limit with solref (1 ms, damping ratio 1, 2, 4) and
impedance 0.9-0.95 left the table again at 14 %, 4.9 %, 1.4 % of its landing speed; in
the 20-link chain, landed links bounced at up to 0.21 m/s (ratio 1) and 0.06 m/s (ratio
4, 0.5 ms), and a smooth impedance (dmin 1e-4) at 0.09-0.31 m/s. A bounced link carries
momentum across a window's end: the window's mean force came out 0.07-0.33 % off the
lumped value and did not converge with the step (-0.074 %, -0.084 % at 20, 10 us) nor
in a clean order with the time constant (slope 0.7 over tau = 2 to 0.25 ms).
So the lab's callback is the table: on a link below z = 0 it adds
the critically damped spring-damper m (w^2 p + 2 w p'), p the depth, which may pull
while the link is below the surface (the links stick where they land, a perfectly
inelastic landing): from p = 0 such a link crosses its rest depth g/w^2 at most once and
never returns to p = 0, and its speed dies as (1 + w t) e^{-w t}. w = 1/tau with
tau = (the last landing period)/80, so by the next midpoint w t >= 40 and what is left of
a landed link's momentum is below 1e-15 of it.

Measured from the run, from the links' states only: the landing times (the last sample
before each link reaches z = 0 carried on by its free fall, g t^2/2), the window from the
midpoint after landing N//2 to that after landing N-2, and the table's mean force over
it, which is the chain's momentum balance: the table is the only force on the chain
besides its weight, so its impulse over [s1, s2] is P(s2) - P(s1) + M g (s2 - s1), with
the momentum P of the links still falling carried to s1 and s2 by their free fall (RK4
integrates a constant force exactly). That is the impulse as the integrator delivered it,
four RK4 stages a step: the force law sampled once a step (what a force plate would
read, drawn in the view's plot) starts each landing's pulse with the damper's jump
2 m w v_k somewhere inside a step, and a once-a-step sum misses or doubles up to h/2 of
it, w h m v_k = m v_k/4 a landing at the default step (h = tau/4): measured, its window
mean is +11 % off at N = 5 and -3.2 %, -2.5 % at N = 10, 20, which is why it is not graded.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import closed_form_cache
from analytic import falling_chain as theory
from labs.engine.overlays import Ghost, Plot, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, FLOOR, SAFETY, roundoff
from labs.particles.common import set_gravity

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the table's time constant tau as a fraction of the shortest landing period
CONTACT_FRACTION = 1 / 80
#: steps per tau (w h = 0.25: RK4 resolves the landing and damps it, stable below 2.78)
STEPS_PER_TAU = 4
#: the landing periods the run goes on after the last landing
TAIL_PERIODS = 2.0


@dataclass(frozen=True)
class FallingChainParams:
    links: float = param(
        20, unit="1", min=5, max=40, integer=True, description="links N of the lumped chain"
    )
    length: float = param(1.0, unit="m", min=0.1, max=10.0, description="chain length L")
    mass: float = param(1.0, unit="kg", min=0.01, max=100.0, description="chain mass M")
    g: float = param(9.81, unit="m/s^2", min=1.0, max=30.0, description="gravity g")


def _links(p: FallingChainParams) -> int:
    return int(p.links)


def _shortest_period(p: FallingChainParams) -> float:
    """The last landing period t_{N-1} - t_{N-2} (s), the shortest."""
    t = theory.landing_times(_links(p), p.length, p.g)
    return float(t[-1] - t[-2])


def _contact_rate(p: FallingChainParams) -> float:
    """w = 1/tau (1/s) of the table's spring-damper."""
    return 1.0 / (CONTACT_FRACTION * _shortest_period(p))


@closed_form_cache(maxsize=64)
def _table_constants(p: FallingChainParams) -> tuple[float, float]:
    """(m w^2, 2 m w): the table's stiffness (N/m) and damping (N s/m) on a link, m = M/N;
    cached, since the callback runs four times a step (the landing times' closed form
    there took half the run)."""
    rate = _contact_rate(p)
    link_mass = p.mass / _links(p)
    return link_mass * rate * rate, 2 * link_mass * rate


#: the point :func:`_constants_now` answered last, and its constants
_LAST: tuple = (None, (0.0, 0.0))


def _constants_now(p: FallingChainParams) -> tuple[float, float]:
    """:func:`_table_constants` of ``p``, the last answer kept by identity (the callback
    asks four times a step; the cache's hash of the parameters cost 0.5 us a call)."""
    global _LAST
    last = _LAST
    if last[0] is p:
        return last[1]
    constants = _table_constants(p)
    _LAST = (p, constants)
    return constants


def _steps(p: FallingChainParams, dt: float) -> int:
    return max(1, math.ceil(_duration(p) / dt))


def _duration(p: FallingChainParams) -> float:
    t = theory.landing_times(_links(p), p.length, p.g)
    return float(t[-1] + TAIL_PERIODS * _shortest_period(p))


def _force_tolerance(p: FallingChainParams, dt: float) -> float:
    # the momenta are RK4's exact free fall and exact balance: round-off over the run,
    # the momentum a few ulps a step, against a window mean of its size
    return SAFETY * roundoff(_steps(p, dt)) + FLOOR


def _ratio_gap(p: FallingChainParams, dt: float) -> float:
    gap = theory.lumped_force_ratio(_links(p), p.length, p.g) - 3.0
    return SAFETY * abs(gap) / 3.0 + FLOOR


_FORCE_REASON = (
    f"{BOUND} the table's impulse is the chain's momentum balance $P(s_2) - P(s_1) + M g "
    "(s_2 - s_1)$, RK4 exact on free fall; a landed link's momentum left at the window's "
    "end is $(1 + \\omega t) e^{-\\omega t} < 10^{-15}$ of it ($\\omega t \\ge 40$); "
    "round-off, 4 ulps a step, x5"
)
_WEIGHT_REASON = (
    f"{BOUND} the landing times are the last free-fall sample carried on by $g t^2/2$, "
    "exact; round-off over the run, x5"
)
_RATIO_REASON = (
    "the lumped chain's gap to the continuous $F = 3 \\rho g x$: its impulses $m v_k$ and "
    "the weight on the table averaged over whole landing periods, $3 + O(N^{-4})$ "
    "(analytic, exact for the lumped chain), x5"
)


@register
class FallingChain(System):
    name = "falling_chain"
    title = "Falling chain: the table's force is 3 rho g x"
    section = "4.8"
    run_covers = "the chain's fall until its last link reaches the table"
    tags = ("particles", "variable mass", "impact")
    model_file = "particles/falling_chain.xml"
    Params = FallingChainParams
    named_elements = ("table",)
    notes = (
        "A chain hanging on a table, let go, as N free point links (the hanging part falls "
        "freely: no rope above a link pulls it). The table carries the weight of the fallen "
        "part and stops the arriving momentum, $\\rho v^2 = 2 \\rho g x$: "
        "$F = 3 \\rho g x$. Lumped, the force is an impulse $m v_k$ a landing on the weight "
        "lying there; its mean over the second half of the fall, in whole landing "
        "periods, is 3 times the mean weight to $O(N^{-4})$ ($7.5 \\times 10^{-7}$ at "
        "$N = 20$). The table is a critically damped spring-damper "
        "added by the callback that may pull while a link is below its surface, so links "
        "stick where they land: MuJoCo's soft limits cannot pull and let a landed link "
        "bounce (1.4-14 % of its speed, measured), which carried momentum across the "
        "window's ends (0.07-0.33 % on its mean). The mean force is read from the links' momenta "
        "(the table is the only force on the chain besides its weight). Landed links "
        "are drawn in one heap at the landing point."
    )
    quantities = (
        Quantity(
            "table_force",
            "N",
            "the table's mean force over the second half of the fall (whole landing periods)",
            "relative",
            _force_tolerance,
            _FORCE_REASON,
        ),
        Quantity(
            "fallen_weight",
            "N",
            "the mean weight lying on the table over the same window",
            "relative",
            _force_tolerance,
            _WEIGHT_REASON,
        ),
        Quantity(
            "force_ratio",
            "1",
            "the mean table force over the mean weight lying on it (the book's 3)",
            "relative",
            _ratio_gap,
            _RATIO_REASON,
            graded=False,
        ),
    )
    #: the lumped chain's gap to the book's 3, as N grows: order -4 (N^-4), observed -4.10
    #: over N = 5, 10, 20 (gaps 7.39e-5, 3.68e-6, 2.51e-7 of 3). N = 40 as a fourth rung
    #: moved the order to -4.0 and cost 3.2 s of CPU, 70 % of the lab's validation (its
    #: 25.8 k steps at twice the links' callback cost a step): three rungs fit the order
    convergence = Convergence(
        "force_ratio", factors=(0.25, 0.5, 1.0), expected_order=-4.0, parameter="links"
    )
    overlays = (
        Trail("top", name="top_path", role="ball", description="the chain's top link"),
        Ghost(
            "exact_ghost",
            qpos="analytic_qpos",
            role="marker",
            opacity=0.3,
            description="the lumped closed form: each link in free fall until it lands",
        ),
    )
    view_plot = Plot("time_history", ("table force",), "the table's force against 3 rho g x")

    def edit(self, spec: mujoco.MjSpec, p: FallingChainParams) -> None:
        import mujoco

        set_gravity(spec, p.g)
        n = _links(p)
        spacing = p.length / n
        for k in range(n):
            body = spec.worldbody.add_body(name=f"link{k}")
            body.mass = p.mass / n
            body.inertia = [1e-6, 1e-6, 1e-6]
            body.explicitinertial = True
            body.add_joint(name=f"z{k}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1])
            body.add_geom(
                name=f"link{k}",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[0.4 * spacing, 0, 0],
                material="ball" if k == n - 1 else "body",
                contype=0,
                conaffinity=0,
                mass=0,
            )
            if k == n - 1:
                body.add_site(name="top")
        spec.geom("table").size = [0.3 * p.length, 0.3 * p.length, 0.01 * p.length]
        spec.geom("table").pos = [0, 0, -0.02 * p.length - 0.4 * spacing]

    def convergence_at(self, p: FallingChainParams) -> Convergence:
        """Rungs at whole counts m, 2m, 4m, m = max(5, floor(N/4)) (5 the range's least):
        N/4, N/2, N at the default 20, but a count such as 23 would put the rungs at 5.75
        and 11.5 links, which the model builds as int() of them, 5 and 11, while the fit
        was told 5.75 and 11.5 (a seeded point read order -4.43), and N = 5 at 1.25 links
        (one link: its shortest landing period had no two landings, a traceback)."""
        m = max(5, int(p.links) // 4)
        factors = tuple(k * m / p.links for k in (1, 2, 4))
        return dataclasses.replace(self.convergence, factors=factors)

    def timestep(self, p: FallingChainParams) -> float:
        return CONTACT_FRACTION * _shortest_period(p) / STEPS_PER_TAU

    def duration(self, p: FallingChainParams) -> float:
        return _duration(p)

    def initial_states(self, data: mujoco.MjData, p: FallingChainParams) -> Iterator[None]:
        data.qpos[:] = (np.arange(_links(p)) + 0.5) * p.length / _links(p)
        yield

    def passive_force(
        self, model: mujoco.MjModel, data: mujoco.MjData, p: FallingChainParams
    ) -> None:
        # the table: m (w^2 p + 2 w p') on each link at depth p = -z > 0 (module docstring).
        # Python floats, not numpy: four calls a step on 5-40 links, where numpy's per-call
        # overhead made the callback 49 us of a 73 us step (20 links, CPU time); in floats
        # it is 33 us, with the same arithmetic link by link, so the same numbers. Only the
        # links below the table are written, in place (a memoryview of qfrc_passive), and
        # the constants are the last point's when asked again: 5.3 us a call against
        # 6.5 us with every link landed (best of 300 x 300 calls, load 15; the run's
        # records bit for bit the same)
        heights = data.qpos.tolist()
        if min(heights) >= 0:
            return
        stiffness, damping = _constants_now(p)
        speeds, force = data.qvel.tolist(), memoryview(data.qfrc_passive)
        for k, z in enumerate(heights):
            if z < 0:
                force[k] = force[k] - (stiffness * z + damping * speeds[k])

    def _table_force(self, traj: Trajectory, p: FallingChainParams) -> np.ndarray:
        """The table's force law at the samples, summed over the links (N)."""
        stiffness, damping = _table_constants(p)
        z, v = traj.qpos, traj.qvel
        return np.where(z < 0, -(stiffness * z + damping * v), 0.0).sum(axis=1)

    def measure(self, trajectories: list[Trajectory], p: FallingChainParams) -> dict[str, float]:
        traj = trajectories[0]
        t, z, v = traj.time, traj.qpos, traj.qvel
        n = _links(p)
        link_mass = p.mass / n
        landings = np.empty(n)
        last_free = np.empty(n, dtype=int)
        for k in range(n):
            reached = np.nonzero(z[:, k] <= 0)[0]
            if reached.size == 0:
                raise ValueError(f"link {k} did not reach the table inside the run")
            i = int(reached[0]) - 1  # the last sample in free fall
            if i < 0:
                raise ValueError(f"link {k} started on the table")
            # z + v s - g s^2/2 = 0: the free fall carried on to the landing
            step = (v[i, k] + math.sqrt(v[i, k] ** 2 + 2 * p.g * z[i, k])) / p.g
            landings[k], last_free[k] = t[i] + step, i
        first = n // 2
        start = (landings[first] + landings[first + 1]) / 2
        stop = (landings[-2] + landings[-1]) / 2

        def momentum(at: float) -> float:
            j = int(np.searchsorted(t, at, side="right")) - 1
            total = 0.0
            for k in range(n):
                if at < landings[k]:  # still falling: carried on from its sample
                    total += link_mass * (v[j, k] - p.g * (at - t[j]))
                else:
                    total += link_mass * v[j, k]
            return total

        force = (momentum(stop) - momentum(start)) / (stop - start) + p.mass * p.g
        on_table = np.clip(stop - np.maximum(landings, start), 0.0, None)
        weight = link_mass * p.g * float(on_table.sum()) / (stop - start)
        return {"table_force": force, "fallen_weight": weight, "force_ratio": force / weight}

    def predict(self, p: FallingChainParams) -> dict[str, float]:
        n = _links(p)
        start, stop = theory.window(n, p.length, p.g)
        return {
            "table_force": theory.lumped_mean_force(n, p.length, p.mass, p.g, start, stop),
            "fallen_weight": theory.lumped_fallen_weight(n, p.length, p.mass, p.g, start, stop),
            "force_ratio": 3.0,
        }

    def time_history(self, trajectories: list[Trajectory], p: FallingChainParams) -> dict:
        traj = trajectories[0]
        return {
            "table force": {
                "time": traj.time,
                "simulated": self._table_force(traj, p),
                "predicted": theory.continuum_table_force(p.mass, p.length, p.g, traj.time),
                "unit": "N",
            }
        }

    def analytic_qpos(self, p: FallingChainParams, t: np.ndarray) -> np.ndarray:
        """Each link's closed-form height, free fall until it lands, (n, N)."""
        return theory.lumped_positions(_links(p), p.length, p.g, t)
