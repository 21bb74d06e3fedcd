# Planar two-finger hand rotates a ball by 0.5 rad (contactplan benchmark task, after the published
# CQDC planar hand: ball r 0.25 m, 1 kg, fingers mu 0.8, Kp [50, 25] per finger). The plane is world x-y with
# gravity along -y; the ball rests on the ground y = 0 and both fingertips start 4.5 mm from it.
name: planar_hand_ball
model: ../models/planar_hand_ball.xml
robot:
  joints: [left_j0, left_j1, right_j0, right_j1]
  stiffness: [50, 25, 50, 25]
objects: [ball]
contact:
  detection_distance: 0.03
  robot_environment: false
  friction:
    - {pair: [ball, ground], mu: 0.2}   # a smooth plate: the ball can spin in place
    - {pair: [ball, left_link1], mu: 0.8}
    - {pair: [ball, right_link1], mu: 0.8}
sim:
  h: 0.1
  mode: smoothed
  cone: pyramid
  kappa: 100
  gravity: [0, -9.81, 0]
start:
  q_r: [-0.1, -0.77, 0.1, 0.77]
  objects:
    ball: [0, 0.25, 0]
goal:
  object: ball
  yaw: 0.5
  tolerance: {position_m: 0.05, orientation_deg: 3}
planner:
  # The fingers must press hard enough to spin the ball against the plate's friction: commands up
  # to 0.2 rad from the joints (5–10 N at the fingertips), trust radius 0.2 rad.
  max_command_offset: 0.2
  trust_radius: 0.2
  steps: 80
seed: 0
