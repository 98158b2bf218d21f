<!-- Torque-free rigid body: a body on a ball joint at its centre of mass, no gravity, so
     no moment acts and the motion is Euler's free motion (Housner & Hudson 7.12).
     A ball joint at the centre of mass is exactly a free body whose centre does not move
     (the linear motion decouples); it keeps the state to a quaternion and w in the body
     frame. Canonical values: principal moments 1.0, 1.5, 2.0 e-3 kg m^2 (mass 1 kg), set
     by the labs through MjSpec (explicit inertial; the geom is only for the view: an
     ellipsoid whose semi-axes the lab sizes to the uniform ellipsoid with these moments).
     Sensors: the body-frame angular velocity (gyro), the world-frame one (frameangvel)
     and the body axes in space (framexaxis/yaxis/zaxis of the site at the centre). -->
<mujoco model="torque_free_body">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -1 1.5" dir="0 1 -1"/>
    <body name="body">
      <joint name="ball" type="ball"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.001 0.0015 0.002"/>
      <geom name="shape" type="ellipsoid" size="0.06 0.05 0.03" material="body"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="axis_marker" type="capsule" fromto="0 0 0 0 0 0.08" size="0.004"
            material="marker" contype="0" conaffinity="0" mass="0"/>
      <site name="center" pos="0 0 0"/>
      <site name="axis_tip" pos="0 0 0.08"/>
    </body>
  </worldbody>
  <sensor>
    <gyro name="omega_body" site="center"/>
    <frameangvel name="omega_world" objtype="site" objname="center"/>
    <framexaxis name="axis1" objtype="site" objname="center"/>
    <frameyaxis name="axis2" objtype="site" objname="center"/>
    <framezaxis name="axis3" objtype="site" objname="center"/>
  </sensor>
</mujoco>
