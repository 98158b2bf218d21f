<!-- The Whipple benchmark bicycle (whipple.xml, every number's provenance in README.md),
     as the lab labs/bicycle/free_runs.py runs it. -->
<mujoco model="bicycle_free_runs">
  <compiler angle="radian"/>
  <include file="whipple.xml"/>
</mujoco>
