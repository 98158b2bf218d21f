<!-- Gyrocompass with its spin axis held horizontal, free in azimuth.
     Housner & Hudson 7.14. The Earth is the body "earth", turning about the world z axis
     on the hinge "earth_spin" at the (exaggerated) Earth rate Omega, which the lab writes
     as its initial velocity; its moment of inertia (1e16 kg m^2, set here and checked by
     the lab) makes the gyro's reaction change Omega by less than 1e-10 relative.
     A mocap Earth would not do: it carries no velocity into the dynamics (FIDELITY.md).
     Gravity turns with the Earth: the station (the compass's site on the Earth, frame
     east-north-up) sits R = g cos(lambda)/Omega^2 from the Earth's axis, so that the
     centrifugal field there is the horizontal part of the local vertical and the model's
     gravity (0, 0, -g sin(lambda)) its axial part; the lab sets R, the station's
     orientation and the gravity from the latitude and Omega. The rotor (axial C, transverse
     B) and the gimbal are balanced on the pivot, so gravity exerts no couple here.
     Canonical values: C = 0.01 kg m^2, B = 0.005 kg m^2, gimbal 0.01 kg m^2, latitude
     45 deg (the station's axes below), Omega = 0.5 rad/s (R = 27.7 m). -->
<mujoco model="gyrocompass_horizontal">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -6.9367"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="-27.7 -3 3" dir="0 1 -1"/>
    <body name="earth">
      <joint name="earth_spin" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e16 1e16 1e16"/>
      <geom name="earth_axis" type="cylinder" fromto="0 0 -1 0 0 1" size="0.05" mass="0"
            material="support" contype="0" conaffinity="0"/>
      <!-- east-north-up at 45 deg: x = east (0 1 0), y = north (-sin, 0, cos) -->
      <body name="station" pos="-27.7 0 0" xyaxes="0 1 0 -0.70711 0 0.70711">
        <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
        <geom name="ground" type="box" size="0.3 0.3 0.005" pos="0 0 -0.12" mass="0"
              material="floor" contype="0" conaffinity="0"/>
        <geom name="north" type="box" size="0.01 0.2 0.002" pos="0 0.1 -0.11" mass="0"
              material="marker" contype="0" conaffinity="0"/>
        <site name="station" pos="0 0 0"/>
        <!-- the meridian on the ground: the view's "north" arrow starts here and runs along
             the station's y axis (north), read by the frameyaxis sensor "north" -->
        <site name="meridian" pos="0 -0.3 -0.11"/>
        <body name="gimbal">
          <joint name="azimuth" type="hinge" axis="0 0 1"/>
          <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
          <geom name="gimbal" type="box" size="0.01 0.1 0.01" mass="0" material="rod"
                contype="0" conaffinity="0"/>
          <body name="rotor">
            <joint name="spin" type="hinge" axis="0 1 0"/>
            <inertial pos="0 0 0" mass="1" diaginertia="0.005 0.01 0.005"/>
            <geom name="rotor" type="cylinder" fromto="0 -0.02 0 0 0.02 0" size="0.07"
                  mass="0" material="body" contype="0" conaffinity="0"/>
            <geom name="spin_axis" type="cylinder" fromto="0 0 0 0 0.15 0" size="0.006"
                  mass="0" material="bob" contype="0" conaffinity="0"/>
            <site name="rotor" pos="0 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <sensor>
    <frameyaxis name="north" objtype="body" objname="station"/>
    <jointpos name="azimuth" joint="azimuth"/>
    <jointvel name="azimuth_rate" joint="azimuth"/>
    <jointvel name="earth_rate" joint="earth_spin"/>
    <gyro name="rotor_rate" site="rotor"/>
  </sensor>
</mujoco>
