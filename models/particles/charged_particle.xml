<!-- A charged particle in a uniform magnetic field B along z, crossed with an electric
     field E along y. Housner & Hudson 4.9-4.11. Two slide joints x and y span the plane
     of the motion (the Lorentz force q (E + v x B) has no z component for a velocity in
     that plane), so qvel is the Cartesian velocity and qfrc_passive the Cartesian force;
     the Lorentz force is added there by the mjcb_passive callback at every RK4 stage
     (labs/particles/charged_particle.py). No gravity. Canonical values, scaled units:
     q = 1 C, m = 1 kg, B = 1 T (w = q B/m = 1 rad/s, T = 2 pi s), v0 = 1 m/s along x,
     E = 0.4 V/m (drift E/B = 0.4 m/s, radius m (v0 - E/B)/(q B) = 0.6 m). The 1e-6 kg m^2
     inertia is a placeholder that slide joints never see; geoms are visual only. -->
<mujoco model="charged_particle">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.1" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="field_marker" type="cylinder" size="0.01 0.3" pos="0 0.8 0"
          material="marker" contype="0" conaffinity="0"/>
    <body name="particle">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="particle" type="sphere" size="0.04" material="ball" contype="0"
            conaffinity="0" mass="0"/>
      <site name="particle" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="position" objtype="site" objname="particle"/>
    <framelinvel name="velocity" objtype="site" objname="particle"/>
    <framelinacc name="acceleration" objtype="site" objname="particle"/>
  </sensor>
</mujoco>
