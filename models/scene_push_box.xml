<!--
  HRP-4 and a box to push (thesis §6.2.1, §6.3). `wbc play` places the box at run time so that
  its near face (x = -0.15 in the body frame) touches the hands where the task plans the contact,
  and sets its mass and friction (`--object-mass`, `--friction`; mass inf: the slide joints' ranges
  are closed to [0, 0], fixing the box to the floor).

  The box slides on three slide joints and cannot tip: the thesis's boxes slide, and a box pushed
  1.23 m up would otherwise topple before it moves. Its friction is Coulomb's, mu M g on the x and
  y slides as the joints' dry friction (frictionloss, set by `wbc play` and `wbc probe` from the
  mass and friction): static = dynamic, as the thesis's Eq. (63) assumes. Its geom touches the
  floor with the normal force only (condim 1; priority 1 over the floor) and the palms rule its
  contacts with the hands (priority 2, frictionless: models/hrp4.xml), so its normal load is its
  weight. Floor-contact friction at its four corners came in 1 ms impulses while it slid (0.57 N
  of wrist-force chatter on push_box_10kg against 0.16 N now), and softened to smooth them it let
  the box creep at 77 % of mu M g.
  noslip_iterations 10: see scene_wall.xml. Without it the soles creep under the push's steady
  tangential load (the leg odometry then reads the hands 7 mm ahead of where they are, and Eq. 70
  stops them short), and dry friction creeps below its limit. It costs about a tenth of the
  play's speed.
-->
<mujoco model="hrp4_push_box">
  <include file="hrp4.xml"/>
  <option noslip_iterations="10"/>
  <statistic center="0.3 0 0.75" extent="1.8"/>
  <visual>
    <global offwidth="640" offheight="480" azimuth="150" elevation="-15"/>
    <quality shadowsize="1024" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.92 0.94 0.97" rgb2="0.62 0.70 0.80" width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.84 0.86" rgb2="0.70 0.72 0.75" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0"/>
  </asset>
  <worldbody>
    <light name="sun" pos="1 -1 3" dir="-0.3 0.3 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" contype="1" conaffinity="1"/>
    <body name="object" pos="1.0 0 0.68">
      <joint name="object_x" type="slide" axis="1 0 0" limited="true" range="-5 5"/>
      <joint name="object_y" type="slide" axis="0 1 0" limited="true" range="-5 5"/>
      <joint name="object_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="10" diaginertia="1.3 1.1 0.4"/>
      <geom name="object" type="box" size="0.15 0.35 0.68" rgba="0.75 0.6 0.4 1" priority="1" condim="1" solref="0.004 1" contype="1" conaffinity="1"/>
    </body>
  </worldbody>
</mujoco>
