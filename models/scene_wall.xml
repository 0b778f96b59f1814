<!--
  HRP-4 on a floor, a wall to its front right: the scene of tests/gzmp_wall_mujoco.rs, where
  the robot leans on the wall with its right hand while its CoM moves forward (the GZMP of
  Harada et al. 2006 against physics).

  The wall is a box whose face towards the robot is the plane x = 0.30 m, from y = -0.80 m to
  y = -0.30 m (clear of the torso, which stays within |y| < 0.13 m) and 1.6 m high. World geoms
  have contype = conaffinity = 1 so that they collide with the robot's geoms (contype 2,
  conaffinity 1), which do not collide with each other.

  noslip_iterations: MuJoCo's soft friction lets a contact creep under a steady tangential load;
  a hand pushing on a wall loads the feet sideways and in yaw for seconds, and without the
  no-slip pass the soles turn on the floor (about 0.03 rad in a few seconds). Real friction
  does not creep.
-->
<mujoco model="hrp4_wall">
  <include file="hrp4.xml"/>
  <option noslip_iterations="10"/>
  <statistic center="0.1 -0.2 0.75" extent="1.8"/>
  <visual>
    <global offwidth="640" offheight="480" azimuth="120" elevation="-15"/>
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
    <geom name="wall" type="box" pos="0.35 -0.55 0.8" size="0.05 0.25 0.8" rgba="0.6 0.5 0.4 1" contype="1" conaffinity="1"/>
  </worldbody>
</mujoco>
