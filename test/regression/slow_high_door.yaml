# Slow high-resolution run ending in front of a door: from the faculty corner down to the storage
# junction, a left turn, and a slow approach that stops in front of storage_door.
# 352x288 at 5 fps, 0.2 m/s then 0.1 m/s. Schema: faculty_corridor.yaml.
name: slow_high_door
map: maps/faculty.yaml
seed: 21
start: {node: corner, yaw_deg: -90}
odometry_errors: {yaw_drift_deg_per_m: 0.5, slip_sigma: 0.001, ticks_per_rev: 2048}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 5}}
  mode: high
  encoding: mono8
  delay: 0.05
  exposure: {auto: true}
path:
  - {node: storage_junction, speed: 0.2}
  - {turn_to_deg: 0, rate_deg: 20}
  - {x: 22.5, y: -6.0, speed: 0.1, label: "in front of storage_door"}
  - {pause: 2.0}
