<!-- Spoon against the face and neck: frictionless (condim 1) so the normal force is one constraint row. -->
<mujoco>
  <pair geom1="spoon_scoop" geom2="human_head" condim="1"/>
  <pair geom1="spoon_handle" geom2="human_head" condim="1"/>
  <pair geom1="spoon_scoop" geom2="human_neck" condim="1"/>
  <pair geom1="spoon_handle" geom2="human_neck" condim="1"/>
</mujoco>
