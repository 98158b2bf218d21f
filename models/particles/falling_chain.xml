<!-- The falling chain: a chain of length L = 1 m and mass M = 1 kg hanging with its lower
     end on a table, let go. Housner & Hudson 4.8. The links are added by the lab through
     MjSpec (labs/particles/falling_chain.py), N = 20 by default: link k a point mass M/N on
     its own vertical slide, released at the centre of its segment (k + 1/2) L/N above the
     table. The table is not a MuJoCo limit or contact (those cannot pull, so a soft one
     lets a link leave it again: see the lab's docstring); the lab's mjcb_passive callback
     adds, on each link below z = 0, the critically damped spring-damper that stops it.
     The hanging part needs no ropes: it falls freely (the book's idealization, which the
     lumped chain meets exactly). Geoms are visual only and carry no mass. -->
<mujoco model="falling_chain">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="sun" pos="0 -5 5" dir="0 1 -1" directional="true"/>
    <geom name="table" type="box" size="0.3 0.3 0.01" pos="0 0 -0.02" material="support"
          contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
