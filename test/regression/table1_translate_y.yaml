# Paper, Table I, first experiment: the robot moves along the world y axis under lamps whose long
# axis is along x (second leg of the L corridor, L06..L09), high resolution. Paper's errors:
# x 1.6 / 15.2 / 2.4 / 8.8 mm, y 3.2 / 32.3 / -3.2 / 32 mm (min / max / mean / std).
# 352x288 at 5 fps, 0.25 m/s. Schema: faculty_corridor.yaml.
name: table1_translate_y
map: maps/l_corridor.yaml
seed: 61
start: {x: 12.0, y: 1.0, yaw_deg: 90}
odometry_errors: {yaw_drift_deg_per_m: 0.5, slip_sigma: 0.001, ticks_per_rev: 4096}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 5}}
  mode: high
  encoding: mono8
  delay: 0.05
  exposure: {auto: true}
path:
  - {x: 12.0, y: 8.6, speed: 0.25}
