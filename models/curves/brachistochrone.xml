<!-- Brachistochrone and tautochrone: Housner & Hudson 9.13-9.14. Four beads of 1 kg, each
     a slide joint whose coordinate is the arc length s (m) along its own frictionless curve
     from the origin to the point (pi a, 2 a) below it: the cycloid (twice: from the cusp
     and from part way down), a straight chute and a circular arc whose lowest point is the
     end. The curve enters only through the force along it, m g d(depth)/ds, which the lab
     adds through MuJoCo's mjcb_passive at every RK4 stage (labs/curves/brachistochrone.py);
     each slide's range is set to its curve's length, the end of the descent. Gravity is
     off in MuJoCo (it would act along the slides). The view shows s along four straight
     tracks side by side, not the curves' shapes. Canonical a = 1 m, g = 9.81 m/s^2. -->
<mujoco model="brachistochrone">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 0"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="sun" pos="2 -4 5" dir="0 0.6 -0.8" directional="true"/>
    <body name="cycloid" pos="0 0 0">
      <joint name="cycloid" type="slide" axis="1 0 0" range="0 4" limited="false"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="cycloid_bead" type="sphere" size="0.08" material="ball" contype="0"
            conaffinity="0" mass="0"/>
      <site name="cycloid" pos="0 0 0"/>
    </body>
    <body name="cycloid_late" pos="0 0.5 0">
      <joint name="cycloid_late" type="slide" axis="1 0 0" range="0 4" limited="false"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="cycloid_late_bead" type="sphere" size="0.08" material="bob_secondary"
            contype="0" conaffinity="0" mass="0"/>
      <site name="cycloid_late" pos="0 0 0"/>
    </body>
    <body name="chute" pos="0 1 0">
      <joint name="chute" type="slide" axis="1 0 0" range="0 3.7242" limited="false"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="chute_bead" type="sphere" size="0.08" material="bob" contype="0"
            conaffinity="0" mass="0"/>
      <site name="chute" pos="0 0 0"/>
    </body>
    <body name="arc" pos="0 1.5 0">
      <joint name="arc" type="slide" axis="1 0 0" range="0 3.9314" limited="false"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="arc_bead" type="sphere" size="0.08" material="marker" contype="0"
            conaffinity="0" mass="0"/>
      <site name="arc" pos="0 0 0"/>
    </body>
  </worldbody>
</mujoco>
