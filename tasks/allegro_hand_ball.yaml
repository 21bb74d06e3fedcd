# Allegro-class hand turns a ball (r 0.06 m) in the palm by 30 degrees about world z (contactplan
# benchmark task, after the published CQDC Allegro system: Kp 100 per joint, g = -10, detection
# tolerance 0.025 m, mass scale 5). The palm faces up; the ball rests on it and the four fingertips
# start 3 to 5 mm from the ball.
name: allegro_hand_ball
model: ../models/allegro_hand_ball.xml
robot:
  joints: [ffj0, ffj1, ffj2, ffj3, mfj0, mfj1, mfj2, mfj3, rfj0, rfj1, rfj2, rfj3,
           thj0, thj1, thj2, thj3]
  stiffness: 100
objects: [ball]
contact:
  detection_distance: 0.025
  robot_environment: false
sim:
  h: 0.1
  mode: smoothed
  cone: icecream
  kappa: 100
  mass_scale: 5
  gravity: [0, 0, -10]
start:
  q_r: [0, 0.7, 1.3, 1.0,
        0, 0.7, 1.2, 0.6,
        0, 0.7, 1.3, 1.0,
        0.28, 0.688, 0.957, 1.249]
  objects:
    ball: [-0.05, 0, 0.0711, 1, 0, 0, 0]
goal:
  object: ball
  position: [-0.05, 0, 0.0711]
  quaternion: [0.9659258262890683, 0, 0, 0.25881904510252074]   # 30 degrees about z
  tolerance: {position_m: 0.02, orientation_deg: 5}
planner: {}
seed: 0
