<!-- Planar bimanual scene: two 3-link planar arms and a cylinder (contactplan benchmark scene,
     after the planar iiwa bimanual system). The plane of motion is world x-y, at height z = 0.05 above
     the table top z = 0. Each arm has hinge-z joints (links 0.4, 0.35 and 0.15 m, capsules r 0.04);
     its base stands at y = 0, the left arm at x = -0.35 and the right at x = +0.35; at q = 0 an arm
     points along +y and positive angles turn it counter-clockwise. Position-controller stiffness
     Kp [800, 600, 200] per arm. The cylinder (r 0.15 m, 1 kg) stands between the arms (its collision shape is a sphere of the
     same radius centred in the arms' plane: for links in that plane it gives the cylinder's distances,
     by MuJoCo 2.2.2's exact sphere-capsule test, whose general convex test for cylinders is only
     approximate with margins) on slide-x,
     slide-y, hinge-z joints; its planar coordinates are its world (x, y, yaw) (cylinder_y has
     ref 0.6, so qpos0 is the initial pose at (0, 0.6)).

     Collision bits: 1 = objects, 2 = robot, 4 = environment. Objects collide with everything, the robot
     and the environment only with objects. A planar object has no vertical freedom, so a table
     contact could only produce a normal row with a zero Jacobian; the table is visual, and MuJoCo's
     plant models table friction by dry joint friction on the cylinder's joints. -->
<mujoco model="iiwa_bimanual_planar">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.8"/>

  <default>
    <default class="object">
      <geom contype="1" conaffinity="7" condim="3" friction="0.5 0.005 0.0001" rgba="0.85 0.55 0.2 1"/>
    </default>
    <default class="robot">
      <geom contype="2" conaffinity="1" condim="3" friction="0.5 0.005 0.0001" rgba="1 0.42 0.04 1"/>
      <joint type="hinge" axis="0 0 1" damping="20" armature="0.05"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0.5 3" dir="0 0 -1" directional="true"/>
    <geom name="table" class="visual" type="plane" pos="0 0.5 0" size="1.2 1.2 0.01"
          rgba="0.6 0.65 0.7 1"/>

    <body name="left_link1" pos="-0.35 0 0.05" childclass="robot">
      <joint name="left_j1" range="-2.9 2.9"/>
      <geom name="left_link1" type="capsule" fromto="0 0 0 0 0.4 0" size="0.04" mass="4"/>
      <body name="left_link2" pos="0 0.4 0">
        <joint name="left_j2" range="-2.9 2.9"/>
        <geom name="left_link2" type="capsule" fromto="0 0 0 0 0.35 0" size="0.04" mass="3"/>
        <body name="left_link3" pos="0 0.35 0">
          <joint name="left_j3" range="-2.9 2.9"/>
          <geom name="left_link3" type="capsule" fromto="0 0 0 0 0.15 0" size="0.04" mass="1"/>
        </body>
      </body>
    </body>

    <body name="right_link1" pos="0.35 0 0.05" childclass="robot">
      <joint name="right_j1" range="-2.9 2.9"/>
      <geom name="right_link1" type="capsule" fromto="0 0 0 0 0.4 0" size="0.04" mass="4"/>
      <body name="right_link2" pos="0 0.4 0">
        <joint name="right_j2" range="-2.9 2.9"/>
        <geom name="right_link2" type="capsule" fromto="0 0 0 0 0.35 0" size="0.04" mass="3"/>
        <body name="right_link3" pos="0 0.35 0">
          <joint name="right_j3" range="-2.9 2.9"/>
          <geom name="right_link3" type="capsule" fromto="0 0 0 0 0.15 0" size="0.04" mass="1"/>
        </body>
      </body>
    </body>

    <body name="cylinder" pos="0 0.6 0.05" childclass="object">
      <joint name="cylinder_x" type="slide" axis="1 0 0" frictionloss="1"/>
      <joint name="cylinder_y" type="slide" axis="0 1 0" ref="0.6" frictionloss="1"/>
      <joint name="cylinder_theta" type="hinge" axis="0 0 1" frictionloss="0.05"/>
      <geom name="cylinder_visual" type="cylinder" size="0.15 0.05" mass="1" contype="0" conaffinity="0"/>
      <geom name="cylinder" type="sphere" size="0.15" mass="0" group="3"/>
      <geom name="cylinder_mark" type="box" pos="0.08 0 0.05" size="0.06 0.01 0.002" contype="0"
            conaffinity="0" mass="0" rgba="0.2 0.2 0.2 1"/>
    </body>
  </worldbody>

  <actuator>
    <position name="left_j1" joint="left_j1" kp="800" ctrlrange="-2.9 2.9"/>
    <position name="left_j2" joint="left_j2" kp="600" ctrlrange="-2.9 2.9"/>
    <position name="left_j3" joint="left_j3" kp="200" ctrlrange="-2.9 2.9"/>
    <position name="right_j1" joint="right_j1" kp="800" ctrlrange="-2.9 2.9"/>
    <position name="right_j2" joint="right_j2" kp="600" ctrlrange="-2.9 2.9"/>
    <position name="right_j3" joint="right_j3" kp="200" ctrlrange="-2.9 2.9"/>
  </actuator>
</mujoco>
