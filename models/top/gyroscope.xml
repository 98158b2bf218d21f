<!-- Gyroscope with an axle on a pivot (Housner & Hudson 7.13): a uniform disk (the wheel)
     at distance l along an axle whose end sits in a ball joint. At qpos = identity the axle
     points up (body z); the lab tilts it to the requested elevation (0 = horizontal).
     Canonical values: wheel m = 0.5 kg, radius 0.05 m, thickness 0.01 m, l = 0.1 m;
     MuJoCo's compiler computes the wheel's inertia from the cylinder geom (the axle, stub
     and marker have no mass), the prediction uses the solid-cylinder formulas (7.4). -->
<mujoco model="gyroscope">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.002" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -1 1.5" dir="0 1 -1"/>
    <geom name="post" type="cylinder" fromto="0 0 -0.25 0 0 -0.01" size="0.008"
          material="support" contype="0" conaffinity="0"/>
    <body name="gyro">
      <joint name="pivot" type="ball"/>
      <geom name="axle" type="capsule" fromto="0 0 0 0 0 0.13" size="0.003" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="wheel" type="cylinder" pos="0 0 0.1" size="0.05 0.005" mass="0.5"
            material="body" contype="0" conaffinity="0"/>
      <geom name="spin_marker" type="box" pos="0.035 0 0.1056" size="0.012 0.004 0.0006"
            material="marker" contype="0" conaffinity="0" mass="0"/>
      <site name="pivot" pos="0 0 0"/>
      <site name="axle_end" pos="0 0 0.13"/>
    </body>
  </worldbody>
  <sensor>
    <gyro name="omega_body" site="pivot"/>
    <frameangvel name="omega_world" objtype="site" objname="pivot"/>
    <framexaxis name="axis1" objtype="site" objname="pivot"/>
    <frameyaxis name="axis2" objtype="site" objname="pivot"/>
    <framezaxis name="axis3" objtype="site" objname="pivot"/>
  </sensor>
</mujoco>
