<!-- The cathode-ray tube's deflection: a charged particle from the gun crosses the field
     between two deflecting plates and drifts to the screen. Housner & Hudson 4.9-4.11.
     Two slide joints x (along the tube) and y (across the plates) span the plane of the
     motion, so qvel is the Cartesian velocity and qfrc_passive the Cartesian force; the
     plates' field, E = V_d/d along y with its fringes, is added by the mjcb_passive
     callback at every RK4 stage (labs/particles/cathode_ray_tube.py). No gravity.
     Canonical values: V_a = 1000 V, V_d = 50 V, plates l = 20 mm long and d = 5 mm
     apart from x = 0, the screen L = 200 mm beyond the plates' centre, fringes of width
     l/4 = 5 mm (about a gap), q/m = 1 C/kg (scaled: an electron's 1.76e11 C/kg would
     accelerate it at 1.8e15 m/s^2, beyond MuJoCo's 1e10 bad-acceleration limit, and the
     deflection does not depend on q/m). The plates and the screen are drawn only; the lab
     sets their size and place from the parameters through MjSpec. The 1e-6 kg m^2
     inertia is a placeholder that slide joints never see. -->
<mujoco model="cathode_ray_tube">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="1e-6" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 0 1" dir="0 0 -1" directional="true"/>
    <geom name="upper_plate" type="box" size="0.01 0.0002 0.004" pos="0.01 0.0027 0"
          material="support" contype="0" conaffinity="0"/>
    <geom name="lower_plate" type="box" size="0.01 0.0002 0.004" pos="0.01 -0.0027 0"
          material="support" contype="0" conaffinity="0"/>
    <geom name="screen" type="box" size="0.0005 0.03 0.01" pos="0.2105 0 0"
          material="marker" contype="0" conaffinity="0"/>
    <body name="particle" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="particle" type="sphere" size="0.0006" material="ball" contype="0"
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
