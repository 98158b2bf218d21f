<!-- Pendulous (gravity-controlled) gyrocompass: the spin axis free in azimuth and tilt,
     the case hanging below the pivot as a pendulum. Housner & Hudson 7.14.
     The Earth and the station are as in horizontal.xml (a hinge with 1e16 kg m^2 started
     at the Earth rate; gravity turned with the Earth by placing the station
     R = g cos(lambda)/Omega^2 from the axis; the lab sets R, the station's axes and the
     gravity). In the station's east-north-up axes the gimbal turns in azimuth about up
     ("azimuth"), the case tilts about the gimbal's east-west axis ("tilt", north end up
     positive) and the rotor spins about the case's north axis ("spin"). The case's centre
     of mass hangs l below the pivot; the lab sets its mass, depth and moments through the
     spec. Canonical values: rotor C = 0.01, B = 0.005 kg m^2; case 1 kg, m l = 0.1 kg m,
     moments about the pivot 0.01, 0.01, 0.01 kg m^2 (plus the rotor's B); gimbal
     0.002 kg m^2; latitude 45 deg; Omega = 0.05 rad/s. -->
<mujoco model="gyrocompass_pendulous">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 -6.9367"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="-2774.6 -3 3" dir="0 1 -1"/>
    <body name="earth">
      <joint name="earth_spin" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e16 1e16 1e16"/>
      <geom name="earth_axis" type="cylinder" fromto="0 0 -1 0 0 1" size="0.05" mass="0"
            material="support" contype="0" conaffinity="0"/>
      <body name="station" pos="-2774.6 0 0" xyaxes="0 1 0 -0.70711 0 0.70711">
        <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
        <geom name="ground" type="box" size="0.3 0.3 0.005" pos="0 0 -0.2" mass="0"
              material="floor" contype="0" conaffinity="0"/>
        <geom name="north" type="box" size="0.01 0.2 0.002" pos="0 0.1 -0.19" mass="0"
              material="marker" contype="0" conaffinity="0"/>
        <site name="station" pos="0 0 0"/>
        <!-- the meridian on the ground: the view's "north" arrow starts here and runs along
             the station's y axis (north), read by the frameyaxis sensor "north" -->
        <site name="meridian" pos="0 -0.3 -0.19"/>
        <body name="gimbal">
          <joint name="azimuth" type="hinge" axis="0 0 1"/>
          <inertial pos="0 0 0" mass="1" diaginertia="0.002 0.002 0.002"/>
          <geom name="gimbal" type="box" size="0.1 0.01 0.01" mass="0" material="rod"
                contype="0" conaffinity="0"/>
          <body name="case">
            <joint name="tilt" type="hinge" axis="1 0 0"/>
            <inertial pos="0 0 -0.1" mass="1" diaginertia="0.005 0.005 0.01"/>
            <geom name="case" type="box" size="0.08 0.03 0.08" mass="0" material="glass"
                  contype="0" conaffinity="0"/>
            <geom name="pendulum" type="sphere" pos="0 0 -0.1" size="0.03" mass="0"
                  material="bob" contype="0" conaffinity="0"/>
            <body name="rotor">
              <joint name="spin" type="hinge" axis="0 1 0"/>
              <inertial pos="0 0 0" mass="1" diaginertia="0.005 0.01 0.005"/>
              <geom name="rotor" type="cylinder" fromto="0 -0.02 0 0 0.02 0" size="0.07"
                    mass="0" material="body" contype="0" conaffinity="0"/>
              <geom name="spin_axis" type="cylinder" fromto="0 0 0 0 0.15 0" size="0.006"
                    mass="0" material="body_secondary" contype="0" conaffinity="0"/>
              <site name="rotor" pos="0 0 0"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <sensor>
    <frameyaxis name="north" objtype="body" objname="station"/>
    <jointpos name="azimuth" joint="azimuth"/>
    <jointvel name="azimuth_rate" joint="azimuth"/>
    <jointpos name="tilt" joint="tilt"/>
    <jointvel name="tilt_rate" joint="tilt"/>
    <jointvel name="earth_rate" joint="earth_spin"/>
    <gyro name="rotor_rate" site="rotor"/>
  </sensor>
</mujoco>
