<!-- Spherical pendulum: a point mass on a massless rod on a ball joint at the origin.
     Conical motion at cone angle alpha, Omega = sqrt(g/(L cos alpha)). Canonical values
     L = 1 m, m = 1 kg. The inertia floor, 1e-8 m L^2 (the lab keeps it relative to m L^2,
     which keeps the ball joint's mass matrix well conditioned), makes the bob a point mass. -->
<mujoco model="spherical_pendulum">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -3 3" dir="0 1 -1"/>
    <geom name="support" type="box" size="0.05 0.05 0.02" pos="0 0 0.03" material="support"
          contype="0" conaffinity="0"/>
    <body name="pendulum">
      <joint name="pivot" type="ball"/>
      <inertial pos="0 0 -1" mass="1" diaginertia="1e-8 1e-8 1e-8"/>
      <geom name="rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.008" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="bob" type="sphere" pos="0 0 -1" size="0.05" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="bob" pos="0 0 -1"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="bob_pos" objtype="site" objname="bob"/>
    <framelinvel name="bob_vel" objtype="site" objname="bob"/>
  </sensor>
</mujoco>
