<!-- Projectile: a particle launched from the origin in the x-z plane. Housner & Hudson 4.2
     (with the linear drag of 4.1). Two slide joints x and z make qvel the Cartesian velocity
     (v_x, v_z) and qfrc_passive the Cartesian force, where the lab's drag -c v is added by
     MuJoCo's mjcb_passive callback at every RK4 stage (labs/particles/projectile.py).
     Canonical values: m = 1 kg, g = 9.81 m/s^2. The particle's inertia is irrelevant
     (slides only); 1e-6 kg m^2 is a placeholder. Geoms are visual only and carry no mass;
     the ground is drawn, it is not a contact: the lab measures the landing as the crossing
     of z = 0. -->
<mujoco model="projectile">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="sun" pos="0 -20 30" dir="0 0.5 -1" directional="true"/>
    <geom name="ground" type="plane" size="25 5 0.1" pos="20 0 0" material="floor"
          contype="0" conaffinity="0"/>
    <body name="projectile">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="ball" type="sphere" size="0.3" material="ball" contype="0" conaffinity="0"
            mass="0"/>
      <site name="ball" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="position" objtype="site" objname="ball"/>
    <framelinvel name="velocity" objtype="site" objname="ball"/>
  </sensor>
</mujoco>
