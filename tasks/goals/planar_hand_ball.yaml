# Planar hand: rotate the ball in place by a random angle within ±90 degrees.
task: ../planar_hand_ball.yaml
generator: planar_yaw
yaw_range_deg: 90
