<!--
  HRP-4 (Kawada / AIST) for MuJoCo, written for wbc.

  Kinematics, joint limits (position, velocity, effort), link masses, centres of mass and full
  inertia tensors are HRP-4's published numbers. Everything else is ours:
  - Collision geometry is simple capsules and boxes; there are no meshes.
  - Each sole is a box of 0.22 m x 0.12 m (the reference data has no sole outline), its bottom
    face 0.093 m below the ankle axis, its centre 0.02 m ahead of and 0.01 m outward of the ankle.
  - The sole plates are bodies of their own without mass, welded below the ankle-roll link, so
    that the foot force/torque sensors measure the ground reaction (as HRP-4's sensors do).
  - The finger links (F22..F53 on each hand, 29.37 g per hand, driven with HAND_J1 on the real
    robot) are lumped into *_HAND_J1_LINK, and the ankle plates r_ankle/l_ankle (0.578 kg each)
    into *_ANKLE_R_LINK, keeping their mass, centre of mass and inertia. Total mass: 38.055 kg.
  - Joint velocity limits [rad/s] are stored as each joint's first user value (nuser_jnt = 1).
  - Servo gains (kp, kv) and rotor armature are our estimates of a stiff, high-gain position
    servo; the torque a servo can apply is clamped at the joint's effort limit (actuatorfrcrange).
  Angles are in radians, lengths in metres, masses in kilograms.
-->
<mujoco model="hrp4">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast"/>
  <size nuser_jnt="1"/>

  <default>
    <joint damping="0.2" frictionloss="0"/>
    <!-- robot geoms collide with the world (contype 1) but not with each other -->
    <geom contype="2" conaffinity="1" condim="3" friction="1 0.005 0.0001" rgba="0.75 0.75 0.78 1"/>
    <site group="4" rgba="1 0.3 0.3 1"/>
    <default class="foot">
      <geom type="box" size="0.11 0.06 0.01" rgba="0.25 0.25 0.28 1"/>
    </default>
    <!-- gains: kp [N m/rad], kv [N m s/rad]; armature [kg m^2] -->
    <default class="leg">
      <joint armature="0.1"/>
      <position kp="4000" kv="40"/>
    </default>
    <default class="hip_yaw">
      <joint armature="0.05"/>
      <position kp="1500" kv="15"/>
    </default>
    <default class="ankle_roll">
      <joint armature="0.05"/>
      <position kp="2000" kv="20"/>
    </default>
    <default class="chest">
      <joint armature="0.1"/>
      <position kp="3000" kv="30"/>
    </default>
    <default class="neck">
      <joint armature="0.01"/>
      <position kp="200" kv="2"/>
    </default>
    <default class="arm">
      <joint armature="0.05"/>
      <position kp="800" kv="8"/>
    </default>
    <default class="wrist">
      <joint armature="0.01"/>
      <position kp="200" kv="2"/>
    </default>
    <default class="hand">
      <joint armature="0.002"/>
      <!-- critically damped (they rang at zeta 0.5 and shook the wrist sensors) -->
      <position kp="20" kv="1"/>
    </default>
    <!-- The fingers do not touch anything: the hands push with their palms. Folding under a
         few newtons, they were a soft, ringing contact in front of the wrist sensors. -->
    <default class="finger">
      <geom contype="0" conaffinity="0"/>
    </default>
    <!-- The palm pushes. Its contact rules over the object's (priority 2 over 1): normal
         force only (condim 1; with friction, the hands' small vertical motions on the box face
         load and unload the box on the floor, which changed its friction in step with the
         push and biased the probe's mass estimate by tens of per cent), and soft, a rubber
         pad of a few millimetres (solref time constant 10 ms, critically damped) in front of
         the position-servoed wrists. The same model plays, probes and renders. -->
    <default class="palm">
      <geom priority="2" condim="1" solref="0.01 1"/>
    </default>
  </default>

  <worldbody>
    <body name="waist" pos="0 0 0.792150992963526">
      <freejoint name="root"/>
      <inertial pos="-0.0215609 0.00145914 0.14111505" mass="6.93472" fullinertia="0.05776087 0.0285208 0.05527734 7.331e-05 0.0014889 -0.00075717"/>
      <geom name="waist_geom" type="box" size="0.065 0.115 0.055" pos="-0.015 0 0.07"/>
      <site name="waist" pos="0 0 0" size="0.01"/>
      <site name="imu" pos="-0.0325 0 0.1095" size="0.01"/>
      <body name="R_HIP_Y_LINK" pos="0 -0.0875 0">
        <joint name="R_HIP_Y" class="hip_yaw" axis="0 0 1" range="-0.78539815 0.78539815" actuatorfrcrange="-41.65 41.65" user="5.0789081233"/>
        <inertial pos="-0.01667657 2e-08 0.04993135" mass="1.1356" fullinertia="0.00151524 0.00231285 0.00149651 -2.8e-07 -0.00048566 0"/>
        <geom type="cylinder" size="0.045 0.03" pos="0 0 0.045"/>
        <body name="R_HIP_R_LINK" pos="0 0 0">
          <joint name="R_HIP_R" class="leg" axis="1 0 0" range="-0.436332305555556 0.436332305555556" actuatorfrcrange="-224.91 224.91" user="2.82743338823"/>
          <inertial pos="-0.00431692 0.00595121 -0.00052352" mass="0.58494148" fullinertia="0.00046475 0.00029804 0.00061763 -1.508e-05 -6.5e-07 2.39e-06"/>
          <body name="R_HIP_P_LINK" pos="0 0 0">
            <joint name="R_HIP_P" class="leg" axis="0 1 0" range="-1.34390350111111 0.418879013333333" actuatorfrcrange="-114.95 114.95" user="5.51873109481"/>
            <inertial pos="0.00401404 0.01530275 -0.18851723" mass="2.0648" fullinertia="0.03160432 0.03070237 0.00275655 -3.38e-06 0.00063965 0.00133966"/>
            <geom type="capsule" size="0.05" fromto="0 0 -0.04 0 0.01905 -0.33"/>
            <body name="R_KNEE_P_LINK" pos="0 0.01905 -0.358">
              <joint name="R_KNEE_P" class="leg" axis="0 1 0" range="0.0122173045555556 2.17642554011111" actuatorfrcrange="-242.76 242.76" user="2.61799387799"/>
              <inertial pos="-0.01122115 -0.00133701 -0.15252868" mass="2.08123" fullinertia="0.01900442 0.01944097 0.00189659 -4.75e-06 -0.0014589 2.008e-05"/>
              <geom type="capsule" size="0.045" fromto="0 0 -0.03 0 0 -0.30"/>
              <body name="R_ANKLE_P_LINK" pos="0 0 -0.341150992963526">
                <joint name="R_ANKLE_P" class="leg" axis="0 1 0" range="-0.989601669 0.267035371" actuatorfrcrange="-163.41 163.41" user="4.71238898038"/>
                <inertial pos="-0.00368911 -0.00015844 0.00129883" mass="0.26784726" fullinertia="8.094e-05 0.00015522 0.00017313 -1.6e-07 -1.33e-06 -7e-08"/>
                <body name="R_ANKLE_R_LINK" pos="0 0 0">
                  <joint name="R_ANKLE_R" class="ankle_roll" axis="1 0 0" range="-0.593411935555556 0.593411935555556" actuatorfrcrange="-42.07 42.07" user="5.02654824574"/>
                  <inertial pos="0.00313025439411758 -0.00506512835352675 -0.0604797561198492" mass="1.30119381" fullinertia="0.0025241205563096 0.00398445010083761 0.00463105503816382 6.23729483988492e-05 0.000302373239473002 -0.0001220806456517"/>
                  <geom type="box" size="0.05 0.04 0.03" pos="0 0 -0.05"/>
                  <!-- sole plate below the ankle: its own body so that the r foot force/torque sensor sees the ground reaction -->
                  <body name="r_sole" pos="0 0 -0.093">
                    <geom name="r_foot" class="foot" pos="0.02 -0.01 0.01"/>
                    <site name="r_sole" pos="0 0 0" size="0.01"/>
                    <site name="r_foot_ft" pos="0 0 0" size="0.005"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="L_HIP_Y_LINK" pos="0 0.0875 0">
        <joint name="L_HIP_Y" class="hip_yaw" axis="0 0 1" range="-0.78539815 0.78539815" actuatorfrcrange="-41.65 41.65" user="5.0789081233"/>
        <inertial pos="-0.01667657 2e-08 0.04993135" mass="1.1356" fullinertia="0.00151524 0.00231285 0.00149651 -2.8e-07 -0.00048566 0"/>
        <geom type="cylinder" size="0.045 0.03" pos="0 0 0.045"/>
        <body name="L_HIP_R_LINK" pos="0 0 0">
          <joint name="L_HIP_R" class="leg" axis="1 0 0" range="-0.436332305555556 0.436332305555556" actuatorfrcrange="-224.91 224.91" user="2.82743338823"/>
          <inertial pos="-0.00431692 0.00595121 -0.00052352" mass="0.58494148" fullinertia="0.00046475 0.00029804 0.00061763 -1.508e-05 -6.5e-07 2.39e-06"/>
          <body name="L_HIP_P_LINK" pos="0 0 0">
            <joint name="L_HIP_P" class="leg" axis="0 1 0" range="-1.34390350111111 0.418879013333333" actuatorfrcrange="-114.95 114.95" user="5.51873109481"/>
            <inertial pos="0.00400906 -0.00541624 -0.18827632" mass="2.06366" fullinertia="0.03174381 0.03068623 0.00291548 9.784e-05 0.00063909 -0.00254187"/>
            <geom type="capsule" size="0.05" fromto="0 0 -0.04 0 -0.01905 -0.33"/>
            <body name="L_KNEE_P_LINK" pos="0 -0.01905 -0.358">
              <joint name="L_KNEE_P" class="leg" axis="0 1 0" range="0.0122173045555556 2.17642554011111" actuatorfrcrange="-242.76 242.76" user="2.61799387799"/>
              <inertial pos="-0.01122115 -0.00133701 -0.15252868" mass="2.08123" fullinertia="0.01900442 0.01944097 0.00189659 -4.75e-06 -0.0014589 2.008e-05"/>
              <geom type="capsule" size="0.045" fromto="0 0 -0.03 0 0 -0.30"/>
              <body name="L_ANKLE_P_LINK" pos="0 0 -0.341150992963526">
                <joint name="L_ANKLE_P" class="leg" axis="0 1 0" range="-0.989601669 0.267035371" actuatorfrcrange="-163.41 163.41" user="4.71238898038"/>
                <inertial pos="-0.00368911 -0.00015844 0.00129883" mass="0.26784726" fullinertia="8.094e-05 0.00015522 0.00017313 -1.6e-07 -1.33e-06 -7e-08"/>
                <body name="L_ANKLE_R_LINK" pos="0 0 0">
                  <joint name="L_ANKLE_R" class="ankle_roll" axis="1 0 0" range="-0.593411935555556 0.593411935555556" actuatorfrcrange="-42.07 42.07" user="5.02654824574"/>
                  <inertial pos="0.00313025439411758 0.0050651339090272 -0.0604797561198492" mass="1.30119381" fullinertia="0.00252412048308006 0.00398445010083761 0.00463105496493428 -6.23729011358066e-05 0.000302373239473002 0.000122080540372458"/>
                  <geom type="box" size="0.05 0.04 0.03" pos="0 0 -0.05"/>
                  <!-- sole plate below the ankle: its own body so that the l foot force/torque sensor sees the ground reaction -->
                  <body name="l_sole" pos="0 0 -0.093">
                    <geom name="l_foot" class="foot" pos="0.02 0.01 0.01"/>
                    <site name="l_sole" pos="0 0 0" size="0.01"/>
                    <site name="l_foot_ft" pos="0 0 0" size="0.005"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="CHEST_P_LINK" pos="0.01 0 0.197">
        <joint name="CHEST_P" class="chest" axis="0 1 0" range="-0.209439506666667 0.523598766666667" actuatorfrcrange="-114.95 114.95" user="5.51873109481"/>
        <inertial pos="-0.00442006 0.00280574 0.03664874" mass="1.24072" fullinertia="0.00250228 0.00266086 0.0015461 -1.572e-05 -1.986e-05 0.00013179"/>
        <body name="torso" pos="0 0 0">
          <joint name="CHEST_Y" class="chest" axis="0 0 1" range="-0.610865227777778 0.610865227777778" actuatorfrcrange="-107.1 107.1" user="5.92713813977"/>
          <inertial pos="-0.02868847 -0.00245957 0.20400698" mass="6.67348" fullinertia="0.06656275 0.05508979 0.04262738 -9.681e-05 0.00599103 -0.00017557"/>
          <geom name="torso_geom" type="box" size="0.085 0.125 0.13" pos="-0.03 0 0.22"/>
          <body name="NECK_Y_LINK" pos="-0.04 0 0.434">
            <joint name="NECK_Y" class="neck" axis="0 0 1" range="-1.22173045555556 1.22173045555556" actuatorfrcrange="-12.4 12.4" user="4.1154863762"/>
            <inertial pos="-0.01142441 0.00157484 -0.02134892" mass="0.41214752" fullinertia="0.00061014 0.00068918 0.00040587 4.35e-06 7.329e-05 -1.384e-05"/>
            <body name="NECK_P_LINK" pos="0 0 0">
              <joint name="NECK_P" class="neck" axis="0 1 0" range="-0.523598766666667 0.436332305555556" actuatorfrcrange="-12.4 12.4" user="4.1154863762"/>
              <inertial pos="0.00532833 -0.00053047 0.0176936" mass="0.22297511" fullinertia="0.00069884 0.00093286 0.00100342 -7e-07 3.33e-05 -1.51e-06"/>
              <geom name="head_geom" type="sphere" size="0.085" pos="0.01 0 0.09"/>
            </body>
          </body>
          <body name="R_SHOULDER_P_LINK" pos="-0.04 -0.17 0.285">
            <joint name="R_SHOULDER_P" class="arm" axis="0 1 0" range="-2.56563395666667 1.04719753333333" actuatorfrcrange="-214.2 214.2" user="2.96356906989"/>
            <inertial pos="0.00141599 0.04257567 0.00031503" mass="0.42049079" fullinertia="0.00044203 0.00014181 0.00044502 -4.93e-06 -6.1e-07 -3.34e-06"/>
            <body name="R_SHOULDER_R_LINK" pos="0 0 0">
              <joint name="R_SHOULDER_R" class="arm" axis="1 0 0" range="-1.55334300777778 0.174532922222222" actuatorfrcrange="-60.6 60.6" user="2.05250720035"/>
              <inertial pos="0.00019752 -0.00272557 -0.04191141" mass="0.52070922" fullinertia="0.00062647 0.00071812 0.00029856 -7.3e-06 -6.476e-05 1.818e-05"/>
              <body name="R_SHOULDER_Y_LINK" pos="0 0 0">
                <joint name="R_SHOULDER_Y" class="arm" axis="0 0 1" range="-1.60570288444444 1.60570288444444" actuatorfrcrange="-63.82 63.82" user="2.94262511886"/>
                <inertial pos="-0.00273859 -0.00036268 -0.17426645" mass="1.0874" fullinertia="0.00553694 0.00556222 0.00071841 1.18e-05 -4.295e-05 -9.379e-05"/>
                <geom type="capsule" size="0.042" fromto="0 0 -0.02 0 0 -0.25"/>
                <body name="R_ELBOW_P_LINK" pos="0 0 -0.283">
                  <joint name="R_ELBOW_P" class="arm" axis="0 1 0" range="-2.14675494333333 0.0349065844444444" actuatorfrcrange="-46.99 46.99" user="2.64940980453"/>
                  <inertial pos="-0.01222096 0.00049299 -0.07271909" mass="0.6594031" fullinertia="0.00121955 0.00135563 0.00047041 3.9e-06 4.22e-05 -1.497e-05"/>
                  <body name="R_WRIST_Y_LINK" pos="0 0 0">
                    <joint name="R_WRIST_Y" class="wrist" axis="0 0 1" range="-1.60570288444444 1.60570288444444" actuatorfrcrange="-12.4 12.4" user="4.1154863762"/>
                    <inertial pos="-0.00749481 9.419e-05 -0.17044123" mass="0.38384092" fullinertia="0.00027044 0.00027334 0.00022347 -9.74e-06 1.069e-05 1.745e-05"/>
                    <geom type="capsule" size="0.036" fromto="0 0 -0.02 0 0 -0.21"/>
                    <body name="R_WRIST_P_LINK" pos="0 0 -0.234">
                      <joint name="R_WRIST_P" class="wrist" axis="0 1 0" range="-0.715584981111111 0.715584981111111" actuatorfrcrange="-12.4 12.4" user="4.1154863762"/>
                      <inertial pos="0.00255098 0.00162183 0.01074678" mass="0.25425855" fullinertia="8.763e-05 9.159e-05 5.571e-05 1.53e-06 -3.48e-06 4.48e-06"/>
                      <body name="r_wrist" pos="0 0 0">
                        <joint name="R_WRIST_R" class="wrist" axis="1 0 0" range="-1.60570288444444 1.60570288444444" actuatorfrcrange="-12.4 12.4" user="4.1154863762"/>
                        <inertial pos="-0.00357307 -0.00756083 -0.07562434" mass="0.38811052" fullinertia="0.00041744 0.00053272 0.00022506 -2.58e-06 -3.079e-05 -4.178e-05"/>
                        <geom class="palm" type="box" size="0.035 0.02 0.045" pos="0 0 -0.06"/>
                        <site name="r_wrist_ft" pos="0 0 -0.04435" size="0.005"/>
                        <site name="r_hand" pos="0 0.04 -0.09" size="0.01"/>
                        <body name="R_HAND_J0_LINK" pos="0.03419 0 -0.039" quat="0.978867388761681 0 0.204496051841809 0">
                          <joint name="R_HAND_J0" class="hand" axis="0 0 1" range="0 1.5707963" actuatorfrcrange="-1.06 1.06" user="16.9541283539"/>
                          <inertial pos="0.03905018 0.0103447 -0.02583122" mass="0.02982352" fullinertia="1.307e-05 2.885e-05 2.119e-05 -6.2e-06 1.249e-05 4.36e-06"/>
                          <geom class="finger" type="capsule" size="0.01" fromto="0 0 0 0.04 0 -0.03"/>
                        </body>
                        <body name="R_HAND_J1_LINK" pos="0 0 -0.111">
                          <joint name="R_HAND_J1" class="hand" axis="1 0 0" range="-0.174532922222222 1.5707963" actuatorfrcrange="-1.59 1.59" user="11.2992615774"/>
                          <inertial pos="-0.00505767193884895 -1.05038218412272e-05 -0.0315301409768852" mass="0.10633819" fullinertia="6.98734794253494e-05 0.000120836593991382 5.29230640361357e-05 -3.3601598686429e-08 2.64803963386838e-07 6.39589800775555e-07"/>
                          <geom class="finger" type="box" size="0.035 0.012 0.035" pos="0 0 -0.045"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <body name="L_SHOULDER_P_LINK" pos="-0.04 0.17 0.285">
            <joint name="L_SHOULDER_P" class="arm" axis="0 1 0" range="-2.56563395666667 1.04719753333333" actuatorfrcrange="-214.2 214.2" user="2.96356906989"/>
            <inertial pos="0.00141599 -0.04257567 -0.00031503" mass="0.42049079" fullinertia="0.00044203 0.00014181 0.00044502 4.93e-06 6.1e-07 -3.34e-06"/>
            <body name="L_SHOULDER_R_LINK" pos="0 0 0">
              <joint name="L_SHOULDER_R" class="arm" axis="1 0 0" range="-0.174532922222222 1.55334300777778" actuatorfrcrange="-60.6 60.6" user="2.05250720035"/>
              <inertial pos="0.00019752 -8.916e-05 -0.04191141" mass="0.52070922" fullinertia="0.00063033 0.00071812 0.00030242 -6.01e-06 -6.476e-05 -2.895e-05"/>
              <body name="L_SHOULDER_Y_LINK" pos="0 0 0">
                <joint name="L_SHOULDER_Y" class="arm" axis="0 0 1" range="-1.60570288444444 1.60570288444444" actuatorfrcrange="-63.82 63.82" user="2.94262511886"/>
                <inertial pos="-0.00273859 -0.00036268 -0.17426645" mass="1.0874" fullinertia="0.00553694 0.00556222 0.00071841 1.18e-05 -4.295e-05 -9.379e-05"/>
                <geom type="capsule" size="0.042" fromto="0 0 -0.02 0 0 -0.25"/>
                <body name="L_ELBOW_P_LINK" pos="0 0 -0.283">
                  <joint name="L_ELBOW_P" class="arm" axis="0 1 0" range="-2.14675494333333 0.0349065844444444" actuatorfrcrange="-46.99 46.99" user="2.64940980453"/>
                  <inertial pos="-0.01222096 0.00049299 -0.07271909" mass="0.6594031" fullinertia="0.00121955 0.00135563 0.00047041 3.9e-06 4.22e-05 -1.497e-05"/>
                  <body name="L_WRIST_Y_LINK" pos="0 0 0">
                    <joint name="L_WRIST_Y" class="wrist" axis="0 0 1" range="-1.60570288444444 1.60570288444444" actuatorfrcrange="-12.4 12.4" user="4.1154863762"/>
                    <inertial pos="-0.00749574 -9.418e-05 -0.17044123" mass="0.38384092" fullinertia="0.00027044 0.00027334 0.00022346 9.76e-06 1.07e-05 -1.745e-05"/>
                    <geom type="capsule" size="0.036" fromto="0 0 -0.02 0 0 -0.21"/>
                    <body name="L_WRIST_P_LINK" pos="0 0 -0.234">
                      <joint name="L_WRIST_P" class="wrist" axis="0 1 0" range="-0.715584981111111 0.715584981111111" actuatorfrcrange="-12.4 12.4" user="4.1154863762"/>
                      <inertial pos="-0.00255098 -0.00162183 0.01074678" mass="0.25425855" fullinertia="8.763e-05 9.159e-05 5.571e-05 1.53e-06 3.48e-06 -4.48e-06"/>
                      <body name="l_wrist" pos="0 0 0">
                        <joint name="L_WRIST_R" class="wrist" axis="1 0 0" range="-1.60570288444444 1.60570288444444" actuatorfrcrange="-12.4 12.4" user="4.1154863762"/>
                        <inertial pos="-0.00241915 0.00756006 -0.07562466" mass="0.38811052" fullinertia="0.00041745 0.00053559 0.00022792 4.71e-06 -6.41e-05 4.177e-05"/>
                        <geom class="palm" type="box" size="0.035 0.02 0.045" pos="0 0 -0.06"/>
                        <site name="l_wrist_ft" pos="0 0 -0.04435" size="0.005"/>
                        <site name="l_hand" pos="0 -0.04 -0.09" size="0.01"/>
                        <body name="L_HAND_J0_LINK" pos="0.03419 0 -0.039" quat="0.978867388761681 0 0.204496051841809 0">
                          <joint name="L_HAND_J0" class="hand" axis="0 0 1" range="-1.5707963 0" actuatorfrcrange="-1.06 1.06" user="16.9541283539"/>
                          <inertial pos="0.03905018 -0.0103447 -0.02583122" mass="0.02982352" fullinertia="1.307e-05 2.885e-05 2.119e-05 6.2e-06 1.249e-05 -4.36e-06"/>
                          <geom class="finger" type="capsule" size="0.01" fromto="0 0 0 0.04 0 -0.03"/>
                        </body>
                        <body name="L_HAND_J1_LINK" pos="0 0 -0.111">
                          <joint name="L_HAND_J1" class="hand" axis="1 0 0" range="-1.5707963 0.174532922222222" actuatorfrcrange="-1.59 1.59" user="11.2992615774"/>
                          <inertial pos="-0.00475839857754585 0.000117662099520407 -0.0315301409768852" mass="0.10633819" fullinertia="6.98720189724597e-05 0.000120830736447854 5.29157460397179e-05 -3.06422190450852e-08 3.16769271229544e-07 2.69128645078006e-07"/>
                          <geom class="finger" type="box" size="0.035 0.012 0.035" pos="0 0 -0.045"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- position servos on every joint; the torque each can apply is clamped by the joint's actuatorfrcrange (HRP-4 effort limit) -->
    <position name="R_HIP_Y" joint="R_HIP_Y" class="hip_yaw" inheritrange="1"/>
    <position name="R_HIP_R" joint="R_HIP_R" class="leg" inheritrange="1"/>
    <position name="R_HIP_P" joint="R_HIP_P" class="leg" inheritrange="1"/>
    <position name="R_KNEE_P" joint="R_KNEE_P" class="leg" inheritrange="1"/>
    <position name="R_ANKLE_P" joint="R_ANKLE_P" class="leg" inheritrange="1"/>
    <position name="R_ANKLE_R" joint="R_ANKLE_R" class="ankle_roll" inheritrange="1"/>
    <position name="L_HIP_Y" joint="L_HIP_Y" class="hip_yaw" inheritrange="1"/>
    <position name="L_HIP_R" joint="L_HIP_R" class="leg" inheritrange="1"/>
    <position name="L_HIP_P" joint="L_HIP_P" class="leg" inheritrange="1"/>
    <position name="L_KNEE_P" joint="L_KNEE_P" class="leg" inheritrange="1"/>
    <position name="L_ANKLE_P" joint="L_ANKLE_P" class="leg" inheritrange="1"/>
    <position name="L_ANKLE_R" joint="L_ANKLE_R" class="ankle_roll" inheritrange="1"/>
    <position name="CHEST_P" joint="CHEST_P" class="chest" inheritrange="1"/>
    <position name="CHEST_Y" joint="CHEST_Y" class="chest" inheritrange="1"/>
    <position name="NECK_Y" joint="NECK_Y" class="neck" inheritrange="1"/>
    <position name="NECK_P" joint="NECK_P" class="neck" inheritrange="1"/>
    <position name="R_SHOULDER_P" joint="R_SHOULDER_P" class="arm" inheritrange="1"/>
    <position name="R_SHOULDER_R" joint="R_SHOULDER_R" class="arm" inheritrange="1"/>
    <position name="R_SHOULDER_Y" joint="R_SHOULDER_Y" class="arm" inheritrange="1"/>
    <position name="R_ELBOW_P" joint="R_ELBOW_P" class="arm" inheritrange="1"/>
    <position name="R_WRIST_Y" joint="R_WRIST_Y" class="wrist" inheritrange="1"/>
    <position name="R_WRIST_P" joint="R_WRIST_P" class="wrist" inheritrange="1"/>
    <position name="R_WRIST_R" joint="R_WRIST_R" class="wrist" inheritrange="1"/>
    <position name="R_HAND_J0" joint="R_HAND_J0" class="hand" inheritrange="1"/>
    <position name="R_HAND_J1" joint="R_HAND_J1" class="hand" inheritrange="1"/>
    <position name="L_SHOULDER_P" joint="L_SHOULDER_P" class="arm" inheritrange="1"/>
    <position name="L_SHOULDER_R" joint="L_SHOULDER_R" class="arm" inheritrange="1"/>
    <position name="L_SHOULDER_Y" joint="L_SHOULDER_Y" class="arm" inheritrange="1"/>
    <position name="L_ELBOW_P" joint="L_ELBOW_P" class="arm" inheritrange="1"/>
    <position name="L_WRIST_Y" joint="L_WRIST_Y" class="wrist" inheritrange="1"/>
    <position name="L_WRIST_P" joint="L_WRIST_P" class="wrist" inheritrange="1"/>
    <position name="L_WRIST_R" joint="L_WRIST_R" class="wrist" inheritrange="1"/>
    <position name="L_HAND_J0" joint="L_HAND_J0" class="hand" inheritrange="1"/>
    <position name="L_HAND_J1" joint="L_HAND_J1" class="hand" inheritrange="1"/>
  </actuator>

  <sensor>
    <!-- 6-axis force/torque sensors, values in the site frame: force [N], torque [N m] -->
    <force name="r_foot_force" site="r_foot_ft"/>
    <torque name="r_foot_torque" site="r_foot_ft"/>
    <force name="l_foot_force" site="l_foot_ft"/>
    <torque name="l_foot_torque" site="l_foot_ft"/>
    <force name="r_wrist_force" site="r_wrist_ft"/>
    <torque name="r_wrist_torque" site="r_wrist_ft"/>
    <force name="l_wrist_force" site="l_wrist_ft"/>
    <torque name="l_wrist_torque" site="l_wrist_ft"/>
    <!-- IMU in the waist: linear acceleration [m/s^2], angular velocity [rad/s] -->
    <accelerometer name="imu_acc" site="imu"/>
    <gyro name="imu_gyro" site="imu"/>
  </sensor>

  <keyframe>
    <!-- half-sitting: knees bent 0.895 rad, feet flat (hip pitch + knee + ankle pitch = 0), CoM 0.76 m high
         above the centre of the soles, which lie on z = 0 around the world origin; arms slightly abducted,
         elbows bent. ctrl holds the same pose. -->
    <key name="half_sitting"
         qpos="-0.008444161751 0 0.7232430168 1 0 0 0 0 0 -0.4176 0.895 -0.4774 0 0 0 -0.4176 0.895 -0.4774 0 0 0 0 0 0 -0.17 0 -0.52 0 0 0 0 0 0 0.17 0 -0.52 0 0 0 0 0"
         ctrl="0 0 -0.4176 0.895 -0.4774 0 0 0 -0.4176 0.895 -0.4774 0 0 0 0 0 0 -0.17 0 -0.52 0 0 0 0 0 0 0.17 0 -0.52 0 0 0 0 0"/>
  </keyframe>
</mujoco>
