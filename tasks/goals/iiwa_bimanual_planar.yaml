# Bimanual planar arms: move the cylinder within 0.05 m of its start and turn it within ±45 degrees.
task: ../iiwa_bimanual_planar.yaml
generator: planar_pose
position_radius_m: 0.05
yaw_range_deg: 45
