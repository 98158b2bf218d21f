<!-- Two beads on a freely spinning rod, pulled inward by springs: the rod spins up.
     Housner & Hudson 6.4 (moment of momentum of a system of particles), 7.10. Canonical
     values: the rod's moment of inertia about its axis I_rod = 0.02 kg m^2 (a thin rod of
     0.24 kg, 1 m long: m L^2/12); beads of 0.5 kg each, released at 0.5 m from the axis
     at rest on the rod while it turns at 2 rad/s; each bead's spring (the slide's joint
     stiffness, 20 N/m) pulls it toward 0.05 m. The rod turns on a vertical hinge with no
     friction or torque; each bead is a point mass on a slide along the rod (bead 1 along
     +x, bead 2 along -x: both at the same positive slide position). Gravity is along the
     hinge and across the slides: it does no work. Geoms are visual only and carry no
     mass. See models/particle_systems/README.md. -->
<mujoco model="masses_on_spinning_rod">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.005" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -2 3" dir="0 0.6 -1" directional="true"/>
    <geom name="post" type="cylinder" size="0.02 0.25" pos="0 0 -0.27" material="support"
          contype="0" conaffinity="0"/>
    <body name="rod">
      <joint name="spin" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="0.24" diaginertia="0.02 0.02 0.02"/>
      <geom name="rod" type="capsule" fromto="-0.6 0 0 0.6 0 0" size="0.012" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <site name="axis" pos="0 0 0"/>
      <body name="bead1">
        <joint name="slide1" type="slide" axis="1 0 0" stiffness="20" springref="0.05"/>
        <inertial pos="0 0 0" mass="0.5" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="bead1" type="sphere" size="0.04" material="bob" contype="0"
              conaffinity="0" mass="0"/>
        <site name="bead1" pos="0 0 0"/>
      </body>
      <body name="bead2">
        <joint name="slide2" type="slide" axis="-1 0 0" stiffness="20" springref="0.05"/>
        <inertial pos="0 0 0" mass="0.5" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="bead2" type="sphere" size="0.04" material="bob_secondary" contype="0"
              conaffinity="0" mass="0"/>
        <site name="bead2" pos="0 0 0"/>
      </body>
    </body>
  </worldbody>
  <sensor>
    <jointvel name="spin_rate" joint="spin"/>
    <jointpos name="radius1" joint="slide1"/>
    <jointpos name="radius2" joint="slide2"/>
    <jointvel name="radial_speed1" joint="slide1"/>
    <subtreeangmom name="angular_momentum" body="rod"/>
  </sensor>
</mujoco>
