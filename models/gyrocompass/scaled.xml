<!-- Scaled models of a full-scale pendulous gyrocompass (Housner & Hudson 1.8, 7.14).
     Three copies of pendulous.xml ("n1_", "n2_", "n4_"), each with its own Earth, run side
     by side in one rollout: the model Earth turns n, n/2 and n/4 times faster than the
     real one, and each copy's gravity is scaled with its Earth rate (a centrifuge model),
     so that the Earth rate against the pendulum's precession rate, Omega cos(lambda) H /
     (m g l), is the prototype's and the period scales as 1/n. Rotor, case and pendulum are
     the prototype's (the lab sets them through the spec). The model's gravity is the
     fastest copy's; the other copies' moving bodies carry gravcomp = 1 - g_k/g_max, and
     each copy's station sits R_k = g_k cos(lambda)/Omega_k^2 from its Earth's axis. -->
<mujoco model="gyrocompass_scaled">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 -6.9367"/>
  <asset>
    <model name="compass" file="pendulous.xml"/>
  </asset>
  <worldbody>
    <light name="key" pos="0 -3 3" dir="0 1 -1"/>
    <attach model="compass" body="earth" prefix="n1_"/>
    <attach model="compass" body="earth" prefix="n2_"/>
    <attach model="compass" body="earth" prefix="n4_"/>
  </worldbody>
</mujoco>
