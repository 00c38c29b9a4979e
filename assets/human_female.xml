<!-- Seated female care-receiver (Assistive Gym human, spec section 4), 62.5 kg, static in the wheelchair pose:
     elbows -90 deg, hips -90 deg, knees +80 deg, shoulder sockets +-5 deg. Only the neck and head move, driven by
     the env's servo (4 joints). Neck and head masses are 1 % and 7 % of the body mass; the rest is fixed.
     Generated from the spec tables; both genders share one structure so the env can swap them per environment. -->
<mujoco>
  <worldbody>
    <body name="human_base" pos="0 0.03 0.86">
      <geom name="human_chest" class="human_touch" type="capsule" size="0.127" fromto="-0.005 0 0 0.005 0 0"/>
      <body name="human_shoulders" pos="0 0 0.132">
        <geom name="human_shoulder_r" class="human_touch" type="capsule" size="0.092" fromto="-0.08995 0 0 -0.06185 0 0"/>
        <geom name="human_shoulder_l" class="human_touch" type="capsule" size="0.092" fromto="0.06185 0 0 0.08995 0 0"/>
        <body name="human_upperarm_r" pos="-0.159 0 0" euler="0 0.0872665 0">
          <geom name="human_upperarm_r" class="human_touch" type="capsule" size="0.0355" fromto="0 0 -0.264 0 0 0"/>
          <body name="human_forearm_r" pos="0 0 -0.264" euler="-1.5708 0 0">
            <geom name="human_forearm_r" class="human_touch" type="capsule" size="0.027" fromto="0 0 -0.234 0 0 0"/>
            <body name="human_hand_r" pos="0 0 -0.261">
              <geom name="human_hand_r" class="human_touch" type="sphere" size="0.0355" pos="0 0 -0.0355"/>
            </body>
          </body>
        </body>
        <body name="human_upperarm_l" pos="0.159 0 0" euler="0 -0.0872665 0">
          <geom name="human_upperarm_l" class="human_touch" type="capsule" size="0.0355" fromto="0 0 -0.264 0 0 0"/>
          <body name="human_forearm_l" pos="0 0 -0.264" euler="-1.5708 0 0">
            <geom name="human_forearm_l" class="human_touch" type="capsule" size="0.027" fromto="0 0 -0.234 0 0 0"/>
            <body name="human_hand_l" pos="0 0 -0.261">
              <geom name="human_hand_l" class="human_touch" type="sphere" size="0.0355" pos="0 0 -0.0355"/>
            </body>
          </body>
        </body>
      </body>
      <body name="human_neck" pos="0 0 0.132" gravcomp="1">
        <joint name="human_neck" axis="1 0 0" range="-0.174533 0.349066"/>
        <geom name="human_neck" class="human_touch" type="capsule" size="0.05" fromto="0 0 0.0295 0 0 0.1505" mass="0.625"/>
        <body name="human_head" pos="0 0 0.12" gravcomp="1">
          <!-- three joints in one body: the head turns by Rx(head_x) Ry(head_y) Rz(head_z) relative to the neck -->
          <joint name="human_head_x" axis="1 0 0" range="-0.872665 0.872665"/>
          <joint name="human_head_y" axis="0 1 0" range="-0.593412 0.593412"/>
          <joint name="human_head_z" axis="0 0 1" range="-1.22173 1.22173"/>
          <geom name="human_head" class="food_contact" type="sphere" size="0.085" pos="0 -0.02 0.072" mass="4.375" rgba="0.85 0.66 0.52 1"/>
          <geom type="sphere" size="0.012" pos="-0.035 -0.085 0.09" rgba="0.1 0.1 0.1 1"/>
          <geom type="sphere" size="0.012" pos="0.035 -0.085 0.09" rgba="0.1 0.1 0.1 1"/>
          <geom type="box" size="0.02 0.004 0.006" pos="0 -0.096 0.03" rgba="0.6 0.2 0.2 1"/>
          <site name="mouth" pos="0 -0.1 0.03" size="0.006" rgba="1 0 0 1"/>
        </body>
      </body>
      <body name="human_waist" pos="0 0 -0.15">
        <geom name="human_waist" class="human_touch" type="capsule" size="0.11" fromto="-0.0045 0 0 0.0045 0 0"/>
        <body name="human_hips" pos="0 0 -0.075">
          <geom name="human_hips" class="human_touch" type="capsule" size="0.127" fromto="-0.0585 0 -0.075 0.0585 0 -0.075"/>
        <body name="human_thigh_r" pos="-0.092 0 -0.075" euler="-1.5708 0 0">
          <geom name="human_thigh_r" class="human_touch" type="capsule" size="0.0775" fromto="0 0 -0.391 0 0 0"/>
          <body name="human_shin_r" pos="0 0 -0.391" euler="1.39626 0 0">
            <geom name="human_shin_r" class="human_touch" type="capsule" size="0.045" fromto="0 0 -0.367 0 0 0"/>
            <body name="human_foot_r" pos="0 0 -0.3895">
              <geom name="human_foot_r" class="human_touch" type="capsule" size="0.045" fromto="0 -0.1875 -0.0225 0 0.0075 -0.0225"/>
            </body>
          </body>
        </body>
        <body name="human_thigh_l" pos="0.092 0 -0.075" euler="-1.5708 0 0">
          <geom name="human_thigh_l" class="human_touch" type="capsule" size="0.0775" fromto="0 0 -0.391 0 0 0"/>
          <body name="human_shin_l" pos="0 0 -0.391" euler="1.39626 0 0">
            <geom name="human_shin_l" class="human_touch" type="capsule" size="0.045" fromto="0 0 -0.367 0 0 0"/>
            <body name="human_foot_l" pos="0 0 -0.3895">
              <geom name="human_foot_l" class="human_touch" type="capsule" size="0.045" fromto="0 -0.1875 -0.0225 0 0.0075 -0.0225"/>
            </body>
          </body>
        </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
