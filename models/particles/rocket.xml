<!-- The rocket: two rockets side by side on vertical slides, one free of gravity and one
     under g. Housner & Hudson 4.7-4.8. Canonical values: exhaust speed u = 2000 m/s, burn
     rate mu = 10 kg/s, launch mass m0 = 1000 kg, mass ratio m0/m1 = 4 (burnout at
     t_b = 75 s), g = 9.81 m/s^2 (liftoff thrust over weight u mu/(m0 g) = 2.04). The
     model has no gravity: the lab's mjcb_passive callback adds the thrust and, on
     `rocket` only, the weight, at every RK4 stage (labs/particles/rocket.py). A compiled
     MuJoCo body's mass is a constant (the lab sets it to m0 through MjSpec); the
     callback applies the variable-mass equation's force m0 (u mu/m(t)), i.e. the body
     accelerates as the rocket of mass m(t) = m0 - mu t does. The hulls are drawn only;
     the 1 kg m^2 inertia is a placeholder that slide joints never see. -->
<mujoco model="rocket">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="1" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -5 5" dir="0 1 -1" directional="true"/>
    <geom name="pad" type="box" size="40 20 0.5" pos="25 0 -0.5" material="support"
          contype="0" conaffinity="0"/>
    <body name="free_rocket" pos="0 0 0">
      <joint name="free_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1000" diaginertia="1 1 1"/>
      <geom name="free_hull" type="capsule" size="2 6" pos="0 0 8" material="body"
            contype="0" conaffinity="0" mass="0"/>
      <site name="free_rocket" pos="0 0 0"/>
    </body>
    <body name="rocket" pos="50 0 0">
      <joint name="z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1000" diaginertia="1 1 1"/>
      <geom name="hull" type="capsule" size="2 6" pos="0 0 8" material="ball"
            contype="0" conaffinity="0" mass="0"/>
      <site name="rocket" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="free_position" objtype="site" objname="free_rocket"/>
    <framelinvel name="free_velocity" objtype="site" objname="free_rocket"/>
    <framepos name="position" objtype="site" objname="rocket"/>
    <framelinvel name="velocity" objtype="site" objname="rocket"/>
  </sensor>
</mujoco>
