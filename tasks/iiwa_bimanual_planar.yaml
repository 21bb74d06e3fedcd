# Two planar 3-link arms turn a cylinder (r 0.15 m, 1 kg) by 45 degrees in place (contactplan
# benchmark task, after the published planar iiwa bimanual system: Kp [800, 600, 200] per arm,
# g = -9.8, normal to the plane of motion). Both hands start 4.5 mm from the cylinder.
name: iiwa_bimanual_planar
model: ../models/iiwa_bimanual_planar.xml
robot:
  joints: [left_j1, left_j2, left_j3, right_j1, right_j2, right_j3]
  stiffness: [800, 600, 200, 800, 600, 200]
objects: [cylinder]
contact:
  detection_distance: 0.03
  robot_environment: false
  exclude: [[cylinder, table]]   # planar object: the table contact has no normal freedom
sim:
  h: 0.05
  mode: exact        # the true step of rollouts; the planners smooth their local models at kappa
                     # (a smoothed rollout lets the object float on the barrier: 1.6 cm for the box)
  cone: icecream
  kappa: 100
start:
  q_r: [0.1, -0.6, -0.6, -0.1, 0.6, 0.6]
  objects:
    cylinder: [0, 0.6, 0]
goal:
  object: cylinder
  position: [0, 0.6]
  yaw: 0.7853981633974483
  tolerance: {position_m: 0.02, orientation_deg: 3}
planner: {}
seed: 0
