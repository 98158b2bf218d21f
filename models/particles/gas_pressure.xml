<!-- Gas pressure: N spheres in a cube, each bouncing between the walls. Housner & Hudson
     4.6. The lab adds the box and the particles through MjSpec
     (labs/particles/gas_pressure.py): six thin wall boxes, drawn only, and N spheres,
     each a point mass on three slides x, y, z whose limits [r, L - r] are the walls felt
     (the depth a sphere-plane contact on a wall's inner face would give; the inverse mass
     of the limit is the exact 1/m). Collisions are off (flag contact="disable"): no
     sphere-sphere forces, an ideal gas, and no collision tests (a third of the step with
     six sphere-plane contacts per sphere). The walls are undamped: solreflimit =
     (-k, 0), k = (pi/t_c)^2 per unit mass, constant impedance (solimp 0.99 0.99).
     Solver tolerance 1e-15 (as hard_sphere_scattering.xml: the default 1e-8 leaves a
     floor). No gravity. Springs and dampers off too (flag spring, damper="disable"): the
     model has none, and MuJoCo then skips its passive-force stage (the run bit-identical,
     a step about 9 % cheaper: 19.2 against 21.2 us, medians of ten interleaved 8 k-step
     turns, load 16). Canonical values: N = 12, m = 1 kg, L = 1 m, r = 0.05 m,
     t_c = 10 ms, velocity components N(0, (1 m/s)^2) drawn with seed 46, each draw with
     its two cyclic permutations. -->
<mujoco model="gas_pressure">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="2.5e-4" integrator="RK4" gravity="0 0 0" tolerance="1e-15" iterations="50">
    <flag contact="disable" spring="disable" damper="disable"/>
  </option>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0.5 0.5 5" dir="0 0 -1" directional="true"/>
  </worldbody>
</mujoco>
