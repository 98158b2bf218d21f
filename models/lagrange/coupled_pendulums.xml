<!-- Two equal pendulums joined by a spring. Housner & Hudson 9.4-9.5 (two degrees of
     freedom, principal modes, beats). Canonical values: L = 1 m, point bobs m = 1 kg,
     pivots d = 0.5 m apart, spring k = 2 N/m fixed a = 0.5 m below the pivots, g = 9.81.
     The spring is MuJoCo's spatial tendon "spring" between the sites on the two rods; its
     rest length is its length at qpos0 (d), so it is idle when both hang straight. Rods
     and spring are massless; bob inertia is a 1e-12 kg m^2 floor. -->
<mujoco model="coupled_pendulums">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -4 3" dir="0 1 -0.8"/>
    <geom name="support" type="box" size="0.4 0.03 0.02" pos="0 0 0.03" material="support"
          contype="0" conaffinity="0"/>
    <body name="left" pos="-0.25 0 0">
      <joint name="left_pivot" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -1" mass="1" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="left_rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.008" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="left_bob" type="sphere" pos="0 0 -1" size="0.05" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="left_spring" pos="0 0 -0.5"/>
      <site name="left_bob" pos="0 0 -1"/>
    </body>
    <body name="right" pos="0.25 0 0">
      <joint name="right_pivot" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -1" mass="1" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="right_rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.008" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="right_bob" type="sphere" pos="0 0 -1" size="0.05" material="bob_secondary"
            contype="0" conaffinity="0" mass="0"/>
      <site name="right_spring" pos="0 0 -0.5"/>
      <site name="right_bob" pos="0 0 -1"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="spring" stiffness="2" width="0.006" material="marker">
      <site site="left_spring"/>
      <site site="right_spring"/>
    </spatial>
  </tendon>
  <sensor>
    <jointpos name="theta_left" joint="left_pivot"/>
    <jointvel name="rate_left" joint="left_pivot"/>
    <jointpos name="theta_right" joint="right_pivot"/>
    <jointvel name="rate_right" joint="right_pivot"/>
    <tendonpos name="spring_length" tendon="spring"/>
  </sensor>
</mujoco>
