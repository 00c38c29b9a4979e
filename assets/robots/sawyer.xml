<!-- Sawyer (right arm). Chain, masses and limits from the URDF (spec 3.2); the URDF's collision primitives
     (cylinders become capsules) carry the link masses. The gripper is Baxter's. -->
<mujoco>
  <worldbody>
    <!-- URDF base link `base`. PyBullet's base pose (and the observation frame) is the base inertial frame at
         (-0.1, 0, 0.07) in `base`; the env sets the pose per environment -->
    <body name="robot_base" pos="-0.9 -0.1 0.905">
      <geom class="link" type="box" pos="-0.1 0 -0.29" size="0.18 0.18 0.31" rgba="0.2 0.2 0.2 1"/>
      <body name="right_arm_base_link" gravcomp="1">
        <geom class="link" type="capsule" size="0.08" fromto="0 0 0 0 0 0.24" mass="2.069" rgba="0.6 0.1 0.1 1"/>
        <body name="right_l0" pos="0 0 0.08" gravcomp="1">
          <joint name="robot_joint_1" axis="0 0 1" range="-3.0503 3.0503"/>
          <geom class="link" type="sphere" size="0.07" pos="0.081 0 0.237" mass="5.321" rgba="0.6 0.1 0.1 1"/>
          <geom type="sphere" size="0.09" pos="0 0 0.36" rgba="0.2 0.2 0.2 1"/>
          <body name="right_l1" pos="0.081 0.05 0.237" euler="-1.57079633 1.57079633 0" gravcomp="1">
            <joint name="robot_joint_2" axis="0 0 1" range="-3.8183 2.2824"/>
            <geom class="link" type="sphere" size="0.07" pos="0 0 0.1225" mass="4.505"/>
            <body name="right_l2" pos="0 -0.14 0.1425" euler="1.57079633 0 0" gravcomp="1">
              <joint name="robot_joint_3" axis="0 0 1" range="-3.0514 3.0514"/>
              <geom class="link" type="capsule" size="0.06" fromto="0 0 -0.035 0 0 0.315" mass="1.725" rgba="0.6 0.1 0.1 1"/>
              <body name="right_l3" pos="0 -0.042 0.26" euler="-1.57079633 0 0" gravcomp="1">
                <joint name="robot_joint_4" axis="0 0 1" range="-3.0514 3.0514"/>
                <geom class="link" type="sphere" size="0.06" pos="0 -0.01 -0.12" mass="2.474"/>
                <body name="right_l4" pos="0 -0.125 -0.1265" euler="1.57079633 0 0" gravcomp="1">
                  <joint name="robot_joint_5" axis="0 0 1" range="-2.9842 2.9842"/>
                  <geom name="robot_forearm" class="link" type="capsule" size="0.045" fromto="0 0 -0.04 0 0 0.32" mass="1.043" rgba="0.6 0.1 0.1 1"/>
                  <body name="right_l5" pos="0 0.031 0.275" euler="-1.57079633 0 0" gravcomp="1">
                    <joint name="robot_joint_6" axis="0 0 1" range="-2.9842 2.9842"/>
                    <geom name="robot_wrist" class="link" type="sphere" size="0.06" pos="0.01 0 0.09" mass="1.534"/>
                    <body name="right_l6" pos="0 -0.11 0.1053" euler="-1.57079633 -0.17453 3.14159265" gravcomp="1">
                      <joint name="robot_joint_7" axis="0 0 1" range="-4.7104 4.7104"/>
                      <geom name="robot_l6" class="link" type="capsule" size="0.065" fromto="0 0 -0.03 0 0 0.02" mass="0.329" rgba="0.6 0.1 0.1 1"/>
                      <body name="right_hand" pos="0 0 0.0245" euler="0 0 1.57079633" gravcomp="1">
                        <body name="right_gripper_base" pos="0 0 0.025" gravcomp="1">
                          <geom name="robot_hand" class="link" type="capsule" size="0.029" fromto="0 -0.05 0 0 0.05 0" mass="0.3"/>
                          <geom class="link" type="box" size="0.005 0.007 0.056" pos="0 0.03 0.07" rgba="0.3 0.3 0.3 1"/>
                          <geom class="link" type="box" size="0.005 0.007 0.056" pos="0 -0.03 0.07" rgba="0.3 0.3 0.3 1"/>
                          <frame pos="0.1 -0.02 0.12" euler="0 -1.57079633 -0.1">
                            <include file="spoon.xml"/>
                          </frame>
                          <body name="right_gripper" pos="0 0 0.1327" gravcomp="1">
                            <inertial pos="0 0 0" mass="0.0001" diaginertia="1e-8 1e-8 1e-8"/>
                            <site name="ee" size="0.005" rgba="0 1 0 1"/>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
