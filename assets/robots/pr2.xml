<!-- PR2, right arm (pr2_no_torso_lift_tall: torso fixed tall). Chain, masses and limits from the URDF (spec 3.2);
     one box per link fitted to its mesh bounding box carries the link mass. The left arm is not modelled
     (upstream parks it out of the way; it never touches the person). -->
<mujoco>
  <worldbody>
    <!-- URDF base link `base_footprint`, on the floor -->
    <body name="robot_base" pos="-0.75 -0.2 0">
      <body name="base_link" pos="0 0 0.051" gravcomp="1">
        <geom class="link" type="box" pos="0 0 0.328" size="0.334 0.334 0.328" mass="116.0"/>
        <body name="torso_lift_link" pos="-0.05 0 1.069675" gravcomp="1">
          <geom class="link" type="box" pos="-0.088 0 -0.096" size="0.2 0.264 0.41" mass="36.25"/>
          <geom type="sphere" size="0.12" pos="-0.01 0 0.38" rgba="0.75 0.77 0.8 1"/>
          <body name="r_shoulder_pan_link" pos="0 -0.188 0" gravcomp="1">
            <joint name="robot_joint_1" axis="0 0 1" range="-2.2854 0.7146"/>
            <geom class="link" type="box" pos="0.051 0 -0.1745" size="0.178 0.127 0.3165" mass="25.80"/>
            <body name="r_shoulder_lift_link" pos="0.1 0 0" gravcomp="1">
              <joint name="robot_joint_2" axis="0 1 0" range="-0.5236 1.3963"/>
              <geom class="link" type="box" pos="-0.0025 -0.0005 0" size="0.1245 0.0765 0.127" mass="2.750"/>
              <body name="r_upper_arm_roll_link" gravcomp="1">
                <joint name="robot_joint_3" axis="1 0 0" range="-3.9 0.8"/>
                <geom class="link" type="box" pos="0.1295 0 0" size="0.0105 0.072 0.072" mass="0.1"/>
                <body name="r_upper_arm_link" gravcomp="1">
                  <geom class="link" type="box" pos="0.216 -0.0005 -0.0015" size="0.268 0.0765 0.0845" mass="6.018"/>
                  <body name="r_elbow_flex_link" pos="0.4 0 0" gravcomp="1">
                    <joint name="robot_joint_4" axis="0 1 0" range="-2.3213 0"/>
                    <geom class="link" type="box" pos="0.0065 -0.0005 0" size="0.0865 0.0465 0.08" mass="1.903"/>
                    <body name="r_forearm_roll_link" gravcomp="1">
                      <!-- continuous in the URDF: the env uses +-1e10 as its limits -->
                      <joint name="robot_joint_5" axis="1 0 0" range="-1e10 1e10"/>
                      <geom class="link" type="box" pos="0.0415 0 0" size="0.0655 0.041 0.041" mass="0.1"/>
                      <body name="r_forearm_link" gravcomp="1">
                        <geom name="robot_forearm" class="link" type="box" pos="0.226 0 0.006" size="0.131 0.06 0.06" mass="2.580"/>
                        <body name="r_wrist_flex_link" pos="0.321 0 0" gravcomp="1">
                          <joint name="robot_joint_6" axis="0 1 0" range="-2.18 0"/>
                          <geom class="link" type="box" pos="-0.0045 0 -0.002" size="0.0325 0.021 0.039" mass="0.614"/>
                          <body name="r_wrist_roll_link" gravcomp="1">
                            <joint name="robot_joint_7" axis="1 0 0" range="-1e10 1e10"/>
                            <geom class="link" type="box" pos="0.0335 0 0" size="0.0085 0.019 0.019" mass="0.1"/>
                            <body name="r_gripper_palm_link" gravcomp="1">
                              <geom class="link" type="box" pos="0.077 0.0005 0" size="0.048 0.0505 0.024" mass="0.580"/>
                              <!-- fingers at the 0.03 opening: drawn only -->
                              <geom class="link" type="box" pos="0.17 0.028 0" size="0.05 0.01 0.012" rgba="0.3 0.3 0.3 1"/>
                              <geom class="link" type="box" pos="0.17 -0.028 0" size="0.05 0.01 0.012" rgba="0.3 0.3 0.3 1"/>
                              <geom name="robot_hand" class="robot_collision" type="capsule" fromto="0.05 0 0 0.2 0 0" size="0.045"/>
                              <body name="r_gripper_tool_frame" pos="0.18 0 0" gravcomp="1">
                                <inertial pos="0 0 0" mass="1.0" diaginertia="0.001 0.001 0.001"/>
                                <site name="ee" size="0.005" rgba="0 1 0 1"/>
                                <frame pos="0 -0.03 -0.11" euler="-0.2 0 0">
                                  <include file="spoon.xml"/>
                                </frame>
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
      </body>
    </body>
  </worldbody>
</mujoco>
