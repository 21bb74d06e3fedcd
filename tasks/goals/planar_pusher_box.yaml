# Random planar pushing goals: box position uniform in the 0.3 m disk around its start, yaw within
# ±60 degrees (contactplan bench mpc; goal i of seed s depends on (s, i) only).
task: ../planar_pusher_box.yaml
generator: planar_pose
position_radius_m: 0.3
yaw_range_deg: 60
