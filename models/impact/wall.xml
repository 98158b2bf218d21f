<!-- Oblique impact of a sphere on a fixed plane. Housner & Hudson 4.4 (and 7.11 for the
     spin that friction gives). Gravity is off; the floor plane is the fixed surface.
     Two balls strike it side by side in each case: "smooth" (condim="1": frictionless)
     and "rough" (condim="3", Coulomb friction mu set by the lab; an elliptic cone).
     The floor has condim 1 and friction 0: a contact takes the larger condim and
     friction of its two geoms, so each ball's own values decide.
     Contact parameters, set by the lab on ALL geoms through MjSpec: solref="-k -b"
     (direct form), k = (pi / t_c)^2 per unit mass, b = 2 zeta sqrt(k); canonical e = 0.7,
     t_c = 0.01 s: k = 98696.044, b = 76.7898; solimp="0.99 0.99 ...": constant impedance.
     Balls: radius 5 cm, 0.1 kg, solid (k^2 = 2 r^2 / 5). -->
<mujoco model="oblique_impact">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 0" cone="elliptic"/>
  <include file="../common/materials.xml"/>
  <include file="../common/floor.xml"/>
  <default>
    <geom solref="-98696.044 -76.7898" solimp="0.99 0.99 0.001 0.5 2"/>
  </default>
  <worldbody>
    <body name="smooth" pos="0 -0.3 0.05">
      <freejoint name="smooth"/>
      <geom name="smooth" type="sphere" size="0.05" mass="0.1" material="ball" condim="1"
            friction="0 0 0"/>
      <site name="smooth" pos="0 0 0"/>
    </body>
    <body name="rough" pos="0 0.3 0.05">
      <freejoint name="rough"/>
      <geom name="rough" type="sphere" size="0.05" mass="0.1" material="body_secondary"
            condim="3" friction="0.2 0 0"/>
      <site name="rough" pos="0 0 0"/>
    </body>
  </worldbody>
  <sensor>
    <framelinvel name="smooth_vel" objtype="body" objname="smooth"/>
    <framelinvel name="rough_vel" objtype="body" objname="rough"/>
    <frameangvel name="rough_spin" objtype="body" objname="rough"/>
  </sensor>
</mujoco>
