"""What the bicycle labs share: contact settings, the start, lean and steer, the
linearization and the time-domain fit.

The model (models/bicycle/whipple.xml) is the Whipple benchmark bicycle of Meijaard et al.
(2007) in MuJoCo's axes (x forward, y left, z up). The readers below return lean and
steer in the paper's convention (positive to the right), so that every measured number
is comparable with ``analytic/bicycle.py`` as it stands.

Soft contact behaves like a compliant tyre: every eigenvalue carries an error
proportional to the contact's time constant tc (solref[0]); the labs' convergence studies
shrink tc and show that order 1. The errors' slopes, measured over the ladder
tc = 2, 1, 0.5, 0.25 ms at 5 m/s, set the tolerances (:data:`CONTACT_SLOPE`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from labs.engine.overlays import Trail, Vector

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: the geoms whose contact pairs carry the bicycle: both are given tc, so nothing is mixed
CONTACT_GEOMS = ("rear_wheel", "front_wheel", "floor")
#: critical damping of the contact (solref's second number)
DAMPRATIO = 1.0
#: steps per contact time constant: implicitfast at dt = tc/4 resolves the contact
#: (MuJoCo clamps tc to 2 dt beyond tc/2). At a fixed tc = 2 ms, dt = tc/10 instead
#: moves the 5 m/s eigenvalues by 3.4e-4 (weave real part), 1.6e-4 (imaginary part),
#: 5e-5 (capsize) and 2.2e-3 (castering) of themselves: the step's share of the error,
#: first order in tc too since dt follows tc
STEPS_PER_TIMECONST = 4
#: contact transients die as e^{-t/tc} and slower (the slowest in-plane contact mode,
#: the pitch bounce, at about 0.65/tc): 60 tc leave e^{-39}
SETTLE_TIMECONSTS = 60.0
#: wheel radii of the model file (m): the rolling start spins each wheel at v/r
REAR_RADIUS, FRONT_RADIUS = 0.3, 0.35
#: FD step of mjd_transitionFD (centred differences): from 1e-5 to 1e-6 the 5 m/s
#: eigenvalues move by at most 4e-7 1/s, from 1e-6 to 1e-7 by 4e-9 1/s
FD_EPSILON = 1e-6
#: speeds (m/s) of the error tables below
TABLE_SPEEDS = (4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0, 8.0, 9.0, 10.0)
#: |linearization - benchmark| / tc of each eigenvalue (1/s per s of contact time
#: constant) at each speed of :data:`TABLE_SPEEDS`, measured at tc = 2 ms and 0.5 ms
#: (the larger of the two; they agree to 2 %: the error is first order in tc, the
#: tyre's compliance). The weave and castering errors grow about as v^2. The capsize
#: root's error also holds a part that does not shrink with tc (:data:`CONTACT_FLOOR`)
CONTACT_SLOPE = {
    "weave_real": (3.90, 5.61, 7.09, 8.43, 9.83, 11.34, 12.97, 16.61, 20.76, 25.42),
    "weave_imag": (4.58, 5.98, 6.96, 8.08, 9.38, 10.83, 12.40, 15.90, 19.87, 24.29),
    "capsize": (2.43, 0.98, 0.25, 0.061, 0.010, 0.003, 0.004, 0.001, 0.004, 0.006),
    "castering": (39.0, 48.8, 59.7, 71.8, 85.1, 99.6, 115.3, 150.5, 190.6, 235.6),
}
#: the capsize root's error at tc -> 0 (1/s), e(2 ms) = 5.1e-4, e(0.5 ms) = 1.9e-4 at
#: 5 m/s: e = 0.88e-4 + 0.21 tc. It does not shrink with tc; it is mostly the
#: ellipsoid's rounded rim: halving its half-width b from 1 to 0.5 mm lowers the error by
#: 5.7e-5 at both tc
CONTACT_FLOOR = {"capsize": 1e-4}
#: margin of each tolerance over the contact model's measured error (slope x tc +
#: floor): the tables interpolate linearly between speeds 0.5 to 1 m/s apart
CONTACT_MARGIN = 1.5


#: the 3-D view of a run: the two contact paths, the rear frame's up axis (its lean) and
#: the front frame's heading (the steer); the wheels' spokes and red sectors show spin
OVERLAYS = (
    Trail("rear_contact", name="rear_contact_path", role="bob", description="rear contact"),
    Trail(
        "front_contact",
        name="front_contact_path",
        role="bob_secondary",
        description="front contact",
    ),
    Vector(
        "lean",
        at="rear_hub",
        kind="sensor",
        sensor="rear_frame_up",
        scale=0.8,
        unit="1",
        role="marker",
        description="the rear frame's up axis: its tilt from vertical is the lean (0.8 m)",
    ),
    Vector(
        "steer",
        at="front_hub",
        kind="sensor",
        sensor="front_frame_forward",
        scale=0.6,
        unit="1",
        role="body_secondary",
        description="the front frame's forward axis: its turn from the rear frame's is the steer",
    ),
)
#: the floor's drawn half-size (m): the plane collides everywhere, but is drawn this big
#: so that a 12 s run at 8 m/s (96 m) stays over it
FLOOR_HALF_SIZE = 120.0


def contact_tolerance(quantity: str, speed: float, timeconst: float) -> float:
    """Tolerance (1/s) of a measured eigenvalue: the contact model's first-order error,
    slope(v) x tc + floor (:data:`CONTACT_SLOPE` interpolated in speed,
    :data:`CONTACT_FLOOR`), times :data:`CONTACT_MARGIN`."""
    slope = float(np.interp(speed, TABLE_SPEEDS, CONTACT_SLOPE[quantity]))
    return CONTACT_MARGIN * (slope * timeconst + CONTACT_FLOOR.get(quantity, 0.0))


def set_contact(spec: mujoco.MjSpec, timeconst: float) -> None:
    """solref (tc, 1) on both wheels and the floor."""
    for name in CONTACT_GEOMS:
        spec.geom(name).solref = [timeconst, DAMPRATIO]
    spec.geom("floor").size = [FLOOR_HALF_SIZE, FLOOR_HALF_SIZE, 0.1]
    # the checker keeps its 1 m squares on the larger floor (one repeat is 2 x 2 squares)
    spec.material("floor").texrepeat = [FLOOR_HALF_SIZE, FLOOR_HALF_SIZE]


def timestep(timeconst: float) -> float:
    return timeconst / STEPS_PER_TIMECONST


def start_rolling(data: mujoco.MjData, speed: float, lean_rate: float) -> None:
    """Upright, rolling forward (+x) at ``speed`` with the wheels spinning at v/r, and
    leaning at ``lean_rate`` (rad/s, to the right) about the line through both contacts
    (the ground line, 0.3 m below the rear hub), so the contacts start at rest."""
    frame = data.joint("rear_frame")
    # free joint: linear velocity of the hub (world), angular velocity in the body frame;
    # a rotation w_x about the ground line moves the hub by w x r = (0, -0.3 w_x, 0)
    frame.qvel[:3] = [speed, -REAR_RADIUS * lean_rate, 0.0]
    frame.qvel[3:] = [lean_rate, 0.0, 0.0]  # +x roll leans the top to -y: right
    data.joint("rear_wheel").qvel = speed / REAR_RADIUS
    data.joint("front_wheel").qvel = speed / FRONT_RADIUS


def lean_and_steer(trajectory: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """Lean phi and steer delta (rad) over time, positive to the right (the paper's).

    Lean is the rear frame's roll: the angle of its up axis from the vertical plane
    through its heading; steer is the steer hinge's angle with its sign flipped (the
    hinge's axis points up, the paper's down).
    """
    return lean(trajectory), -trajectory.sensor("steer_angle")


def lean(trajectory: Trajectory) -> np.ndarray:
    """Lean phi (rad) over time, positive to the right: the rear frame's roll, the angle
    of its up axis from the vertical plane through its heading (:func:`lean_and_steer`)."""
    forward = trajectory.sensor("rear_frame_forward")
    up = trajectory.sensor("rear_frame_up")
    # the up axis on the heading's left (-f_y, f_x)/|f_xy|, as two columns' products
    # (np.hypot for the norm: one rounding, where the stacked arrays had made 5 temporaries)
    fx, fy = forward[:, 0], forward[:, 1]
    left = (up[:, 1] * fx - up[:, 0] * fy) / np.hypot(fx, fy)
    return -np.arcsin(np.clip(left, -1.0, 1.0))


def settled_index(trajectory: Trajectory, timeconst: float) -> int:
    """The first sample after the contact has settled (:data:`SETTLE_TIMECONSTS`)."""
    index = int(np.searchsorted(trajectory.time, SETTLE_TIMECONSTS * timeconst))
    if index >= trajectory.time.size:
        raise ValueError("the run ends before the contact has settled")
    return index


def lateral_eigenvalues(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """The bicycle's four lean-and-steer eigenvalues s (1/s) of the simulation at the
    state (qpos, qvel), from MuJoCo's finite-difference transition matrix A
    (mjd_transitionFD, centred): s = log(mu)/dt for each eigenvalue mu of A.

    The upright symmetric state decouples the linearization into the in-plane motion
    (forward speed, pitch, bounce, wheel spins) and the lateral one. The lateral block
    is taken in the coordinates roll, steer, lateral velocity in the heading frame
    (v_y - v psi), roll rate, yaw rate and steer rate; in them the lateral position y
    and the heading psi are ignorable (a flat floor), so the block holds every lateral
    eigenvalue but theirs (zero). Of its six eigenvalues, two are the wheels' lateral
    creep relaxations (at about -3/tc); the four slowest are the bicycle's, sorted by
    real part, ascending.

    The state is set on this thread's kept ``MjData`` of the model's sizes, reset first
    (``mj_resetData``: a fresh ``MjData``'s state, its warm start included, so the same
    numbers), where a new ``MjData`` a call had cost about 1 ms: the stable range's 132
    calls a validation.
    """
    import mujoco

    from labs.engine import kept

    data = kept.scratch(model, "labs.bicycle.common.lateral_eigenvalues")[0]
    mujoco.mj_resetData(model, data)
    data.qpos[:] = qpos
    data.qvel[:] = qvel
    mujoco.mj_forward(model, data)
    nv = model.nv
    transition = np.zeros((2 * nv, 2 * nv))
    mujoco.mjd_transitionFD(model, data, FD_EPSILON, 1, transition, None, None, None)
    free = int(model.jnt_dofadr[model.joint("rear_frame").id])
    steer = int(model.jnt_dofadr[model.joint("steer").id])
    # tangent coordinates of the free joint: 0-2 translation (world), 3-5 rotation (local)
    heading_frame = np.eye(2 * nv)
    heading_frame[nv + free + 1, free + 5] = -float(qvel[free])
    transition = heading_frame @ transition @ np.linalg.inv(heading_frame)
    lateral = [free + 3, steer, nv + free + 1, nv + free + 3, nv + free + 5, nv + steer]
    multipliers = np.linalg.eigvals(transition[np.ix_(lateral, lateral)])
    rates = np.log(multipliers.astype(complex)) / model.opt.timestep
    slowest = rates[np.argsort(np.abs(rates))[:4]]
    return slowest[np.lexsort((slowest.imag, slowest.real))]


def at_speed(qvel: np.ndarray, from_speed: float, to_speed: float) -> np.ndarray:
    """A steady rolling state's velocities carried to another speed: every velocity of
    upright straight rolling is proportional to the speed (the loads are static)."""
    return qvel * (to_speed / from_speed)


def named_modes(values: np.ndarray) -> dict[str, float]:
    """Weave (the complex pair's upper member), capsize (the real root nearer zero) and
    castering (the most negative root) from four eigenvalues (1/s)."""
    values = np.asarray(values)
    pair = values[np.abs(values.imag) > 1e-9]
    real = np.sort(values[np.abs(values.imag) <= 1e-9].real)
    if pair.size != 2 or real.size != 2:
        raise ValueError(f"the eigenvalues hold no weave oscillation: {np.round(values, 4)}")
    weave = pair[np.argmax(pair.imag)]
    return {
        "weave_real": float(weave.real),
        "weave_imag": float(weave.imag),
        "capsize": float(real[-1]),
        "castering": float(real[0]),
    }


# ---- the time-domain fit -------------------------------------------------------------------


def _matrix_pencil(signals: np.ndarray, order: int, step: float, width: int = 16) -> np.ndarray:
    """Exponents s of sum_k a_k e^{s_k t} common to every row of ``signals`` (uniform
    samples ``step`` apart), by the matrix pencil of their stacked Hankel matrices.

    The Hankel matrices are ``width`` columns wide (tall and thin: any width above the
    order separates the exponents of noise-free data, and the SVD stays cheap).
    """
    count = signals.shape[1] - width + 1
    hankel = np.vstack(
        [np.stack([s[i : i + count] for i in range(width)], axis=1) for s in signals]
    )
    left, singular, right = np.linalg.svd(hankel[:, :-1], full_matrices=False)
    left, singular, right = left[:, :order], singular[:order], right[:order]
    reduced = np.diag(1 / singular) @ left.conj().T @ hankel[:, 1:] @ right.conj().T
    return np.log(np.linalg.eigvals(reduced).astype(complex)) / step


def _basis(exponents: np.ndarray, t: np.ndarray) -> np.ndarray:
    weave_real, weave_imag, capsize, castering = exponents
    decay = np.exp(weave_real * t)
    return np.stack(
        [
            decay * np.cos(weave_imag * t),
            decay * np.sin(weave_imag * t),
            np.exp(capsize * t),
            np.exp(castering * t),
        ],
        axis=1,
    )


def fit_modes(t: np.ndarray, lean: np.ndarray, steer: np.ndarray) -> dict[str, float]:
    """The four eigenvalues from a free run: lean and steer fitted together to one damped
    cosine (the weave) plus two real exponentials (capsize, castering), each signal with
    its own amplitudes and the exponents shared (variable projection, least squares).

    The start comes from the data alone: the matrix pencil of both signals (order 4,
    every 4th sample), which needs no guess. Returns the exponents (1/s) and the fit's
    rms residual over the rms signal (``fit_residual``).
    """
    from scipy import optimize

    t = t - t[0]
    signals = np.stack([lean, steer])
    scale = np.sqrt(np.mean(signals**2, axis=1, keepdims=True))
    signals = signals / scale  # both signals weigh alike
    stride = 4
    start = named_modes(_matrix_pencil(signals[:, ::stride], 4, stride * (t[1] - t[0])))

    def residual(exponents: np.ndarray) -> np.ndarray:
        basis = _basis(exponents, t)
        amplitudes = np.linalg.lstsq(basis, signals.T, rcond=None)[0]
        return (basis @ amplitudes - signals.T).ravel()

    names = ("weave_real", "weave_imag", "capsize", "castering")
    solution = optimize.least_squares(
        residual, [start[n] for n in names], x_scale="jac", xtol=1e-14, ftol=1e-14
    )
    result = dict(zip(names, (float(x) for x in solution.x), strict=True))
    result["fit_residual"] = float(np.sqrt(np.mean(solution.fun**2)))
    return result


def log_slope(t: np.ndarray, values: np.ndarray) -> float:
    """Least-squares slope of log|values| against t (1/s): an exponential's rate."""
    return float(np.polyfit(t, np.log(np.abs(values)), 1)[0])
