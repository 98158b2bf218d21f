<!-- The Whipple benchmark bicycle (whipple.xml, every number's provenance in README.md),
     as the lab labs/bicycle/stable_range.py runs it. -->
<mujoco model="bicycle_stable_range">
  <compiler angle="radian"/>
  <include file="whipple.xml"/>
</mujoco>
