<!-- Theory of models: five simple pendulums side by side, each a scaled copy of the first.
     Housner & Hudson 1.7-1.8 (the period group T sqrt(g/L)) and 7.10. Canonical values:
     the prototype L = 1 m, m = 1 kg, g = 9.81 m/s^2; the copies scale its length by 1/4,
     its gravity by 4, its mass by 10, and all three at once (the "model"). One model
     file holds one gravity: the world's is the largest copy's, 4 g = 39.24 m/s^2, and each
     copy's body feels the fraction g_k/g_max of it through MuJoCo's gravcomp (a passive
     force -gravcomp m g at its centre of mass, evaluated at every RK4 stage): gravcomp
     0.75 gives 9.81 m/s^2. Bobs are point masses: an inertia floor of 1e-12 m L^2 about
     the bob (at least 1e-14 kg m^2), the same for every copy, which lengthens each period
     by 5e-13. Pivots 1.2 x the longest length apart; geoms are visual only and carry no
     mass. See models/similarity/README.md. -->
<mujoco model="pendulum_similarity">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.005" integrator="RK4" gravity="0 0 -39.24"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="2.4 -6 4" dir="0 1 -0.6"/>
    <geom name="support" type="box" size="2.6 0.03 0.02" pos="2.4 0 0.03" material="support"
          contype="0" conaffinity="0"/>
    <body name="prototype_pendulum" pos="0 0 0" gravcomp="0.75">
      <joint name="prototype_pivot" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -1" mass="1" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="prototype_rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.008"
            material="rod" contype="0" conaffinity="0" mass="0"/>
      <geom name="prototype_bob" type="sphere" pos="0 0 -1" size="0.0439" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="prototype_bob" pos="0 0 -1"/>
    </body>
    <body name="length_pendulum" pos="1.2 0 0" gravcomp="0.75">
      <joint name="length_pivot" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -0.25" mass="1" diaginertia="6.25e-14 6.25e-14 6.25e-14"/>
      <geom name="length_rod" type="capsule" fromto="0 0 0 0 0 -0.25" size="0.008"
            material="rod" contype="0" conaffinity="0" mass="0"/>
      <geom name="length_bob" type="sphere" pos="0 0 -0.25" size="0.0439" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="length_bob" pos="0 0 -0.25"/>
    </body>
    <body name="gravity_pendulum" pos="2.4 0 0" gravcomp="0">
      <joint name="gravity_pivot" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -1" mass="1" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="gravity_rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.008"
            material="rod" contype="0" conaffinity="0" mass="0"/>
      <geom name="gravity_bob" type="sphere" pos="0 0 -1" size="0.0439" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="gravity_bob" pos="0 0 -1"/>
    </body>
    <body name="mass_pendulum" pos="3.6 0 0" gravcomp="0.75">
      <joint name="mass_pivot" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -1" mass="10" diaginertia="1e-11 1e-11 1e-11"/>
      <geom name="mass_rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.008"
            material="rod" contype="0" conaffinity="0" mass="0"/>
      <geom name="mass_bob" type="sphere" pos="0 0 -1" size="0.06" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="mass_bob" pos="0 0 -1"/>
    </body>
    <body name="model_pendulum" pos="4.8 0 0" gravcomp="0">
      <joint name="model_pivot" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -0.25" mass="10" diaginertia="6.25e-13 6.25e-13 6.25e-13"/>
      <geom name="model_rod" type="capsule" fromto="0 0 0 0 0 -0.25" size="0.008"
            material="rod" contype="0" conaffinity="0" mass="0"/>
      <geom name="model_bob" type="sphere" pos="0 0 -0.25" size="0.06" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="model_bob" pos="0 0 -0.25"/>
    </body>
  </worldbody>
  <sensor>
    <jointpos name="prototype_theta" joint="prototype_pivot"/>
    <jointvel name="prototype_theta_rate" joint="prototype_pivot"/>
    <jointpos name="length_theta" joint="length_pivot"/>
    <jointvel name="length_theta_rate" joint="length_pivot"/>
    <jointpos name="gravity_theta" joint="gravity_pivot"/>
    <jointvel name="gravity_theta_rate" joint="gravity_pivot"/>
    <jointpos name="mass_theta" joint="mass_pivot"/>
    <jointvel name="mass_theta_rate" joint="mass_pivot"/>
    <jointpos name="model_theta" joint="model_pivot"/>
    <jointvel name="model_theta_rate" joint="model_pivot"/>
  </sensor>
</mujoco>
