<!-- Fall from rest through a resisting medium: two particles released side by side, one
     under linear drag -c v, one under quadratic drag -k v |v|. Housner & Hudson 4.1.
     Each hangs on its own vertical slide joint, so qvel is its vertical velocity and
     qfrc_passive its vertical force; the drag is added there by the mjcb_passive callback
     at every RK4 stage (labs/particles/fall.py). Canonical values: m = 1 kg each,
     c = 1 N s/m (v_t = m g/c = 9.81 m/s), k = 0.1 N s^2/m^2 (v_t = sqrt(m g/k) = 9.90 m/s),
     g = 9.81 m/s^2. The 1e-6 kg m^2 inertia is a placeholder that slide joints never see;
     geoms are visual only and carry no mass. framelinacc reads a - g (MuJoCo's body
     accelerations carry -g: the world's is set to -gravity), i.e. the drag per unit mass:
     what an accelerometer on the particle would read. -->
<mujoco model="fall">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.025" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="sun" pos="0 -5 5" dir="0 1 -1" directional="true"/>
    <geom name="release" type="box" size="1 0.1 0.01" pos="0 0 0.32" material="support"
          contype="0" conaffinity="0"/>
    <body name="linear" pos="-0.5 0 0">
      <joint name="linear_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="linear" type="sphere" size="0.3" material="ball" contype="0"
            conaffinity="0" mass="0"/>
      <site name="linear" pos="0 0 0"/>
    </body>
    <body name="quadratic" pos="0.5 0 0">
      <joint name="quadratic_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="quadratic" type="sphere" size="0.3" material="bob_secondary" contype="0"
            conaffinity="0" mass="0"/>
      <site name="quadratic" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="linear_pos" objtype="site" objname="linear"/>
    <framelinvel name="linear_vel" objtype="site" objname="linear"/>
    <framelinacc name="linear_acc" objtype="site" objname="linear"/>
    <framepos name="quadratic_pos" objtype="site" objname="quadratic"/>
    <framelinvel name="quadratic_vel" objtype="site" objname="quadratic"/>
    <framelinacc name="quadratic_acc" objtype="site" objname="quadratic"/>
  </sensor>
</mujoco>
