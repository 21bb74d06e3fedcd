<!-- Planar pusher and sugar box 0.106 x 0.185 m (contactplan benchmark scene).
     The plane of motion is world x-y; the table top is z = 0. The pusher is a vertical cylinder
     (r 0.015 m) on slide-x / slide-y joints, hovering 5 mm above the table. Its collision
     shape is a sphere of the same radius at the slider's mid-height: for vertical-walled sliders this
     gives the same distances as the cylinder, by MuJoCo 2.2.2's exact sphere-box test (its general
     convex test, used for cylinders, is only approximate with margins). The slider moves on
     slide-x, slide-y, hinge-z joints; its planar coordinates equal its world (x, y, yaw) because the
     body frame starts at x = y = 0 (at the centre of mass, where the hinge is).
     Benchmark parameters (GCS planar pushing): slider mass 0.1 kg, mu_table 0.5, mu_pusher 0.1,
     g 9.81, pusher r 0.015 m.

     Collision bits: 1 = objects, 2 = robot, 4 = environment. Objects collide with everything, the robot
     and the environment only with objects, so the robot never collides with itself or the table in
     MuJoCo's plant. A planar object has no vertical freedom, so a table contact could only produce a
     normal row with a zero Jacobian; the table is therefore visual here, and MuJoCo's plant models
     table friction by dry joint friction (frictionloss = mu_table m g = 0.49 N on the slides, about
     0.3 mu_table m g r_max on the hinge). Friction: pusher 0.1, slider 0.1 (MuJoCo's max rule gives
     pusher-slider 0.1). -->
<mujoco model="planar_pusher_sugar_box">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.81"/>

  <default>
    <default class="object">
      <geom contype="1" conaffinity="7" condim="3" friction="0.1 0.005 0.0001" rgba="0.85 0.55 0.2 1"/>
    </default>
    <default class="robot">
      <geom contype="2" conaffinity="1" condim="3" friction="0.1 0.005 0.0001" rgba="0.3 0.3 0.35 1"/>
      <joint damping="10" armature="0.01"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="table" class="visual" type="plane" size="1 1 0.01" friction="0.5 0.005 0.0001"
          rgba="0.6 0.65 0.7 1"/>

    <body name="pusher" pos="0 0 0.025" childclass="robot">
      <joint name="pusher_x" type="slide" axis="1 0 0" range="-0.6 0.6"/>
      <joint name="pusher_y" type="slide" axis="0 1 0" range="-0.6 0.6"/>
      <geom name="pusher_visual" class="visual" type="cylinder" size="0.015 0.02" mass="0.5"
            rgba="0.3 0.3 0.35 1"/>
      <geom name="pusher" type="sphere" size="0.015" mass="0" group="3"/>
    </body>

    <body name="sugar_box" pos="0 0 0.025" childclass="object">
      <joint name="sugar_box_x" type="slide" axis="1 0 0" frictionloss="0.49"/>
      <joint name="sugar_box_y" type="slide" axis="0 1 0" frictionloss="0.49"/>
      <joint name="sugar_box_theta" type="hinge" axis="0 0 1" frictionloss="0.0157"/>
      <geom name="sugar_box" type="box" size="0.053 0.0925 0.025" mass="0.1"/>
    </body>
  </worldbody>

  <actuator>
    <position name="pusher_x" joint="pusher_x" kp="100" ctrlrange="-0.6 0.6"/>
    <position name="pusher_y" joint="pusher_y" kp="100" ctrlrange="-0.6 0.6"/>
  </actuator>
</mujoco>
