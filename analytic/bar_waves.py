"""Longitudinal waves in an elastic bar, continuous and lumped; the bar striking a wall.

Housner & Hudson 8.1-8.3. A bar of length L (m), Young's modulus E (Pa), density rho
(kg/m^3) and cross-section A (m^2) carries longitudinal waves u(x, t) (m) obeying
u_tt = c^2 u_xx with c = sqrt(E/rho) (m/s) (8.1). Lumped into N segments of length
dx = L/N, its mass sits at the N + 1 segment ends (rho A dx at each interior node, half
of it at each end node) joined by N springs of stiffness k = E A/dx (N/m). Times in s,
angular frequencies in rad/s.

The lumped chain's equation at an interior node, m u_i'' = k (u_(i+1) - 2 u_i + u_(i-1)),
is the wave equation's central difference; its long waves travel at dx sqrt(k/m) = c
exactly, and a wave of wavenumber kappa at the phase speed c sin(kappa dx/2)/(kappa dx/2):
the lumping makes the bar dispersive, by O((kappa dx)^2).

A continuous bar striking a rigid wall at speed v stays in contact for 2L/c: the
compression wave runs to the free end and back, and the bar leaves at v (8.3).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from analytic import ClosedForms, closed_form_cache


def wave_speed(youngs_modulus: float, density: float) -> float:
    """c = sqrt(E/rho) (m/s): the speed of longitudinal waves in the bar (8.1)."""
    return math.sqrt(youngs_modulus / density)


def lump_mass(density: float, area: float, length: float, lumps: int) -> float:
    """m = rho A L/N (kg): the mass of one segment, carried by an interior node (an end
    node carries m/2)."""
    return density * area * length / lumps


def lump_stiffness(youngs_modulus: float, area: float, length: float, lumps: int) -> float:
    """k = E A N/L (N/m): the stiffness of one segment of length L/N in tension."""
    return youngs_modulus * area * lumps / length


def clamped_free_continuum_frequencies(speed: float, length: float, count: int) -> np.ndarray:
    """w_n = (2n - 1) pi c/(2L) (rad/s), n = 1..count: the natural frequencies of a bar
    clamped at x = 0 and free at x = L (8.2), whose modes are sin((2n - 1) pi x/(2L))."""
    n = np.arange(1, count + 1)
    return (2 * n - 1) * math.pi * speed / (2 * length)


def clamped_free_chain_frequencies(
    stiffness: float, mass: float, lumps: int, count: int
) -> np.ndarray:
    """w_n = 2 sqrt(k/m) sin((2n - 1) pi/(4N)) (rad/s), n = 1..count: the natural
    frequencies of the lumped clamped-free bar (N springs k, interior masses m, the free
    end's mass m/2).

    Derivation: u_i = sin(i theta) solves the interior equation with
    w = 2 sqrt(k/m) sin(theta/2) and vanishes at the clamp (i = 0); the free end's half
    mass, (m/2) u_N'' = k (u_(N-1) - u_N), is the interior equation with the mirror node
    u_(N+1) = u_(N-1), which holds when cos(N theta) = 0: theta = (2n - 1) pi/(2N). The
    mode shapes are the continuum's, sampled at the nodes. With sqrt(k/m) = N c/L the
    frequency is the continuum's times sin(phi)/phi, phi = (2n - 1) pi/(4N).
    """
    n = np.arange(1, count + 1)
    return 2.0 * math.sqrt(stiffness / mass) * np.sin((2 * n - 1) * math.pi / (4 * lumps))


def lumping_frequency_gap(mode: int, lumps: int) -> float:
    """1 - sin(phi)/phi, phi = (2n - 1) pi/(4N): the lumped bar's relative shortfall of
    its n-th natural frequency against the continuum's; phi^2/6 to leading order, so it
    falls as 1/N^2."""
    phi = (2 * mode - 1) * math.pi / (4 * lumps)
    return 1.0 - math.sin(phi) / phi


def clamped_free_mode_shape(x: np.ndarray, length: float, mode: int) -> np.ndarray:
    """sin((2n - 1) pi x/(2L)) (dimensionless): the n-th mode of the clamped-free bar, of
    the continuum and (at the nodes x = i L/N) of the lumped bar alike."""
    return np.sin((2 * mode - 1) * math.pi * np.asarray(x, dtype=float) / (2 * length))


def pulse_peak_speed_gap(spacing: float, width: float) -> float:
    """dx^2/(8 sigma^2): the leading-order relative slowdown of the peak of a Gaussian
    pulse exp(-xi^2/(2 sigma^2)) travelling along the lumped bar of node spacing dx.

    Derivation: the chain's dispersion w = c kappa (1 - (kappa dx)^2/24 + ...) adds to the
    travelling shape f(x - c t) the term -(c dx^2 t/24) f'''(x - c t); the peak, where
    f' - (c dx^2 t/24) f'''' = 0, sits at xi = (c dx^2 t/24) f''''(0)/f''(0) =
    -c t dx^2/(8 sigma^2) behind x = c t (f''''(0)/f''(0) = -3/sigma^2 for a Gaussian):
    it moves at c (1 - dx^2/(8 sigma^2)).
    """
    return spacing**2 / (8.0 * width**2)


def clamped_free_pulse(
    x: np.ndarray,
    t: np.ndarray,
    *,
    centre: float,
    width: float,
    amplitude: float,
    length: float,
    speed: float,
) -> np.ndarray:
    """u(x, t) (m) of the continuous clamped-free bar released at rest from the Gaussian
    u(x, 0) = A exp(-(x - x0)^2/(2 sigma^2)) (8.1, d'Alembert's solution).

    u = (F(x - c t) + F(x + c t))/2, F the initial shape extended odd about the clamp
    x = 0 (u = 0 there) and even about the free end x = L (u_x = 0), hence with period 4L:
    a sum over the images at 4 L j +- x0 (odd about 0) and 4 L j + 2 L -+ x0 (even
    about L). ``x`` and ``t`` broadcast against each other.
    """
    x = np.asarray(x, dtype=float)
    t = np.asarray(t, dtype=float)

    def extended(s: np.ndarray) -> np.ndarray:
        total = np.zeros(np.broadcast(s).shape)
        period = 4.0 * length
        lowest = math.floor((float(np.min(s)) - 2 * length) / period) - 1
        highest = math.ceil((float(np.max(s)) + 2 * length) / period) + 1
        for j in range(lowest, highest + 1):
            shift = period * j
            for image, sign in (
                (shift + centre, 1.0),
                (shift - centre, -1.0),
                (shift + 2 * length - centre, 1.0),
                (shift + 2 * length + centre, -1.0),
            ):
                total = total + sign * np.exp(-((s - image) ** 2) / (2 * width**2))
        return amplitude * total

    return 0.5 * (extended(x - speed * t) + extended(x + speed * t))


def free_free_lumped_matrices(
    stiffness: float, mass: float, lumps: int, wall_stiffness: float
) -> tuple[np.ndarray, np.ndarray]:
    """(K, M) of the free-free lumped bar pressed on a wall: N + 1 nodes (the end nodes
    carry m/2), N springs k between neighbours, and the wall's spring k_w on node 0 (N/m,
    kg): K = sum over segments of k (e_i - e_(i+1)) (e_i - e_(i+1))^T + k_w e_0 e_0^T."""
    n = lumps + 1
    main = np.full(n, 2.0 * stiffness)
    main[0] = main[-1] = stiffness
    main[0] += wall_stiffness
    k_matrix = np.diag(main) - stiffness * (np.eye(n, k=1) + np.eye(n, k=-1))
    masses = np.full(n, float(mass))
    masses[0] = masses[-1] = mass / 2
    return k_matrix, np.diag(masses)


def lumped_impact(
    stiffness: float, mass: float, lumps: int, wall_stiffness: float, speed: float
) -> tuple[float, float]:
    """(contact time (s), speed after it (m/s)) of the free-free lumped bar striking a
    wall at ``speed`` (m/s), the wall a one-sided linear spring k_w on the leading node:
    the first two of :func:`lumped_impact_end`."""
    end, exit_speed, _, _ = lumped_impact_end(stiffness, mass, lumps, wall_stiffness, speed)
    return end, exit_speed


@closed_form_cache(maxsize=16)
def _chain_modes(
    stiffness: float, mass: float, lumps: int, wall_stiffness: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(w_j, phi (node i, mode j), the node masses) of :func:`lumped_impact_modes`, the
    arrays read-only (kept per argument set: 60 ms of CPU at 400 lumps)."""
    n = lumps + 1
    masses = np.full(n, float(mass))
    masses[0] = masses[-1] = mass / 2
    main = np.full(n, 2.0 * stiffness)
    main[0] = main[-1] = stiffness
    main[0] += wall_stiffness
    root = np.sqrt(masses)
    coupling = -stiffness / (root[:-1] * root[1:])
    squares, vectors = np.linalg.eigh(
        np.diag(main / masses) + np.diag(coupling, 1) + np.diag(coupling, -1)
    )
    omegas = np.sqrt(np.maximum(squares, 0.0))
    modes = vectors / root[:, None]  # phi = M^-1/2 psi
    for array in (omegas, modes, masses):
        array.setflags(write=False)
    return omegas, modes, masses


def lumped_impact_modes(
    stiffness: float, mass: float, lumps: int, wall_stiffness: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(w_j (rad/s), phi_j at the leading node (kg^-1/2), phi_j^T M 1 (kg^1/2)) of the
    free-free lumped bar pressed on the wall (``free_free_lumped_matrices``), by mode j in
    ascending frequency, phi^T M phi = 1.

    M is diagonal, so K phi = w^2 M phi is the symmetric tridiagonal problem
    A psi = w^2 psi, A = M^-1/2 K M^-1/2 (A_ii = K_ii/m_i, A_i,i+1 = -k/sqrt(m_i m_i+1)),
    phi = M^-1/2 psi: solved as such (numpy's symmetric eigh; numpy alone, so that
    ``dynlab show``, which states the accuracy a lab's default step gives, imports no
    scipy), kept per argument set (the exact solution, RK4's and the return share it)."""
    omegas, modes, masses = _chain_modes(stiffness, mass, lumps, wall_stiffness)
    return omegas, modes[0], masses @ modes


def _bisect(f: Callable[[float], float], a: float, b: float) -> float:
    """The root of f in [a, b] (f(a) < 0 <= f(b)) to the last bit, by bisection: the
    closer end once the two are adjacent floats."""
    fa, fb = f(a), f(b)
    while True:
        middle = 0.5 * (a + b)
        if not a < middle < b:
            return a if abs(fa) < abs(fb) else b
        value = f(middle)
        if value < 0:
            a, fa = middle, value
        else:
            b, fb = middle, value


class _Contact(metaclass=ClosedForms):
    """The lumped bar in contact with the wall, by modes (:func:`lumped_impact_end`)."""

    def __init__(
        self,
        stiffness: float,
        mass: float,
        lumps: int,
        wall_stiffness: float,
        speed: float,
        rk4_step: float | None,
    ) -> None:
        omegas, self.lead, self.participation = lumped_impact_modes(
            stiffness, mass, lumps, wall_stiffness
        )
        self.omegas, self.rk4 = omegas, rk4_step is not None
        self.amplitudes = self.participation * -speed  # phi_j^T M u'(0), u'(0) = -v
        self.phases, self.decays = omegas, np.zeros_like(omegas)
        if rk4_step is not None:
            z = 1j * omegas * rk4_step
            growth = 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24
            self.phases = np.angle(growth) / rk4_step
            self.decays = -np.log(np.abs(growth)) / rk4_step
        moving = omegas > 0
        shares = self.lead * self.amplitudes
        self.weights = np.where(moving, shares / np.where(moving, omegas, 1.0), 0.0)
        self.drift = float(np.sum(np.where(moving, 0.0, shares)))  # a rigid mode's a t

    def lead_at(self, times: np.ndarray) -> np.ndarray:
        """u_0 (m) at ``times`` (s): sum_j phi_j0 a_j e^(-l_j t) sin(w_j' t)/w_j."""
        waves = np.sin(np.outer(times, self.phases))
        if self.rk4:
            waves *= np.exp(-np.outer(times, self.decays))
        return waves @ self.weights + self.drift * times

    def slope_at(self, times: np.ndarray) -> np.ndarray:
        """u_0' (m/s) at ``times`` (s), the derivative of :meth:`lead_at`."""
        angles = np.outer(times, self.phases)
        waves = np.cos(angles) * self.phases - np.sin(angles) * self.decays
        if self.rk4:
            waves *= np.exp(-np.outer(times, self.decays))
        return waves @ self.weights + self.drift

    def first_zero(self, start: float, stop: float, rising: bool) -> float | None:
        """The first time in (start, stop] (s) where u_0 crosses zero upward (``rising``,
        the node leaving the wall) or downward (back into it), None if none does.

        Sampled at 40 points a period of the fastest mode, a chunk at a time; a crossing
        and its return inside one interval (an excursion shorter than a sample, as at
        175 lumps, kappa 1.25, where the node leaves for 0.8 of one) show as a turning
        point of u_0 near zero: each such one is refined (bisection on u_0') and
        its extreme value read. Each crossing is bisected to the last bit."""
        sign = 1.0 if rising else -1.0

        def value(t: float) -> float:
            return sign * float(self.lead_at(np.array([t]))[0])

        def slope(t: float) -> float:
            return float(self.slope_at(np.array([t]))[0])

        fastest = float(self.omegas[-1])
        grid = np.linspace(start, stop, int(40 * (stop - start) * fastest / (2 * math.pi)) + 2)
        previous = np.empty(0)
        for part in np.array_split(grid, 1 + grid.size // 2048):
            part = np.concatenate((previous, part))
            values = sign * self.lead_at(part)
            below = values[:-1] < 0
            found = [(i, None) for i in np.flatnonzero(below & (values[1:] >= 0))]
            # a maximum of sign * u_0 between samples that may reach zero: a sample above
            # both neighbours, below zero, whose slope s could close the gap within a
            # sample's interval dt (the peak lies below u + |s| dt; taken twice, the
            # slope not quite linear over 1/40 of the fastest period)
            peaks = 1 + np.flatnonzero(
                (values[1:-1] >= values[:-2]) & (values[1:-1] >= values[2:]) & (values[1:-1] < 0)
            )
            if peaks.size:
                slopes = sign * self.slope_at(part[peaks])
                gap = part[1] - part[0]
                near = values[peaks] + 2 * np.abs(slopes) * gap >= 0
                for j, s in zip(peaks[near], slopes[near], strict=True):
                    found.append((int(j) if s > 0 else int(j) - 1, True))
            for i, turning in sorted(found):
                a, b = float(part[i]), float(part[i + 1])
                if turning:
                    if not sign * slope(a) > 0 >= sign * slope(b):
                        continue
                    peak = _bisect(lambda t: -slope(t), a, b)
                    if value(peak) < 0:
                        continue
                    b = peak
                return _bisect(value, a, b)
            previous = part[-2:]
        return None


class _Free(metaclass=ClosedForms):
    """The lumped bar off the wall from the exact contact's state at its end: free-free
    modes (k_w = 0, one rigid), u_0(s) = sum_j phi_j0 (q_j cos(w_j s) + q_j' sin(w_j s)/w_j)
    (+ phi_00 (q_0 + q_0' s) for the rigid one), s the time since the end."""

    def __init__(
        self,
        stiffness: float,
        mass: float,
        lumps: int,
        wall_stiffness: float,
        speed: float,
        end: float,
    ) -> None:
        omegas, modes, masses = _chain_modes(stiffness, mass, lumps, wall_stiffness)
        amplitudes = (masses @ modes) * -speed
        position = modes @ (amplitudes * np.sin(omegas * end) / omegas)
        velocity = modes @ (amplitudes * np.cos(omegas * end))
        free, free_modes, _ = _chain_modes(stiffness, mass, lumps, 0.0)
        self.omegas = free
        # the free-free chain's one rigid mode is its lowest (eigh sorts ascending); its
        # computed rate is round-off, sqrt(eps) x the fastest (1.2e-3 rad/s at 50 lumps),
        # which a threshold relative to the fastest would take for a vibration
        rigid = np.arange(free.size) == 0
        rate = np.where(rigid, 1.0, free)
        q, dq = free_modes.T @ (masses * position), free_modes.T @ (masses * velocity)
        lead = free_modes[0]
        self.cosines = np.where(rigid, 0.0, lead * q)
        self.sines = np.where(rigid, 0.0, lead * dq / rate)
        self.rates = rate
        self.offset = float(np.sum(np.where(rigid, lead * q, 0.0)))
        self.drift = float(np.sum(np.where(rigid, lead * dq, 0.0)))

    def lead_at(self, times: np.ndarray) -> np.ndarray:
        angles = np.outer(times, self.rates)
        waves = np.cos(angles) @ self.cosines + np.sin(angles) @ self.sines
        return waves + self.offset + self.drift * times

    def slope_at(self, times: np.ndarray) -> np.ndarray:
        angles = np.outer(times, self.rates)
        waves = np.cos(angles) @ (self.sines * self.rates) - np.sin(angles) @ (
            self.cosines * self.rates
        )
        return waves + self.drift

    def latest_return(self) -> float:
        """The time (s) after the end past which the leading node cannot be back at the
        wall: u_0(s) >= offset + drift s - A, A = sum_j (|q_j| + |q_j'|/w_j) |phi_j0| the
        vibration's largest reach, and the rigid drift (the exit speed, > 0) carries the
        bar away, so u_0 < 0 needs s < (A - offset)/drift (0 if that is negative; infinite
        for a bar that does not leave)."""
        reach = float(np.sum(np.abs(self.cosines)) + np.sum(np.abs(self.sines)))
        if self.drift <= 0:
            return math.inf
        return max(0.0, (reach - self.offset) / self.drift)

    first_zero = _Contact.first_zero


def lumped_impact_lead(
    stiffness: float,
    mass: float,
    lumps: int,
    wall_stiffness: float,
    speed: float,
    times: np.ndarray,
    rk4_step: float | None = None,
) -> np.ndarray:
    """u_0(t) (m) at ``times`` (s): the leading node's position while the bar stays on the
    wall's spring (the linear contact of :func:`lumped_impact_end`, which it follows to
    the contact's end; ``rk4_step`` as there)."""
    contact = _Contact(stiffness, mass, lumps, wall_stiffness, speed, rk4_step)
    return contact.lead_at(np.asarray(times, dtype=float))


def lumped_impact_end(
    stiffness: float,
    mass: float,
    lumps: int,
    wall_stiffness: float,
    speed: float,
    rk4_step: float | None = None,
) -> tuple[float, float, float, float]:
    """(contact time (s), speed after it (m/s), the leading node's velocity u_0' (m/s) and
    acceleration u_0'' (m/s^2) at the contact's end) of the free-free lumped bar striking a
    wall at ``speed`` (m/s), the wall a one-sided linear spring k_w on the leading node.

    In contact the bar is linear, M u'' = -K u (``free_free_lumped_matrices``), from u = 0
    and u' = -v (every node): by its modes phi_j (phi^T M phi = 1, frequencies w_j),
    u(t) = sum_j phi_j (phi_j^T M u'(0)) sin(w_j t)/w_j. Contact ends at the first t > 0
    where the leading node's penetration -u_0 returns to zero (the wall spring's force
    with it), however brief the node's excursion off the wall: found on a grid of 40
    points a period of the fastest mode, turning points near zero refined, and bisected
    to the last bit (:meth:`_Contact.first_zero`). The speed after it is the centre of
    mass's, (sum m_i u_i')/M, which no force changes once the bar has left the wall. The
    leading node's u_0' and u_0'' there are the wall force's slope and curvature at its
    end over -k_w (the kink a time-stepper steps across).

    ``rk4_step`` h (s): the solution RK4 computes at that step while the bar is in
    contact (linear there), on the step grid and between it. On x'' = -w^2 x RK4
    multiplies z = x' + i w x by R(i w h) = 1 + z + z^2/2 + z^3/6 + z^4/24 (z = i w h) a
    step, so each mode runs at arg R/h = w (1 - (w h)^4/120 + ...) and decays at
    -ln|R|/h = w (w h)^5/144 + ... (1/s): u_j = a_j e^(-l_j t) sin(w_j' t)/w_j,
    u_j' = a_j e^(-l_j t) cos(w_j' t). Its contact time and exit speed less the exact
    ones are RK4's error on the smooth part of the contact (the step across its end,
    where the wall's force has a kink, is not in it).
    """
    contact = _Contact(stiffness, mass, lumps, wall_stiffness, speed, rk4_step)
    phases, decays = contact.phases, contact.decays
    lead_shape, participation, amplitudes = contact.lead, contact.participation, contact.amplitudes
    # the continuum's 2L/c is 2 N/sqrt(k/m); look up to three times that
    horizon = 6.0 * lumps / math.sqrt(stiffness / mass)
    end = contact.first_zero(0.0, horizon, rising=True)
    if end is None:
        raise ValueError("the bar does not leave the wall within three times 2L/c")
    fading = amplitudes * np.exp(-decays * end)
    velocities = fading * np.cos(phases * end)  # by mode
    total_mass = mass * lumps  # N - 1 interior nodes of m, two ends of m/2
    return (
        float(end),
        float(participation @ velocities / total_mass),
        float(lead_shape @ velocities),
        -float(lead_shape @ (fading * phases * np.sin(phases * end))),
    )


def lumped_impact_return(
    stiffness: float,
    mass: float,
    lumps: int,
    wall_stiffness: float,
    speed: float,
    within: float,
    end: float | None = None,
) -> float | None:
    """The time (s) after the contact's end (:func:`lumped_impact_end`) at which the
    leading node, the bar off the wall (free-free, from the contact's state at its end),
    is back at the wall, if that is within ``within`` (s); else None: the bar strikes
    again (the lumped bar chatters on the wall, and its contact time is not one number).
    ``end``: the contact's end if known (s), else found again.

    The search stops at :meth:`_Free.latest_return`, past which the free bar's drift has
    carried it out of its vibration's reach (5.6 % of 2L/c after the end at most, at
    N = 25, kappa = 0.25, over N = 25..400 by 15 and nine kappa from 0.25 to 1.25): a
    ``within`` of any length costs no more than that."""
    if end is None:
        end, _, _, _ = lumped_impact_end(stiffness, mass, lumps, wall_stiffness, speed)
    free = _Free(stiffness, mass, lumps, wall_stiffness, speed, end)
    stop = min(within, free.latest_return())
    if stop <= 1e-9 * end:
        return None
    return free.first_zero(1e-9 * end, stop, rising=False)


def lumped_impact_latest_return(
    stiffness: float, mass: float, lumps: int, wall_stiffness: float, speed: float, end: float
) -> float:
    """The time (s) after the contact's end past which the free bar cannot be back at the
    wall (:meth:`_Free.latest_return`): offset + drift s minus the vibration's largest
    reach is positive from then on."""
    return _Free(stiffness, mass, lumps, wall_stiffness, speed, end).latest_return()


def continuum_contact_time(length: float, speed: float) -> float:
    """t = 2 L/c (s): the contact of a continuous free bar with a rigid wall it strikes
    end-on (8.3): the compression wave reaches the free end at L/c and the relief wave
    returns to the wall at 2 L/c, when the bar, at rest in compression no more, leaves at
    its striking speed."""
    return 2.0 * length / speed
