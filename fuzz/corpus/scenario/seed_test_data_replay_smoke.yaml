# The scenario of the committed bag test/data/replay_smoke.bag (test/ros/replay_launch.test):
# 5 s from home along the faculty corridor at 176x144, 6 fps, mono8 (31 frames, small enough to
# commit). Schema: test/regression/faculty_corridor.yaml. Regenerate with
#   rosrun ceiling_lamp_nav record_scenario test/data/replay_smoke.yaml test/data/replay_smoke.bag
#   rosbag compress --bz2 test/data/replay_smoke.bag && rm test/data/replay_smoke.orig.bag   (~0.5 MB)
name: replay_smoke
map: maps/faculty.yaml
seed: 7
duration: 5.0
start: {node: home}
speed: 0.6
odometry_errors: {yaw_drift_deg_per_m: 0.5, slip_sigma: 0.002, ticks_per_rev: 2048}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}}
  mode: low
  encoding: mono8
  delay: 0.05
path:
  - {node: lab_junction, speed: 0.6}
