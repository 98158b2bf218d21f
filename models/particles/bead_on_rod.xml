<!-- A bead on a frictionless rod turning at a constant rate about the vertical z axis.
     Housner & Hudson 2.3. The rod is a body on the hinge "spin" about z; the bead a body on
     the rod with the slide joint "slide" along the rod (x in the rod's frame), at rest
     relative to it at r0. The rate is held by a huge armature on the hinge (1e12 kg m^2),
     started at the rate: the hinge then keeps (I + m r^2) w, so w falls by at most
     m L^2/1e12 (4e-12 at the canonical values). A velocity actuator was not used: holding
     w that closely needs a gain whose k h/I is far beyond RK4's stability. Canonical
     values: w = 1 rad/s, r0 = 0.1 m, rod length L = 2 m, m = 1 kg, g = 9.81 m/s^2 (along
     the hinge axis: the rod carries the weight and it does no work). The rod's mass and
     inertia are placeholders: with the armature they change nothing. The force sensor at
     the bead reads the rod's push on it (in the bead's frame, whose x is along the rod). -->
<mujoco model="bead_on_rod">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.025" integrator="RK4" gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <worldbody>
    <light name="key" pos="0 -3 4" dir="0 0.6 -1" directional="true"/>
    <geom name="post" type="cylinder" size="0.03 0.15" pos="0 0 -0.15" material="support"
          contype="0" conaffinity="0"/>
    <body name="rod">
      <joint name="spin" type="hinge" axis="0 0 1" armature="1e12"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
      <geom name="rod" type="capsule" fromto="0 0 0 2 0 0" size="0.01" material="rod"
            contype="0" conaffinity="0" mass="0"/>
      <body name="bead">
        <joint name="slide" type="slide" axis="1 0 0"/>
        <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
        <geom name="bead" type="sphere" size="0.04" material="bob" contype="0"
              conaffinity="0" mass="0"/>
        <site name="bead" pos="0 0 0"/>
      </body>
    </body>
  </worldbody>
  <sensor>
    <jointpos name="r" joint="slide"/>
    <jointvel name="r_rate" joint="slide"/>
    <jointvel name="rate" joint="spin"/>
    <force name="rod_push" site="bead"/>
    <framelinacc name="bead_acc" objtype="site" objname="bead"/>
  </sensor>
</mujoco>
