<!-- Eight food particles: spheres of radius 5 mm and 1 g, the only bodies that feel gravity.
     Their start poses are overwritten at every reset from the settled bank. -->
<mujoco>
  <worldbody>
    <body name="food_0" pos="0 -0.6 1.0"><freejoint/><geom name="food_0" class="food"/></body>
    <body name="food_1" pos="0 -0.6 1.02"><freejoint/><geom name="food_1" class="food"/></body>
    <body name="food_2" pos="0 -0.6 1.04"><freejoint/><geom name="food_2" class="food"/></body>
    <body name="food_3" pos="0 -0.6 1.06"><freejoint/><geom name="food_3" class="food"/></body>
    <body name="food_4" pos="0 -0.6 1.08"><freejoint/><geom name="food_4" class="food"/></body>
    <body name="food_5" pos="0 -0.6 1.10"><freejoint/><geom name="food_5" class="food"/></body>
    <body name="food_6" pos="0 -0.6 1.12"><freejoint/><geom name="food_6" class="food"/></body>
    <body name="food_7" pos="0 -0.6 1.14"><freejoint/><geom name="food_7" class="food"/></body>
  </worldbody>
</mujoco>
