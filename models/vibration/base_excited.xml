<!-- A mass on a spring and dashpot whose base is shaken: Housner & Hudson 5.7 (vibration
     isolation, transmissibility) and 5.8 (seismometer, accelerometer). Canonical values
     m = 1 kg, k = 4 pi^2 N/m (w_n = 2 pi rad/s), base mass 1e4 kg.

     Which MuJoCo feature stands for which textbook element:
     * the base (foundation, instrument case) -> the body "base" on the slide joint
       "base_x" along world x; its displacement y is the base motion;
     * the prescribed base motion y = Y sin(Omega t) -> the motor actuator "base_drive"
       on base_x with force M_b y''(t) per step; the base is 1e4 times heavier than the
       mass so the spring's reaction moves it by about 1e-4 of Y. The comparison does
       not rely on that: x / y is measured from both simulated motions, and the mass's
       equation m x'' + c (x' - y') + k (x - y) = 0 makes x / y the transmissibility for
       whatever sinusoidal y the base performs;
     * the mass m -> the body "mass", a child of the base, on the slide joint "z":
       z = x - y is the relative motion (what a seismometer or accelerometer reads);
     * the spring k and dashpot c between base and mass -> the joint z's own stiffness
       and damping, which act on the relative coordinate z and its rate, exactly the
       textbook's k (x - y) and c (x' - y');
     * the absolute motion x -> the framepos sensor of the site "center" on the mass. -->
<mujoco model="base_excited">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0.5 -3 3" dir="0 1 -1"/>
    <geom name="track" type="box" size="1.0 0.06 0.005" pos="0 0 -0.165" material="support"
          contype="0" conaffinity="0"/>
    <body name="base" pos="0 0 0">
      <joint name="base_x" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="1e4" diaginertia="1 1 1"/>
      <geom name="case" type="box" size="0.5 0.16 0.01" pos="0 0 -0.15" material="support"
            contype="0" conaffinity="0"/>
      <geom name="post" type="box" size="0.02 0.15 0.14" pos="-0.48 0 0" material="support"
            contype="0" conaffinity="0"/>
      <site name="anchor" pos="-0.46 0 0"/>
      <body name="mass" pos="0 0 0">
        <joint name="z" type="slide" axis="1 0 0" stiffness="39.47841760435743" springref="0"
               damping="0.6283185307179586"/>
        <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
        <geom name="block" type="box" size="0.1 0.1 0.1" material="body" contype="0"
              conaffinity="0"/>
        <site name="mass" pos="-0.1 0 0"/>
        <site name="center" pos="0 0 0"/>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="spring" width="0.01" material="rod">
      <site site="anchor"/>
      <site site="mass"/>
    </spatial>
  </tendon>
  <actuator>
    <motor name="base_drive" joint="base_x" gear="1" ctrllimited="false"/>
  </actuator>
  <sensor>
    <jointpos name="y" joint="base_x"/>
    <jointvel name="y_rate" joint="base_x"/>
    <jointpos name="z" joint="z"/>
    <jointvel name="z_rate" joint="z"/>
    <framepos name="x" objtype="site" objname="center"/>
    <framelinvel name="x_rate" objtype="site" objname="center"/>
  </sensor>
</mujoco>
