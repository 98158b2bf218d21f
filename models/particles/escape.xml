<!-- Escape: a probe launched at the pericentre r_p of an attracting centre at or above the
     escape speed sqrt(2 mu/r_p), so that it leaves on a parabola or a hyperbola.
     Housner & Hudson 4.3. As models/particles/kepler.xml: two slide joints (x, y) in the
     plane, no gravity field, the inverse-square attraction added by the mjcb_passive
     callback at every RK4 stage (labs/particles/escape.py). Canonical values, scaled
     units: mu = 1 m^3/s^2, r_p = 0.5 m, launch at 1.2 escape speeds, read at 10 r_p.
     framelinacc reads the acceleration itself here (no gravity to offset it). -->
<mujoco model="escape">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="sun_light" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="sun" type="sphere" size="0.08" material="body_secondary" contype="0"
          conaffinity="0"/>
    <body name="probe">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="probe" type="sphere" size="0.04" material="body" contype="0"
            conaffinity="0" mass="0"/>
      <site name="probe" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="position" objtype="site" objname="probe"/>
    <framelinvel name="velocity" objtype="site" objname="probe"/>
    <framelinacc name="acceleration" objtype="site" objname="probe"/>
  </sensor>
</mujoco>
