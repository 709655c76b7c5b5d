# l_corridor_fast_low (176x144, 1.2 m/s) on a robot and camera the stack was not tuned on: wheel
# radii 1 % small, wheel base 2 % short, heading drift 1 deg/m, slip 2 mm/sqrt(m), a wide lens
# (k1 -0.3 with k2, tangential terms, off-centre principal point), the camera turned -90 deg on its
# mount, images 0.05-0.2 s late. L03 dark. Targets (issue bounds for 176x144 at 1.2 m/s):
# RMSE <= 20 mm, max <= 100 mm, yaw max <= 2 deg, 0 wrong labels. Schema: faculty_corridor.yaml.
name: hard_l_corridor_fast_low
map: maps/l_corridor.yaml
seed: 102
start: {x: 1.5, y: 0.0, yaw: 0.0}
lamps_out_of_order: [L03]
robot: {max_accel: 1.0}
odometry_errors: {yaw_drift_deg_per_m: -1.0, radius_error_left: -0.01, radius_error_right: -0.01,
                  wheel_base_error: -0.02, slip_sigma: 0.002, ticks_per_rev: 2048}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}}
  mode: low
  encoding: yuv422_yuy2
  delay: {min: 0.05, max: 0.2}
  intrinsics: {width: 176, height: 144, fx: 128, fy: 127, cx: 91.0, cy: 69.5,
               k1: -0.30, k2: 0.08, p1: -0.001, p2: 0.0012}
  mount: {x: -0.05, y: -0.03, z: 0.42, yaw_deg: -90}
  exposure: {auto: true, time: 0.006}
path:
  - {node: corner, speed: 1.2}
  - {turn_to_deg: 90, rate_deg: 60}
  - {node: end, speed: 1.2}
