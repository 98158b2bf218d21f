<!-- Newton's cradle: up to five equal balls in a row along x. Housner & Hudson 4.4.
     The strings of a real cradle only set the balls' heights: during the few
     milliseconds of the impacts they exert nothing along the row, so the balls here are
     free (gravity off) and the row is the x axis. The lab deletes the balls beyond
     n_balls (through MjSpec) and sets the initial positions: touching (each pair in
     contact with zero overlap) or with a gap between neighbours.
     Contact parameters, set by the lab on every ball through MjSpec: solref="-k -b"
     (direct form), k = (pi / t_c)^2 per unit mass, b = 2 zeta sqrt(k); canonical e = 0.8,
     t_c = 0.01 s: k = 98696.044, b = 46.7187; solimp="0.99 0.99 ...": constant impedance;
     condim="1": frictionless. Balls: radius 2.5 cm, 0.1 kg.
     For the view only, each ball carries its two strings (class "string") up to a frame
     of two bars 0.3 m above the row: they neither collide nor weigh, and they translate
     with the ball (they are not hinged at the bar: the model has no strings), which over
     the run's few centimetres of travel looks like the real cradle's V. -->
<mujoco model="newtons_cradle">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <default>
    <geom type="sphere" size="0.025" mass="0.1" condim="1" solref="-98696.044 -46.7187"
          solimp="0.99 0.99 0.001 0.5 2" material="ball"/>
    <default class="string">
      <geom type="capsule" size="0.0015" mass="0" contype="0" conaffinity="0"
            material="rod"/>
    </default>
    <default class="frame">
      <geom type="box" mass="0" contype="0" conaffinity="0" material="support"/>
    </default>
  </default>
  <worldbody>
    <light name="key" pos="0 -2 2" dir="0 1 -1"/>
    <geom name="frame_bar_front" class="frame" size="0.34 0.005 0.005" pos="0.14 -0.08 0.8"/>
    <geom name="frame_bar_back" class="frame" size="0.34 0.005 0.005" pos="0.14 0.08 0.8"/>
    <geom name="frame_end_left" class="frame" size="0.006 0.085 0.006" pos="-0.2 0 0.8"/>
    <geom name="frame_end_right" class="frame" size="0.006 0.085 0.006" pos="0.48 0 0.8"/>
    <body name="ball1" pos="0.00 0 0.5"><freejoint name="ball1"/><geom name="ball1" material="body_secondary"/><geom name="ball1_string_front" class="string" fromto="0 0 0.02 0 -0.08 0.3"/><geom name="ball1_string_back" class="string" fromto="0 0 0.02 0 0.08 0.3"/></body>
    <body name="ball2" pos="0.05 0 0.5"><freejoint name="ball2"/><geom name="ball2"/><geom name="ball2_string_front" class="string" fromto="0 0 0.02 0 -0.08 0.3"/><geom name="ball2_string_back" class="string" fromto="0 0 0.02 0 0.08 0.3"/></body>
    <body name="ball3" pos="0.10 0 0.5"><freejoint name="ball3"/><geom name="ball3"/><geom name="ball3_string_front" class="string" fromto="0 0 0.02 0 -0.08 0.3"/><geom name="ball3_string_back" class="string" fromto="0 0 0.02 0 0.08 0.3"/></body>
    <body name="ball4" pos="0.15 0 0.5"><freejoint name="ball4"/><geom name="ball4"/><geom name="ball4_string_front" class="string" fromto="0 0 0.02 0 -0.08 0.3"/><geom name="ball4_string_back" class="string" fromto="0 0 0.02 0 0.08 0.3"/></body>
    <body name="ball5" pos="0.20 0 0.5"><freejoint name="ball5"/><geom name="ball5"/><geom name="ball5_string_front" class="string" fromto="0 0 0.02 0 -0.08 0.3"/><geom name="ball5_string_back" class="string" fromto="0 0 0.02 0 0.08 0.3"/></body>
  </worldbody>
</mujoco>
