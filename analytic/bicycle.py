"""The Whipple bicycle, linearized about steady upright rolling: the benchmark.

Meijaard, Papadopoulos, Ruina and Schwab (2007), "Linearized dynamics equations for the
balance and steer of a bicycle: a benchmark and review", Proc. R. Soc. A 463, 1955-1982:
equations (A 1)-(A 25) of the appendix, Table 1 (the benchmark parameters) and Table 2
(the benchmark eigenvalues, to 14 digits). The book's nearest system is the rolling disk
(Housner & Hudson 7.15-7.16): the bicycle is the self-stable vehicle built from two.

Units: SI (m, kg, kg m^2, m/s, s), angles in radians. The paper's frame is used here:
x forward, z down, y to the right; lean phi (roll of the rear frame about x) and steer
delta (rotation of the front frame about the steer axis, positive down) are positive to
the right. The linearized equations of motion with no applied torques are

    M q'' + v C1 q' + (g K0 + v^2 K2) q = 0,        q = (phi, delta)

and their eigenvalues s (e^{s t} solutions) are the roots of
det(M s^2 + v C1 s + g K0 + v^2 K2) = 0: four of them, the weave pair (an oscillation
of lean and steer), the capsize root (a slow lean-over) and the castering root (the
front wheel's fast alignment, like a castor's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analytic import ClosedForms


@dataclass(frozen=True)
class Benchmark(metaclass=ClosedForms):
    """The benchmark bicycle's parameters (Meijaard et al. 2007, Table 1).

    Positions are in the paper's frame (x forward from the rear contact, z down); the
    bodies are the rear wheel R, the rear frame with rider B, the front frame H (fork
    and handlebar) and the front wheel F. Wheels are axisymmetric: I_xx = I_zz.
    """

    w: float = 1.02  # wheelbase, m
    c: float = 0.08  # trail, m
    lam: float = math.pi / 10  # steer axis tilt from vertical, rad
    g: float = 9.81  # gravity, m/s^2
    rR: float = 0.3  # rear wheel radius, m
    mR: float = 2.0  # kg
    IRxx: float = 0.0603  # kg m^2
    IRyy: float = 0.12  # kg m^2 (about the axle)
    xB: float = 0.3  # m
    zB: float = -0.9  # m
    mB: float = 85.0  # kg
    IBxx: float = 9.2
    IByy: float = 11.0
    IBzz: float = 2.8
    IBxz: float = 2.4
    xH: float = 0.9  # m
    zH: float = -0.7  # m
    mH: float = 4.0  # kg
    IHxx: float = 0.05892
    IHyy: float = 0.06
    IHzz: float = 0.00708
    IHxz: float = -0.00756
    rF: float = 0.35  # front wheel radius, m
    mF: float = 3.0  # kg
    IFxx: float = 0.1405
    IFyy: float = 0.28


BENCHMARK = Benchmark()

#: the paper's Table 2 (its section 6 and figure 3): eigenvalues at v = 5 m/s (1/s) and
#: the ends of the self-stable speed range (m/s), to the digits the paper prints
PUBLISHED = {
    "weave_real": -0.775_341_882_195_85,
    "weave_imag": 4.464_867_713_788_23,
    "capsize": -0.322_866_429_004_09,
    "castering": -14.078_389_692_798_22,
    "weave_speed": 4.292_382_536_341_11,
    "capsize_speed": 6.024_262_015_388_37,
}


def matrices(b: Benchmark = BENCHMARK) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """M (kg m^2), C1 (kg m), K0 (kg m), K2 (kg) of the appendix, equations (A 1)-(A 25).

    Totals and the front assembly A = H + F:

        m_T = m_R + m_B + m_H + m_F
        x_T = (x_B m_B + x_H m_H + w m_F) / m_T
        z_T = (-r_R m_R + z_B m_B + z_H m_H - r_F m_F) / m_T
        I_Txx = I_Rxx + I_Bxx + I_Hxx + I_Fxx + m_R r_R^2 + m_B z_B^2 + m_H z_H^2 + m_F r_F^2
        I_Txz = I_Bxz + I_Hxz - m_B x_B z_B - m_H x_H z_H + m_F w r_F
        I_Tzz = I_Rzz + I_Bzz + I_Hzz + I_Fzz + m_B x_B^2 + m_H x_H^2 + m_F w^2
        m_A = m_H + m_F,  x_A = (x_H m_H + w m_F)/m_A,  z_A = (z_H m_H - r_F m_F)/m_A
        I_Axx = I_Hxx + I_Fxx + m_H (z_H - z_A)^2 + m_F (r_F + z_A)^2
        I_Axz = I_Hxz - m_H (x_H - x_A)(z_H - z_A) + m_F (w - x_A)(r_F + z_A)
        I_Azz = I_Hzz + I_Fzz + m_H (x_H - x_A)^2 + m_F (w - x_A)^2
        u_A = (x_A - w - c) cos(lambda) - z_A sin(lambda)
        I_All = m_A u_A^2 + I_Axx sin^2(lambda) + 2 I_Axz sin(lambda) cos(lambda)
                + I_Azz cos^2(lambda)
        I_Alx = -m_A u_A z_A + I_Axx sin(lambda) + I_Axz cos(lambda)
        I_Alz = m_A u_A x_A + I_Axz sin(lambda) + I_Azz cos(lambda)
        mu = (c / w) cos(lambda)
        S_R = I_Ryy / r_R,  S_F = I_Fyy / r_F,  S_T = S_R + S_F,  S_A = m_A u_A + mu m_T x_T

    and the matrices

        M  = [[I_Txx, I_Alx + mu I_Txz], [I_Alx + mu I_Txz, I_All + 2 mu I_Alz + mu^2 I_Tzz]]
        K0 = [[m_T z_T, -S_A], [-S_A, -S_A sin(lambda)]]
        K2 = [[0, (S_T - m_T z_T) cos(lambda) / w], [0, (S_A + S_F sin(lambda)) cos(lambda) / w]]
        C1 = [[0, mu S_T + S_F cos(lambda) + I_Txz cos(lambda)/w - mu m_T z_T],
              [-(mu S_T + S_F cos(lambda)), I_Alz cos(lambda)/w + mu (S_A + I_Tzz cos(lambda)/w)]]

    The trail enters through mu and u_A; K2 multiplies v^2 (the centripetal and
    gyroscopic stiffness of a steered, rolling bicycle), C1 multiplies v.
    """
    lam, w, c = b.lam, b.w, b.c
    s, co = math.sin(lam), math.cos(lam)
    mT = b.mR + b.mB + b.mH + b.mF
    xT = (b.xB * b.mB + b.xH * b.mH + w * b.mF) / mT
    zT = (-b.rR * b.mR + b.zB * b.mB + b.zH * b.mH - b.rF * b.mF) / mT
    ITxx = (
        b.IRxx
        + b.IBxx
        + b.IHxx
        + b.IFxx
        + b.mR * b.rR**2
        + b.mB * b.zB**2
        + b.mH * b.zH**2
        + b.mF * b.rF**2
    )
    ITxz = b.IBxz + b.IHxz - b.mB * b.xB * b.zB - b.mH * b.xH * b.zH + b.mF * w * b.rF
    IRzz, IFzz = b.IRxx, b.IFxx
    ITzz = IRzz + b.IBzz + b.IHzz + IFzz + b.mB * b.xB**2 + b.mH * b.xH**2 + b.mF * w**2
    mA = b.mH + b.mF
    xA = (b.xH * b.mH + w * b.mF) / mA
    zA = (b.zH * b.mH - b.rF * b.mF) / mA
    IAxx = b.IHxx + b.IFxx + b.mH * (b.zH - zA) ** 2 + b.mF * (b.rF + zA) ** 2
    IAxz = b.IHxz - b.mH * (b.xH - xA) * (b.zH - zA) + b.mF * (w - xA) * (b.rF + zA)
    IAzz = b.IHzz + IFzz + b.mH * (b.xH - xA) ** 2 + b.mF * (w - xA) ** 2
    uA = (xA - w - c) * co - zA * s
    IAll = mA * uA**2 + IAxx * s**2 + 2 * IAxz * s * co + IAzz * co**2
    IAlx = -mA * uA * zA + IAxx * s + IAxz * co
    IAlz = mA * uA * xA + IAxz * s + IAzz * co
    mu = c / w * co
    SR, SF = b.IRyy / b.rR, b.IFyy / b.rF
    ST = SR + SF
    SA = mA * uA + mu * mT * xT
    M = np.array(
        [[ITxx, IAlx + mu * ITxz], [IAlx + mu * ITxz, IAll + 2 * mu * IAlz + mu**2 * ITzz]]
    )
    K0 = np.array([[mT * zT, -SA], [-SA, -SA * s]])
    K2 = np.array([[0.0, (ST - mT * zT) / w * co], [0.0, (SA + SF * s) / w * co]])
    C1 = np.array(
        [
            [0.0, mu * ST + SF * co + ITxz / w * co - mu * mT * zT],
            [-(mu * ST + SF * co), IAlz / w * co + mu * (SA + ITzz / w * co)],
        ]
    )
    return M, C1, K0, K2


def state_matrix(speed: float, b: Benchmark = BENCHMARK) -> np.ndarray:
    """The 4x4 first-order matrix of x = (phi, delta, phi', delta') at speed v (m/s):

    x' = [[0, I], [-M^-1 (g K0 + v^2 K2), -v M^-1 C1]] x      [1/s, 1/s^2]
    """
    M, C1, K0, K2 = matrices(b)
    stiffness = np.linalg.solve(M, b.g * K0 + speed**2 * K2)
    damping = np.linalg.solve(M, speed * C1)
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-stiffness, -damping]])


def eigenvalues(speed: float, b: Benchmark = BENCHMARK) -> np.ndarray:
    """The four eigenvalues s (1/s) at speed v (m/s), sorted by real part, ascending."""
    values = np.linalg.eigvals(state_matrix(speed, b))
    return values[np.lexsort((values.imag, values.real))]


def modes(speed: float, b: Benchmark = BENCHMARK) -> dict[str, float]:
    """The named modes at a speed where the weave is an oscillation (v above about
    0.7 m/s for the benchmark): weave real and imaginary part (the pair's upper member),
    capsize (the real root nearer zero) and castering (the most negative root), 1/s."""
    values = eigenvalues(speed, b)
    pair = values[np.abs(values.imag) > 1e-9]
    if pair.size != 2:
        raise ValueError(f"at v = {speed:g} m/s the weave is not an oscillation: {values}")
    real = np.sort(values[np.abs(values.imag) <= 1e-9].real)
    weave = pair[np.argmax(pair.imag)]
    return {
        "weave_real": float(weave.real),
        "weave_imag": float(weave.imag),
        "capsize": float(real[-1]),
        "castering": float(real[0]),
    }


def weave_speed(b: Benchmark = BENCHMARK, bracket: tuple[float, float] = (2.0, 5.0)) -> float:
    """v_w (m/s): the speed where the weave's real part crosses zero (stable above it)."""
    from scipy import optimize

    return float(optimize.brentq(lambda v: modes(v, b)["weave_real"], *bracket, xtol=1e-12))


def capsize_speed(b: Benchmark = BENCHMARK, bracket: tuple[float, float] = (5.0, 8.0)) -> float:
    """v_c (m/s): the speed where the capsize root crosses zero (unstable above it)."""
    from scipy import optimize

    return float(optimize.brentq(lambda v: modes(v, b)["capsize"], *bracket, xtol=1e-12))


def max_growth_rate(speed: float, b: Benchmark = BENCHMARK) -> float:
    """The largest real part of the four eigenvalues (1/s): the upright rolling is
    asymptotically stable where it is negative, v_w < v < v_c."""
    return float(eigenvalues(speed, b).real.max())


def lean_response(
    speed: float, lean_rate: float, t: np.ndarray, b: Benchmark = BENCHMARK
) -> np.ndarray:
    """Lean phi(t) (rad) of the linearized bicycle started upright, unsteered, with lean
    rate ``lean_rate`` (rad/s) and no steer rate: x(t) = expm(A t) x(0),
    x(0) = (0, 0, phi'(0), 0), A = :func:`state_matrix` at speed v (m/s)."""
    values, vectors, weights = _leaning_start_modes(speed, lean_rate, b)
    modal = np.exp(np.outer(np.asarray(t, dtype=float), values)) * weights
    return np.real(modal @ vectors[0])


def _leaning_start_modes(
    speed: float, lean_rate: float, b: Benchmark = BENCHMARK
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues s_k, eigenvectors v_k (columns) and weights c_k of the start
    x(0) = (0, 0, lean_rate, 0) = sum_k c_k v_k: x(t) = sum_k c_k v_k e^(s_k t)."""
    start = np.array([0.0, 0.0, lean_rate, 0.0])
    values, vectors = np.linalg.eig(state_matrix(speed, b))
    return values, vectors, np.linalg.solve(vectors, start)


def capsize_share(speed: float, b: Benchmark = BENCHMARK) -> float:
    """How much of the capsize mode a leaning start excites: the capsize term's lean
    amplitude |c_c v_c,phi| over the weave oscillation's lean amplitude 2 |c_w v_w,phi|
    (the pair's two conjugate terms), for the start of :func:`lean_response`
    (dimensionless; the same at every lean rate, the response being linear in it).

    It falls through zero near 4.52 m/s, where the start lies in the span of the weave
    and castering modes (0.38 at 4.0, 0.020 at 4.4859, 0.011 at 4.5, 0.0014 at 4.52,
    0.020 at 4.5511, 0.22 at 5 m/s)."""
    values, vectors, weights = _leaning_start_modes(speed, 1.0, b)
    lean = np.abs(weights * vectors[0])
    real = np.abs(values.imag) <= 1e-9
    capsize = np.flatnonzero(real)[np.argmax(values.real[real])]
    return float(lean[capsize] / (2.0 * lean[~real].max()))
