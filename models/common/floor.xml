<!-- A floor plane and a light, for models that rest on or roll over the ground. -->
<mujoco>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="5 5 0.1" material="floor"/>
  </worldbody>
</mujoco>
