# The Allegro ball task with the hand tilted 15 degrees fingers-down: gravity (10 m/s²) at 15
# degrees from the palm normal toward the fingers holds the ball against the fingertips. On the
# flat palm of allegro_hand_ball.yaml the fingertips all touch the ball's finger side, so in MuJoCo
# every push rolls the ball toward the wrist and, condim 4 having no rolling friction, off the
# palm. Rotations as in allegro_hand_ball.yaml.
#
# Planner: kappa annealed 200 -> 20000 (not 6000) over 3 trust-region iterations per MPC step
# (not 6), and steps accepted from a ratio of actual to predicted decrease of 0.01 (not 0.1): the
# default rejected first steps that did decrease the cost, at ratios of 0.08-0.09, after which the
# smaller radii and larger kappa did worse, so MPC applied hold-still inputs and the ball never
# moved. On 60 goals (seeds 0 and 1) 30 reached against 21, median error 4.9° against 11° (docs/
# architecture.md, "What limits the local planner"). On the flat palm the same settings move the
# ball more and it falls off more often (30 goals: 3 reached against 2, median error 52° against
# 41°), so that task keeps its own.
task: ../allegro_hand_ball.yaml
set: ["sim.gravity=[2.5881904510252074, 0, -9.659258262890683]", "planner.kappa_end=20000",
      "planner.iterations_per_step=3", "planner.accept_ratio=0.01"]
generator: rotation
max_angle_deg: 45
