<!--
  HRP-4 and a fridge door to pull open (thesis §6.2.2, Fig. 20). The door hangs on a vertical
  hinge; `wbc play` moves the hinge to the task's hinge point and the handle to its contact point,
  turns the hook on when the hand reaches the handle (a ball joint between the hand site and
  the handle: the thesis's hook), and emulates the magnetic latch as a closing force at the
  handle that decays with the opening gap (1.5 kgf when closed).
  The door opens the way the task's arc turns (its hinge range is set to match), and its panel
  is resized to span from the hinge past the handle.
  The door is a visual panel (no collisions): the hook, the hinge and the latch are what act.
  The hook hangs on a vertical bar (slide joints of the handle): it pulls along the door's
  normal; it neither lifts the hand nor holds it sideways.
-->
<mujoco model="hrp4_fridge">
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
    <body name="door" pos="0.45 0.30 0">
      <joint name="door_hinge" type="hinge" axis="0 0 1" range="-1.6 0" damping="0.5" limited="true"/>
      <!-- 3 kg effective at the handle (0.45 m): I_hinge = 3 x 0.45^2 = 0.6075 kg m^2 -->
      <inertial pos="0 -0.30 1.0" mass="3.0" diaginertia="0.35 0.35 0.3375"/>
      <geom name="door" type="box" size="0.02 0.30 0.6" pos="0.07 -0.27 1.0" rgba="0.9 0.9 0.92 1" contype="0" conaffinity="0"/>
      <body name="handle" pos="0 -0.45 1.0">
        <!-- the hook slides along the vertical bar: it pulls, it does not hold the hand up -->
        <joint name="handle_slide" type="slide" axis="0 0 1" limited="true" range="-0.07 0.07"/>
        <!-- and a little along the door (the hook's width): it pulls along the door's normal -->
        <joint name="handle_side" type="slide" axis="0 1 0" limited="true" range="-0.02 0.02"/>
        <inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>
        <geom name="handle" type="capsule" size="0.012" fromto="0 0 -0.08 0 0 0.08" rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/>
        <geom type="capsule" size="0.008" fromto="0 0 0.07 0.05 0 0.07" rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/>
        <geom type="capsule" size="0.008" fromto="0 0 -0.07 0.05 0 -0.07" rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/>
        <site name="handle_grip" pos="0 0 0" size="0.015"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <!-- the hook: on once the hand reaches the handle -->
    <connect name="hook" site1="r_hand" site2="handle_grip" active="false"/>
  </equality>
</mujoco>
