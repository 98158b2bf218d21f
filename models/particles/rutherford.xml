<!-- Rutherford scattering: a particle deflected by a repulsive inverse-square force k/r^2
     from a fixed nucleus at the origin. Housner & Hudson 4.5. As models/particles/
     escape.xml: two slide joints (x, y) in the plane of the orbit, no gravity field; the
     repulsion +k r/r^3 is added by the mjcb_passive callback at every RK4 stage
     (labs/particles/rutherford.py). The particle starts at distance r0 = 20 m, offset b
     from the axis, moving along +x at v0. Canonical values, scaled units: k = 1 N m^2,
     m = 1 kg, v0 = 1 m/s, b = 1 m (Rutherford angle pi/2). framelinacc reads the
     acceleration itself (no gravity to offset it). -->
<mujoco model="rutherford">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="sun_light" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="nucleus" type="sphere" size="0.08" material="body_secondary" contype="0"
          conaffinity="0"/>
    <body name="particle">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="particle" type="sphere" size="0.04" material="body" contype="0"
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
