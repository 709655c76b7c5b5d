# Through the T-junction of the faculty map: south from the storage junction to t_junction,
# a left turn there (the east branch) and on to the office door. 176x144 at 8 fps, 0.5 m/s.
# Schema: faculty_corridor.yaml.
name: t_junction
map: maps/faculty.yaml
seed: 31
start: {node: storage_junction, yaw_deg: -90}
odometry_errors: {yaw_drift_deg_per_m: 0.8, slip_sigma: 0.001, ticks_per_rev: 2048}
camera:
  modes: {low: {width: 176, height: 144, fps: 8}, high: {width: 352, height: 288, fps: 3}}
  mode: low
  encoding: mono8
  delay: 0.04
  exposure: {auto: true}
path:
  - {node: t_junction, speed: 0.5}
  - {turn_to_deg: 0, rate_deg: 45}
  - {node: office_door, speed: 0.5}
