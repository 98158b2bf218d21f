<!-- A thrown pair: two point masses joined by a spring, thrown and spinning.
     Housner & Hudson 6.1-6.4 (the centre of mass of a system of particles, its kinetic
     energy split as KE_cm + KE_rel, its moment of momentum about the centre of mass).
     Canonical values: m1 = 1 kg, m2 = 2 kg, spring k = 200 N/m of natural length 0.5 m,
     g = 9.81 m/s^2. Each mass moves on three slide joints (x, y, z): a particle, with no
     rotation to carry. The spring is a spatial tendon between the two masses' sites (its
     force lies along the line joining them, evaluated at every RK4 stage). The lab writes
     the throw (centre-of-mass speed and angle, spin, stretch) as initial velocities.
     Geoms are visual only and carry no mass. See models/particle_systems/README.md. -->
<mujoco model="thrown_pair">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.002" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="5 -12 8" dir="0 1 -0.5" directional="true"/>
    <geom name="ground" type="plane" size="12 2 0.1" pos="4.4 0 0" material="floor"
          contype="0" conaffinity="0"/>
    <body name="first" pos="0 0 1">
      <joint name="first_x" type="slide" axis="1 0 0"/>
      <joint name="first_y" type="slide" axis="0 1 0"/>
      <joint name="first_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="first" type="sphere" size="0.06" material="bob" contype="0"
            conaffinity="0" mass="0"/>
      <site name="first" pos="0 0 0"/>
    </body>
    <body name="second" pos="0 0 1">
      <joint name="second_x" type="slide" axis="1 0 0"/>
      <joint name="second_y" type="slide" axis="0 1 0"/>
      <joint name="second_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="2" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="second" type="sphere" size="0.0756" material="bob_secondary" contype="0"
            conaffinity="0" mass="0"/>
      <site name="second" pos="0 0 0"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="spring" stiffness="200" springlength="0.5" width="0.012" material="rod">
      <site site="first"/>
      <site site="second"/>
    </spatial>
  </tendon>
  <sensor>
    <framepos name="first_pos" objtype="site" objname="first"/>
    <framepos name="second_pos" objtype="site" objname="second"/>
    <framelinvel name="first_vel" objtype="site" objname="first"/>
    <framelinvel name="second_vel" objtype="site" objname="second"/>
    <subtreecom name="centre_of_mass" body="world"/>
    <subtreelinvel name="centre_velocity" body="world"/>
    <tendonpos name="separation" tendon="spring"/>
  </sensor>
</mujoco>
