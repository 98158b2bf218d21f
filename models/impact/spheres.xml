<!-- Direct central impact of two spheres of unequal mass. Housner & Hudson 4.4.
     Gravity is off: the spheres move along x (free joints; a frictionless contact,
     condim="1", exerts no moment on a sphere, so they do not spin).
     Contact parameters, set by the lab on BOTH geoms through MjSpec: solref="-k -b"
     (direct form), k = (pi / t_c)^2 per unit mass, b = 2 zeta sqrt(k); canonical e = 0.7,
     t_c = 0.01 s: k = 98696.044, b = 76.7898. MuJoCo's contact acts on the relative normal
     motion per unit effective mass, so its restitution does not depend on the masses.
     solimp="0.99 0.99 ...": constant impedance (a linear spring-dashpot). Radii 5 cm;
     masses 1 kg and 3 kg (set by the lab through the spec). -->
<mujoco model="two_spheres">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <default>
    <geom condim="1" solref="-98696.044 -76.7898" solimp="0.99 0.99 0.001 0.5 2"/>
  </default>
  <worldbody>
    <light name="key" pos="0 -2 2" dir="0 1 -1"/>
    <body name="sphere1" pos="-0.2 0 0.5">
      <freejoint name="sphere1"/>
      <geom name="sphere1" type="sphere" size="0.05" mass="1" material="ball"/>
      <site name="sphere1" pos="0 0 0"/>
    </body>
    <body name="sphere2" pos="0.0 0 0.5">
      <freejoint name="sphere2"/>
      <geom name="sphere2" type="sphere" size="0.05" mass="3" material="body_secondary"/>
      <site name="sphere2" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framelinvel name="sphere1_vel" objtype="body" objname="sphere1"/>
    <framelinvel name="sphere2_vel" objtype="body" objname="sphere2"/>
  </sensor>
</mujoco>
