# Planar pushing of a Tee (bar 0.2 x 0.05 m, stem 0.05 x 0.15 m, COM 0.0429 m below the bar centre) to the origin (contactplan benchmark task, after the
# GCS planar-pushing benchmark: slider 0.1 kg, mu_table 0.5, mu_pusher 0.1, g 9.81, pusher r 0.015;
# the pusher starts and ends at (-0.3, 0)). mu_table is given as the slider-table friction: planners
# with a limit surface read it there; the pair is excluded from contact candidates because the planar
# slider has no normal freedom against the table.
name: planar_pusher_tee
model: ../models/planar_pusher_tee.xml
robot:
  joints: [pusher_x, pusher_y]
  stiffness: [100, 100]
objects: [tee]
contact:
  detection_distance: 0.02
  robot_environment: false
  exclude: [[tee, table]]
  friction:
    - {pair: [pusher, tee], mu: 0.1}
    - {pair: [tee, table], mu: 0.5}
sim:
  h: 0.1
  mode: smoothed
  cone: pyramid
  kappa: 100
  gravity: [0, 0, -9.81]
start:
  q_r: [-0.3, 0]
  objects:
    tee: [0.1, 0.15, 0.6]
goal:
  object: tee
  position: [0, 0]
  yaw: 0
  tolerance: {position_m: 0.01, orientation_deg: 5}
planner: {}
seed: 1
