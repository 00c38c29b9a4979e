<!-- The spoon, included inside the robot's tool link (a rigid child body, no equality constraint).
     Frame: origin at the bottom-centre of the scoop, +y the open side, +z along the handle.
     Scaled size: x [-0.018, 0.018], y [0.0007, 0.0174], z [-0.030, 0.140]; the inner surface of the scoop
     runs from y 0.0016 at the bottom to 0.0156 at the rim. That surface is built from a flat bottom and four
     inclined plates, so food collects in the middle as in the curved original. The plates are 12 mm thick,
     growing outward from the inner surface, because a 1 mm plate lets a falling particle tunnel through it
     in one 0.02 s step; only food touches them (the person feels `spoon_scoop` and `spoon_handle`). -->
<mujoco>
  <body name="spoon" gravcomp="1">
    <site name="spoon" size="0.003" rgba="0 0.6 1 1"/>
    <geom name="spoon_bottom" class="food_contact" type="box" pos="0 -0.0044 0" size="0.009 0.006 0.015" mass="1.0" group="3"/>
    <geom name="spoon_tip" class="food_contact" type="box" pos="0 0.0042137 -0.026594" euler="0.75093 0 0" size="0.018 0.006 0.010259" group="3"/>
    <geom name="spoon_heel" class="food_contact" type="box" pos="0 0.0042137 0.026594" euler="-0.75093 0 0" size="0.018 0.006 0.010259" group="3"/>
    <geom name="spoon_side_r" class="food_contact" type="box" pos="-0.018547 0.0053555 0" euler="0 0 -0.99946" size="0.0083217 0.006 0.03" group="3"/>
    <geom name="spoon_side_l" class="food_contact" type="box" pos="0.018547 0.0053555 0" euler="0 0 0.99946" size="0.0083217 0.006 0.03" group="3"/>
    <!-- the whole scoop and the handle as the person feels them (explicit pairs with the face and neck) -->
    <geom name="spoon_scoop" type="box" pos="0 0.00815 0" size="0.018 0.00745 0.03" group="3"/>
    <geom name="spoon_handle" type="capsule" fromto="0 0.005 0.032 0 0.008 0.14" size="0.004" rgba="0.8 0.8 0.85 1"/>
    <!-- drawn scoop -->
    <geom type="ellipsoid" size="0.018 0.0045 0.03" pos="0 0.005 0" rgba="0.8 0.8 0.85 0.6"/>
  </body>
</mujoco>
