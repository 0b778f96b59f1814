<!--
  HRP-4 and a 10 kg measuring box (thesis §6.3.4, Fig. 28): the hands push a plate, and a force
  sensor between the plate and the box measures what reaches the box. As scene_push_box.xml
  otherwise; the plate is part of the box body's subtree, welded to it (no joint), so the
  sensor reads the plate-to-box force.
-->
<mujoco model="hrp4_force_sensor">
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
      <body name="object_plate" pos="-0.16 0 0">
        <inertial pos="0 0 0" mass="0.2" diaginertia="0.01 0.01 0.01"/>
        <geom name="object_plate" type="box" size="0.01 0.30 0.25" pos="0 0 0.55" rgba="0.3 0.5 0.8 1" priority="1" solref="0.004 1" friction="0.3 0.005 0.0001" contype="1" conaffinity="1"/>
        <site name="object_sensor" pos="0.01 0 0.55" size="0.02"/>
      </body>
    </body>
  </worldbody>
  <sensor>
    <!-- what the plate exerts on the box, in the site frame (x: into the box) [N] -->
    <force name="object_force" site="object_sensor"/>
  </sensor>
</mujoco>
