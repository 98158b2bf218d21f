<!-- Planetary motion: a particle about a fixed centre of attraction (the Sun, drawn at the
     origin). Housner & Hudson 4.3. Two slide joints x and y span the orbit's plane, so qvel
     is the Cartesian velocity and qfrc_passive the Cartesian force; the inverse-square
     attraction -mu m r/r^3 is added there by the mjcb_passive callback at every RK4 stage
     (labs/particles/kepler.py). No gravity field: the centre is the only attraction.
     Canonical values, in scaled units (the formulas hold at any scale): mu = 1 m^3/s^2,
     a = 1 m, e = 0.5, so T = 2 pi s; m = 1 kg (the orbit does not depend on it). The
     1e-6 kg m^2 inertia is a placeholder that slide joints never see; geoms are visual
     only and carry no mass. -->
<mujoco model="kepler">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="sun_light" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="sun" type="sphere" size="0.08" material="body_secondary" contype="0"
          conaffinity="0"/>
    <body name="planet">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="planet" type="sphere" size="0.04" material="body" contype="0"
            conaffinity="0" mass="0"/>
      <site name="planet" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="position" objtype="site" objname="planet"/>
    <framelinvel name="velocity" objtype="site" objname="planet"/>
  </sensor>
</mujoco>
