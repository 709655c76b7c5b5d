# The faculty map's T-junction on another robot and camera: 320x240 wide-angle lens (fx 190 px,
# ~80 deg horizontal field of view, k1 -0.38, k2, k3, tangential terms, off-centre principal point)
# turned 90 deg on its mount, wheel radii 2 % / 1 % large (heading drift from the difference plus
# 0.8 deg/m), wheel base 2 % long, slip 2 mm/sqrt(m), images 0.2 s late; along the branch, a turn
# at the junction, on to the office door. Schema: faculty_corridor.yaml.
name: hard_t_junction
map: maps/faculty.yaml
seed: 103
start: {node: storage_junction, yaw_deg: -90}
odometry_errors: {yaw_drift_deg_per_m: 0.8, radius_error_left: 0.02, radius_error_right: 0.01,
                  wheel_base_error: 0.02, slip_sigma: 0.002, ticks_per_rev: 1024}
camera:
  modes: {low: {width: 320, height: 240, fps: 8}}
  mode: low
  encoding: mono8
  delay: 0.2
  intrinsics: {width: 320, height: 240, fx: 190, fy: 192, cx: 166.0, cy: 114.0,
               k1: -0.38, k2: 0.14, p1: 0.002, p2: 0.001, k3: -0.02}
  mount: {x: 0.12, y: -0.05, z: 0.30, yaw_deg: 90}
  exposure: {auto: true}
path:
  - {node: t_junction, speed: 0.5}
  - {turn_to_deg: 0, rate_deg: 45}
  - {node: office_door, speed: 0.5}
