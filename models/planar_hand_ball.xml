<!-- Planar two-finger hand and ball (contactplan benchmark scene).
     The plane of motion is world x-y with gravity along -y; the ground is the plane y = 0 (normal +y).
     Ball: r 0.25 m, 1 kg, mu 0.8, on slide-x, slide-y, hinge-z joints (planar coordinates equal world
     x, y and the rotation about z: the body frame is the ball centre, 0.25 m above the ground, and
     ball_y has ref 0.25, so qpos0 is the resting pose). Two fingers of two capsule links each (0.25 m and 0.2 m,
     r 0.03 m) on hinge-z joints stand left and right of the ball; at q = 0 each finger points
     straight up (+y) from its base; positive angles turn counter-clockwise.
     Position-controller stiffness Kp [50, 25] per finger. Friction: fingers 0.8 on the ball, the ground
     a smooth plate (0.2 on the ball), so that the fingers can spin the ball in place; on a 0.8 ground
     the fingers, which touch the ball above its equator, can only roll it (MuJoCo takes the larger
     coefficient of a geom pair: ball and ground carry 0.2, the fingers 0.8).

     Collision bits: 1 = objects, 2 = robot, 4 = environment. Objects collide with everything, the robot
     and the environment only with objects (no finger-finger or finger-ground contact in MuJoCo). -->
<mujoco model="planar_hand_ball">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 -9.81 0"/>

  <default>
    <default class="object">
      <geom contype="1" conaffinity="7" condim="3" friction="0.2 0.005 0.0001" rgba="0.85 0.55 0.2 1"/>
    </default>
    <default class="robot">
      <geom contype="2" conaffinity="1" condim="3" friction="0.8 0.005 0.0001" rgba="0.3 0.3 0.35 1"/>
      <joint type="hinge" axis="0 0 1" damping="2" armature="0.01"/>
    </default>
    <default class="environment">
      <geom contype="4" conaffinity="1" condim="3" friction="0.2 0.005 0.0001" rgba="0.6 0.65 0.7 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 1 3" dir="0 0 -1" directional="true"/>
    <geom name="ground" class="environment" type="plane" zaxis="0 1 0" size="1.5 1 0.01"/>

    <body name="ball" pos="0 0.25 0" childclass="object">
      <joint name="ball_x" type="slide" axis="1 0 0"/>
      <joint name="ball_y" type="slide" axis="0 1 0" ref="0.25"/>
      <joint name="ball_theta" type="hinge" axis="0 0 1"/>
      <geom name="ball" type="sphere" size="0.25" mass="1"/>
      <geom name="ball_mark" type="box" pos="0.15 0 0.2" size="0.1 0.01 0.01" contype="0" conaffinity="0"
            mass="0" rgba="0.2 0.2 0.2 1"/>
    </body>

    <body name="left_link0" pos="-0.4 0.05 0" childclass="robot">
      <joint name="left_j0" range="-1.6 1.6"/>
      <geom name="left_link0" type="capsule" fromto="0 0 0 0 0.25 0" size="0.03" mass="0.2"/>
      <body name="left_link1" pos="0 0.25 0">
        <joint name="left_j1" range="-2.2 2.2"/>
        <geom name="left_link1" type="capsule" fromto="0 0 0 0 0.2 0" size="0.03" mass="0.15"/>
      </body>
    </body>

    <body name="right_link0" pos="0.4 0.05 0" childclass="robot">
      <joint name="right_j0" range="-1.6 1.6"/>
      <geom name="right_link0" type="capsule" fromto="0 0 0 0 0.25 0" size="0.03" mass="0.2"/>
      <body name="right_link1" pos="0 0.25 0">
        <joint name="right_j1" range="-2.2 2.2"/>
        <geom name="right_link1" type="capsule" fromto="0 0 0 0 0.2 0" size="0.03" mass="0.15"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="left_j0" joint="left_j0" kp="50" ctrlrange="-1.6 1.6"/>
    <position name="left_j1" joint="left_j1" kp="25" ctrlrange="-2.2 2.2"/>
    <position name="right_j0" joint="right_j0" kp="50" ctrlrange="-1.6 1.6"/>
    <position name="right_j1" joint="right_j1" kp="25" ctrlrange="-2.2 2.2"/>
  </actuator>
</mujoco>
