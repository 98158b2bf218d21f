<!-- The Whipple benchmark bicycle of Meijaard, Papadopoulos, Ruina and Schwab (2007),
     Table 1, in MuJoCo's axes: x forward, y to the left, z up (the paper's z points down,
     its y to the right: a half turn about x, which flips the sign of every Ixz and
     mirrors the steer angle; see README.md for each number's provenance).

     Four rigid bodies: the rear frame with its rider (B) on a free joint, whose frame
     sits at the rear hub; the rear wheel (R) and the front wheel (F) on hinges along
     their axles; the front frame (H, fork and handlebar) on the steer hinge, tilted
     pi/10 back from vertical and meeting the ground the trail c = 0.08 m ahead of the
     front contact. Masses and inertias are explicit <inertial> elements; every geom is
     massless, so the contact shapes do not carry the mass distribution.

     Wheels touch the ground as thin ellipsoids (semi-axes r, 1 mm, r): a knife-edge
     wheel, as the benchmark's. Cylinders (5 mm half-width), with their sharp rim
     edges, give a wrong, unstable oscillation (+0.19 +- 11.56i at 5 m/s, castering at
     -700 s^-1); an ellipsoid's rounded rim moves the contact by b^2/r of
     the lean (3e-6 m per rad at b = 1 mm), and a 20 mm half-width shifts the capsize
     root from -0.322 to -0.292 s^-1.

     Contact: condim 3, elliptic cone, impratio 20, friction 2 (no slip), solref
     "0.002 1" (the lab sets tc and runs at dt = tc/4), solimp "0.95 0.99 0.001".
     A preliminary study (MuJoCo 4.0.1) found noslip iterations, impratio 1-100,
     friction 1-5, the cone and solimp to leave the 5 m/s eigenvalues unchanged to 4
     digits (README.md). -->
<mujoco model="whipple_bicycle">
  <compiler angle="radian"/>
  <option timestep="0.0005" integrator="implicitfast" cone="elliptic" impratio="20"
          gravity="0 0 -9.81"/>
  <include file="../common/materials.xml"/>
  <default>
    <geom condim="3" friction="2 0 0" solref="0.002 1" solimp="0.95 0.99 0.001"/>
    <default class="visual">
      <geom contype="0" conaffinity="0" mass="0"/>
    </default>
  </default>
  <include file="../common/floor.xml"/>
  <worldbody>
    <body name="rear_frame" pos="0 0 0.3">
      <freejoint name="rear_frame"/>
      <!-- B: (0.3, -0.9) m in the paper's frame is 0.3 m ahead of and 0.9 m above the
           rear contact, 0.6 m above the hub; Ixz = -2.4 here (+2.4 z down) -->
      <inertial pos="0.3 0 0.6" mass="85" fullinertia="9.2 11 2.8 0 -2.4 0"/>
      <geom name="rear_frame_tube" class="visual" type="capsule" size="0.015"
            fromto="0 0 0 0.95 0 0.45" material="rod"/>
      <geom name="seat_tube" class="visual" type="capsule" size="0.015"
            fromto="0 0 0 0.25 0 0.55" material="rod"/>
      <geom name="rider" class="visual" type="ellipsoid" size="0.14 0.18 0.3"
            pos="0.3 0 0.6" material="body"/>
      <site name="rear_contact" pos="0 0 -0.3" size="0.01"/>
      <site name="rear_hub" pos="0 0 0" size="0.01"/>
      <body name="rear_wheel">
        <joint name="rear_wheel" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="2" diaginertia="0.0603 0.12 0.0603"/>
        <geom name="rear_wheel" type="ellipsoid" size="0.3 0.001 0.3" mass="0"
              material="support"/>
        <geom name="rear_tyre" class="visual" type="cylinder" size="0.3 0.012"
              quat="0.7071068 0.7071068 0 0" rgba="0.15 0.15 0.15 0.35"/>
        <geom name="rear_spoke_a" class="visual" type="capsule" size="0.006"
              fromto="-0.29 0 0 0.29 0 0" material="marker"/>
        <geom name="rear_spoke_b" class="visual" type="capsule" size="0.006"
              fromto="0 0 -0.29 0 0 0.29" material="marker"/>
        <geom name="rear_sector" class="visual" type="box" size="0.04 0.016 0.02"
              pos="0 0 0.27" material="bob"/>
      </body>
      <!-- H, F: the front hub is 1.02 m ahead of the rear one and 0.05 m higher; the
           steer axis passes 0.0337 m behind it, (w + c - rF tan(lambda)) - w -->
      <body name="front_frame" pos="1.02 0 0.05">
        <joint name="steer" type="hinge" pos="-0.0337219 0 0"
               axis="-0.3090170 0 0.9510565"/>
        <!-- H: (0.9, -0.7) m, 0.12 m behind and 0.35 m above the front hub;
             Ixz = +0.00756 here -->
        <inertial pos="-0.12 0 0.35" mass="4" fullinertia="0.05892 0.06 0.00708 0 0.00756 0"/>
        <geom name="fork" class="visual" type="capsule" size="0.014"
              fromto="0 0 0 -0.1535 0 0.4724" material="rod"/>
        <geom name="handlebar" class="visual" type="capsule" size="0.014"
              fromto="-0.1535 -0.25 0.4724 -0.1535 0.25 0.4724" material="rod"/>
        <site name="front_contact" pos="0 0 -0.35" size="0.01"/>
        <site name="handlebar_tip" pos="-0.1535 0.25 0.4724" size="0.01"/>
        <site name="front_hub" pos="0 0 0" size="0.01"/>
        <body name="front_wheel">
          <joint name="front_wheel" type="hinge" axis="0 1 0"/>
          <inertial pos="0 0 0" mass="3" diaginertia="0.1405 0.28 0.1405"/>
          <geom name="front_wheel" type="ellipsoid" size="0.35 0.001 0.35" mass="0"
                material="support"/>
          <geom name="front_tyre" class="visual" type="cylinder" size="0.35 0.012"
                quat="0.7071068 0.7071068 0 0" rgba="0.15 0.15 0.15 0.35"/>
          <geom name="front_spoke_a" class="visual" type="capsule" size="0.006"
                fromto="-0.34 0 0 0.34 0 0" material="marker"/>
          <geom name="front_spoke_b" class="visual" type="capsule" size="0.006"
                fromto="0 0 -0.34 0 0 0.34" material="marker"/>
          <geom name="front_sector" class="visual" type="box" size="0.04 0.016 0.02"
                pos="0 0 0.32" material="bob"/>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude body1="rear_frame" body2="front_frame"/>
    <exclude body1="rear_frame" body2="front_wheel"/>
  </contact>
  <sensor>
    <framexaxis name="rear_frame_forward" objtype="xbody" objname="rear_frame"/>
    <framezaxis name="rear_frame_up" objtype="xbody" objname="rear_frame"/>
    <framepos name="rear_hub_pos" objtype="site" objname="rear_hub"/>
    <framexaxis name="front_frame_forward" objtype="xbody" objname="front_frame"/>
    <jointpos name="steer_angle" joint="steer"/>
    <jointvel name="steer_rate" joint="steer"/>
  </sensor>
</mujoco>
