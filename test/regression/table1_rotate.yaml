# Paper, Table II / Table I second experiment: the robot turns about the camera optical axis
# (camera mounted on the rotation axis, mount x = y = 0) beside lamp L07, whose long axis is along
# x, high resolution. Paper's orientation error: 0.5 / 4.5 / 0.04 / 0.5 deg (min / max / mean /
# std). 352x288 at 5 fps, one full turn at 12 deg/s. Schema: faculty_corridor.yaml.
name: table1_rotate
map: maps/l_corridor.yaml
seed: 71
start: {x: 12.3, y: 4.4, yaw_deg: 90}
odometry_errors: {yaw_drift_deg_per_m: 0.5, slip_sigma: 0.001, ticks_per_rev: 4096}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 5}}
  mode: high
  encoding: mono8
  delay: 0.05
  exposure: {auto: true}
  mount: {x: 0.0, y: 0.0, z: 0.40}
path:
  - {pause: 1.0}
  - {turn_deg: 180, rate_deg: 12}
  - {turn_deg: 179, rate_deg: 12}
  - {pause: 1.0}
