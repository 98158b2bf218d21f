<!-- Newton's cradle: up to five equal balls in a row along x. Housner & Hudson 4.4.
     The strings of a real cradle only set the balls' heights: during the few
     milliseconds of the impacts they exert nothing along the row, so the balls here are
     free (gravity off) and the row is the x axis. The lab deletes the balls beyond
     n_balls (through MjSpec) and sets the initial positions: touching (each pair in
     contact with zero overlap) or with a gap between neighbours.
     Contact parameters, set by the lab on every ball through MjSpec: solref="-k -b"
     (direct form), k = (pi / t_c)^2 per unit mass, b = 2 zeta sqrt(k); canonical e = 0.8,
     t_c = 0.01 s: k = 98696.044, b = 46.7187; solimp="0.99 0.99 ...": constant impedance;
     condim="1": frictionless. Balls: radius 2.5 cm, 0.1 kg. -->
<mujoco model="newtons_cradle">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <default>
    <geom type="sphere" size="0.025" mass="0.1" condim="1" solref="-98696.044 -46.7187"
          solimp="0.99 0.99 0.001 0.5 2" material="ball"/>
  </default>
  <worldbody>
    <light name="key" pos="0 -2 2" dir="0 1 -1"/>
    <body name="ball1" pos="0.00 0 0.5"><freejoint name="ball1"/><geom name="ball1" material="body_secondary"/></body>
    <body name="ball2" pos="0.05 0 0.5"><freejoint name="ball2"/><geom name="ball2"/></body>
    <body name="ball3" pos="0.10 0 0.5"><freejoint name="ball3"/><geom name="ball3"/></body>
    <body name="ball4" pos="0.15 0 0.5"><freejoint name="ball4"/><geom name="ball4"/></body>
    <body name="ball5" pos="0.20 0 0.5"><freejoint name="ball5"/><geom name="ball5"/></body>
  </worldbody>
</mujoco>
