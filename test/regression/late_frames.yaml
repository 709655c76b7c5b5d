# Frames that arrive late: each image is published 0.3-0.5 s after its capture stamp (the paper's
# slow parallel-port link), in order. Localization must pair every image with the odometry at
# its own stamp. First leg of the L corridor, 176x144 at 6 fps, 0.6 m/s, with a flickering lamp.
# Schema: faculty_corridor.yaml.
name: late_frames
map: maps/l_corridor.yaml
seed: 51
start: {node: start}
odometry_errors: {yaw_drift_deg_per_m: 1.0, slip_sigma: 0.001, ticks_per_rev: 4096}
flicker:
  - {lamp: L04, random_off: 0.3}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 3}}
  mode: low
  encoding: yuv422
  delay: {min: 0.3, max: 0.5}
  exposure: {auto: true}
path:
  - {x: 11.0, y: 0.0, speed: 0.6}
