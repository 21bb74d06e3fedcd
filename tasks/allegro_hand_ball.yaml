# Allegro-class hand turns a ball (r 0.06 m) in the palm by 30 degrees about world z (contactplan
# benchmark task, after the published CQDC Allegro system: Kp 100 per joint, g = -10, detection
# tolerance 0.025 m, mass scale 5). The palm faces up; the ball rests on it and the four fingertips
# start 0.2 mm from it (ffj1, mfj1, rfj1 and thj0 closed until the tip's signed distance is 0.2 mm;
# nothing presses, so the start is at rest), close to the published Allegro start with the fingers
# in contact. From the earlier 3 to 5 mm gaps the smoothed models promised motion through "force at
# a distance" that the exact step does not deliver, and MPC made no progress at all.
#
# The task's step is exact (the planners' rollouts and the CQDC plant; the smoothed step at kappa
# 100 pushes the resting ball off the palm under hold-still inputs). Each MPC step takes one
# accepted trust-region step: first on motion-set models smoothed at kappa 6000, and only when that
# step is rejected on models at kappa 100, whose force at a distance moves fingertips that are
# short of the ball; the subproblems are solved to 1e-5 rather than 1e-8. Against the published
# iterative-MPC schedule (kappa 200 -> 6000 over 6 iterations per step, REFERENCES.md §1), on 60
# goals (seeds 0, 1) in MuJoCo: 6 reached against 6, median MPC step 18-25 ms against 83-86 ms
# (docs/architecture.md, "What limits the local planner").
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
  mode: exact
  cone: icecream
  kappa: 100
  mass_scale: 5
  gravity: [0, 0, -10]
start:
  q_r: [0, 0.76019, 1.3, 1.0,
        0, 0.7306, 1.2, 0.6,
        0, 0.76019, 1.3, 1.0,
        0.34536, 0.688, 0.957, 1.249]
  objects:
    ball: [-0.05, 0, 0.0711, 1, 0, 0, 0]
goal:
  object: ball
  position: [-0.05, 0, 0.0711]
  quaternion: [0.9659258262890683, 0, 0, 0.25881904510252074]   # 30 degrees about z
  tolerance: {position_m: 0.02, orientation_deg: 5}
planner:
  kappa_start: 6000
  kappa_end: 100
  iterations_per_step: 2
  accepted_per_step: 1
  solver_tolerance: 1e-5
seed: 0
