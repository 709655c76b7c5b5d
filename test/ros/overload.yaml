# Overload test (test/ros/overload.test): home -> lab_junction on the faculty map at 0.5 m/s,
# 352x288 at 10 fps; the vision nodelet is slowed to 2.5 fps by a test-only processing delay (0.4 s per frame).
# Schema: test/regression/faculty_corridor.yaml.
name: overload
map: maps/faculty.yaml
seed: 3
start: {node: home}
odometry_errors: {yaw_drift_deg_per_m: 0.5, radius_error_left: 0.002, radius_error_right: 0.002,
                  slip_sigma: 0.001, ticks_per_rev: 2048}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 10}}
  mode: high
  encoding: yuv422
  delay: 0.03
  exposure: {auto: true, time: 0.008}
path:
  - {node: lab_junction, speed: 0.5}
