# L corridor fast at low resolution: 176x144 at 6 fps, 1.2 m/s, L03 out of order, the same
# odometry drift as l_corridor_high (about 1 deg per metre). Accuracy target (issue 4): RMSE <=
# 20 mm, max <= 100 mm, yaw max <= 2 deg, zero wrong labels. Schema: faculty_corridor.yaml.
name: l_corridor_fast_low
map: maps/l_corridor.yaml
seed: 12
start: {node: start}
lamps_out_of_order: [L03]
robot: {max_accel: 1.0}
odometry_errors: {yaw_drift_deg_per_m: 1.0, radius_error_left: 0.004, radius_error_right: 0.004,
                  slip_sigma: 0.002, ticks_per_rev: 4096}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 3}}
  mode: low
  encoding: yuv422_yuy2
  delay: 0.03
  exposure: {auto: true, time: 0.006}
path:
  - {node: corner, speed: 1.2}
  - {turn_to_deg: 90, rate_deg: 60}
  - {node: end, speed: 1.2}
