<!-- Unbalanced rotors spun up by a motor: the shaft's reactions (Housner & Hudson 7.10).
     Two rotors on vertical shafts, side by side: a statically unbalanced one (centre of
     mass e = 5 mm off the axis, principal axes along it) and a dynamically unbalanced one
     (centre of mass on the axis, product of inertia J_xz = -5e-4 kg m^2: a disk mounted
     skew). Canonical values: m = 2 kg; about the centre of mass I_xx = I_yy = 0.006,
     I_zz = 0.01 kg m^2; bearings b = 0.2 m apart. Each shaft is a hinge about z driven by
     a velocity actuator (a motor, torque kv (w_f - w)) that the lab sets so that both spin
     up with the time constant tau: kv = I_axis/tau. Gravity is off: the reactions are the
     unbalance's alone. Force and torque sensors at each rotor's centre site (on the axis,
     midway between the bearings) read what the shaft exerts on the rotor, in the rotor's
     frame. Geoms are visual only and carry no mass. See models/rotors/README.md. -->
<mujoco model="unbalanced_rotor">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0.3 -2 2" dir="0 1 -0.8" directional="true"/>
    <geom name="static_shaft" type="cylinder" size="0.008 0.15" pos="0 0 0"
          material="support" contype="0" conaffinity="0"/>
    <geom name="static_bearing_top" type="box" size="0.03 0.03 0.01" pos="0 0 0.1"
          material="support" contype="0" conaffinity="0"/>
    <geom name="static_bearing_bottom" type="box" size="0.03 0.03 0.01" pos="0 0 -0.1"
          material="support" contype="0" conaffinity="0"/>
    <geom name="dynamic_shaft" type="cylinder" size="0.008 0.15" pos="0.4 0 0"
          material="support" contype="0" conaffinity="0"/>
    <geom name="dynamic_bearing_top" type="box" size="0.03 0.03 0.01" pos="0.4 0 0.1"
          material="support" contype="0" conaffinity="0"/>
    <geom name="dynamic_bearing_bottom" type="box" size="0.03 0.03 0.01" pos="0.4 0 -0.1"
          material="support" contype="0" conaffinity="0"/>
    <body name="static_rotor" pos="0 0 0">
      <joint name="static_spin" type="hinge" axis="0 0 1"/>
      <inertial pos="0.005 0 0" mass="2" diaginertia="0.006 0.006 0.01"/>
      <geom name="static_disk" type="cylinder" size="0.1 0.01" material="body"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="static_weight" type="sphere" size="0.015" pos="0.08 0 0.012"
            material="bob" contype="0" conaffinity="0" mass="0"/>
      <site name="static_centre" pos="0 0 0"/>
      <site name="static_weight" pos="0.08 0 0.012"/>
    </body>
    <body name="dynamic_rotor" pos="0.4 0 0">
      <joint name="dynamic_spin" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="2" fullinertia="0.006 0.006 0.01 0 -0.0005 0"/>
      <geom name="dynamic_disk" type="cylinder" size="0.1 0.01" euler="0 0.1 0"
            material="body_secondary" contype="0" conaffinity="0" mass="0"/>
      <site name="dynamic_centre" pos="0 0 0"/>
    </body>
  </worldbody>
  <actuator>
    <velocity name="static_motor" joint="static_spin" kv="0.0505"/>
    <velocity name="dynamic_motor" joint="dynamic_spin" kv="0.05"/>
  </actuator>
  <sensor>
    <jointvel name="static_rate" joint="static_spin"/>
    <jointvel name="dynamic_rate" joint="dynamic_spin"/>
    <force name="static_force" site="static_centre"/>
    <torque name="static_torque" site="static_centre"/>
    <force name="dynamic_force" site="dynamic_centre"/>
    <torque name="dynamic_torque" site="dynamic_centre"/>
  </sensor>
</mujoco>
