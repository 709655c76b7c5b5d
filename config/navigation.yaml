# Navigator and base controller (launch/navigation.launch): the mission on the topological map,
# the hop-by-hop trajectory from lamp to lamp (paper section IV), the unicycle control laws, the
# base limits and the supervisor's stops. Both nodelets read this file into their private
# namespaces. Every value here is the default the nodelets use when a parameter is not set; every
# valid range is in doc/parameters.md (generated from the table in src/navigation/navigation_params.cpp).
# The laws, their convergence and the lamp speed limit are explained in doc/control.md.
# map_file comes from the launch file's args.

# --- mission on the topological map --------------------------------------------------------------
node_radius: 0.5             # (m) a robot this close to a node starts its mission at that node, else on the nearest edge
turn_threshold: 0.35         # (rad) smaller heading changes at a node are not a turn (20 deg)

# --- hop-by-hop trajectory -----------------------------------------------------------------------
lamp_lateral_offset: 0.0     # (m) camera centre's offset from the lamp centre when passing under it, + left
point_spacing: 0.05          # (m) between the reference points sent to the base controller
obstacle_clearance: 0.35     # (m) robot half-width plus margin kept from every map obstacle
corner_radius: 0.0           # (m) 0: turn on the spot at nodes; > 0: an arc of this radius
cruise_speed: 0.5            # (m/s) along corridors; the lamp speed limit and max_v may lower it
turn_speed_factor: 0.5       # (1) speed near a turn node = cruise_speed times this
door_speed_factor: 0.5       # (1) speed on an EnterDoor step = cruise_speed times this
approach_speed: 0.1          # (m/s) within approach_distance of the goal
approach_distance: 1.0       # (m) from this close to the goal: approach_speed and high_resolution
max_lateral_shift: 1.0       # (m) how far the path may leave the edge line for a lamp or an obstacle
# The speed limit v = W / (frames_per_lamp / r + d) (doc/control.md#speed-limit): every lamp on the
# way fully in view in at least this many processed images, the last one processed (r the measured
# processed image rate, d the measured image-to-lamps delay) while the lamp is still in view.
frames_per_lamp: 3           # (count) images per lamp; the paper: "one or two" suffice along a corridor

# --- velocity limits of the base (applied last to every command) ---------------------------------
max_v: 0.8                   # (m/s) forward speed
max_reverse_v: 0.1           # (m/s) backward speed (0: never backwards); only the final approach reverses
max_w: 1.2                   # (rad/s) yaw rate
max_accel: 0.5               # (m/s^2) speeding up
max_decel: 0.8               # (m/s^2) slowing down: the smooth stop and the stop profile sqrt(2 max_decel remaining)
max_w_accel: 2.0             # (rad/s^2) yaw acceleration

# --- trajectory tracking, Kanayama et al. 1990 ---------------------------------------------------
# v = v_r cos(e_th) + kx e_x, w = w_r + v_r (ky e_y + kth sin(e_th)), (e_x, e_y, e_th) the reference
# pose in the robot frame. Linearised at speed v_r the lateral error has natural frequency
# v_r sqrt(ky) and damping kth / (2 sqrt(ky)): 0.61 here.
tracking_kx: 1.0             # (1/s) gain on the error along the robot's heading
tracking_ky: 6.0             # (1/m^2) gain on the lateral error
tracking_kth: 3.0            # (1/m) gain on the heading error

# --- posture stabilisation for the final approach, Aicardi et al. 1995 ----------------------------
# In polar coordinates of the goal (rho distance, alpha bearing from the heading, theta bearing in
# the goal frame): v = gamma cos(alpha) rho, w = k alpha + gamma cos(alpha) sin(alpha)/alpha (alpha + h theta).
posture_gamma: 0.6           # (1/s) rate at which the distance shrinks
posture_k: 2.0               # (1/s) rate at which the bearing alpha shrinks
posture_h: 1.5               # (1) weight of the goal-heading error theta
posture_rho_done: 0.002      # (m) closer than this only the heading is turned (must be below position_tolerance)
posture_yaw_gain: 2.0        # (1/s) gain of that last rotation on the spot

# --- base supervisor: smooth stops (at max_decel) and slow-down ----------------------------------
# Priority: emergency_stop, stale odometry, stale localization, LOST, stale reference, no goal.
reference_timeout: 1.0       # (s) the navigator's reference older than this during a goal: stop
odom_timeout: 0.5            # (s) odometry older than this: stop (the base itself stops 0.5 s after the last cmd_vel)
localization_timeout: 1.5    # (s) localization status older than this: stop
degraded_speed_factor: 0.5   # (1) speed limits times this while the localization is DEGRADED

# --- goal and arrival (the contract: 5 mm and 0.5 deg) -------------------------------------------
position_tolerance: 0.005    # (m) arrived when the estimate is this close to the goal ...
yaw_tolerance: 0.0087        # (rad) ... and this well aligned (0.5 deg) ...
stopped_speed: 0.005         # (m/s) ... and the base slower than this (and 0.01 rad/s)
fine_approach_distance: 0.3  # (m) this close to the goal: posture stabilisation instead of path tracking
replan_distance: 1.0         # (m) farther than this off the planned path (initialpose, kidnap): plan again
lost_abort_time: 60.0        # (s) LOST (or not localized) longer than this during a goal: abort it
goal_timeout: 600.0          # (s) a goal taking longer is aborted
low_resolution: low          # (mode) camera/set_resolution mode while travelling
high_resolution: high        # (mode) camera/set_resolution mode within approach_distance of the goal
resolution_timeout: 2.0      # (s) waiting for camera/set_resolution, then warn and go on
default_frame_rate: 10.0     # (Hz) speed limit: processed image rate assumed until it is measured
default_processing_delay: 0.05  # (s) speed limit: image-to-lamps delay assumed until it is measured
goal_node_max_distance: 3.0  # (m) a 2D Nav Goal farther than this from every node with a yaw is refused

# --- rates, map and frames (ROS nodes only) ------------------------------------------------------
controller_rate: 20.0        # (Hz) cmd_vel while a goal is active (the contract asks >= 10)
navigator_rate: 10.0         # (Hz) progress, path and reference updates
feedback_rate: 2.0           # (Hz) action feedback
# map_file: ""               # (path) the topological map (the localization's, maps/*.yaml)
map_frame: map               # (frame) fixed frame of the map and of the path
base_frame: base_link        # (frame) robot frame
