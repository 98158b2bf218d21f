"""Three masses and springs: principal modes and orthogonality (Housner & Hudson 9.6-9.11): the
declaration of ``spring_chain``; the family's shared helpers are in
``labs.lagrange.common``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import closed_form_cache
from analytic import lagrange as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import (
    BOUND,
    DEFAULT_ACCURACY,
    EPS,
    FLOOR,
    SAFETY,
    rk4_phase_error,
    rk4_timestep,
)
from labs.lagrange.common import FIT_SAMPLES, SAMPLES_PER_PERIOD, _cases, _fit_frequencies

if TYPE_CHECKING:
    import mujoco


def _chain_shape_gap(p: Any, simulated: np.ndarray) -> float:
    """max |phi_sim - phi| over the modes (either sign of each unit shape): the simulated
    shapes (columns) against the closed-form ones."""
    _, predicted = _chain_modes(p)
    return float(
        max(
            min(
                np.max(np.abs(simulated[:, j] - predicted[:, j])),
                np.max(np.abs(simulated[:, j] + predicted[:, j])),
            )
            for j in range(simulated.shape[1])
        )
    )


def _chain_mass_gap(p: Any, mass: np.ndarray) -> float:
    """max |M_mujoco - M| / max |M|: MuJoCo's mass matrix against the closed form."""
    analytic, _ = _chain_matrices(p)
    return float(np.max(np.abs(mass - analytic)) / np.max(np.abs(analytic)))


CHAIN_MAX_STEPS = 200_000


@dataclass(frozen=True)
class ChainParams:
    m1: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass 1 (by the wall)")
    m2: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass 2")
    m3: float = param(1.0, unit="kg", min=0.01, max=100.0, description="mass 3 (the end)")
    k1: float = param(
        100.0, unit="N/m", min=0.1, max=1e5, description="spring from the wall to mass 1"
    )
    k2: float = param(100.0, unit="N/m", min=0.1, max=1e5, description="spring mass 1-2")
    k3: float = param(100.0, unit="N/m", min=0.1, max=1e5, description="spring mass 2-3")
    k4: float = param(
        0.0,
        unit="N/m",
        min=0.0,
        max=1e5,
        description="spring from mass 3 to a second wall (0: free end)",
    )
    amplitude: float = param(
        0.1,
        unit="m",
        min=1e-5,
        max=0.2,
        state=True,
        description="largest initial displacement (the three modes "
        "started with equal amplitude); the system is "
        "linear, so it only sets the picture's scale",
    )
    periods: float = param(
        8.0,
        unit="1",
        min=4.0,
        max=200.0,
        state=True,
        description="periods of the slowest mode simulated",
        run_length=True,
    )


def _chain_matrices(p: ChainParams) -> tuple[np.ndarray, np.ndarray]:
    return (
        theory.chain_mass_matrix(np.array([p.m1, p.m2, p.m3])),
        theory.chain_stiffness_matrix(np.array([p.k1, p.k2, p.k3]), p.k4),
    )


def _chain_modes(p: ChainParams) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and the mode shapes in absolute displacements, unit length."""
    omegas, shapes = theory.principal_modes(*_chain_matrices(p))
    absolute = theory.relative_to_absolute(3) @ shapes
    return omegas, absolute / np.linalg.norm(absolute, axis=0)


def _chain_duration(p: ChainParams) -> float:
    """periods x the slowest period, and at least 8 pi over the closest pair's gap, so
    that the spectrum separates every peak before the fit refines them."""
    omegas, _ = _chain_modes(p)
    return max(p.periods * 2 * math.pi / omegas[0], 8 * math.pi / np.min(np.diff(omegas)))


def _chain_leaks(p: ChainParams, dt: float) -> np.ndarray:
    """c[i, j]: how much of mode i's shape the fit puts into mode j's (relative to mode
    j's amplitude). RK4 keeps a linear system's eigenvectors, so the run is an exact sum
    of the model's modes, each decaying at RK4's rate sigma_i = (w_i h)^6 / (144 h); the
    fit's constant amplitudes leave a_i sigma_i (t - T/2) cos(w_i t) unexplained, whose
    projection on mode j's sinusoid over the run T is at most
    a_i sigma_i (1/(2 D) + 2/(D^2 T)), D = |w_i - w_j|. So the leak lies along phi_i:
    c[i, j] = |a_i / a_j| sigma_i (1/(2 D) + 2/(D^2 T)), a the pluck's modal amplitudes."""
    omegas, shapes = _chain_modes(p)
    length = _chain_duration(p)
    amplitudes = np.linalg.solve(shapes, SpringChain().initial_displacement(p))
    decay = (omegas * dt) ** 6 / (144 * dt)
    leaks = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            if i != j:
                gap = abs(omegas[i] - omegas[j])
                ratio = abs(amplitudes[i] / amplitudes[j])
                leaks[i, j] = ratio * decay[i] * (1 / (2 * gap) + 2 / (gap**2 * length))
    return leaks


#: what the three-sinusoid fit resolves of a frequency once RK4's phase error and the
#: modes' decay (:func:`_chain_frequency_leaks`) are accounted for, relative. The
#: registry's FLOOR (1e-10) stood here: 390x the slow mode's error at a seeded point
#: (0.53, 2.84, 32.8 rad/s: 2.6e-13 off, phase + leak 5.3e-14). Over the defaults, 12
#: seeded points at h and 2h, and the corners and one-at-a-time extremes, the error left
#: above phase + leak was at most 1.4e-12 (k1 = 0.1: 1.38e-12 against 2.5e-15), so 1e-11
#: (1e-12 failed there). Where the leak is small (k3 = 0.1: 3.5e-14 at h, 1.8e-12 at h/2;
#: k4 = 1e5: 8.7e-14 at h, 2.8e-13 at h/2) this floor is what is left, 126 to 293 times
#: the error at the default step and 6 to 36 at half of it
CHAIN_FIT_FLOOR = 1e-11


FREQUENCY_REASON = (
    "SAFETY x (RK4 phase error $(\\omega_{index} h)^4/120$, plus the modes' RK4 decay "
    "$\\sigma_i = (\\omega_i h)^6/(144 h)$ left by the fit's constant amplitudes, carried "
    "through the fit linearized at the run's modes and sample times, "
    "$\\delta\\theta = (J^T J)^{{-1}} J^T r$, $r = -\\sum_i a_i \\sigma_i t "
    "\\cos(\\omega_i t) \\varphi_i$: first order in $\\sigma T$), plus the fit's floor 1e-11"
)


@closed_form_cache(maxsize=64)
def _chain_frequency_leaks(p: ChainParams, dt: float) -> np.ndarray:
    """The relative error of each fitted frequency from the modes' RK4 decay, to first
    order: the fit's own response to it, not a bound over the run's end phases.

    RK4 keeps a linear system's eigenvectors, so the run from rest is
    x(t) = sum_i a_i phi_i |R_i|^n cos(w_i t): each mode decays at RK4's rate
    sigma_i = (w_i h)^6 / (144 h), which the fit's constant amplitudes leave as the residual
    r = -sum_i a_i sigma_i t cos(w_i t) phi_i. The fit (:func:`labs.engine.measure.frequencies`
    on the samples :func:`labs.lagrange.common._fit_frequencies` keeps: every k-th step) is
    least squares in the offsets and cos/sin amplitudes of each signal and the three shared
    frequencies; linearized at the run's modes its parameters move by (J^T J)^-1 J^T r,
    J's frequency columns -t a_j phi_j sin(w_j t). That is exact to first order in sigma T
    for these sample times and phases. The worst case over the end phases (the bound
    this replaced, o_ij |a_i/a_j| sigma_i (6/(D T) + 24/(D T)^2) / w_j) sat 2000x above the
    error where one mass is light (m2 = 0.01: mode 3 at 142 rad/s, its decay projected on
    mode 1 at 5.4 rad/s over a run whose end phases nearly cancel it)."""
    omegas, shapes = _chain_modes(p)
    amplitudes = np.linalg.solve(shapes, SpringChain().initial_displacement(p))
    steps = math.ceil(_chain_duration(p) / dt - 1e-9)
    per_period = 2 * math.pi / (omegas[-1] * dt)
    stride = max(1, min(math.ceil((steps + 1) / FIT_SAMPLES), int(per_period / SAMPLES_PER_PERIOD)))
    t = dt * np.arange(0, steps + 1, stride)
    decay = (omegas * dt) ** 6 / (144 * dt)
    n = t.size
    cosines, sines = np.cos(np.outer(t, omegas)), np.sin(np.outer(t, omegas))
    residual = -(cosines * (amplitudes * decay) * t[:, None]) @ shapes.T  # (n, 3 signals)
    columns = []
    for k in range(3):  # per signal: its offset and the cos/sin amplitudes of each mode
        for basis in (np.ones((n, 1)), cosines, sines):
            for column in basis.T:
                block = np.zeros((n, 3))
                block[:, k] = column
                columns.append(block.ravel())
    for j in range(3):  # the shared frequencies
        columns.append(np.outer(-t * sines[:, j], amplitudes[j] * shapes[:, j]).ravel())
    jacobian = np.stack(columns, axis=1)
    shift, *_ = np.linalg.lstsq(jacobian, residual.ravel(), rcond=None)
    return np.abs(shift[-3:]) / omegas


def _chain_frequency_tolerance(p: ChainParams, dt: float, mode: int) -> float:
    """SAFETY x (RK4's phase error at the mode's frequency + the modes' decay moving its
    fit, :func:`_chain_frequency_leaks`) + CHAIN_FIT_FLOOR."""
    omega = float(_chain_modes(p)[0][mode])
    leak = float(_chain_frequency_leaks(p, dt)[mode])
    return SAFETY * (rk4_phase_error(omega, dt) + leak) + CHAIN_FIT_FLOOR


def _chain_shape_tolerance(p: ChainParams, dt: float) -> float:
    """SAFETY x the largest shape error the leaks make (:func:`_chain_leaks`):
    max_j sum_i c[i, j] |phi_i|_inf, plus the floor. (It was 2 N (w3 h)^6 / 144 /
    (gap T) for every pair, the fastest decay over the closest gap: 88x the error.)"""
    _, shapes = _chain_modes(p)
    leaks = _chain_leaks(p, dt)
    largest = np.max(np.abs(shapes), axis=0)
    worst = max(sum(leaks[i, j] * largest[i] for i in range(3) if i != j) for j in range(3))
    return SAFETY * float(worst) + FLOOR


def _orthogonality_tolerance(p: ChainParams, dt: float, matrix: np.ndarray) -> float:
    """SAFETY x the largest normalized off-diagonal the leaks make, plus the floor: with
    mode j's shape off by c[i, j] phi_i (:func:`_chain_leaks`), and phi_i^T A phi_j = 0,
    phi_i^T A phi_j / norms becomes c[i, j] sqrt(E_i/E_j) + c[j, i] sqrt(E_j/E_i) to first
    order, E_k = phi_k^T A phi_k in the relative (joint) coordinates. (It was a
    Cauchy-Schwarz bound on an error of any direction: 556x and 182x the error.)"""
    _, shapes = _chain_modes(p)
    relative = np.linalg.solve(theory.relative_to_absolute(3), shapes)
    energies = np.einsum("ij,ik,kj->j", relative, matrix, relative)
    leaks = _chain_leaks(p, dt)
    worst = max(
        leaks[i, j] * math.sqrt(energies[i] / energies[j])
        + leaks[j, i] * math.sqrt(energies[j] / energies[i])
        for i in range(3)
        for j in range(3)
        if i != j
    )
    return SAFETY * float(worst) + FLOOR


def _normalized_off_diagonal(shapes: np.ndarray, matrix: np.ndarray) -> float:
    """max over i != j of |phi_i^T A phi_j| / sqrt(phi_i^T A phi_i phi_j^T A phi_j)."""
    gram = shapes.T @ matrix @ shapes
    scale = np.sqrt(np.outer(np.diag(gram), np.diag(gram)))
    off = np.abs(gram / scale)
    np.fill_diagonal(off, 0.0)
    return float(off.max())


@register
class SpringChain(System):
    name = "spring_chain"
    title = "Three masses and springs: principal modes and orthogonality"
    section = "9.6-9.11"
    tags = ("lagrange", "modes", "eigenproblem", "conservative")
    model_file = "lagrange/chain.xml"
    Params = ChainParams
    named_elements = (
        "mass1",
        "mass2",
        "mass3",
        "q1",
        "q2",
        "q3",
        "end_spring",
        "wall",
        "far_wall",
        "x1",
        "x2",
        "x3",
        "spring1_visual",
        "spring2_visual",
        "spring3_visual",
    )
    overlays = (
        Trail(site="mass3", name="end_path", role="marker"),
        Ghost(
            "modal_ghost",
            role="marker",
            opacity=0.3,
            description="the sum of the three principal modes (9.9)",
        ),
    )
    notes = (
        "Wall $- k_1 - m_1 - k_2 - m_2 - k_3 - m_3$ ($- k_4 -$ wall). MuJoCo's generalized "
        "coordinates are the relative displacements $q_i = x_i - x_{i-1}$ (each slide joint "
        "sits in the previous mass's body), in which each spring is the joint's own "
        "stiffness and the mass matrix is full, $M_{ij} = \\sum_{k \\ge \\max(i, j)} m_k$; "
        "MuJoCo's mj_fullM is checked against it. The eigenproblem "
        "$K \\phi = \\omega^2 M \\phi$ "
        "gives the three frequencies and shapes; the run starts from rest with the "
        "three predicted shapes added at equal amplitude (any start excites the "
        "model's own modes; equal amplitudes keep each above the fit's floor) and a "
        "three-sinusoid least-squares fit of $x_1$, $x_2$, $x_3$ gives the simulated spectrum "
        "and shapes. RK4's step is the polynomial $R(hA)$ of the linear system's matrix, "
        "so it keeps the eigenvectors: the simulated shapes match to the fit's "
        "precision while the frequencies carry RK4's $(\\omega h)^4/120$. Orthogonality "
        "$\\phi_i^T M \\phi_j = \\phi_i^T K \\phi_j = 0$ is checked on the simulated shapes "
        "with MuJoCo's $M$ and $K$. Nearly equal frequencies need a run of "
        "$8 \\pi/\\mathrm{gap}$; more than "
        "200000 steps is refused."
    )
    quantities = (
        Quantity(
            "omega_1",
            "rad/s",
            "lowest principal frequency",
            "relative",
            lambda p, dt: _chain_frequency_tolerance(p, dt, 0),
            FREQUENCY_REASON.format(index=1),
        ),
        Quantity(
            "omega_2",
            "rad/s",
            "second principal frequency",
            "relative",
            lambda p, dt: _chain_frequency_tolerance(p, dt, 1),
            FREQUENCY_REASON.format(index=2),
        ),
        Quantity(
            "omega_3",
            "rad/s",
            "highest principal frequency",
            "relative",
            lambda p, dt: _chain_frequency_tolerance(p, dt, 2),
            FREQUENCY_REASON.format(index=3),
        ),
        Quantity(
            "mode_shape_error",
            "1",
            "$\\max |\\varphi_{sim} - \\varphi|$ over modes, unit shapes in absolute displacements",
            "absolute",
            lambda p, dt: _chain_shape_tolerance(p, dt),
            "RK4 keeps the eigenvectors; the fit's own error: each mode's RK4 decay, at "
            "$\\sigma_i = (\\omega_i h)^6/(144 h)$, left by the fit's constant amplitudes "
            "and projected on another mode's sinusoid, "
            "$c_{ij} = |a_i/a_j| \\sigma_i (1/(2 D) + 2/(D^2 T))$, $D = |\\omega_i - \\omega_j|$, "
            "along $\\varphi_i$, x SAFETY",
            presented=lambda p, shapes: _chain_shape_gap(p, shapes),
        ),
        Quantity(
            "orthogonality_mass",
            "1",
            "$\\max |\\varphi_i^T M \\varphi_j| / \\mathrm{norms}$, simulated shapes, MuJoCo's M",
            "absolute",
            lambda p, dt: _orthogonality_tolerance(p, dt, _chain_matrices(p)[0]),
            "the shapes' leaks $c_{ij} \\varphi_i$ (as mode_shape_error's) carried through the "
            "normalized product to first order, "
            "$c_{ij} \\sqrt{E_i/E_j} + c_{ji} \\sqrt{E_j/E_i}$, "
            "$E_k = \\varphi_k^T M \\varphi_k$, x SAFETY",
        ),
        Quantity(
            "orthogonality_stiffness",
            "1",
            "$\\max |\\varphi_i^T K \\varphi_j| / \\mathrm{norms}$, simulated shapes, MuJoCo's "
            "joint and tendon stiffness",
            "absolute",
            lambda p, dt: _orthogonality_tolerance(p, dt, _chain_matrices(p)[1]),
            "as orthogonality_mass, with K",
        ),
        Quantity(
            "mass_matrix_error",
            "1",
            "$\\max |M_{mujoco} - M| / \\max |M|$ (mj_fullM at rest)",
            "absolute",
            8 * EPS,
            f"{BOUND} float64 sums of three masses: $8 \\epsilon$ (measured exact)",
            presented=lambda p, mass: _chain_mass_gap(p, mass),
        ),
    )
    #: a 2x ladder ending at the default step (the run itself), its coarsest rung where the
    #: fastest mode's w h stays <= 0.42, 4x the step meeting 1e-6: at 8x (COARSE_LADDER,
    #: w h = 0.84) a seeded point read 0.40 against RK4's (w h)^4/120 = 4e-3
    convergence = Convergence("omega_3", factors=(4.0, 2.0, 1.0), expected_order=4.0)

    def check(self, p: ChainParams) -> None:
        steps = _chain_duration(p) / self.timestep(p)
        if steps > CHAIN_MAX_STEPS:
            omegas, _ = _chain_modes(p)
            raise InputError(
                f"frequencies {', '.join(f'{w:.4g}' for w in omegas)} rad/s are too close "
                f"(or too spread) to separate in {CHAIN_MAX_STEPS} steps ({steps:.0f} needed);"
                " change the masses m1..m3 or the springs k1..k4"
            )

    def edit(self, spec: mujoco.MjSpec, p: ChainParams) -> None:
        for i, (mass, spring) in enumerate(((p.m1, p.k1), (p.m2, p.k2), (p.m3, p.k3)), 1):
            spec.body(f"mass{i}").mass = mass
            spec.joint(f"q{i}").stiffness = [spring, 0, 0]
        spec.tendon("end_spring").stiffness = [p.k4, 0, 0]
        if p.k4 == 0:  # a free end: no spring to draw to the far wall
            spec.delete(spec.tendon("spring4_visual"))

    #: omega_3's estimated error the default step is chosen for
    accuracy = DEFAULT_ACCURACY

    def timestep(self, p: ChainParams) -> float:
        # (w3 h)^4/120 = 1e-6 at the fastest mode (1/60 of its period; was 1/90, 1/100)
        return rk4_timestep(_chain_modes(p)[0][-1], DEFAULT_ACCURACY)

    def duration(self, p: ChainParams) -> float:
        return _chain_duration(p)

    def initial_displacement(self, p: ChainParams) -> np.ndarray:
        """x(0): the three predicted shapes added with equal amplitude, scaled so that the
        largest displacement is ``amplitude``. Every mode then stands well above the
        fit's floor (a pluck of one mass can leave a mode a thousandth of the others).
        The measurement does not rest on it: the run's modes are the model's own, and a
        wrong prediction would only make the three amplitudes unequal."""
        _, shapes = _chain_modes(p)
        signed = shapes / np.max(np.abs(shapes), axis=0) * np.sign(shapes[-1])
        total = signed.sum(axis=1)
        return p.amplitude * total / np.max(np.abs(total))

    def initial_states(self, data: mujoco.MjData, p: ChainParams) -> Iterator[None]:
        relative = np.diff(self.initial_displacement(p), prepend=0.0)  # q_i = x_i - x_(i-1)
        for i in range(3):
            data.joint(f"q{i + 1}").qpos = relative[i]
        yield

    def analytic_qpos(self, p: ChainParams, t: np.ndarray) -> np.ndarray:
        """Relative coordinates q(t) from the pluck, by principal modes."""
        relative = np.diff(self.initial_displacement(p), prepend=0.0)
        return theory.linear_free_response(*_chain_matrices(p), relative, t)

    def time_history(self, trajectories: list, p: ChainParams) -> dict:
        traj = trajectories[0]
        absolute = np.cumsum(self.analytic_qpos(p, traj.time), axis=1)
        simulated = np.cumsum(traj.qpos, axis=1)
        return {
            f"x{i + 1}": {
                "time": traj.time,
                "simulated": simulated[:, i],
                "predicted": absolute[:, i],
                "unit": "m",
            }
            for i in range(3)
        }

    def measure(self, trajectories: list, p: ChainParams) -> dict[str, float]:
        import mujoco

        (traj,) = _cases(trajectories, 1)
        model = traj.model
        # rest positions: the sensors of the compiled model at its rest pose (qpos0)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        rest = np.array([data.sensor(f"x{i}").data[0] for i in (1, 2, 3)])
        positions = np.stack([traj.sensor(f"x{i}")[:, 0] for i in (1, 2, 3)], axis=1) - rest
        mass_mujoco = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, mass_mujoco)
        stiffness_mujoco = np.diag(model.jnt_stiffness) + float(
            model.tendon_stiffness[model.tendon("end_spring").id]
        ) * np.ones((3, 3))
        # the fit's stride from the recorded signals' own spectrum (_fit_frequencies)
        omegas, amplitudes = _fit_frequencies(traj.time, positions, 3)
        simulated = amplitudes.T / np.linalg.norm(amplitudes, axis=1)  # columns: shapes
        # absolute displacements x = T q from the relative (joint) ones: T lower-triangular ones
        relative = np.linalg.solve(np.tril(np.ones((3, 3))), simulated)
        return {
            "omega_1": omegas[0],
            "omega_2": omegas[1],
            "omega_3": omegas[2],
            "mode_shape_error": simulated,  # presented against the closed-form shapes
            "orthogonality_mass": _normalized_off_diagonal(relative, mass_mujoco),
            "orthogonality_stiffness": _normalized_off_diagonal(relative, stiffness_mujoco),
            "mass_matrix_error": mass_mujoco,  # presented against the closed-form M
        }

    def predict(self, p: ChainParams) -> dict[str, float]:
        omegas, _ = _chain_modes(p)
        return {
            "omega_1": omegas[0],
            "omega_2": omegas[1],
            "omega_3": omegas[2],
            "mode_shape_error": 0.0,
            "orthogonality_mass": 0.0,
            "orthogonality_stiffness": 0.0,
            "mass_matrix_error": 0.0,
        }
