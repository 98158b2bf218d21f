<!-- Three masses and springs in a line. Housner & Hudson 9.6-9.11 (principal modes,
     K phi = w^2 M phi, orthogonality). Canonical values: m = 1 kg each, k = 100 N/m each,
     wall - k1 - m1 - k2 - m2 - k3 - m3, free end (k4 = 0: the optional spring "end_spring"
     from m3 to a second wall).
     The generalized coordinates are relative: each mass's slide joint lives in the body of
     the mass before it, so q_i = x_i - x_(i-1) and each spring between neighbours is the
     joint's own stiffness (MuJoCo's joint spring). The mass matrix in these coordinates is
     full (M_ij = sum of m_k for k >= max(i, j)): the lab checks MuJoCo's mj_fullM against
     it. The end spring, stretched by x3 = q1 + q2 + q3, is a fixed tendon. -->
<mujoco model="spring_chain">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="1 -3 2" dir="0 1 -0.6"/>
    <geom name="wall" type="box" size="0.02 0.15 0.15" pos="0 0 0" material="support"
          contype="0" conaffinity="0"/>
    <geom name="far_wall" type="box" size="0.02 0.15 0.15" pos="2 0 0" material="support"
          contype="0" conaffinity="0"/>
    <site name="wall_anchor" pos="0.02 0 0"/>
    <site name="far_wall_anchor" pos="1.98 0 0"/>
    <body name="mass1" pos="0.5 0 0">
      <joint name="q1" type="slide" axis="1 0 0" stiffness="100"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
      <geom name="mass1" type="box" size="0.06 0.06 0.06" material="body" contype="0"
            conaffinity="0" mass="0"/>
      <site name="mass1" pos="0 0 0"/>
      <site name="mass1_left" pos="-0.06 0 0"/>
      <site name="mass1_right" pos="0.06 0 0"/>
      <body name="mass2" pos="0.5 0 0">
        <joint name="q2" type="slide" axis="1 0 0" stiffness="100"/>
        <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
        <geom name="mass2" type="box" size="0.06 0.06 0.06" material="body_secondary"
              contype="0" conaffinity="0" mass="0"/>
        <site name="mass2" pos="0 0 0"/>
        <site name="mass2_left" pos="-0.06 0 0"/>
        <site name="mass2_right" pos="0.06 0 0"/>
        <body name="mass3" pos="0.5 0 0">
          <joint name="q3" type="slide" axis="1 0 0" stiffness="100"/>
          <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
          <geom name="mass3" type="box" size="0.06 0.06 0.06" material="body" contype="0"
                conaffinity="0" mass="0"/>
          <site name="mass3" pos="0 0 0"/>
          <site name="mass3_left" pos="-0.06 0 0"/>
          <site name="mass3_right" pos="0.06 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <!-- drawn springs only (no stiffness, so no force): the forces are the joints' own -->
    <spatial name="spring1_visual" width="0.008" material="rod">
      <site site="wall_anchor"/><site site="mass1_left"/>
    </spatial>
    <spatial name="spring2_visual" width="0.008" material="rod">
      <site site="mass1_right"/><site site="mass2_left"/>
    </spatial>
    <spatial name="spring3_visual" width="0.008" material="rod">
      <site site="mass2_right"/><site site="mass3_left"/>
    </spatial>
    <spatial name="spring4_visual" width="0.008" material="rod">
      <site site="mass3_right"/><site site="far_wall_anchor"/>
    </spatial>
    <fixed name="end_spring" stiffness="0">
      <joint joint="q1" coef="1"/>
      <joint joint="q2" coef="1"/>
      <joint joint="q3" coef="1"/>
    </fixed>
  </tendon>
  <sensor>
    <framepos name="x1" objtype="site" objname="mass1"/>
    <framepos name="x2" objtype="site" objname="mass2"/>
    <framepos name="x3" objtype="site" objname="mass3"/>
  </sensor>
</mujoco>
