# Closed loop on the shipped faculty map: the robot starts at home and is driven by cmd_vel (the
# base controller); the navigator chooses the path (the paper's mission: along the corridor
# counting lamps, right after the 5th, through the lab door). The camera and odometry errors are
# those of the faculty regression plus a 1 % wheel-radius mismatch and a wheel-base error, as the
# randomized worlds draw them. Schema: test/regression/faculty_corridor.yaml.
name: faculty_mission
map: maps/faculty.yaml
seed: 7
start: {node: home}
duration: 600
max_duration: 600
odometry_errors: {yaw_drift_deg_per_m: 0.5, radius_error_left: 0.010, radius_error_right: 0.004,
                  wheel_base_error: 0.01, slip_sigma: 0.001, ticks_per_rev: 2048}
robot: {time_constant: 0.15}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 3}}
  mode: low
  encoding: yuv422
  delay: 0.05
  exposure: {auto: true, time: 0.01}
