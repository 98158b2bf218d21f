<!-- The Whipple benchmark bicycle (whipple.xml, every number's provenance in README.md),
     as the lab labs/bicycle/spectrum.py runs it. -->
<mujoco model="bicycle_spectrum">
  <compiler angle="radian"/>
  <include file="whipple.xml"/>
</mujoco>
