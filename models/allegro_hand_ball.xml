<!-- Allegro-class right hand (16 joints) with a free ball r 0.06 m (contactplan benchmark scene).
     Kinematics (joint axes, body offsets and joint limits) follow the published Wonik Allegro right
     hand; collision and visual shapes are primitives: a box per palm and link, a capsule per
     fingertip, with the published collision-box sizes. The palm faces up: its frame maps palm +x
     (the palmar normal) to world +z and the finger direction (palm +z) to world +x, so the palm's
     contact face is the plane z = 0.0111 over x in [-0.095, 0], y in [-0.0565, 0.0565].
     Ball: r 0.06 m, 0.1 kg, free joint. Position-controller stiffness Kp 100 on every joint; g = -10.

     Collision bits: 1 = objects, 2 = robot links, 4 = environment (the fixed palm). Objects collide
     with everything, links and palm only with objects: no link-link or palm-link contact in MuJoCo. -->
<mujoco model="allegro_hand_ball">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -10" cone="elliptic" impratio="10"/>

  <default>
    <default class="object">
      <geom contype="1" conaffinity="7" condim="4" friction="0.8 0.01 0.0001" rgba="0.85 0.55 0.2 1"/>
    </default>
    <default class="palm">
      <geom type="box" contype="4" conaffinity="1" condim="4" friction="0.8 0.01 0.0001"
            rgba="0.25 0.25 0.28 1"/>
    </default>
    <default class="link">
      <geom type="box" contype="2" conaffinity="1" condim="4" friction="0.8 0.01 0.0001"
            rgba="0.2 0.2 0.2 1"/>
      <joint axis="0 1 0" damping="0.1" armature="0.001"/>
      <position kp="100"/>
      <default class="tip">
        <geom type="capsule" rgba="0.9 0.9 0.9 1"/>
      </default>
      <default class="abduction">
        <joint axis="0 0 1" range="-0.47 0.47"/>
        <position ctrlrange="-0.47 0.47"/>
      </default>
      <default class="proximal">
        <joint range="-0.196 1.61"/>
        <position ctrlrange="-0.196 1.61"/>
      </default>
      <default class="medial">
        <joint range="-0.174 1.709"/>
        <position ctrlrange="-0.174 1.709"/>
      </default>
      <default class="distal">
        <joint range="-0.227 1.618"/>
        <position ctrlrange="-0.227 1.618"/>
      </default>
      <default class="thumb_base">
        <joint axis="-1 0 0" range="0.263 1.396"/>
        <position ctrlrange="0.263 1.396"/>
      </default>
      <default class="thumb_proximal">
        <joint axis="0 0 1" range="-0.105 1.163"/>
        <position ctrlrange="-0.105 1.163"/>
      </default>
      <default class="thumb_medial">
        <joint range="-0.189 1.644"/>
        <position ctrlrange="-0.189 1.644"/>
      </default>
      <default class="thumb_distal">
        <joint range="-0.162 1.719"/>
        <position ctrlrange="-0.162 1.719"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 1" dir="0 0 -1" directional="true"/>
    <body name="palm" quat="0 1 0 1" childclass="link">
      <geom name="palm" class="palm" size="0.0204 0.0565 0.0475" pos="-0.0093 0 -0.0475" mass="0.4154"/>
      <!-- First finger -->
      <body name="ff_base" pos="0 0.0435 -0.001542" quat="0.999048 -0.0436194 0 0">
        <joint name="ffj0" class="abduction"/>
        <geom name="ff_base" size="0.0098 0.01375 0.0082" pos="0 0 0.0082" mass="0.0119"/>
        <body name="ff_proximal" pos="0 0 0.0164">
          <joint name="ffj1" class="proximal"/>
          <geom name="ff_proximal" size="0.0098 0.01375 0.027" pos="0 0 0.027" mass="0.065"/>
          <body name="ff_medial" pos="0 0 0.054">
            <joint name="ffj2" class="medial"/>
            <geom name="ff_medial" size="0.0098 0.01375 0.0192" pos="0 0 0.0192" mass="0.0355"/>
            <body name="ff_distal" pos="0 0 0.0384">
              <joint name="ffj3" class="distal"/>
              <geom name="ff_distal" size="0.0098 0.01375 0.008" pos="0 0 0.008" mass="0.0096"/>
              <geom name="ff_tip" class="tip" size="0.012 0.01" pos="0 0 0.019" mass="0.0168"/>
            </body>
          </body>
        </body>
      </body>
      <!-- Middle finger -->
      <body name="mf_base" pos="0 0 0.0007">
        <joint name="mfj0" class="abduction"/>
        <geom name="mf_base" size="0.0098 0.01375 0.0082" pos="0 0 0.0082" mass="0.0119"/>
        <body name="mf_proximal" pos="0 0 0.0164">
          <joint name="mfj1" class="proximal"/>
          <geom name="mf_proximal" size="0.0098 0.01375 0.027" pos="0 0 0.027" mass="0.065"/>
          <body name="mf_medial" pos="0 0 0.054">
            <joint name="mfj2" class="medial"/>
            <geom name="mf_medial" size="0.0098 0.01375 0.0192" pos="0 0 0.0192" mass="0.0355"/>
            <body name="mf_distal" pos="0 0 0.0384">
              <joint name="mfj3" class="distal"/>
              <geom name="mf_distal" size="0.0098 0.01375 0.008" pos="0 0 0.008" mass="0.0096"/>
              <geom name="mf_tip" class="tip" size="0.012 0.01" pos="0 0 0.019" mass="0.0168"/>
            </body>
          </body>
        </body>
      </body>
      <!-- Ring finger -->
      <body name="rf_base" pos="0 -0.0435 -0.001542" quat="0.999048 0.0436194 0 0">
        <joint name="rfj0" class="abduction"/>
        <geom name="rf_base" size="0.0098 0.01375 0.0082" pos="0 0 0.0082" mass="0.0119"/>
        <body name="rf_proximal" pos="0 0 0.0164">
          <joint name="rfj1" class="proximal"/>
          <geom name="rf_proximal" size="0.0098 0.01375 0.027" pos="0 0 0.027" mass="0.065"/>
          <body name="rf_medial" pos="0 0 0.054">
            <joint name="rfj2" class="medial"/>
            <geom name="rf_medial" size="0.0098 0.01375 0.0192" pos="0 0 0.0192" mass="0.0355"/>
            <body name="rf_distal" pos="0 0 0.0384">
              <joint name="rfj3" class="distal"/>
              <geom name="rf_distal" size="0.0098 0.01375 0.008" pos="0 0 0.008" mass="0.0096"/>
              <geom name="rf_tip" class="tip" size="0.012 0.01" pos="0 0 0.019" mass="0.0168"/>
            </body>
          </body>
        </body>
      </body>
      <!-- Thumb -->
      <body name="th_base" pos="-0.0182 0.019333 -0.045987" quat="0.477714 -0.521334 -0.521334 -0.477714">
        <joint name="thj0" class="thumb_base"/>
        <geom name="th_base" size="0.0179 0.017 0.02275" pos="-0.0179 0.009 0.0145" mass="0.0176"/>
        <body name="th_proximal" pos="-0.027 0.005 0.0399">
          <joint name="thj1" class="thumb_proximal"/>
          <geom name="th_proximal" size="0.0098 0.01375 0.00885" pos="0 0 0.00885" mass="0.0119"/>
          <body name="th_medial" pos="0 0 0.0177">
            <joint name="thj2" class="thumb_medial"/>
            <geom name="th_medial" size="0.0098 0.01375 0.0257" pos="0 0 0.0257" mass="0.038"/>
            <body name="th_distal" pos="0 0 0.0514">
              <joint name="thj3" class="thumb_distal"/>
              <geom name="th_distal" size="0.0098 0.01375 0.0157" pos="0 0 0.0157" mass="0.0388"/>
              <geom name="th_tip" class="tip" size="0.012 0.008" pos="0 0 0.035" mass="0.0168"/>
            </body>
          </body>
        </body>
      </body>
    </body>

    <body name="ball" pos="-0.05 0 0.0711" childclass="object">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.06" mass="0.1"/>
      <geom name="ball_mark" type="box" pos="0 0 0.05" size="0.02 0.003 0.012" contype="0"
            conaffinity="0" mass="0" rgba="0.2 0.2 0.2 1"/>
    </body>
  </worldbody>

  <actuator>
    <position name="ffa0" joint="ffj0" class="abduction"/>
    <position name="ffa1" joint="ffj1" class="proximal"/>
    <position name="ffa2" joint="ffj2" class="medial"/>
    <position name="ffa3" joint="ffj3" class="distal"/>
    <position name="mfa0" joint="mfj0" class="abduction"/>
    <position name="mfa1" joint="mfj1" class="proximal"/>
    <position name="mfa2" joint="mfj2" class="medial"/>
    <position name="mfa3" joint="mfj3" class="distal"/>
    <position name="rfa0" joint="rfj0" class="abduction"/>
    <position name="rfa1" joint="rfj1" class="proximal"/>
    <position name="rfa2" joint="rfj2" class="medial"/>
    <position name="rfa3" joint="rfj3" class="distal"/>
    <position name="tha0" joint="thj0" class="thumb_base"/>
    <position name="tha1" joint="thj1" class="thumb_proximal"/>
    <position name="tha2" joint="thj2" class="thumb_medial"/>
    <position name="tha3" joint="thj3" class="thumb_distal"/>
  </actuator>
</mujoco>
