# The Allegro ball task with the hand tilted 15 degrees fingers-down: gravity (10 m/s²) at 15
# degrees from the palm normal toward the fingers holds the ball against the fingertips. On the
# flat palm of allegro_hand_ball.yaml the fingertips all touch the ball's finger side, so in MuJoCo
# every push rolls the ball toward the wrist and, condim 4 having no rolling friction, off the
# palm. Rotations as in allegro_hand_ball.yaml.
task: ../allegro_hand_ball.yaml
set: ["sim.gravity=[2.5881904510252074, 0, -9.659258262890683]"]
generator: rotation
max_angle_deg: 45
