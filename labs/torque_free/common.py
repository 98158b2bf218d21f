"""What the torque_free labs share: the helpers, parameter bases and tolerances that more
than one of the family's systems (or its tests) use."""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from labs.engine import measure
from labs.engine.system import param

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory


#: the variance of the least-squares slope of a phase whose rate follows a random walk of
#: unit variance a unit time, over a run of unit length (a rate fitted to an angle, a
#: period fitted to crossing times): the slope is 6/T^3 int t (T - t) W(t) dt, whose
#: variance is 36 int int s(1-s) t(1-t) min(s, t) ds dt = 13/35
FITTED_RATE_WEIGHT = 13 / 35
#: the variance of a random walk's mean over the run, int int min(s, t) = 1/3 (a mean angle)
RUN_MEAN_WEIGHT = 1 / 3


def state_param(default: float, **kwargs: object) -> object:
    """A parameter that never reaches the model (an initial condition, a run length):
    :func:`param` with ``state=True``, so points differing only in it share a model."""
    return param(default, state=True, **kwargs)  # type: ignore[arg-type]


def _ellipsoid_semi_axes(inertia: tuple[float, float, float], mass: float) -> list[float]:
    """Semi-axes of the uniform solid ellipsoid with these principal moments (7.4 table):
    I1 = m (b^2 + c^2)/5 etc., so a^2 = 5 (I2 + I3 - I1) / (2 m)  [m]; for the view."""
    i1, i2, i3 = inertia
    return [
        math.sqrt(max(5 * (j + k - i) / (2 * mass), 1e-8))
        for i, j, k in ((i1, i2, i3), (i2, i3, i1), (i3, i1, i2))
    ]


def _edit_inertia(spec: mujoco.MjSpec, inertia: tuple[float, float, float]) -> None:
    body = spec.body("body")
    body.inertia = list(inertia)
    spec.geom("shape").size = _ellipsoid_semi_axes(inertia, float(body.mass))


def _momentum_world(traj: Trajectory, inertia: np.ndarray, rows: int | None = None) -> np.ndarray:
    """H in space (n, 3): sum_i I_i w_i e_i, e_i the body axes from the axis sensors;
    ``rows``: of the first samples only (each row the same numbers as in the whole)."""
    w = traj.sensor("omega_body")[:rows]
    axes = [traj.sensor(f"axis{i}")[:rows] for i in (1, 2, 3)]
    return _momentum_from(w, axes, inertia)


def _momentum_from(w: np.ndarray, axes: list[np.ndarray], inertia: np.ndarray) -> np.ndarray:
    """H in space (..., 3) [kg m^2/s]: sum_i I_i w_i e_i (7.12) from the body-frame w
    (..., 3) [rad/s] and the body axes e_1, e_2, e_3 in space (``axes``, (..., 3) each),
    elementwise: a stack of cases gives each case's own numbers."""
    return sum(inertia[i] * w[..., i : i + 1] * axes[i] for i in range(3))


def _case_sensors(trajectories: list[Trajectory], names: tuple[str, ...]) -> list[np.ndarray]:
    """Each sensor of ``names`` over the cases of one batch (one model), (cases, n, dim):
    the cases' sensor records stacked once (a copy), each sensor a view whose case slices
    have a case's own layout (rows a record apart, as :meth:`Trajectory.sensor`'s), so
    that an elementwise operation on every case is one call of the same numbers."""
    records = np.stack([tr.sensordata for tr in trajectories])
    cases, samples, width = records.shape
    whole = dataclasses.replace(trajectories[0], sensordata=records.reshape(-1, width))
    return [whole.sensor(name).reshape(cases, samples, -1) for name in names]


def _invariant_drifts(
    traj: Trajectory, inertia: np.ndarray, momentum: np.ndarray | None = None
) -> tuple[float, float]:
    """(max |T - T0| / T0, max |H - H0| / |H0|): energy and momentum-vector drift;
    ``momentum``: the trajectory's :func:`_momentum_world`, if already made."""
    w = traj.sensor("omega_body")
    energy = 0.5 * np.sum(inertia * w**2, axis=1)  # T = (I1 w1^2 + I2 w2^2 + I3 w3^2)/2
    if momentum is None:
        momentum = _momentum_world(traj, inertia)
    return (
        measure.relative_drift(energy),
        float(np.max(np.linalg.norm(momentum - momentum[0], axis=1)) / np.linalg.norm(momentum[0])),
    )


def _angle_between(vectors: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Angle (rad) between each row of ``vectors`` and ``direction``, by atan2 (accurate
    at small angles, where acos loses half the digits)."""
    unit = direction / np.linalg.norm(direction)
    along = vectors @ unit
    across = np.linalg.norm(_cross(vectors, unit), axis=1)
    return np.arctan2(across, along)


def _cross(vectors: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Each row of ``vectors`` (n, 3) crossed with ``direction`` (3,): ``np.cross``'s
    operations (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0, each product rounded, then the
    difference), so the same bits, without its axis moves, casts and broadcasts (29 against
    13 us for 422 rows, load 16)."""
    product = np.empty(vectors.shape)
    a0, a1, a2 = vectors[:, 0], vectors[:, 1], vectors[:, 2]
    b0, b1, b2 = direction
    np.multiply(a1, b2, out=product[:, 0])
    product[:, 0] -= a2 * b1
    np.multiply(a2, b0, out=product[:, 1])
    product[:, 1] -= a0 * b2
    np.multiply(a0, b1, out=product[:, 2])
    product[:, 2] -= a1 * b0
    return product
