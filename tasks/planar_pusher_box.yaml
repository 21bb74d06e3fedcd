# Planar pusher pushes a 0.1 m box 0.1 m along +x (contactplan benchmark task).
# Quasi-dynamic pusher system after the published CQDC benchmark: Kp [100, 100], g = 0 (the table
# carries no load in the model of the plane; the box's table friction lives only in MuJoCo's plant,
# as joint frictionloss).
name: planar_pusher_box
model: ../models/planar_pusher_box.xml
robot:
  joints: [pusher_x, pusher_y]
  stiffness: [100, 100]
objects: [box]
contact:
  detection_distance: 0.02
  robot_environment: false
  exclude: [[box, table]]       # planar object: the table contact has no normal freedom
  friction:
    - {pair: [pusher, box], mu: 0.1}
sim:
  h: 0.1
  mode: smoothed
  cone: pyramid
  kappa: 100
  mass_scale: 1
  gravity: [0, 0, 0]
start:
  q_r: [-0.07, 0]               # pusher 5 mm from the box's -x face
  objects:
    box: [0, 0, 0]
goal:
  object: box
  position: [0.1, 0]
  yaw: 0
  tolerance: {position_m: 0.01, orientation_deg: 5}
planner: {}
seed: 0
