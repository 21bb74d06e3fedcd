# The Allegro ball task with the hand tilted 15 degrees fingers-down: gravity (10 m/s²) at 15
# degrees from the palm normal toward the fingers holds the ball against the fingertips. On the
# flat palm of allegro_hand_ball.yaml the fingertips all touch the ball's finger side, so in MuJoCo
# every push rolls the ball toward the wrist and, condim 4 having no rolling friction, off the
# palm. Rotations as in allegro_hand_ball.yaml.
#
# Planner: as the task (one accepted step per MPC step, tried on the stiff models first and on
# models at kappa 100 after a rejection), but the stiff models at kappa 20000 (not 6000), and steps
# accepted from a ratio of actual to predicted decrease of 0.01 (not 0.1): at 0.1, first steps that
# did decrease the cost were rejected at ratios of 0.08-0.09. With the task's 40 MPC steps, on 60
# goals (seeds 0 and 1) in MuJoCo 35 reached, median error 4.0° and 3.8°, median MPC step 20 ms
# (66 of 120 on seeds 0-3), against 30, 4.9° and 4.9°, 60 ms with kappa 200 -> 20000 over 3
# iterations per step (subproblems solved to 1e-8), and 21, 12.3° and 9.7°, 99 ms with the
# published schedule (docs/architecture.md, "What limits the local planner").
#
# MPC runs up to 120 steps (12 s of motion; the task has 40): on seeds 0-3 (120 goals) 83 reached
# against 66, median error 3.83°, median MPC step 19.3-24.3 ms against 19.0-20.6 ms (the added
# steps belong to the goals that take long). With planner.stop_tolerance_scale=0.4 (stop only
# once held within 8 mm and 2°, not at the tolerances' edge, where the final errors pile up just
# below 5°): 78 reached, median error 2.03°. docs/architecture.md, "How long MPC runs".
task: ../allegro_hand_ball.yaml
set: ["sim.gravity=[2.5881904510252074, 0, -9.659258262890683]", "planner.kappa_start=20000",
      "planner.accept_ratio=0.01", "planner.steps=120"]
generator: rotation
max_angle_deg: 45
