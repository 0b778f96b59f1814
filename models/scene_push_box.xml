<!--
  HRP-4 and a box to push (thesis §6.2.1, §6.3). `wbc play` places the box at run time so that
  its near face (x = -0.15 in the body frame) touches the hands where the task plans the contact,
  and sets its mass and friction (`--object-mass`, `--friction`; mass inf: the slide joints' ranges
  are closed to [0, 0], fixing the box to the floor).

  The box slides on three slide joints and cannot tip: the thesis's boxes slide, and a box pushed
  1.23 m up would otherwise topple before it moves. Its geom has priority 1, so its friction
  coefficient (not the floor's or the hand's) is the one MuJoCo uses in its contacts.
  noslip_iterations: see scene_wall.xml (soles creep under a steady tangential load otherwise).
-->
<mujoco model="hrp4_push_box">
  <include file="hrp4.xml"/>
  <option noslip_iterations="0"/>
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
      <geom name="object" type="box" size="0.15 0.35 0.68" rgba="0.75 0.6 0.4 1" priority="1" solref="0.004 1" friction="0.3 0.005 0.0001" contype="1" conaffinity="1"/>
    </body>
  </worldbody>
</mujoco>
