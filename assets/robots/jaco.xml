<!-- Kinova Jaco 2, 7 DoF (j2s7s300), mounted on the wheelchair. Chain, masses and limits from the URDF
     (spec 3.2); one capsule per link fitted to its collision bounding box carries the link mass. -->
<mujoco>
  <worldbody>
    <!-- arm mount bars on the wheelchair (static upstream, drawn here) -->
    <geom class="furniture" type="cylinder" size="0.0425 0.2" pos="-0.35 -0.10 0.32" euler="1.5708 0 0"/>
    <geom class="furniture" type="cylinder" size="0.0425 0.2" pos="-0.35 -0.30 0.12"/>
    <!-- URDF base link `root`; the env sets its pose per environment (Jaco's never moves) -->
    <body name="robot_base" pos="-0.35 -0.30 0.36" euler="0 0 -1.5708">
      <body name="link_base" gravcomp="1">
        <geom class="link" type="capsule" size="0.04" fromto="0 0 0.0 0 0 0.12" mass="0.468"/>
        <body name="link_1" pos="0 0 0.15675" euler="0 3.14159265 0" gravcomp="1">
          <joint name="robot_joint_1" axis="0 0 1" range="-6.28318531 6.28318531"/>
          <geom class="link" type="capsule" size="0.041" fromto="0 0 -0.119 0 0 -0.041" mass="0.748"/>
          <body name="link_2" pos="0 0.0016 -0.11875" euler="-1.57079633 0 3.14159265" gravcomp="1">
            <joint name="robot_joint_2" axis="0 0 1" range="0.8203 5.4629"/>
            <geom class="link" type="capsule" size="0.041" fromto="0 -0.164 0 0 0 0" mass="0.845"/>
            <body name="link_3" pos="0 -0.205 0" euler="-1.57079633 0 0" gravcomp="1">
              <joint name="robot_joint_3" axis="0 0 1" range="-6.28318531 6.28318531"/>
              <geom class="link" type="capsule" size="0.041" fromto="0 0 -0.205 0 0 -0.041" mass="0.845"/>
              <body name="link_4" pos="0 0 -0.205" euler="1.57079633 0 3.14159265" gravcomp="1">
                <joint name="robot_joint_4" axis="0 0 1" range="0.5236 5.7596"/>
                <geom class="link" type="capsule" size="0.041" fromto="0 0 0 0 0.166 0" mass="0.676"/>
                <body name="link_5" pos="0 0.2073 -0.0114" euler="-1.57079633 0 3.14159265" gravcomp="1">
                  <joint name="robot_joint_5" axis="0 0 1" range="-6.28318531 6.28318531"/>
                  <geom name="robot_link_5" class="link" type="capsule" size="0.032" fromto="0 0 -0.103 0 0 -0.032" mass="0.463"/>
                  <body name="link_6" pos="0 0 -0.10375" euler="1.57079633 0 3.14159265" gravcomp="1">
                    <joint name="robot_joint_6" axis="0 0 1" range="1.1345 5.1487"/>
                    <geom name="robot_link_6" class="link" type="capsule" size="0.032" fromto="0 0 0 0 0.072 0" mass="0.463"/>
                    <body name="link_7" pos="0 0.10375 0" euler="-1.57079633 0 3.14159265" gravcomp="1">
                      <joint name="robot_joint_7" axis="0 0 1" range="-6.28318531 6.28318531"/>
                      <geom name="robot_hand" class="link" type="capsule" size="0.05" fromto="0 0 -0.071 0 0 -0.05" mass="0.99"/>
                      <!-- three fingers held at the 1.33 rad opening: drawn only -->
                      <geom class="link" type="box" size="0.012 0.01 0.03" pos="0.003 0.035 -0.145" euler="-0.5 0 0" rgba="0.3 0.3 0.3 1"/>
                      <geom class="link" type="box" size="0.012 0.01 0.03" pos="0.025 -0.03 -0.145" euler="0.5 0 0.5" rgba="0.3 0.3 0.3 1"/>
                      <geom class="link" type="box" size="0.012 0.01 0.03" pos="-0.025 -0.03 -0.145" euler="0.5 0 -0.5" rgba="0.3 0.3 0.3 1"/>
                      <body name="end_effector" pos="0 0 -0.16" euler="3.14159265 0 0" gravcomp="1">
                        <inertial pos="0 0 0" mass="0.001" diaginertia="1e-6 1e-6 1e-6"/>
                        <site name="ee" size="0.005" rgba="0 1 0 1"/>
                        <!-- spoon at the tool offset, in the URDF frame of the tool link -->
                        <frame pos="0.1 -0.0225 0.03" euler="0 -1.57079633 -0.1">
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
  </worldbody>
</mujoco>
