# l_corridor_high on a robot and camera the stack was not tuned on: wheel radii 1.5 % large
# (distance scale), wheel base 2 % off (rotation scale), heading drift 1 deg/m, wheel slip
# 2 mm/sqrt(m) (twice the modelled 1 mm), a wide lens with strong barrel distortion, tangential
# terms and an off-centre principal point, the camera turned 90 deg on its mount and off the
# robot's centre line, images 0.1-0.2 s late. L03 dark (~2.5 m without a lamp). Targets (issue
# bounds for 352x288): RMSE <= 10 mm, max <= 50 mm, yaw max <= 1 deg, 0 wrong labels, <= 4 state
# changes per minute. Schema: faculty_corridor.yaml.
name: hard_l_corridor_high
map: maps/l_corridor.yaml
seed: 101
start: {x: 1.5, y: 0.0, yaw: 0.0}
lamps_out_of_order: [L03]
odometry_errors: {yaw_drift_deg_per_m: 1.0, radius_error_left: 0.015, radius_error_right: 0.015,
                  wheel_base_error: 0.02, slip_sigma: 0.002, ticks_per_rev: 2048}
camera:
  modes: {high: {width: 352, height: 288, fps: 10}}
  mode: high
  encoding: yuv422
  delay: {min: 0.1, max: 0.2}
  intrinsics: {width: 352, height: 288, fx: 248, fy: 250, cx: 183.5, cy: 137.0,
               k1: -0.35, k2: 0.12, p1: 0.0015, p2: -0.001, k3: -0.015}
  mount: {x: 0.05, y: 0.04, z: 0.35, yaw_deg: 90}
  exposure: {auto: true, time: 0.008}
path:
  - {node: corner, speed: 0.5}
  - {turn_to_deg: 90, rate_deg: 45}
  - {node: end, speed: 0.5}
