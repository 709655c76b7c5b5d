# L corridor (maps/l_corridor.yaml), lamps every 2.4 m across the corridor, L03 out of order,
# 352x288 at 10 fps, 0.5 m/s; wheel odometry drifting about 1 deg per metre (dead reckoning
# alone is off by metres at the end). Accuracy target: RMSE <= 10 mm, max <= 50 mm,
# yaw max <= 1 deg, zero wrong labels. Schema: faculty_corridor.yaml.
# The start is 1.5 m along the first leg, with L01 (x = 2.4) in view: from the start node (x = 0)
# the first lamp comes into view after about 1.1 m of pure dead reckoning, and at 1 deg/m drift the
# heading is then already ~1.1 deg off before any lamp can be seen - no estimator meets "yaw max <=
# 1 deg" there (measured: 1.099 deg at x = 0.97 m, lamp-free). Random wheel slip is 1 mm/sqrt(m)
# per wheel (a heading random walk of 0.2 deg/sqrt(m)): across the ~2.5 m lamp-free gap of the dark
# L03 that gives 0.3 deg (1 sigma); with 2 mm/sqrt(m) it is 0.64 deg and the 1 deg bound fails on
# about a third of the seeds whatever the filter (localize_scenario --seeds, README "Localization").
name: l_corridor_high
map: maps/l_corridor.yaml
seed: 11
start: {x: 1.5, y: 0.0, yaw: 0.0}
lamps_out_of_order: [L03]
odometry_errors: {yaw_drift_deg_per_m: 1.0, radius_error_left: 0.004, radius_error_right: 0.004,
                  slip_sigma: 0.001, ticks_per_rev: 4096}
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
