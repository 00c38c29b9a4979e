<!-- Floor, wheelchair, table and bowl. Drawn only: no reward term or contact needs them
     (food that leaves the spoon is out of play; see docs/fidelity.md). -->
<mujoco>
  <worldbody>
    <light pos="0 -1 3" dir="0 0.3 -1" diffuse="0.8 0.8 0.8"/>
    <light pos="-1.5 -1.5 2.5" dir="0.5 0.5 -1" diffuse="0.4 0.4 0.4"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="grid"/>
    <!-- wheelchair, base at (0, 0, 0.06); collision hull x [-0.39, 0.39], y [-0.55, 0.40], z [0, 1.24] -->
    <body name="wheelchair" pos="0 0 0.06">
      <geom name="wheelchair_seat" class="furniture" type="box" pos="0 -0.05 0.40" size="0.28 0.30 0.04"/>
      <geom name="wheelchair_back" class="furniture" type="box" pos="0 0.30 0.80" size="0.28 0.04 0.40" euler="-0.12 0 0"/>
      <geom name="wheelchair_wheel_r" class="furniture" type="cylinder" pos="-0.33 0.05 0.30" size="0.30 0.02" euler="0 1.5708 0"/>
      <geom name="wheelchair_wheel_l" class="furniture" type="cylinder" pos="0.33 0.05 0.30" size="0.30 0.02" euler="0 1.5708 0"/>
      <geom name="wheelchair_arm_r" class="furniture" type="box" pos="-0.30 -0.05 0.62" size="0.03 0.22 0.02"/>
      <geom name="wheelchair_arm_l" class="furniture" type="box" pos="0.30 -0.05 0.62" size="0.03 0.22 0.02"/>
      <geom name="wheelchair_footrest" class="furniture" type="box" pos="0 -0.50 0.06" size="0.20 0.05 0.01"/>
    </body>
    <!-- table: only the top collides upstream; box 1.5 x 1.0 x 0.05 centred at (0.25, -1.0, 0.70) -->
    <body name="table" pos="0.25 -1.0 0.70">
      <geom name="table_top" class="furniture" type="box" size="0.75 0.5 0.025" rgba="0.6 0.45 0.3 1"/>
      <geom class="furniture" type="box" pos="-0.7 -0.45 -0.35" size="0.025 0.025 0.35" rgba="0.6 0.45 0.3 1"/>
      <geom class="furniture" type="box" pos="0.7 -0.45 -0.35" size="0.025 0.025 0.35" rgba="0.6 0.45 0.3 1"/>
      <geom class="furniture" type="box" pos="-0.7 0.45 -0.35" size="0.025 0.025 0.35" rgba="0.6 0.45 0.3 1"/>
      <geom class="furniture" type="box" pos="0.7 0.45 -0.35" size="0.025 0.025 0.35" rgba="0.6 0.45 0.3 1"/>
    </body>
    <!-- bowl (decorative upstream too), about 0.145 m wide and 0.06 m tall, resting on the table -->
    <body name="bowl" pos="-0.15 -0.65 0.755">
      <geom class="furniture" type="cylinder" size="0.0725 0.03" pos="0 0 0.03" rgba="0.9 0.9 0.95 1"/>
    </body>
  </worldbody>
</mujoco>
