# The latency benchmark's drive (test/bench/latency.test): along the faculty corridor from home at
# 0.8 m/s with the camera at 30 fps in the mode the test names (640x480 here; 176x144 and
# 352x288: latency.yaml). Schema: test/regression/faculty_corridor.yaml.
name: latency_vga
map: maps/faculty.yaml
seed: 1
start: {node: home}
odometry_errors: {yaw_drift_deg_per_m: 0.5, radius_error_left: 0.002, radius_error_right: 0.002,
                  slip_sigma: 0.001, ticks_per_rev: 2048}
camera:
  # a 4:3 webcam with the same field of view as the 352x288 default lens (58 deg across)
  intrinsics: {width: 640, height: 480, fx: 567.3, fy: 567.3, cx: 319.5, cy: 239.5, k1: -0.20, k2: 0.05}
  modes: {vga: {width: 640, height: 480, fps: 30}}
  mode: vga
  encoding: yuv422
  delay: 0.03
  exposure: {auto: true, time: 0.008}
path:
  - {node: corner, speed: 0.8}
