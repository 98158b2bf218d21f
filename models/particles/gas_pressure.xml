<!-- Gas pressure: N spheres in a cube, each bouncing between the walls. Housner & Hudson
     4.6. The lab adds the box and the particles through MjSpec
     (labs/particles/gas_pressure.py): six thin wall boxes, drawn only, and the six planes
     of their inner faces (geom group 3, not drawn), the walls the spheres collide with
     (a half-space has no edge a sphere could meet), and N spheres, each a point mass on
     three slides x, y, z (MuJoCo's approximate inverse mass of a contact is then its exact
     1/m, and the contact pushes with the stiffness asked for). Sphere-sphere collisions are
     off (particles contype 1 conaffinity 0, planes contype 0 conaffinity 1): an ideal gas.
     The wall contact is frictionless (condim 1) and undamped: solref = (-k, 0),
     k = (pi/t_c)^2 per unit mass, constant impedance (solimp 0.99 0.99) on both geoms.
     Solver tolerance 1e-15 (as hard_sphere_scattering.xml: the default 1e-8 leaves a
     floor). No gravity. Canonical values: N = 12, m = 1 kg, L = 1 m, r = 0.05 m,
     t_c = 10 ms, velocity components N(0, (1 m/s)^2) drawn with seed 46, each draw with
     its two cyclic permutations. -->
<mujoco model="gas_pressure">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="2.5e-4" integrator="RK4" gravity="0 0 0" tolerance="1e-15" iterations="50"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0.5 0.5 5" dir="0 0 -1" directional="true"/>
  </worldbody>
</mujoco>
