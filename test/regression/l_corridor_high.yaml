# L corridor (maps/l_corridor.yaml), lamps every 2.4 m across the corridor, L03 out of order,
# 352x288 at 10 fps, 0.5 m/s; wheel odometry drifting about 1 deg per metre (dead reckoning
# alone is off by metres at the end). Accuracy target (issue 4): RMSE <= 10 mm, max <= 50 mm,
# yaw max <= 1 deg, zero wrong labels. Schema: faculty_corridor.yaml.
name: l_corridor_high
map: maps/l_corridor.yaml
seed: 11
start: {node: start}
lamps_out_of_order: [L03]
odometry_errors: {yaw_drift_deg_per_m: 1.0, radius_error_left: 0.004, radius_error_right: 0.004,
                  slip_sigma: 0.002, ticks_per_rev: 4096}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 10}}
  mode: high
  encoding: yuv422
  delay: 0.03
  exposure: {auto: true, time: 0.008}
path:
  - {node: corner, speed: 0.5}
  - {turn_to_deg: 90, rate_deg: 45}
  - {node: end, speed: 0.5}
