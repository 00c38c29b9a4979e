<!-- One torque motor per controlled joint, capped at 1 N m as upstream's position motors. The env's control law
     (mjx_assist/envs/control.py) turns the position target into the torque each substep. -->
<mujoco>
  <actuator>
    <motor name="robot_joint_1" joint="robot_joint_1" ctrlrange="-1 1"/>
    <motor name="robot_joint_2" joint="robot_joint_2" ctrlrange="-1 1"/>
    <motor name="robot_joint_3" joint="robot_joint_3" ctrlrange="-1 1"/>
    <motor name="robot_joint_4" joint="robot_joint_4" ctrlrange="-1 1"/>
    <motor name="robot_joint_5" joint="robot_joint_5" ctrlrange="-1 1"/>
    <motor name="robot_joint_6" joint="robot_joint_6" ctrlrange="-1 1"/>
    <motor name="robot_joint_7" joint="robot_joint_7" ctrlrange="-1 1"/>
    <motor name="human_neck" joint="human_neck" ctrlrange="-1 1"/>
    <motor name="human_head_x" joint="human_head_x" ctrlrange="-1 1"/>
    <motor name="human_head_y" joint="human_head_y" ctrlrange="-1 1"/>
    <motor name="human_head_z" joint="human_head_z" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
