<!-- Three identical masses on identical springs with three dashpots, released together:
     under-damped, critically damped and over-damped free vibration side by side
     (Housner & Hudson 5.5). Canonical values m = 1 kg, k = 4 pi^2 N/m
     (w_n = 2 pi rad/s), zeta = 0.2, 1 and 2; the lab sets them through MjSpec.

     Which MuJoCo feature stands for which textbook element (for each of the three):
     * the mass m -> the body "mass_<case>" with an explicit <inertial>;
     * the coordinate x -> the slide joint "x_<case>" along world x (gravity is along z);
     * the spring k -> the joint's own stiffness (springref = 0);
     * the dashpot c -> the joint's own damping (c = 2 zeta sqrt(k m));
     * the spring drawn -> the tendon "spring_<case>" (no stiffness: a picture only).
     The three bodies do not touch (no contacts) and share nothing but the clock. -->
<mujoco model="damping_regimes">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0.5 -3 3" dir="0 1 -1"/>
    <geom name="wall" type="box" size="0.02 0.8 0.15" pos="-0.52 0 0" material="support"
          contype="0" conaffinity="0"/>
    <site name="anchor_under" pos="-0.5 -0.5 0"/>
    <site name="anchor_critical" pos="-0.5 0 0"/>
    <site name="anchor_over" pos="-0.5 0.5 0"/>
    <body name="mass_under" pos="0 -0.5 0">
      <joint name="x_under" type="slide" axis="1 0 0" stiffness="39.47841760435743"
             damping="2.5132741228718345"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
      <geom name="block_under" type="box" size="0.1 0.1 0.1" material="body" contype="0"
            conaffinity="0"/>
      <site name="mass_under" pos="-0.1 0 0"/>
    </body>
    <body name="mass_critical" pos="0 0 0">
      <joint name="x_critical" type="slide" axis="1 0 0" stiffness="39.47841760435743"
             damping="12.566370614359172"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
      <geom name="block_critical" type="box" size="0.1 0.1 0.1" material="body_secondary"
            contype="0" conaffinity="0"/>
      <site name="mass_critical" pos="-0.1 0 0"/>
    </body>
    <body name="mass_over" pos="0 0.5 0">
      <joint name="x_over" type="slide" axis="1 0 0" stiffness="39.47841760435743"
             damping="25.132741228718345"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
      <geom name="block_over" type="box" size="0.1 0.1 0.1" material="ball" contype="0"
            conaffinity="0"/>
      <site name="mass_over" pos="-0.1 0 0"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="spring_under" width="0.01" material="rod">
      <site site="anchor_under"/>
      <site site="mass_under"/>
    </spatial>
    <spatial name="spring_critical" width="0.01" material="rod">
      <site site="anchor_critical"/>
      <site site="mass_critical"/>
    </spatial>
    <spatial name="spring_over" width="0.01" material="rod">
      <site site="anchor_over"/>
      <site site="mass_over"/>
    </spatial>
  </tendon>
  <sensor>
    <jointpos name="x_under" joint="x_under"/>
    <jointpos name="x_critical" joint="x_critical"/>
    <jointpos name="x_over" joint="x_over"/>
    <jointvel name="x_rate_under" joint="x_under"/>
    <jointvel name="x_rate_critical" joint="x_critical"/>
    <jointvel name="x_rate_over" joint="x_over"/>
  </sensor>
</mujoco>
