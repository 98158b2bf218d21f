"""The falling chain: a chain hanging with its lower end on a table, let go.

Housner & Hudson, *Applied Mechanics: Dynamics*, 4.8 (variable mass: the falling chain).
SI units: chain length L (m), mass M (kg), so rho = M/L (kg/m), gravity g (m/s^2).

The continuous chain. The hanging part falls freely (nothing above it pulls: the links
that reach the table stop without tugging on it), so after t its fallen length is
x = g t^2/2 and its speed v = g t, v^2 = 2 g x. The table carries the weight of the
fallen part, rho g x, and stops the momentum arriving at the rate rho v^2 = 2 rho g x:

    F = rho g x + rho v^2 = 3 rho g x,

three times the weight of what lies on it, until the whole chain has landed at
t = sqrt(2 L/g).

The lumped chain. N point links of mass m = M/N, link k (k = 0..N-1) released at the
centre of its segment, z_k = (k + 1/2) a with a = L/N, falls freely and lands at
t_k = sqrt(2 z_k/g) with speed v_k = g t_k, stopped at once. Over a window [s1, s2] the
table's impulse is the momentum of the links landing inside it, sum m v_k, plus the
weight of the links lying on it, m g (number on the table) integrated over time; its
mean force tends to 3 rho g x as N grows (the gap is O(1/N^2) over windows bounded at the
midpoints between landings: :func:`window`).
"""

from __future__ import annotations

import numpy as np


def continuum_table_force(mass: float, length: float, g: float, t: np.ndarray) -> np.ndarray:
    """F(t) = 3 rho g x, x = min(g t^2/2, L), rho = M/L  [N]: while the chain falls; after
    it has all landed (t > sqrt(2 L/g)) the table carries its weight M g."""
    t = np.asarray(t, dtype=float)
    rho = mass / length
    fallen = np.minimum(g * t**2 / 2, length)
    landed = t > np.sqrt(2 * length / g)
    return np.where(landed, mass * g, 3 * rho * g * fallen)


def fall_time(length: float, g: float) -> float:
    """sqrt(2 L/g)  [s]: when the continuous chain's top reaches the table."""
    return float(np.sqrt(2 * length / g))


def landing_times(links: int, length: float, g: float) -> np.ndarray:
    """t_k = sqrt(2 z_k/g), z_k = (k + 1/2) L/N  [s]: when lumped link k lands."""
    heights = (np.arange(links) + 0.5) * length / links
    return np.sqrt(2 * heights / g)


def lumped_positions(links: int, length: float, g: float, t: np.ndarray) -> np.ndarray:
    """z_k(t) = max(z_k - g t^2/2, 0)  [m], (n, N): each link in free fall until it lands."""
    t = np.asarray(t, dtype=float)[:, None]
    heights = (np.arange(links) + 0.5) * length / links
    return np.maximum(heights[None, :] - g * t**2 / 2, 0.0)


def window(links: int, length: float, g: float) -> tuple[float, float]:
    """(s1, s2)  [s]: the midpoints between landings N//2 and N//2 + 1, and N-2 and N-1:
    the second half of the fall in whole landing periods, each end where no link is landing."""
    t = landing_times(links, length, g)
    first = links // 2
    return float((t[first] + t[first + 1]) / 2), float((t[-2] + t[-1]) / 2)


def lumped_fallen_weight(
    links: int, length: float, mass: float, g: float, start: float, stop: float
) -> float:
    """(m g/(s2 - s1)) sum_k |[t_k, inf) & [s1, s2]|  [N]: the mean weight lying on the
    table over [s1, s2], m = M/N."""
    t = landing_times(links, length, g)
    on_table = np.clip(stop - np.maximum(t, start), 0.0, None)
    return float(mass / links * g * on_table.sum() / (stop - start))


def lumped_mean_force(
    links: int, length: float, mass: float, g: float, start: float, stop: float
) -> float:
    """(sum_{s1 <= t_k < s2} m v_k)/(s2 - s1) + the mean fallen weight  [N]: the lumped
    chain's mean table force over [s1, s2], every link stopped at once (m = M/N, v_k = g t_k)."""
    t = landing_times(links, length, g)
    inside = (t >= start) & (t < stop)
    momentum = mass / links * g * t[inside].sum()
    weight = lumped_fallen_weight(links, length, mass, g, start, stop)
    return float(momentum / (stop - start) + weight)


def lumped_force_ratio(links: int, length: float, g: float) -> float:
    """The lumped chain's mean table force over its mean fallen weight on :func:`window`
    (1, independent of M): 3 for the continuous chain, 3 + O(1/N^2)."""
    start, stop = window(links, length, g)
    force = lumped_mean_force(links, length, 1.0, g, start, stop)
    return force / lumped_fallen_weight(links, length, 1.0, g, start, stop)
