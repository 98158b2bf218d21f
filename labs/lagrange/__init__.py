"""Chapter 9 as labs: Lagrange's equations, principal modes, small oscillations, Hamilton.

Housner & Hudson 9.1-9.16: the bead on a spinning hoop (equilibria and their bifurcation,
small oscillations), coupled pendulums (two principal modes and their beats), a chain of
three masses and springs (K phi = w^2 M phi against the simulated spectrum, orthogonality,
MuJoCo's own mass matrix), the undamped vibration absorber, and the pendulum's phase
portrait in Hamilton's variables with Liouville's conserved area.

Every model here is integrated with RK4. Tolerances follow labs/pendulum/: for an
oscillator of angular frequency w the RK4 step has the relative frequency error
(w h)^4 / 120 and loses (w h)^6 / 72 of the energy a step; the safety factor SAFETY = 5
(labs/engine/tolerance.py) covers the measurement and the higher harmonics. Two facts of
RK4 on a *linear* system
x' = A x make some tolerances tighter than that: its step is the polynomial R(hA), so it
keeps every eigenvector of A (the simulated mode shapes of the chain are exact, only the
frequencies move), and a start on an invariant subspace (the absorber's steady motion)
stays on it.
"""

#: the order `dynlab list` and the report give the family's systems in (the book's);
#: discovery still finds a module not named here, after these
SYSTEMS = (
    "spinning_hoop",
    "coupled_pendulums",
    "spring_chain",
    "vibration_absorber",
    "phase_portrait",
)
