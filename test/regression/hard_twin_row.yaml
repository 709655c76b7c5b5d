# Association with twin rows of evenly spaced lamps (test/data/maps/twin_row.yaml: rows 1.2 m
# apart, lamps every 2.4 m): every lamp has a twin across and neighbours along, both rows in view.
# Odometry as the other hard worlds (radius 1.5 % large, wheel base 2 % off, drift 1 deg/m, slip
# 2 mm/sqrt(m)), a distorted lens, the camera turned 90 deg; two turns in place under a lamp pair
# (rotation scale observable), then on to the end. Must never label a lamp wrong. Schema:
# faculty_corridor.yaml.
name: hard_twin_row
map: test/data/maps/twin_row.yaml
seed: 104
start: {x: 1.0, y: 0.0, yaw: 0.0}
odometry_errors: {yaw_drift_deg_per_m: 1.0, radius_error_left: 0.015, radius_error_right: 0.015,
                  wheel_base_error: 0.02, slip_sigma: 0.002, ticks_per_rev: 2048}
camera:
  modes: {high: {width: 352, height: 288, fps: 10}}
  mode: high
  encoding: mono8
  delay: {min: 0.05, max: 0.15}
  intrinsics: {width: 352, height: 288, fx: 250, fy: 251, cx: 180.0, cy: 140.0,
               k1: -0.33, k2: 0.10, p1: 0.001, p2: -0.001}
  mount: {x: 0.08, y: 0.02, z: 0.38, yaw_deg: 90}
  exposure: {auto: true}
path:
  - {x: 8.4, y: 0.0, speed: 0.5}
  - {turn_deg: 360, rate_deg: 30}
  - {turn_deg: -180, rate_deg: 30}
  - {turn_deg: 180, rate_deg: 30}
  - {node: end, speed: 0.5}
