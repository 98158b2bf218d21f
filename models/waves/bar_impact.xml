<!-- A lumped elastic bar striking a rigid wall end-on: Housner & Hudson 8.3.
     Canonical bar: steel, E = 2.0e11 Pa, rho = 7800 kg/m^3 (c = 5064 m/s), L = 1 m,
     A = 1e-4 m^2, N = 100 segments, striking at 1 m/s. This file holds the wall (x <= 0)
     only: the lab (labs/waves/bar_impact.py) adds, through mujoco.MjSpec, the N + 1 nodes
     at x_i = i L/N (bodies node_0 .. node_N on slide joints u_i along x; the interior
     nodes carry rho A L/N, the two ends half of it) and the N springs between neighbours
     (fixed tendons spring_i, length u_i - u_(i-1), stiffness E A N/L). The wall's
     contact is a one-sided linear spring on node_0, k_w max(0, -u_0), added by the lab as
     the fixed tendon wall_spring on u_0 with a dead-band spring, slack for u_0 >= 0
     (models/waves/README.md says why not MuJoCo's contact). -->
<mujoco model="bar_impact">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="1e-6" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0.5 -2 1.5" dir="0 0.8 -0.6"/>
    <geom name="wall" type="box" size="0.01 0.06 0.06" pos="-0.01 0 0" material="support"
          contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
