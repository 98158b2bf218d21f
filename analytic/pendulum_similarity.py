"""Theory of models: the simple pendulum's period group (Housner & Hudson 1.7-1.8).

The period T (s) of a simple pendulum can depend only on its length L (m), its mass
m (kg), the gravity g (m/s^2) and the release angle theta0 (rad). Of these, mass alone
carries the kilogram, so it cannot enter; L and g make one time, sqrt(L/g). Dimensional
analysis (1.7) leaves one group, Pi = T sqrt(g/L), a function of theta0 alone: every
pendulum released at the same angle has the same Pi, whatever its size, mass or planet.
That is the law of a model (1.8): a model's period T_m gives the prototype's,
T_p = T_m sqrt((L_p/g_p) / (L_m/g_m)).

The function itself comes from the equation of motion (7.10): Pi(theta0) =
4 K(sin^2(theta0/2)), K the complete elliptic integral of the first kind, which tends to
2 pi as theta0 -> 0.
"""

from __future__ import annotations

import math


def period_group(amplitude: float) -> float:
    """Pi(theta0) = T sqrt(g/L) = 4 K(m), m = sin^2(theta0/2) (dimensionless, 1.7-1.8, 7.10).

    ``amplitude`` theta0 (rad) in [0, pi): the release angle from the downward vertical,
    at rest. scipy's ``ellipk`` takes the parameter m = k^2.
    """
    from scipy import special

    if not 0 <= amplitude < math.pi:
        raise ValueError(f"amplitude must be in [0, pi), got {amplitude}")
    return float(4 * special.ellipk(math.sin(amplitude / 2) ** 2))


def small_amplitude_group() -> float:
    """Pi(0) = 2 pi (dimensionless): the small-oscillation limit T0 = 2 pi sqrt(L/g)."""
    return 2 * math.pi


def period(length: float, g: float, amplitude: float) -> float:
    """T = Pi(theta0) sqrt(L/g) (s): L (m), g (m/s^2), theta0 (rad) (1.8, 7.10)."""
    return period_group(amplitude) * math.sqrt(length / g)


def prototype_period(
    model_period: float,
    model_length: float,
    model_g: float,
    prototype_length: float,
    prototype_g: float,
) -> float:
    """The model law (1.8): T_p = T_m sqrt((L_p/g_p)/(L_m/g_m)) (s), equal Pi for model and
    prototype at the same theta0; lengths in m, gravities in m/s^2, periods in s."""
    return model_period * math.sqrt((prototype_length / prototype_g) / (model_length / model_g))
