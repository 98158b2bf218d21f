<!-- Rolling down an incline: a solid sphere, a solid cylinder and a thin hoop side by side.
     Housner & Hudson 7.11: a = g sin(alpha) / (1 + k^2/r^2), k^2/r^2 = 2/5, 1/2, 1.
     Canonical values: r = 0.05 m, m = 1 kg each, incline 0.3 rad, mu = 0.5.
     The incline is a plane in body "incline", turned about y by alpha in the lab's edit
     (here 0.3 rad); downhill is its +x axis. The hoop is a short cylinder geom carrying an
     explicit inertia (m r^2 about its axis, m r^2/2 + m w^2/3 about a diameter for a shell of
     half-width w), set by the lab through MjSpec.

     Contact parameters (on every geom and the incline, so no averaging with defaults):
     * condim 3 (sliding friction only): condim 4/6 add torsional/rolling resistance that
       the textbook does not have.
     * cone elliptic and impratio 10: the friction rows are 10x stiffer than the normal one,
       which cuts the soft contact's creep (steady slip) tenfold.
     * solref "0.01 1": time constant 10 ms, critical damping; the lab sets the time
       constant (contact_timeconst) and keeps the step at 1/20 of it.
     * tolerance 1e-12: the solver runs to round-off. At MuJoCo's default 1e-8 the hoop's
       two elliptic-cone contacts stop short and its acceleration was off by 1.75e-11
       (2.2e-13 at 1e-10); the lab's tolerances are round-off bounds.
     * solimp "0.9 0.95 0.001 0.5 2": MuJoCo's default impedance, written out because the
       closed forms in analytic/rolling.py use it.
     The steady penetration x (about 1e-4 m for the sphere here) lowers each centre by x and shortens the
     rolling radius to r - x/2: analytic/rolling.py gives both in closed form. -->
<mujoco model="rolling_incline">
  <compiler angle="radian"/>
  <option timestep="0.0005" integrator="implicitfast" cone="elliptic" impratio="10" tolerance="1e-12"
          gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <default>
    <geom condim="3" friction="0.5 0 0" solref="0.01 1" solimp="0.9 0.95 0.001 0.5 2"/>
  </default>
  <worldbody>
    <light name="key" pos="0 -2 3" dir="0 0.6 -1"/>
    <body name="incline" quat="0.98877108 0 0.14943813 0">
      <geom name="incline" type="plane" size="4 1 0.1" material="floor"/>
      <site name="incline" pos="0 0 0"/>
    </body>
    <body name="sphere" pos="0 -0.3 0.05">
      <freejoint name="sphere"/>
      <geom name="sphere" type="sphere" size="0.05" mass="1" material="ball"/>
      <!-- marks that show the spin in the view: no contact, no mass; labs/engine/marks.py
           sizes them with the radius -->
      <geom name="sphere_band" type="ellipsoid" size="0.0515 0.0515 0.015" material="marker"
            contype="0" conaffinity="0" mass="0"/>
    </body>
    <body name="cylinder" pos="0 0 0.05">
      <freejoint name="cylinder"/>
      <geom name="cylinder" type="cylinder" size="0.05 0.05" quat="0.70710678 0.70710678 0 0"
            mass="1" material="body"/>
      <geom name="cylinder_spoke" type="box" size="0.02 0.004 0.0505" pos="0.0225 0 0"
            quat="0.70710678 0.70710678 0 0" material="marker" contype="0" conaffinity="0"
            mass="0"/>
    </body>
    <body name="hoop" pos="0 0.3 0.05">
      <freejoint name="hoop"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.00138333 0.0025 0.00138333"/>
      <geom name="hoop" type="cylinder" size="0.05 0.02" quat="0.70710678 0.70710678 0 0"
            material="body_secondary"/>
      <geom name="hoop_spoke" type="box" size="0.02 0.004 0.0205" pos="0.0225 0 0"
            quat="0.70710678 0.70710678 0 0" material="support" contype="0" conaffinity="0"
            mass="0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="sphere_pos" objtype="body" objname="sphere"/>
    <framelinvel name="sphere_vel" objtype="body" objname="sphere"/>
    <frameangvel name="sphere_angvel" objtype="body" objname="sphere"/>
    <framepos name="cylinder_pos" objtype="body" objname="cylinder"/>
    <framelinvel name="cylinder_vel" objtype="body" objname="cylinder"/>
    <frameangvel name="cylinder_angvel" objtype="body" objname="cylinder"/>
    <framepos name="hoop_pos" objtype="body" objname="hoop"/>
    <framelinvel name="hoop_vel" objtype="body" objname="hoop"/>
    <frameangvel name="hoop_angvel" objtype="body" objname="hoop"/>
  </sensor>
</mujoco>
