<!-- A hanging rod struck by a ball. Housner & Hudson 7.10 (center of percussion) with the
     blow delivered by an impact (4.4). The rod is the pendulum lab's bar: a box 2 cm
     square and 1 m long, 1 kg, hinged at its top end; MuJoCo computes its inertia from
     the box. Gravity is off: the impact lasts about 10 ms, and gravity's share of the
     pivot impulse in that time is the subject of the pendulum lab, not this one.
     The ball (radius 1 cm, 0.02 kg by default, set by the lab) flies along +x and hits
     the rod's face at the strike distance b below the pivot; the lab places it.
     The ball strikes "rod_face", a massless capsule on the rod's axis whose radius is the
     box's half width (sphere-capsule distance is exact); the box gives the mass. Rod and
     ball are thin and light because the blow's line passes through the ball's centre,
     which sits (ball radius + half width) off the rod's axis: as the rod turns during the
     blow, the blow's arm about the pivot changes at first order by that offset x the
     angle. A 0.2 kg ball of 2 cm on a 2 cm rod turned it by 4e-3 rad and moved the pivot
     impulse by 2e-5 to 1e-4 of the blow.
     "pivot_force" reads the hinge's reaction on the rod in the rod's frame (x is
     perpendicular to the rod, the blow's direction).
     Contact parameters, set by the lab on BOTH geoms through MjSpec: solref="-k -b"
     (direct form), k = (pi / t_c)^2 per unit mass, b = 2 zeta sqrt(k); canonical e = 0.7,
     t_c = 0.01 s; solimp="0.99 0.99 ...": constant impedance; condim="1": frictionless. -->
<mujoco model="struck_rod">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <default>
    <geom condim="1" solref="-98696.044 -76.7898" solimp="0.99 0.99 0.001 0.5 2"/>
  </default>
  <worldbody>
    <light name="key" pos="0 -3 3" dir="0 1 -1"/>
    <geom name="support" type="box" size="0.05 0.05 0.02" pos="0 0 0.03" material="support"
          contype="0" conaffinity="0"/>
    <body name="rod">
      <joint name="pivot" type="hinge" axis="0 1 0"/>
      <geom name="rod" type="box" size="0.001 0.001 0.5" pos="0 0 -0.5" mass="1" material="body"
            contype="0" conaffinity="0"/>
      <geom name="rod_face" type="capsule" size="0.001" fromto="0 0 0 0 0 -1" mass="0"
            group="3"/>
      <site name="pivot" pos="0 0 0"/>
      <site name="rod_end" pos="0 0 -1"/>
    </body>
    <body name="ball" pos="-0.011 0 -0.5">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.01" mass="0.02" material="ball"/>
      <site name="ball" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <force name="pivot_force" site="pivot"/>
    <jointvel name="rod_rate" joint="pivot"/>
    <framelinvel name="ball_vel" objtype="body" objname="ball"/>
  </sensor>
</mujoco>
