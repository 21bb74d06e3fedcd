# Allegro hand: rotate the ball in place by up to 45 degrees about a random axis.
task: ../allegro_hand_ball.yaml
generator: rotation
max_angle_deg: 45
