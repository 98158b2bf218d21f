<!-- A ball launched sliding with no spin: it slides, spins up, and rolls.
     Housner & Hudson 7.11 (the struck billiard ball): rolling starts at t = 2 v0/(7 mu g)
     with speed 5 v0/7. Canonical values: solid sphere r = 0.1 m, m = 1 kg, v0 = 0.1 m/s,
     mu = 0.01 (a ball on ice), set by the lab.

     Contact parameters (on the ball and on the floor; see README.md):
     condim 3, elliptic cone, impratio 10, solref "0.02 1", solimp "0.9 0.95 0.001 0.5 2".
     Why so little friction: MuJoCo's soft cone pushes a sliding contact apart with a
     force that grows as mu times the slip speed over the time constant
     (analytic/rolling.py, sliding_penetration). Above mu v0 = 0.52 tc (SI) the ball
     leaves the plane and hops along (2 m/s at mu = 0.2 hops at once); the lab refuses
     from 0.41 tc. Keeping mu v0 small and the slide long against tc leaves
     mu of order 0.01.
     tolerance 1e-12: the solver runs to round-off. At MuJoCo's default 1e-8 the
     all-minimum corner (v0 1 mm/s, mu 1e-3, g 0.1, tc 0.5 ms) stopped short by 1.6e-9 of
     the roll-start time (2.2e-11 at 1e-10, 7.3e-12 at 1e-12, measured). -->
<mujoco model="struck_ball">
  <compiler angle="radian"/>
  <option timestep="0.001" integrator="implicitfast" cone="elliptic" impratio="10"
          tolerance="1e-12" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <default>
    <geom condim="3" friction="0.01 0 0" solref="0.01 1" solimp="0.9 0.95 0.001 0.5 2"/>
  </default>
  <include file="../common/floor.xml"/>
  <worldbody>
    <body name="ball" pos="0 0 0.1">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.1" mass="1" material="ball"/>
      <!-- a belt that shows the spin in the view (the slide-to-roll change): no contact,
           no mass; labs/engine/marks.py sizes it with the radius -->
      <geom name="ball_band" type="ellipsoid" size="0.103 0.103 0.03" material="marker"
            contype="0" conaffinity="0" mass="0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="ball_pos" objtype="body" objname="ball"/>
    <framelinvel name="ball_vel" objtype="body" objname="ball"/>
    <frameangvel name="ball_angvel" objtype="body" objname="ball"/>
  </sensor>
</mujoco>
