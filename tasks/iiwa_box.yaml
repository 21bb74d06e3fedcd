# A 7-joint iiwa-class arm pushes a 0.1 m box 0.1 m along +x on a table with a rod tool (contactplan
# benchmark task, after the published 3D iiwa system: Kp [800, 600, 600, 600, 400, 200, 200],
# g = -9.81). The tool starts vertical, 5 mm from the box's -x face and 25 mm above the table.
name: iiwa_box
model: ../models/iiwa_box.xml
robot:
  joints: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
  stiffness: [800, 600, 600, 600, 400, 200, 200]
objects: [box]
contact:
  detection_distance: 0.03
  robot_environment: false
  friction:
    - {pair: [box, table], mu: 0.5}
    - {pair: [tool, box], mu: 0.5}
sim:
  h: 0.05
  mode: exact        # the true step of rollouts; the planners smooth their local models at kappa
                     # (a smoothed rollout lets the object float on the barrier: 1.6 cm for the box)
  cone: icecream
  kappa: 100
start:
  q_r: [0, 0.70285, 0, -1.75253, 0, 0.686, 0]
  objects:
    box: [0.6, 0, 0.05, 1, 0, 0, 0]
goal:
  object: box
  position: [0.7, 0, 0.05]
  quaternion: [1, 0, 0, 0]
  tolerance: {position_m: 0.01, orientation_deg: 5}
planner: {}
seed: 0
