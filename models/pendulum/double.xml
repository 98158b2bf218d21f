<!-- Double pendulum: two point masses on massless rods, hinges about y.
     Housner & Hudson 9.4 (two degrees of freedom). Canonical values l1 = l2 = 1 m,
     m1 = m2 = 1 kg. Joint "elbow" measures the lower rod's angle relative to the upper. -->
<mujoco model="double_pendulum">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -4 3" dir="0 1 -0.8"/>
    <geom name="support" type="box" size="0.05 0.05 0.02" pos="0 0 0.03" material="support"
          contype="0" conaffinity="0"/>
    <body name="upper">
      <joint name="shoulder" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -1" mass="1" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="upper_rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.008" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="upper_bob" type="sphere" pos="0 0 -1" size="0.05" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="upper_bob" pos="0 0 -1"/>
      <body name="lower" pos="0 0 -1">
        <joint name="elbow" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 -1" mass="1" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="lower_rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.008" material="rod"
              contype="0" conaffinity="0" mass="0"/>
        <geom name="lower_bob" type="sphere" pos="0 0 -1" size="0.05" material="bob_secondary"
              contype="0" conaffinity="0" mass="0"/>
        <site name="lower_bob" pos="0 0 -1"/>
      </body>
    </body>
  </worldbody>
  <sensor>
    <framepos name="upper_pos" objtype="site" objname="upper_bob"/>
    <framelinvel name="upper_vel" objtype="site" objname="upper_bob"/>
    <framepos name="lower_pos" objtype="site" objname="lower_bob"/>
    <framelinvel name="lower_vel" objtype="site" objname="lower_bob"/>
  </sensor>
</mujoco>
