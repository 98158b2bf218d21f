<!-- Bead on a spinning hoop. Housner & Hudson 9.1-9.3 (Lagrange's equations: a bead on a
     circular wire turning about its vertical diameter). Canonical values: hoop radius
     R = 0.2 m, bead m = 0.01 kg (a point: inertia floor 1e-12 kg m^2), g = 9.81 m/s^2, so
     the critical spin sqrt(g/R) is 7.0 rad/s.
     The hoop spins on the hinge "spin" (vertical, z). The textbook's hoop is driven at a
     constant rate; here the spin joint carries an armature of 1e9 m R^2 (set by the lab
     through MjSpec), so the bead's reaction changes the spin by at most
     m R^2 / armature = 1e-9 relative (FIDELITY, "Rotating bases": a mocap hoop would carry
     no velocity into the dynamics). The bead's hinge "bead" is the hoop's diameter
     perpendicular to the hoop's plane (y): the bead sits at distance R from the centre,
     so theta is its angle from the bottom. The visible ring (capsule segments) is added
     by the lab in MjSpec, because its size follows R. -->
<mujoco model="spinning_hoop">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -1.5 1.5" dir="0 1 -1"/>
    <geom name="axle" type="capsule" fromto="0 0 -0.3 0 0 0.3" size="0.004" material="support"
          contype="0" conaffinity="0"/>
    <body name="hoop">
      <joint name="spin" type="hinge" axis="0 0 1" armature="4e5"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-3 1e-3 2e-3"/>
      <body name="bead_arm">
        <joint name="bead" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 -0.2" mass="0.01" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="bead" type="sphere" pos="0 0 -0.2" size="0.012" material="bob"
              contype="0" conaffinity="0" mass="0"/>
        <site name="bead" pos="0 0 -0.2"/>
      </body>
    </body>
  </worldbody>
  <sensor>
    <jointpos name="theta" joint="bead"/>
    <jointvel name="theta_rate" joint="bead"/>
    <jointvel name="spin_rate" joint="spin"/>
    <!-- theta'' = (angular acceleration of the bead) . (hoop's y axis): the bead's angular
         velocity is w z + theta' y_hoop, whose derivative along y_hoop is theta'' -->
    <frameangacc name="bead_angacc" objtype="body" objname="bead_arm"/>
    <frameyaxis name="hoop_yaxis" objtype="body" objname="hoop"/>
    <framepos name="bead_pos" objtype="site" objname="bead"/>
  </sensor>
</mujoco>
