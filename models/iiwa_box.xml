<!-- iiwa-class 7-joint arm pushing a box on a table (contactplan benchmark scene).
     Kinematics (joint axes, link offsets and orientations, joint limits) and link inertias follow the
     published KUKA LBR iiwa 14; collision and visual shapes are primitives: one capsule per link along
     the segment to the next joint, and a rod tool (capsule r 0.02 m, 0.2 m long) on the flange. The arm stands at
     the origin on the table top z = 0; the box (0.1 m cube, 0.5 kg, free joint) rests on the table in
     front of it. Position-controller stiffness Kp [800, 600, 600, 600, 400, 200, 200]; g = -9.81.

     Collision bits: 1 = objects, 2 = robot, 4 = environment. Objects collide with everything, the robot
     and the environment only with objects: no link-link or link-table contact in MuJoCo's plant. -->
<mujoco model="iiwa_box">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.81"/>

  <default>
    <default class="object">
      <geom contype="1" conaffinity="7" condim="3" friction="0.5 0.005 0.0001" rgba="0.85 0.55 0.2 1"/>
    </default>
    <default class="environment">
      <geom contype="4" conaffinity="1" condim="3" friction="0.5 0.005 0.0001" rgba="0.6 0.65 0.7 1"/>
    </default>
    <default class="robot">
      <geom type="capsule" contype="2" conaffinity="1" condim="3" friction="0.5 0.005 0.0001"
            rgba="1 0.42 0.04 1"/>
      <joint axis="0 0 1" damping="5" armature="0.1"/>
      <default class="j_a">
        <joint range="-2.96706 2.96706"/>
        <position kp="800" ctrlrange="-2.96706 2.96706"/>
      </default>
      <default class="j_b">
        <joint range="-2.0944 2.0944"/>
        <position ctrlrange="-2.0944 2.0944"/>
      </default>
      <default class="j_c">
        <joint range="-3.05433 3.05433"/>
        <position ctrlrange="-3.05433 3.05433"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <!-- The table top is a plane: MuJoCo 2.2.2's box-box narrow phase reports half the signed
         distance within about 1e-5 m of contact, which a resting box on a box table hits. -->
    <geom name="table" class="environment" type="plane" pos="0.4 0 0" size="0.8 0.6 0.025"/>

    <body name="base" childclass="robot">
      <geom name="base" class="environment" type="cylinder" pos="0 0 0.075" size="0.1 0.075"
            rgba="0.4 0.4 0.4 1"/>
      <body name="link1" pos="0 0 0.1575">
        <inertial mass="5.76" pos="0 -0.03 0.12" diaginertia="0.0333 0.033 0.0123"/>
        <joint name="joint1" class="j_a"/>
        <geom name="link1" fromto="0 0 0.03 0 0 0.2025" size="0.075"/>
        <body name="link2" pos="0 0 0.2025" quat="0 0 1 1">
          <inertial mass="6.35" pos="0.0003 0.059 0.042" diaginertia="0.0305 0.0304 0.011"
                    quat="0 0 1 1"/>
          <joint name="joint2" class="j_b"/>
          <geom name="link2" fromto="0 0 0 0 0.2045 0" size="0.07"/>
          <body name="link3" pos="0 0.2045 0" quat="0 0 1 1">
            <inertial mass="3.5" pos="0 0.03 0.13" diaginertia="0.025 0.0238 0.0076"/>
            <joint name="joint3" class="j_a"/>
            <geom name="link3" fromto="0 0 0 0 0 0.2155" size="0.065"/>
            <body name="link4" pos="0 0 0.2155" quat="1 1 0 0">
              <inertial mass="3.5" pos="0 0.067 0.034" diaginertia="0.017 0.0164 0.006" quat="1 1 0 0"/>
              <joint name="joint4" class="j_b"/>
              <geom name="link4" fromto="0 0 0 0 0.1845 0" size="0.065"/>
              <body name="link5" pos="0 0.1845 0" quat="0 0 1 1">
                <inertial mass="3.5" pos="0.0001 0.021 0.076" diaginertia="0.01 0.0087 0.00449"/>
                <joint name="joint5" class="j_a"/>
                <geom name="link5" fromto="0 0 0 0 0 0.2155" size="0.055"/>
                <body name="link6" pos="0 0 0.2155" quat="1 1 0 0">
                  <inertial mass="1.8" pos="0 0.0006 0.0004" diaginertia="0.0049 0.0047 0.0036"
                            quat="1 1 0 0"/>
                  <joint name="joint6" class="j_b"/>
                  <geom name="link6" fromto="0 0 0 0 0.081 0" size="0.06"/>
                  <body name="link7" pos="0 0.081 0" quat="0 0 1 1">
                    <inertial mass="1.2" pos="0 0 0.02" diaginertia="0.001 0.001 0.001"/>
                    <joint name="joint7" class="j_c"/>
                    <geom name="link7" fromto="0 0 0 0 0 0.045" size="0.05"/>
                    <geom name="tool" fromto="0 0 0.045 0 0 0.245" size="0.02" mass="0.1"
                          rgba="0.3 0.3 0.35 1"/>
                    <site name="tool_tip" pos="0 0 0.265" size="0.005"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <body name="box" pos="0.6 0 0.05" childclass="object">
      <freejoint name="box"/>
      <geom name="box" type="box" size="0.05 0.05 0.05" mass="0.5"/>
    </body>
  </worldbody>

  <actuator>
    <position name="joint1" joint="joint1" class="j_a" kp="800"/>
    <position name="joint2" joint="joint2" class="j_b" kp="600"/>
    <position name="joint3" joint="joint3" class="j_a" kp="600"/>
    <position name="joint4" joint="joint4" class="j_b" kp="600"/>
    <position name="joint5" joint="joint5" class="j_a" kp="400"/>
    <position name="joint6" joint="joint6" class="j_b" kp="200"/>
    <position name="joint7" joint="joint7" class="j_c" kp="200"/>
  </actuator>
</mujoco>
