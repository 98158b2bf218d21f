<!-- Symmetric heavy top on a fixed point (Housner & Hudson 7.13): a ball joint at the tip,
     the centre of mass on the symmetry axis (body z) at l from it. Canonical values (the
     figures of ../shared FIDELITY.md): m = 1 kg, l = 0.1 m, I1_cm = 0.0025 kg m^2 (so
     I1 = I1_cm + m l^2 = 0.0125 about the tip), I3 = 0.005 kg m^2; the labs set them
     through MjSpec (explicit inertial). The geoms are only for the view and carry no mass.
     At qpos = identity the axis is vertical (the sleeping top). Sensors: the axis in space
     (framezaxis), the body axes for the angular momentum (framexaxis/yaxis), the
     body-frame (gyro) and world-frame (frameangvel) angular velocities. -->
<mujoco model="heavy_top">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.002" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -1 1.5" dir="0 1 -1"/>
    <geom name="support" type="cylinder" size="0.02 0.005" pos="0 0 -0.006"
          material="support" contype="0" conaffinity="0"/>
    <body name="top">
      <joint name="tip" type="ball"/>
      <inertial pos="0 0 0.1" mass="1" diaginertia="0.0025 0.0025 0.005"/>
      <geom name="stem" type="capsule" fromto="0 0 0 0 0 0.15" size="0.004" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="disk" type="cylinder" pos="0 0 0.1" size="0.1 0.01" material="body"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="spin_marker" type="box" pos="0.07 0 0.112" size="0.025 0.006 0.002"
            material="marker" contype="0" conaffinity="0" mass="0"/>
      <site name="tip" pos="0 0 0"/>
      <site name="cm" pos="0 0 0.1"/>
      <site name="apex" pos="0 0 0.15"/>
    </body>
  </worldbody>
  <sensor>
    <gyro name="omega_body" site="tip"/>
    <frameangvel name="omega_world" objtype="site" objname="tip"/>
    <framexaxis name="axis1" objtype="site" objname="tip"/>
    <frameyaxis name="axis2" objtype="site" objname="tip"/>
    <framezaxis name="axis3" objtype="site" objname="tip"/>
  </sensor>
</mujoco>
