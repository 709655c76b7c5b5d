# Closed loop at the faculty map's T-junction: the robot starts at storage_junction facing south
# (-y) and is sent to office_door (a left turn at t_junction) or west_end (a right turn).
# Schema: test/regression/faculty_corridor.yaml.
name: t_junction_mission
map: maps/faculty.yaml
seed: 31
start: {node: storage_junction, yaw_deg: -90}
duration: 600
max_duration: 600
odometry_errors: {yaw_drift_deg_per_m: 0.8, radius_error_left: 0.01, wheel_base_error: -0.01, slip_sigma: 0.001,
                  ticks_per_rev: 2048}
robot: {time_constant: 0.15}
camera:
  modes: {low: {width: 176, height: 144, fps: 8}, high: {width: 352, height: 288, fps: 3}}
  mode: low
  encoding: mono8
  delay: 0.04
  exposure: {auto: true}
