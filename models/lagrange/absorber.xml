<!-- Undamped vibration absorber. Housner & Hudson 9.12 (forced oscillations of a system
     with two degrees of freedom). Canonical values: main mass m1 = 1 kg on k1 = 100 N/m,
     absorber m2 = 0.2 kg on k2 = 20 N/m (tuned: sqrt(k2/m2) = sqrt(k1/m1) = 10 rad/s),
     forcing F0 sin(W t) with W = 10 rad/s.
     The force reaches the main mass through its own spring from a shaker: the base
     "shaker" moves as y = Y sin(W t) and k1 (y - x1) = k1 Y sin(W t) - k1 x1 is exactly the
     textbook's force F0 = k1 Y on a mass held by k1 to a fixed ground. The shaker is a
     heavy oscillator (armature 1e9 m1 on the slide joint, stiffness armature W^2, both set
     by the lab through MjSpec) started in its own motion, so that the system stays linear,
     autonomous and smooth (RK4 keeps its order; a control held per step would not), and
     the reaction of the springs changes its motion by about 1e-9 relative
     (FIDELITY, "Rotating bases": a mocap base would carry no velocity into the dynamics).
     Relative coordinates: q_main = x1 - y, q_absorber = x2 - x1; each spring is its
     joint's stiffness. -->
<mujoco model="vibration_absorber">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0.5 -3 2" dir="0 1 -0.6"/>
    <body name="shaker" pos="0 0 0">
      <joint name="shaker" type="slide" axis="1 0 0" armature="1e9" stiffness="1e11"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
      <geom name="shaker" type="box" size="0.03 0.2 0.2" material="support" contype="0"
            conaffinity="0" mass="0"/>
      <site name="shaker_anchor" pos="0.03 0 0"/>
      <body name="main" pos="0.6 0 0">
        <joint name="main" type="slide" axis="1 0 0" stiffness="100"/>
        <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
        <geom name="main" type="box" size="0.1 0.1 0.1" material="body" contype="0"
              conaffinity="0" mass="0"/>
        <site name="main" pos="0 0 0"/>
        <site name="main_left" pos="-0.1 0 0"/>
        <site name="main_right" pos="0.1 0 0"/>
        <body name="absorber" pos="0.5 0 0">
          <joint name="absorber" type="slide" axis="1 0 0" stiffness="20"/>
          <inertial pos="0 0 0" mass="0.2" diaginertia="1e-3 1e-3 1e-3"/>
          <geom name="absorber" type="box" size="0.05 0.05 0.05" material="body_secondary"
                contype="0" conaffinity="0" mass="0"/>
          <site name="absorber" pos="0 0 0"/>
          <site name="absorber_left" pos="-0.05 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <!-- drawn springs only (no stiffness, so no force): the forces are the joints' own -->
    <spatial name="main_spring_visual" width="0.008" material="rod">
      <site site="shaker_anchor"/><site site="main_left"/>
    </spatial>
    <spatial name="absorber_spring_visual" width="0.008" material="rod">
      <site site="main_right"/><site site="absorber_left"/>
    </spatial>
  </tendon>
  <sensor>
    <jointpos name="base_x" joint="shaker"/>
    <framepos name="main_pos" objtype="site" objname="main"/>
    <framepos name="absorber_pos" objtype="site" objname="absorber"/>
    <framelinvel name="main_vel" objtype="site" objname="main"/>
  </sensor>
</mujoco>
