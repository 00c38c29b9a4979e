<!-- Shared compiler, physics and default settings of every feeding scene. -->
<mujoco>
  <!-- URDF rpy is fixed-axis roll-pitch-yaw, R = Rz*Ry*Rx: MuJoCo's extrinsic "XYZ". -->
  <!-- fusestatic merges jointless bodies into their parents: a shallower tree is much faster in MJX.
       Bodies named in the contact excludes of each scene (robot_base, human_base) are kept. -->
  <compiler angle="radian" eulerseq="XYZ" autolimits="true" fusestatic="true"/>
  <!-- 0.02 s physics step as upstream; 5 substeps make one 0.1 s env step (the env loops them).
       Joint limits are enforced by the env's control law and clamps, not by constraint rows. -->
  <option timestep="0.02" integrator="Euler" solver="Newton" iterations="4" ls_iterations="6"
          cone="pyramidal" jacobian="dense" gravity="0 0 -9.81">
    <flag limit="disable" frictionloss="disable" eulerdamp="disable"/>
  </option>
  <size memory="2M"/>
  <visual>
    <global offwidth="640" offheight="480" azimuth="35" elevation="-15"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
    <quality shadowsize="2048"/>
  </visual>
  <default>
    <!-- Geoms are visual and massless unless a class says otherwise. -->
    <geom contype="0" conaffinity="0" density="0" group="1"/>
    <joint damping="0" armature="0"/>
    <default class="link">
      <!-- a robot link: shape for drawing and for the inertia of the link's mass -->
      <geom rgba="0.75 0.77 0.8 1"/>
    </default>
    <default class="robot_collision">
      <!-- distal robot parts that may touch the person (explicit pairs only) -->
      <geom group="3" rgba="0.9 0.4 0.2 0.3"/>
    </default>
    <default class="skin">
      <geom rgba="0.85 0.66 0.52 1"/>
    </default>
    <default class="human_touch">
      <!-- human parts that food can land on: food passes them physically, the env measures touch -->
      <geom rgba="0.85 0.66 0.52 1"/>
    </default>
    <default class="food_contact">
      <!-- surfaces food rests on or bumps into (scoop, face): collide with food only (contype 0, conaffinity 1) -->
      <geom conaffinity="1" condim="3" friction="0.25 0.005 0.0001" solref="0.04 1" rgba="0.8 0.8 0.85 1"/>
    </default>
    <default class="food">
      <geom type="sphere" size="0.005" contype="1" conaffinity="1" condim="3" friction="0.25 0.005 0.0001"
            solref="0.04 1" mass="0.001" group="0" rgba="0.95 0.55 0.1 1"/>
    </default>
    <default class="furniture">
      <geom rgba="0.35 0.35 0.4 1"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.55 0.6 0.65" rgb2="0.45 0.5 0.55" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.05"/>
  </asset>
</mujoco>
