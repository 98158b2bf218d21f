<!-- Simple pendulum: a point mass on a massless rod, hinged at the origin.
     Housner & Hudson 7.10 and the large-amplitude period; canonical values L = 1 m,
     m = 1 kg, g = 9.81 m/s^2. The bob's inertia is a 1e-12 kg m^2 floor (a point mass);
     it shifts the period by about 1e-12 relative, far below any tolerance tested. -->
<mujoco model="simple_pendulum">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -3 3" dir="0 1 -1"/>
    <geom name="support" type="box" size="0.05 0.05 0.02" pos="0 0 0.03" material="support"
          contype="0" conaffinity="0"/>
    <body name="pendulum">
      <joint name="pivot" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -1" mass="1" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.008" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="bob" type="sphere" pos="0 0 -1" size="0.05" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="bob" pos="0 0 -1"/>
    </body>
  </worldbody>
  <sensor>
    <jointpos name="theta" joint="pivot"/>
    <jointvel name="theta_rate" joint="pivot"/>
    <framepos name="bob_pos" objtype="site" objname="bob"/>
  </sensor>
</mujoco>
