<!-- Baxter, right arm. Chain, masses and limits from the URDF (spec 3.2); the URDF's collision cylinders
     become capsules of the same radius and length. The left arm is not modelled (parked upstream). -->
<mujoco>
  <worldbody>
    <!-- URDF base link `base` (z 0.925) -->
    <body name="robot_base" pos="-0.95 0.15 0.925">
      <body name="torso" gravcomp="1">
        <geom class="link" type="box" pos="-0.009 -0.0005 0.4065" size="0.209 0.3355 0.4685" mass="35.34"/>
        <geom type="sphere" size="0.11" pos="0.06 0 0.72" rgba="0.6 0.1 0.1 1"/>
        <body name="right_arm_mount" pos="0.024645 -0.219645 0.118588" euler="0 0 -0.7854" gravcomp="1">
          <inertial pos="0 0 0" mass="0.0001" diaginertia="1e-8 1e-8 1e-8"/>
          <body name="right_upper_shoulder" pos="0.055695 0 0.011038" gravcomp="1">
            <joint name="robot_joint_1" axis="0 0 1" range="-1.7017 1.7017"/>
            <geom class="link" type="capsule" size="0.06" fromto="0 0 0 0 0 0.2722" mass="5.700" rgba="0.6 0.1 0.1 1"/>
            <body name="right_lower_shoulder" pos="0.069 0 0.27035" euler="-1.57079633 0 0" gravcomp="1">
              <joint name="robot_joint_2" axis="0 0 1" range="-2.147 1.047"/>
              <geom class="link" type="capsule" size="0.06" fromto="0 0 -0.06 0 0 0.06" mass="3.227"/>
              <body name="right_upper_elbow" pos="0.102 0 0" euler="1.57079633 0 1.57079633" gravcomp="1">
                <joint name="robot_joint_3" axis="0 0 1" range="-3.0542 3.0542"/>
                <geom class="link" type="capsule" size="0.06" fromto="0 0 -0.107 0 0 0" mass="4.313" rgba="0.6 0.1 0.1 1"/>
                <body name="right_lower_elbow" pos="0.069 0 0.26242" euler="-1.57079633 -1.57079633 0" gravcomp="1">
                  <joint name="robot_joint_4" axis="0 0 1" range="-0.05 2.618"/>
                  <geom class="link" type="capsule" size="0.06" fromto="0 0 -0.05 0 0 0.05" mass="2.072"/>
                  <body name="right_upper_forearm" pos="0.10359 0 0" euler="1.57079633 0 1.57079633" gravcomp="1">
                    <joint name="robot_joint_5" axis="0 0 1" range="-3.059 3.059"/>
                    <geom name="robot_forearm" class="link" type="capsule" size="0.06" fromto="0 0 -0.088 0 0 0" mass="2.247" rgba="0.6 0.1 0.1 1"/>
                    <body name="right_lower_forearm" pos="0.01 0 0.2707" euler="-1.57079633 -1.57079633 0" gravcomp="1">
                      <joint name="robot_joint_6" axis="0 0 1" range="-1.5708 2.094"/>
                      <geom class="link" type="capsule" size="0.06" fromto="0 0 -0.05 0 0 0.05" mass="1.610"/>
                      <body name="right_wrist" pos="0.115975 0 0" euler="1.57079633 0 1.57079633" gravcomp="1">
                        <joint name="robot_joint_7" axis="0 0 1" range="-3.059 3.059"/>
                        <geom name="robot_wrist" class="link" type="capsule" size="0.06" fromto="0 0 -0.0825 0 0 0.0825" mass="0.351"/>
                        <body name="right_hand" pos="0 0 0.11355" gravcomp="1">
                          <geom class="link" type="capsule" size="0.04" fromto="0 0 -0.0464 0 0 0" mass="0.191"/>
                          <body name="right_gripper_base" pos="0 0 0.025" gravcomp="1">
                            <geom name="robot_hand" class="link" type="capsule" size="0.029" fromto="0 -0.05 0 0 0.05 0" mass="0.3"/>
                            <!-- fingers at 0: drawn only -->
                            <geom class="link" type="box" size="0.005 0.007 0.056" pos="0 0.03 0.07" rgba="0.3 0.3 0.3 1"/>
                            <geom class="link" type="box" size="0.005 0.007 0.056" pos="0 -0.03 0.07" rgba="0.3 0.3 0.3 1"/>
                            <!-- spoon at the tool offset, in the URDF frame of the tool link -->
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
    </body>
  </worldbody>
</mujoco>
