# The latency benchmark's drive (test/bench/latency.test): along the faculty corridor from home at
# 0.8 m/s with the camera at 30 fps in the mode the test names (low 176x144, high 352x288; the
# lens scales with the mode; 640x480: latency_vga.yaml). Schema: test/regression/faculty_corridor.yaml.
name: latency
map: maps/faculty.yaml
seed: 1
start: {node: home}
odometry_errors: {yaw_drift_deg_per_m: 0.5, radius_error_left: 0.002, radius_error_right: 0.002,
                  slip_sigma: 0.001, ticks_per_rev: 2048}
camera:
  modes: {low: {width: 176, height: 144, fps: 30}, high: {width: 352, height: 288, fps: 30}}
  mode: high
  encoding: yuv422
  delay: 0.03
  exposure: {auto: true, time: 0.008}
path:
  - {node: corner, speed: 0.8}
