<!-- Physical (compound) pendulum: a uniform bar hinged at a point on its axis.
     Housner & Hudson 7.10. The bar is a box 2 cm square and 1 m long, 1 kg, hinged at
     its end (pivot 0.5 m from the centre of mass); MuJoCo's compiler computes its inertia
     from the box, I_cm = m (l^2 + w^2)/12 about the hinge axis, which the analytic side
     states in closed form independently. The blow is an external force on the bar
     (xfrc_applied, set per step by the lab) along x at the "strike" site; the
     "pivot_force" sensor reads the hinge's reaction on the bar in the bar's frame.
     (An actuator would not do: its force enters as a generalized force, which the force
     sensor does not subtract, so the sensor would read m a rather than the reaction.) -->
<mujoco model="physical_pendulum">
  <compiler angle="radian"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -3 3" dir="0 1 -1"/>
    <geom name="support" type="box" size="0.05 0.05 0.02" pos="0 0 0.03" material="support"
          contype="0" conaffinity="0"/>
    <body name="bar">
      <joint name="pivot" type="hinge" axis="0 1 0"/>
      <geom name="bar" type="box" size="0.01 0.01 0.5" pos="0 0 -0.5" mass="1" material="body"
            contype="0" conaffinity="0"/>
      <site name="pivot" pos="0 0 0"/>
      <site name="strike" pos="0 0 -0.5"/>
      <site name="cm" pos="0 0 -0.5"/>
    </body>
  </worldbody>
  <sensor>
    <jointpos name="theta" joint="pivot"/>
    <jointvel name="theta_rate" joint="pivot"/>
    <force name="pivot_force" site="pivot"/>
  </sensor>
</mujoco>
