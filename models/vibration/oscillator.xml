<!-- Mass, spring and dashpot with one degree of freedom, driven by a force:
     Housner & Hudson 5.4-5.6 and 5.9. Canonical values m = 1 kg, k = 4 pi^2 N/m
     (w_n = 2 pi rad/s, natural period 1 s), zeta = 0.05; the labs set m, k and c
     through MjSpec from their parameters.

     Which MuJoCo feature stands for which textbook element:
     * the mass m       -> the body "mass" with an explicit <inertial> (mass only moves
                           along x, so its rotational inertia never enters);
     * the coordinate x -> the slide joint "x" along the world x axis (gravity is along z
                           and does no work on it);
     * the spring k     -> the joint's own stiffness (passive force -k (x - springref),
                           springref = 0: x is measured from the spring's rest length);
     * the dashpot c    -> the joint's own damping (passive force -c x');
     * the force F(t)   -> the motor actuator "force" on the joint (gear 1, force = ctrl,
                           unlimited), its ctrl prescribed per step by the lab;
     * the spring drawn -> the tendon "spring" from the wall to the mass (no stiffness,
                           no damping: a picture only). -->
<mujoco model="oscillator">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0.5 -3 3" dir="0 1 -1"/>
    <geom name="wall" type="box" size="0.02 0.15 0.15" pos="-0.52 0 0" material="support"
          contype="0" conaffinity="0"/>
    <geom name="track" type="box" size="0.8 0.06 0.005" pos="0.2 0 -0.105" material="support"
          contype="0" conaffinity="0"/>
    <site name="anchor" pos="-0.5 0 0"/>
    <body name="mass">
      <joint name="x" type="slide" axis="1 0 0" stiffness="39.47841760435743" springref="0"
             damping="0.6283185307179586"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
      <geom name="block" type="box" size="0.1 0.1 0.1" material="body" contype="0"
            conaffinity="0"/>
      <site name="mass" pos="-0.1 0 0"/>
      <site name="center" pos="0 0 0"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="spring" width="0.01" material="rod">
      <site site="anchor"/>
      <site site="mass"/>
    </spatial>
  </tendon>
  <actuator>
    <motor name="force" joint="x" gear="1" ctrllimited="false"/>
  </actuator>
  <sensor>
    <jointpos name="x" joint="x"/>
    <jointvel name="x_rate" joint="x"/>
    <accelerometer name="acceleration" site="center"/>
    <actuatorfrc name="applied_force" actuator="force"/>
  </sensor>
</mujoco>
