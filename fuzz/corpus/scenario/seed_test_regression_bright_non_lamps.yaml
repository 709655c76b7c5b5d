# Bright things on the ceiling that are not lamps of the map: a square skylight between L02 and
# L03 and two small exit signs beside the corridor axis, on the first leg of the L corridor.
# Localization must not label them as map lamps (ground_truth/lamps lists map lamps only).
# 352x288 at 5 fps, 0.5 m/s. Schema: faculty_corridor.yaml.
name: bright_non_lamps
map: maps/l_corridor.yaml
seed: 41
start: {node: start}
odometry_errors: {yaw_drift_deg_per_m: 1.0, slip_sigma: 0.001, ticks_per_rev: 4096}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 5}}
  mode: high
  encoding: mono8
  delay: 0.03
  exposure: {auto: true}
extras:
  - {label: skylight, x: 6.0, y: 0.0, length: 1.0, width: 1.0, radiance: 1.3}
  - {label: exit sign, x: 3.6, y: 0.9, length: 0.35, width: 0.15, radiance: 0.9, halo: false}
  - {label: exit sign, x: 8.4, y: -0.9, yaw_deg: 90, length: 0.35, width: 0.15, radiance: 0.9, halo: false}
path:
  - {x: 11.0, y: 0.0, speed: 0.5}
