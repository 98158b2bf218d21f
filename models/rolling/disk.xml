<!-- A thin uniform disk rolling on a plane: steady circular rolling (7.15) and the
     stability of upright rolling (7.16). Housner & Hudson: a = 0.1 m, m = 1 kg (the
     textbook's thin disk, C = m a^2/2 about its axis, A = m a^2/4 about a diameter, set
     by the lab through MjSpec as an explicit inertia: the contact shape below is not the
     mass distribution).

     The contact shape is an ellipsoid with semi-axes a, a, 0.002 m (its z is the disk's
     axis), not a cylinder: a cylinder's sharp rim edges change the wobble, the ellipsoid
     rim matched linear theory (FIDELITY.md). Its rounded rim moves the contact point by
     b^2/a of the rim's tilt; analytic/rolling.py keeps it in the contact-aware formulas.

     Contact parameters (on the disk and on the floor): condim 3 (condim 4 damps the
     wobble out, 6 adds rolling drag), elliptic cone with impratio 10 (creep tenfold
     smaller), solref "0.01 1" (the lab sets tc and runs at dt = tc/20), solimp
     "0.9 0.95 0.001 0.5 2" (MuJoCo's default, used by the closed forms). -->
<mujoco model="rolling_disk">
  <compiler angle="radian"/>
  <option timestep="0.0005" integrator="RK4" cone="elliptic" impratio="10"
          gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <default>
    <geom condim="3" friction="1 0 0" solref="0.01 1" solimp="0.9 0.95 0.001 0.5 2"/>
  </default>
  <include file="../common/floor.xml"/>
  <worldbody>
    <body name="disk" pos="0 0 0.1">
      <freejoint name="disk"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.0025 0.0025 0.005"/>
      <geom name="disk" type="ellipsoid" size="0.1 0.1 0.002" material="body"/>
      <!-- a spoke that shows the spin in the view: no contact, no mass (the inertial
           above is the body's); labs/engine/marks.py sizes it with the radius -->
      <geom name="disk_spoke" type="box" size="0.04 0.008 0.0025" pos="0.045 0 0"
            material="marker" contype="0" conaffinity="0" mass="0"/>
      <site name="disk" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="disk_pos" objtype="body" objname="disk"/>
    <framelinvel name="disk_vel" objtype="body" objname="disk"/>
    <frameangvel name="disk_angvel" objtype="body" objname="disk"/>
    <framezaxis name="disk_axis" objtype="body" objname="disk"/>
  </sensor>
</mujoco>
