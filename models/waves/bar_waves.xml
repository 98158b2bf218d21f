<!-- Longitudinal waves in an elastic bar, lumped: Housner & Hudson 8.1-8.2.
     Canonical bar: steel, E = 2.0e11 Pa, rho = 7800 kg/m^3 (c = sqrt(E/rho) = 5064 m/s),
     length L = 1 m, cross-section A = 1e-4 m^2 (it cancels: mass and stiffness both scale
     with it), clamped at x = 0 (the wall) and free at x = L, lumped into N = 200 segments.
     This file holds the clamp only: the lab (labs/waves/bar_waves.py) adds, through
     mujoco.MjSpec, the N nodes at x_i = i L/N (bodies node_1 .. node_N, each with a slide
     joint u_i along x; node i carries the segment mass m = rho A L/N, the free end's node
     m/2), the clamp's spring (node_1's joint stiffness k = E A N/L) and the N - 1 springs
     between neighbours (fixed tendons spring_i, length u_i - u_(i-1), stiffness k), and
     the sensors and sites it reads (models/waves/README.md). -->
<mujoco model="bar_waves">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="1e-6" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0.5 -2 1.5" dir="0 0.8 -0.6"/>
    <geom name="clamp" type="box" size="0.01 0.06 0.06" pos="-0.01 0 0" material="support"
          contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
