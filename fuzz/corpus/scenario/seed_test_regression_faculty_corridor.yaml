# The paper's run (section V, Fig. 9): from home along the faculty corridor, counting the lamps;
# after the 5th lamp the robot turns right through the lab door into the robotics laboratory.
# Low resolution in the corridor, high resolution for the final approach (paper, section IV).
#
# ---------------------------------------------------------------------------------------------
# SCENARIO SCHEMA (read by ceiling_lamp_nav::loadScenario, src/sim/scenario.cpp). Units: m, rad,
# s; any angle key also exists as <key>_deg in degrees. Unknown keys are errors (typos), and every
# error names the file, the key path (e.g. camera.modes.low.fps) and the line.
#   name: text (default: file stem)            description: free text
#   map: maps/NAME.yaml     the map (contract format); relative paths are searched in the package
#                           root, then in the scenario's folder and its parents
#   seed: N                 random seed (noise, slip, flicker, delays); record_scenario --seed overrides
#   duration: S | until_path_done (default)    tail: S after the path is done (1)
#   max_duration: S (300)   start_time: S, stamp of the first message (100; bags cannot hold t=0)
#   start: {node: ID} (the node's yaw, or yaw/yaw_deg given here) | {x, y, yaw | yaw_deg}
#   speed: default waypoint speed (0.5 m/s)    turn_rate[_deg]: default turn rate (0.5 rad/s)
#   path: list of steps, each exactly one of
#     {x, y, speed?}  {node: ID, speed?}  {lamp: ID, speed?}   drive to a point (a map node/lamp)
#     {turn[_deg]: A, rate[_deg]?}   turn in place by A (+ = counter-clockwise)
#     {turn_to[_deg]: A, rate?}      turn in place to the absolute heading A
#     {pause: S}                     stand still
#     any step may add `mode: low|high` (camera switches when the step begins) and `label: text`
#   robot: {wheel_radius 0.05, wheel_base 0.40 (nominal: what the odometry is told), max_speed 1.5,
#           max_angular_speed 2.0, max_accel 1.0, max_angular_accel 3.0, time_constant 0.1 (s,
#           first-order lag), encoder_rate 50 (Hz: joint_states, odom, ground truth), physics_dt 0.005}
#   odometry_errors: {radius_error_left/right (relative: true = nominal*(1+e)), wheel_base_error
#           (relative), yaw_drift_deg_per_m (adds a left/right radius difference so that dead
#           reckoning turns this much per metre driven straight, + = counter-clockwise),
#           slip_sigma (m per sqrt(m) of wheel travel, random walk), ticks_per_rev (0 = exact)}
#   follower: {lookahead 0.4, heading_gain 2.5, max_angular_speed 1.0, position_tolerance 0.02,
#           linear_decel 0.4}      (scripted pursuit law on the true pose)
#   camera:
#     modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 3}}
#     mode: initial mode (first of modes)     switch: [{time: S from start, mode: M}, ...]
#     encoding: mono8 | yuv422 (UYVY) | yuv422_yuy2 (YUYV) | rgb8 | bgr8  (grey; chroma 128)
#     delay: S | {min: S, max: S}   capture stamp -> publication, uniform per frame, in order
#     drop_probability: P (0)   chance that a frame is lost on the link (rendered, never published)
#     lens: path of a camera_calibration yaml | intrinsics: {width, height, fx, fy, cx, cy,
#           k1, k2, p1, p2, k3} (default 352x288, f 312 px, k1 -0.20, k2 0.05); modes scale it
#     exposure: {time 0.01 s, reference_time 0.01 s (renders lamps at nominal brightness),
#           auto false (paper: set from the background's median), target_background 50 (grey),
#           min_time 0.001, max_time 0.04, gain 0.5}
#     brightness 0 (grey levels), contrast 1, noise_sigma 2.5, vignetting 0.35, halo_strength,
#     halo_radius, supersample 3     (renderer response and sensor)
#     mount: {x 0.10, y 0, z 0.40, roll, pitch, yaw (0)}: camera optical frame in base_link; with
#           zero angles it looks straight up, image top = robot forward (optical x = base +y,
#           optical y = base -x, optical z = base +z)
#   ceiling: {tile_size 0.6, albedo 0.25, seam_darkening 0.3, louvre_bars 6, halo true, radiance 1,
#           tubes 1 (2 = two parallel tubes along the lamp), tube_gap 0.3 (gap between two tubes, fraction
#           of the width, lit at 0.35 of a tube), soft_edge 0 (m: diffuser edge, radiance ramps from the
#           ceiling's at the outline to the tube's this far inside)}   (every map lamp's style)
#   lamp_styles: [{lamp: ID, radiance, louvre_bars, halo, tubes, tube_gap, soft_edge}]   one lamp's
#           style and brightness, overriding `ceiling`
#   lamps_out_of_order: [ID, ...]     never lit (and absent from ground_truth/lamps)
#   flicker: [{lamp: ID, period: S (square wave, 0 = steady), duty 0.5, low 0 (radiance while
#           off), phase 0 (s), random_off 0 (probability of a dark frame)}]
#   extras: [{label, x, y, z (ceiling), yaw, length 0.6, width 0.6, radiance 1, louvre_bars 0,
#           halo true}]   bright things that are not map lamps (skylights, exit signs)
# ---------------------------------------------------------------------------------------------
name: faculty_corridor
map: maps/faculty.yaml
seed: 1
start: {node: home}
speed: 0.4
odometry_errors: {yaw_drift_deg_per_m: 0.5, radius_error_left: 0.002, radius_error_right: 0.002,
                  slip_sigma: 0.001, ticks_per_rev: 2048}
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 3}}
  mode: low
  encoding: yuv422
  delay: 0.05
  exposure: {auto: true, time: 0.01}
path:
  - {node: lab_junction, speed: 0.4, label: "along the corridor past L01..L05"}
  - {turn_to_deg: -90, rate_deg: 30, label: "right, toward the lab door"}
  - {node: lab_door, speed: 0.25, mode: high}
  - {node: robotics_lab, speed: 0.25}
