"""Vibrating systems with one degree of freedom (Housner & Hudson, chapter 5).

Free vibration and its damping regimes (5.4-5.5), forced vibration and resonance (5.6),
vibration isolation (5.7), the seismometer and the accelerometer (5.8), and the step,
impulse and rectangular-pulse responses with the shock spectrum (5.9). The models are a
slide joint whose own stiffness and damping are the spring and the dashpot, driven by a
motor actuator (a force) or through a heavy base (a prescribed base motion); each model
file says which MuJoCo feature stands for which textbook element.

How the tolerances are derived (RK4 at h = T/100 unless said otherwise; the labs whose
error is RK4's alone then take the step at which their convergence quantity's estimate
meets the 1e-6 accuracy target, common.accuracy_step: T/61 for free_vibration at its
defaults; forced_vibration's held force (order 2, 1.6e-4 at T/100: 1e-6 would cost 13x
the steps) and the pulses, whose ends sit on steps, keep T/100 or their pulse's grid):

* RK4 on the linear system s' = A s advances by T4(hA) = 1 + hA + ... + (hA)^4/24 exactly,
  so its oscillation has the exact rate lambda_h = ln(T4(h lambda))/h instead of lambda:
  :func:`rk4_effective` gives the effective natural frequency and damping ratio, and
  frequencies and decrements measured from the simulation differ from the textbook's by
  that much (relative error about (w_n h)^4/120).
* The error over time is, to leading order, e(t) = -(t h^4/120) A^5 e^{tA} s0
  (T4(hA)^k = e^{khA}(1 - k (hA)^5/120 + ...)): :func:`rk4_response_error`.
* Prescribed forces are controls, held constant over each step (zero-order hold); the
  labs sample the force at each step's midpoint. The staircase's component at the
  forcing frequency is then F0 sinc(Omega h/2) sin(Omega t): the same phase, an
  amplitude short by (Omega h)^2/24. That is second order in h, and it is why the
  forced-vibration study converges at order 2. The staircase's harmonics, sampled at
  the steps, alias onto Omega as well; :func:`hold_error_forced` gives the whole effect
  exactly (from the exact discretization of the held system). Under a held input RK4
  adds its own O(h^4): :func:`rk4_forced_error`. forced_vibration's tolerances take both
  at once and exactly (RK4 under a held input is a linear map:
  forced_vibration.rk4_held_error) with the transient's actual part in the fitted window
  (forced_vibration.transient_left); the runs meet that model to 3e-12. A rectangular
  pulse whose ends fall on steps is held exactly (no error). The base-excited labs cancel
  the sinc factor, because the base and the mass respond to the same staircase and the
  ratio of the two motions is measured; what is left is O((Omega h)^4)
  (:func:`hold_error_base`), so they converge at RK4's order 4. Their tolerances take
  RK4's map of base and mass under the held force solved exactly
  (:func:`held_base_ratio`): at light damping the leading part is nearly real and the
  phase error is the next order's.
* Measurements: crossings and peaks on cubic Hermite interpolants of the samples and
  their derivatives, interpolation error at most h^4 max|x''''|/384; sinusoid fits
  against the samples' times, the engine's clock t_0 + k h (labs/engine/simulate.py), not
  MuJoCo's accumulated ``data.time``: after 1.2e5 steps to t = 584 s that sum was 1.2e-9 s
  off k h, a fitted phase at 13 rad/s 4e-8 rad off, ten times a phase tolerance.
* SAFETY (labs/engine/tolerance.py) over these estimates covers the next order in h.

The integrator matters for damping. Measured from the one-step map of the simulated
states at h = T/100 (tests/test_vibration.py): RK4 changes zeta = 0.05 by -3.8e-7
relative, exactly as ln T4(h lambda)/h predicts; Euler, implicit and implicitfast (one
map here) by -1.7e-3 (-9.4e-3 at zeta = 0.3), first order in h; `discrete` by +62 %
(+9.3 % at 0.3): it adds about w_n h / 2 to zeta whatever zeta is, the numerical damping
of a backward-Euler step, so it halves with h (FIDELITY.md said "doubles").
"""

#: the order `dynlab list` and the report give the family's systems in (the book's);
#: discovery still finds a module not named here, after these
SYSTEMS = (
    "free_vibration",
    "damping_regimes",
    "forced_vibration",
    "vibration_isolation",
    "seismometer",
    "accelerometer",
    "step_response",
    "rectangular_pulse",
    "impulse_response",
)
