<!-- Bouncing ball: a sphere dropped on the floor. Housner & Hudson 4.4 (coefficient of
     restitution, bounce heights h_n = e^(2n) h_0).
     Contact parameters (the lab rewrites both from its parameters, through MjSpec):
     solref="-k -b" in MuJoCo's direct form, k = (pi / t_c)^2 per unit mass (1/s^2) and
     b = 2 zeta sqrt(k) (1/s), zeta from the closed form of the force-limited
     spring-dashpot's restitution (analytic/impact.py). Canonical values: e = 0.7,
     t_c = 0.01 s: k = 98696.044, zeta = 0.122215, b = 76.7898. solref is set on BOTH
     geoms (a geom's solref is mixed with the other's). solimp="0.99 0.99 ..." makes the
     impedance d constant (0.99) so the contact is a linear spring-dashpot; with d < 1 a
     fraction (1 - d) of gravity leaks through the contact, which the closed form includes.
     condim="1": a frictionless normal contact (the ball falls straight). The ball's 5 cm
     radius and 0.1 kg do not enter the result (the contact acts per unit mass). -->
<mujoco model="bouncing_ball">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <include file="../common/floor.xml"/>
  <worldbody>
    <body name="ball" pos="0 0 0.05">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.05" mass="0.1" material="ball" condim="1"
            solref="-98696.044 -76.7898" solimp="0.99 0.99 0.001 0.5 2"/>
      <site name="ball" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="ball_pos" objtype="body" objname="ball"/>
    <framelinvel name="ball_vel" objtype="body" objname="ball"/>
  </sensor>
</mujoco>
