<!-- Shared look of every lab, named by role so that no model file carries a colour. -->
<mujoco>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.84 0.86" rgb2="0.72 0.74 0.77"
             width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8" rgba="0.8 0.8 0.8 1"/>
    <material name="support" rgba="0.35 0.35 0.38 1"/>
    <material name="rod" rgba="0.55 0.57 0.62 1"/>
    <material name="bob" rgba="0.85 0.33 0.20 1"/>
    <material name="bob_secondary" rgba="0.20 0.45 0.80 1"/>
    <material name="body" rgba="0.25 0.55 0.75 1"/>
    <material name="body_secondary" rgba="0.90 0.70 0.20 1"/>
    <material name="marker" rgba="0.95 0.95 0.95 1"/>
    <material name="ball" rgba="0.80 0.25 0.30 1"/>
    <!-- a see-through case: the parts inside it (a compass's rotor) stay in view -->
    <material name="glass" rgba="0.55 0.60 0.68 0.3"/>
  </asset>
</mujoco>
