<!--
  HRP-4 and a wheeled cart to pull while walking (issue 34: the thesis's pull, beyond one door).
  `wbc play` places the cart so that the two grips on its handle are where the task plans the
  hands' contact, raises the handle (and stretches its posts) to the task's hand height, and
  sets the cart's mass and its rolling resistance from the task (`--object-mass`, `--friction`;
  mass inf closes the slides' ranges, fixing the cart).

  The cart rolls straight along x on a slide joint (its wheels fixed: it neither slips sideways
  nor turns) and does not tip or lift: its wheels are drawn, not simulated. (Casters that let it
  turn about its handle made it swing ±0.2 rad as the hands' forces came unequal in the steps.) The rolling resistance is Coulomb's, c_rr M g (c_rr: the
  task's `friction`), as the slide's dry friction (frictionloss, as the box's in scene_push_box.xml): it resists the pull
  with the force the plan knows beforehand, whatever the speed. Nothing of the cart collides
  (contype 0): the grips are what act. Each grip is a ball joint between a hand's site and its
  grip site (equality `grip_r`, `grip_l`), on while the plan holds the handle and off when it
  lets go: a closed hand on a bar. As the door's hook, a grip slides along the bar and a few
  centimetres up and down it (weightless): it pulls along x, it does not carry the arm's weight
  nor pull the hand sideways.
-->
<mujoco model="hrp4_cart">
  <include file="hrp4.xml"/>
  <option noslip_iterations="10"/>
  <statistic center="0.0 0 0.75" extent="1.8"/>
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
  <default>
    <default class="cart">
      <geom contype="0" conaffinity="0" rgba="0.35 0.45 0.6 1"/>
    </default>
    <default class="wheel">
      <geom contype="0" conaffinity="0" type="cylinder" size="0.07 0.02" euler="1.5708 0 0" rgba="0.15 0.15 0.15 1"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="1 -1 3" dir="-0.3 0.3 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" contype="1" conaffinity="1"/>
    <!-- The body's frame: on the floor below the middle of the handle. -->
    <body name="cart" pos="0.4 0 0">
      <joint name="cart_x" type="slide" axis="1 0 0" limited="true" range="-5 5"/>
      <inertial pos="0.42 0 0.35" mass="20" diaginertia="1.2 1.6 1.4"/>
      <geom name="cart" class="cart" type="box" size="0.36 0.27 0.15" pos="0.42 0 0.45"/>
      <geom name="cart_chassis" class="cart" type="box" size="0.38 0.25 0.015" pos="0.42 0 0.14" rgba="0.3 0.3 0.32 1"/>
      <geom class="wheel" pos="0.12 0.22 0.07"/>
      <geom class="wheel" pos="0.12 -0.22 0.07"/>
      <geom class="wheel" pos="0.72 0.22 0.07"/>
      <geom class="wheel" pos="0.72 -0.22 0.07"/>
      <!-- The posts from the basket's back up to the handle; their length is set with the handle's height. -->
      <geom name="cart_post_r" class="cart" type="capsule" size="0.012 0.2" pos="0 -0.24 0.8" rgba="0.3 0.3 0.32 1"/>
      <geom name="cart_post_l" class="cart" type="capsule" size="0.012 0.2" pos="0 0.24 0.8" rgba="0.3 0.3 0.32 1"/>
      <body name="cart_handle" pos="0 0 1.0">
        <geom name="cart_handle" class="cart" type="capsule" size="0.016" fromto="0 -0.26 0 0 0.26 0" rgba="0.2 0.2 0.2 1"/>
        <!-- Each grip slides along the bar and a little up and down it: it pulls along x, it
             neither holds the arm up nor the hand sideways (the plan knows only the pull). -->
        <body name="cart_grip_r" pos="0 -0.15 0" gravcomp="1">
          <joint name="cart_grip_r_z" type="slide" axis="0 0 1" limited="true" range="-0.05 0.05"/>
          <joint name="cart_grip_r_y" type="slide" axis="0 1 0" limited="true" range="-0.15 0.15"/>
          <inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>
          <site name="cart_grip_r" pos="0 0 0" size="0.015"/>
        </body>
        <body name="cart_grip_l" pos="0 0.15 0" gravcomp="1">
          <joint name="cart_grip_l_z" type="slide" axis="0 0 1" limited="true" range="-0.05 0.05"/>
          <joint name="cart_grip_l_y" type="slide" axis="0 1 0" limited="true" range="-0.15 0.15"/>
          <inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>
          <site name="cart_grip_l" pos="0 0 0" size="0.015"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <!-- the grips: on while the plan holds the handle -->
    <connect name="grip_r" site1="r_hand" site2="cart_grip_r" active="false"/>
    <connect name="grip_l" site1="l_hand" site2="cart_grip_l" active="false"/>
  </equality>
</mujoco>
