<!-- Feeding scene: PR2 (free-standing) feeds a seated person. -->
<mujoco model="feeding_pr2">
  <include file="scene_options.xml"/>
  <include file="furniture.xml"/>
  <include file="human_male.xml"/>
  <include file="robots/pr2.xml"/>
  <include file="food.xml"/>
  <include file="actuators.xml"/>
  <contact>
    <!-- never collide; naming the two base frames here also keeps them as bodies (see fusestatic) -->
    <exclude body1="robot_base" body2="human_base"/>
    <include file="spoon_human_pairs.xml"/>
    <!-- distal robot links against the face and neck -->
    <pair geom1="robot_hand" geom2="human_head" condim="1"/>
    <pair geom1="robot_forearm" geom2="human_head" condim="1"/>
    <pair geom1="robot_hand" geom2="human_neck" condim="1"/>
  </contact>
</mujoco>
