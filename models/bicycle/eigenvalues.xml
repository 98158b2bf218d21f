<!-- The Whipple benchmark bicycle (whipple.xml, every number's provenance in README.md),
     as the lab labs/bicycle/eigenvalues.py runs it. -->
<mujoco model="bicycle_eigenvalues">
  <compiler angle="radian"/>
  <include file="whipple.xml"/>
</mujoco>
