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

from analytic import lagrange as theory
from labs.engine.errors import InputError
from labs.engine.overlays import Ghost, Trail
from labs.engine.system import Convergence, Quantity, System, param, register
from labs.engine.tolerance import BOUND, EPS, FLOOR, SAFETY, rk4_energy_drift, rk4_phase_error
from labs.lagrange.common import _cases, _fit_frequencies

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


CHAIN_STEPS_PER_PERIOD = 100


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


def _chain_shape_tolerance(p: ChainParams, dt: float) -> float:
    """RK4 keeps the eigenvectors, so a shape error comes from the fit alone: each mode
    decays by N (w h)^6/144 over the run (RK4's amplitude loss) while the fit holds its
    amplitude constant, and the misfit leaks into the other modes through the overlap of
    their sinusoids over the run, at most 2 / (gap T). Times SAFETY, plus the floor."""
    omegas, _ = _chain_modes(p)
    length = _chain_duration(p)
    decay = rk4_energy_drift(omegas[-1], dt, round(length / dt)) / 2
    return SAFETY * decay * 2 / (np.min(np.diff(omegas)) * length) + FLOOR


def _orthogonality_factor(p: ChainParams, matrix: np.ndarray) -> float:
    """First-order bound on how much a shape error (the infinity norm of unit shapes in
    absolute displacements, sqrt(3) of it in the 2-norm) can raise the normalized
    off-diagonal |phi_i^T A phi_j| / sqrt(phi_i^T A phi_i phi_j^T A phi_j): in relative
    coordinates the error is at most ||T^-1|| of it, and phi_i^T A d_j is at most
    |A phi_i| |d_j| (Cauchy-Schwarz), so the factor is
    sqrt(3) ||T^-1|| (|A phi_i| + |A phi_j|) / sqrt(phi_i^T A phi_i phi_j^T A phi_j),
    the worst pair, with the predicted shapes."""
    _, shapes = _chain_modes(p)
    inverse = np.linalg.inv(theory.relative_to_absolute(3))
    relative = inverse @ shapes
    images = np.linalg.norm(matrix @ relative, axis=0)
    energies = np.einsum("ij,ik,kj->j", relative, matrix, relative)
    worst = max(
        (images[i] + images[j]) / math.sqrt(energies[i] * energies[j])
        for i in range(3)
        for j in range(3)
        if i != j
    )
    return math.sqrt(3) * np.linalg.norm(inverse, 2) * worst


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
        "Wall - k1 - m1 - k2 - m2 - k3 - m3 (- k4 - wall). MuJoCo's generalized "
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
            lambda p, dt: SAFETY * rk4_phase_error(_chain_modes(p)[0][0], dt) + FLOOR,
            "RK4 phase error $(\\omega_1 h)^4/120$, x SAFETY",
        ),
        Quantity(
            "omega_2",
            "rad/s",
            "second principal frequency",
            "relative",
            lambda p, dt: SAFETY * rk4_phase_error(_chain_modes(p)[0][1], dt) + FLOOR,
            "RK4 phase error $(\\omega_2 h)^4/120$, x SAFETY",
        ),
        Quantity(
            "omega_3",
            "rad/s",
            "highest principal frequency",
            "relative",
            lambda p, dt: SAFETY * rk4_phase_error(_chain_modes(p)[0][2], dt) + FLOOR,
            "RK4 phase error $(\\omega_3 h)^4/120$, x SAFETY",
        ),
        Quantity(
            "mode_shape_error",
            "1",
            "$\\max |\\varphi_{sim} - \\varphi|$ over modes, unit shapes in absolute displacements",
            "absolute",
            lambda p, dt: _chain_shape_tolerance(p, dt),
            "RK4 keeps the eigenvectors; the fit's own error: RK4's decay $N (\\omega_3 h)^6/144$ "
            "leaking between modes through their overlap $2/(\\mathrm{gap}\\, T)$, x SAFETY",
            presented=lambda p, shapes: _chain_shape_gap(p, shapes),
        ),
        Quantity(
            "orthogonality_mass",
            "1",
            "$\\max |\\varphi_i^T M \\varphi_j| / \\mathrm{norms}$, simulated shapes, MuJoCo's M",
            "absolute",
            lambda p, dt: (
                _chain_shape_tolerance(p, dt) * _orthogonality_factor(p, _chain_matrices(p)[0])
            ),
            "the shapes' tolerance carried through the normalized product to first "
            "order ($\\sqrt{3} \\|T^{-1}\\| (|M \\varphi_i| + |M \\varphi_j|)/\\mathrm{norms}$)",
        ),
        Quantity(
            "orthogonality_stiffness",
            "1",
            "$\\max |\\varphi_i^T K \\varphi_j| / \\mathrm{norms}$, simulated shapes, MuJoCo's "
            "joint and tendon stiffness",
            "absolute",
            lambda p, dt: (
                _chain_shape_tolerance(p, dt) * _orthogonality_factor(p, _chain_matrices(p)[1])
            ),
            "as orthogonality_mass, with K",
        ),
        Quantity(
            "mass_matrix_error",
            "1",
            "max |M_mujoco - M| / max |M| (mj_fullM at rest)",
            "absolute",
            8 * EPS,
            f"{BOUND} float64 sums of three masses: $8 \\epsilon$ (measured exact)",
            presented=lambda p, mass: _chain_mass_gap(p, mass),
        ),
    )
    convergence = Convergence("omega_3", factors=(2.0, 1.0, 0.5, 0.25), expected_order=4.0)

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

    def timestep(self, p: ChainParams) -> float:
        return 2 * math.pi / _chain_modes(p)[0][-1] / CHAIN_STEPS_PER_PERIOD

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
        from scipy import linalg as scipy_linalg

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
        # the fit's stride from the model's own fastest mode (its M and K, no closed form)
        fastest = math.sqrt(float(np.max(scipy_linalg.eigvalsh(stiffness_mujoco, mass_mujoco))))
        omegas, amplitudes = _fit_frequencies(traj.time, positions, 3, fastest)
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
