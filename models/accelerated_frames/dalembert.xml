<!-- D'Alembert: a simple pendulum hung in a car that accelerates at a constant rate a.
     Housner & Hudson 7.17. The car is a body of 1e12 kg on a slide joint along x, pushed by
     the constant force (M + m) a that the lab adds through MuJoCo's mjcb_passive callback
     (labs/accelerated_frames/dalembert.py): the bob's reaction changes the car's
     acceleration by at most m/M = 1e-12 of g. Canonical values: L = 1 m, m = 1 kg,
     g = 9.81 m/s^2, a = 3 m/s^2. The bob is a point mass (1e-12 kg m^2 floor). Geoms are
     visual only and carry no mass. See models/accelerated_frames/README.md. -->
<mujoco model="dalembert">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.004" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="sun" pos="0 -4 4" dir="0 0.7 -0.7" directional="true"/>
    <body name="car">
      <joint name="car" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="1e12" diaginertia="1 1 1"/>
      <geom name="car_body" type="box" size="0.8 0.4 0.1" pos="0 0 -1.3" material="body"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="mast" type="box" size="0.02 0.02 0.7" pos="-0.7 0 -0.5" material="support"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="beam" type="box" size="0.37 0.02 0.02" pos="-0.35 0 0.2" material="support"
            contype="0" conaffinity="0" mass="0"/>
      <site name="pivot" pos="0 0 0"/>
      <body name="pendulum">
        <joint name="swing" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 -1" mass="1" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="string" type="capsule" fromto="0 0 0 0 0 -1" size="0.008" material="rod"
              contype="0" conaffinity="0" mass="0"/>
        <geom name="bob" type="sphere" pos="0 0 -1" size="0.05" material="bob"
              contype="0" conaffinity="0" mass="0"/>
        <site name="bob" pos="0 0 -1"/>
      </body>
    </body>
  </worldbody>
  <sensor>
    <jointpos name="theta" joint="swing"/>
    <jointvel name="theta_rate" joint="swing"/>
    <jointvel name="car_speed" joint="car"/>
    <framelinacc name="specific_force" objtype="site" objname="pivot"/>
  </sensor>
</mujoco>
