<!-- Hard-sphere scattering: a particle of radius R1 bounces off a fixed sphere of radius R2
     at the origin. Housner & Hudson 4.5. Three slide joints x, y, z (a free point mass:
     MuJoCo's approximate inverse mass of the contact, from the body's inverse weight,
     is then its exact 1/m and the contact acts with the stiffness asked for); the motion
     stays in the x-z plane (offset b along z; the view's camera looks across that
     plane), since the contact pushes along the line of centres.
     The contact is frictionless (condim 1) and undamped: solref = (-k, 0), k = (pi/t_c)^2
     per unit mass, with a constant impedance (solimp 0.99 0.99), on BOTH geoms (MuJoCo
     mixes the two); the lab sets k from the contact time t_c through MjSpec. Canonical
     values: R1 = 0.1 m, R2 = 0.9 m (R = 1 m), b = 0.5 m, v0 = 1 m/s, t_c = 10 ms
     (hard-sphere deflection 2 acos(1/2) = 2.094 rad); no gravity. -->
<mujoco model="hard_sphere_scattering">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="2.5e-4" integrator="RK4" gravity="0 0 0" tolerance="1e-15" iterations="50"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="target" type="sphere" size="0.9" material="body_secondary" condim="1"
          solref="-98696.04401 0" solimp="0.99 0.99 0.001 0.5 2"/>
    <body name="particle">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="particle" type="sphere" size="0.1" material="ball" condim="1" mass="0"
            solref="-98696.04401 0" solimp="0.99 0.99 0.001 0.5 2"/>
      <site name="particle" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="position" objtype="site" objname="particle"/>
    <framelinvel name="velocity" objtype="site" objname="particle"/>
    <framelinacc name="acceleration" objtype="site" objname="particle"/>
  </sensor>
</mujoco>
