<!-- Foucault pendulum: a spherical pendulum in the Earth's frame at latitude lambda.
     Housner & Hudson 2.3 (motion relative to the rotating Earth). x points east, y north,
     z up; the bob hangs on a massless rod from a ball joint at the origin. The Earth's
     rotation enters as the Coriolis force -2 m Omega x v of that frame, Omega = Omega_E
     (0, cos lambda, sin lambda), added by the mjcb_passive callback at every RK4 stage
     (labs/particles/foucault.py); the centrifugal force is absorbed into the local g, as
     on the Earth. Omega_E is scaled (the lab's earth_rate_scale) as the gyrocompass labs
     scale it, and the results are mapped back to the real Earth. Canonical values:
     L = 1 m, m = 1 kg, g = 9.81 m/s^2, latitude 48.85 degrees (Paris, the Pantheon).
     The bob's inertia is a 1e-9 kg m^2 floor (a point mass). -->
<mujoco model="foucault">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -3 3" dir="0 1 -1" directional="true"/>
    <geom name="support" type="box" size="0.05 0.05 0.02" pos="0 0 0.03" material="support"
          contype="0" conaffinity="0"/>
    <geom name="ground" type="box" size="0.6 0.6 0.005" pos="0 0 -1.1" material="floor"
          contype="0" conaffinity="0"/>
    <body name="pendulum">
      <joint name="pivot" type="ball"/>
      <inertial pos="0 0 -1" mass="1" diaginertia="1e-9 1e-9 1e-9"/>
      <geom name="rod" type="capsule" fromto="0 0 0 0 0 -1" size="0.005" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <geom name="bob" type="sphere" pos="0 0 -1" size="0.04" material="bob"
            contype="0" conaffinity="0" mass="0"/>
      <site name="bob" pos="0 0 -1"/>
    </body>
  </worldbody>
  <sensor>
    <framepos name="bob_pos" objtype="site" objname="bob"/>
    <framelinvel name="bob_vel" objtype="site" objname="bob"/>
  </sensor>
</mujoco>
