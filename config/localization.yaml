# LocalizationNodelet (launch/localization.launch): lamp-based localization.
# Every parameter with its unit and meaning. The noise values set here are those of the simulated
# robot of test/regression (see the comments); the defaults the nodelet uses for a parameter that
# is not set, and every valid range, are in doc/parameters.md (generated from the parameter table).
# map_file and start_node come from the launch file's args.

# --- map, start, frames ------------------------------------------------------------------------
# map_file: ""               # (path) the topological map (maps/*.yaml); invalid map -> the nodelet refuses to start
# start_node: home           # (node id) the robot starts at this node's pose; the node must have a yaw
# start_pose: [x, y, yaw]    # (m, m, rad) optional: start here instead of at start_node (experiments off the graph's nodes)
mode: filter                 # filter (EKF fusing odometry and lamps) | reset (the paper: odometry reset to the lamp pose)
map_frame: map               # (frame) fixed frame of the map
odom_frame: odom             # (frame) odometry frame
base_frame: base_link        # (frame) robot frame
odom_source: topic           # topic (nav_msgs/Odometry on `odom`) | tf (odom_frame -> base_frame looked up at each image stamp)
transform_tolerance: 0.1     # (s) map->odom is stamped image time + this (as amcl), so it stays valid until the next image
publish_tf: true             # (bool) publish map -> odom
node_radius: 0.5             # (m) graph_position names a node when the robot is within this of it
markers_min_period: 0.5      # (s) localization/markers is republished at most this often (when the observed set changes)
odom_wait: 0.3               # (wall s) an image newer than the newest odometry waits at most this long for the odometry at its stamp, then uses the odometry extrapolated (odom_max_extrapolation) or the newest
initial_sigma_xy: 0.02       # (m) 1-sigma of the start pose (and floor of an initialpose's covariance)
initial_sigma_yaw: 0.01      # (rad) same for yaw
global_localization: false   # start with no pose and localize globally (start_node ignored)

# --- input faults (doc/reliability.md) ------------------------------------------------------------
max_lamps: 64                # a vision/lamps message with more entries is dropped whole (counted; the image is used for prediction only)
time_jump_back: 1.0          # (s) a lamps/odom stamp or the ROS clock this much older than the newest: time went backwards (bag looped): buffers and tf cleared, re-initialised at the start pose (or globally)
odom_max_speed: 5.0          # (m/s) an odom step faster than this (and longer than odom_jump_min) is a jump: the odometry continues from its last pose
odom_max_turn_rate: 10.0     # (rad/s) same for rotation
odom_jump_min: 0.2           # (m, rad) odom steps shorter than this (turns smaller) are never jumps
odom_stall: 1.0              # (wall s) no odom this long while images come: a stall, logged and counted (images use the newest odometry, see odom_wait)

# --- prediction: wheel odometry with variance growing linearly with motion (random walk) ---------------
# The defaults are those of random wheel slip of 1 mm per sqrt(m) of each wheel's travel on a
# 0.40 m wheel base (sigma_w = 0.001, the simulated robot of test/regression): along = sigma_w / sqrt(2),
# yaw per metre = sqrt(2) sigma_w / B, yaw per radian turned in place = sigma_w / sqrt(B). Scale them
# to your base (drive 10 m under lamps a few times and compare the odometry with the lamp poses).
# Systematic errors (wheel radius mismatch: drift per metre) are not noise: the filter estimates
# them (below).
odom_sigma_along_per_sqrt_m: 0.0007  # (m/sqrt(m)) position noise along the direction of travel
odom_sigma_cross_per_sqrt_m: 0.0003  # (m/sqrt(m)) position noise across it (side slip; the heading error adds the rest)
odom_sigma_yaw_per_sqrt_m: 0.0035    # (rad/sqrt(m)) heading noise per distance driven
odom_sigma_yaw_per_sqrt_rad: 0.0016  # (rad/sqrt(rad)) heading noise per rotation
odom_sigma_xy_per_sqrt_s: 0.0      # (m/sqrt(s)) creep while standing still (0 = none)
odom_max_extrapolation: 0.05       # (s) an image up to this much newer than the odometry uses it extrapolated at constant velocity
history: 10.0                      # (s) odometry kept to pair late images with the odometry at their stamp

# --- systematic odometry errors, estimated in the state (lamps seen in a row make them observable) ----
estimate_odometry_bias: true       # (bool) false: pose-only filter
bias_yaw_per_m_sigma: 0.03         # (rad/m) prior 1-sigma of the heading drift per metre (wheel radius mismatch)
bias_scale_sigma: 0.02             # (1) prior 1-sigma of the distance scale error (wheel radius)
bias_rot_scale_sigma: 0.03         # (1) prior 1-sigma of the rotation scale error (wheel base)
bias_yaw_per_m_walk: 0.0005         # (rad/m/sqrt(m)) random walk of the drift per metre driven
bias_scale_walk: 0.0005             # (1/sqrt(m)) random walk of the scale error per metre
bias_rot_scale_walk: 0.0005         # (1/sqrt(rad)) random walk of the rotation scale per radian turned

# --- noise that adapts to the innovations (covariance matching, bounded) ----------------------------
# The configured odometry and lamp noise are the floor: the filter never becomes more confident
# than them. When the innovations say the noise is larger (another robot's slip, another lens or
# lamp look), the factors below grow, each bounded, estimated over the last adapt_window updates:
# updates dominated by the prediction inform the process noise factor, those dominated by the
# lamps the measurement noise factor.
adapt_window: 40.0                 # (images) forgetting window of the measurement noise statistics (0 = no adaptation at all)
adapt_lamp_window: 10.0            # (lamps) forgetting window of the process noise statistics, from lamps associated afresh (their innovations test the state's covariance)
adapt_max_process_scale: 16.0      # (1) largest factor on the odometry process noise variance (4x sigma)
adapt_max_noise_scale: 25.0        # (1) largest factor on the lamp measurement variance (5x sigma)
gate_retry_inflation: 36.0        # (1) all usable lamps of an image failed the gate, a whole one among them (a recovered lamp failing alone is no sign of bad odometry): associate once more with the predicted pose covariance times this (6x sigma; 1 = no retry); two candidates passing stays ambiguous

# --- measurement noise (lamp -> base_link through the camera intrinsics and tf extrinsics) --------
# The floors are the detector's measured accuracy (doc/vision.md: ~0.06 px per axis (0.07 px radial), ~0.02 deg axis
# on full lamps); the map and mount terms are small because the simulated map and camera mount are
# exact. On a real robot raise lamp_position_sigma / lamp_yaw_sigma to the accuracy of your lamp
# survey and height_sigma / tilt_sigma to that of the mount calibration.
default_pixel_sigma: 0.5     # (px) lamp-centre 1-sigma when the detector gives no sigma_u/sigma_v
default_theta_sigma: 0.01    # (rad) axis 1-sigma when the detector gives no sigma_theta
min_pixel_sigma: 0.06        # (px) floor on the detector's sigma_u/sigma_v
min_theta_sigma: 0.0003      # (rad) floor on the detector's sigma_theta
bias_pixel_sigma: 0.2         # (px) 1-sigma of the part of the lamp-centre error that persists while a lamp is tracked (vignetting, halo, lens residuals; used with bias_states)
bias_theta_sigma: 0.002       # (rad) the same for the lamp axis
height_sigma: 0.001           # (m) uncertainty of the lamp plane height above the camera
tilt_sigma: 0.0002            # (rad) uncertainty of the camera mounting angles
lamp_position_sigma: 0.0003   # (m) uncertainty of a map lamp's centre
lamp_yaw_sigma: 0.0           # (rad) uncertainty of a map lamp's yaw
recovered_sigma_scale: 2.0   # (1) sigma multiplier for a partial lamp completed from its known shape
partial_sigma_scale: 4.0     # (1) sigma multiplier for a partial lamp not completed (only with use_partial_unrecovered)
reliability_floor: 0.1       # (1) variance is divided by max(reliability, this) (reliability 0 = not given: no scaling)

# --- data association ----------------------------------------------------------------------------
gate_probability: 0.99             # (1) Mahalanobis gate as chi-square quantile (3 dof with axis, 2 without)
reacquire_gate_probability: 0.999  # (1) wider gate while LOST (still only unambiguous matches)
candidate_radius: 3.0              # (m) map lamps within this (+ 3 sigma) of the lamp's predicted place are candidates
shape_tolerance: 0.35              # (1) a full lamp's length and width (px) must match the map lamp's within this fraction ...
shape_tolerance_px: 2.5            # (px) ... plus this (small images): skylights and exit signs are rejected
min_axis_ratio: 1.3                # (1) map lamps with length/width below this give no orientation measurement
track_timeout: 2.0                 # (s) a tracker track's label is forgotten after this long unseen
# An id claims "this detection's centre is that lamp's centre": a partial lamp carries one only
# when the detector completed it and its centre lies this far inside the image (the centre of a
# piece, or a completion extrapolated at the border, can be half a lamp off).
id_border_margin: 0.1              # (1) a partial lamp names its map lamp only when completed with its centre this far (fraction of the image width) inside the image
use_partial_unrecovered: false     # (bool) let partial lamps the detector did not complete correct the pose (paper: no)
min_reliability: 0.2               # (1) lamps less reliable than this (and > 0) are labelled but not used
iterations: 3                      # (count) iterated-EKF iterations (1 = plain EKF)
correlation_window: 10.0           # (tracks) forgetting window of the lamp variance factor learnt from lamp tracks whose innovations are correlated (errors persisting over the images a lamp is seen in; 0 = off)
correlation_max_scale: 400.0       # (1) largest such factor on the lamp measurement variance (20x sigma); with bias_states the factor is on the bias covariance instead
bias_states: 0                     # (count) lamps whose persisting error (bias_pixel_sigma, bias_theta_sigma) is a filter state while tracked (0 = off: every image's error counts as independent). 6 makes the covariance honest on twice as many randomized worlds (doc/localization.md#lamp-bias-states) but underconfident on the regressions, whose lamps have no persisting error and whose odometry noise is below the configured one
bias_length: 0.25                  # (1) correlation length of that error as the lamp moves in the image, fraction of the image width
bias_timeout: 2.0                  # (s) a lamp unseen this long loses its bias state
bias_min_scale: 0.04               # (1) smallest factor the innovations of lamps associated afresh may scale the bias covariance by (0.2x sigma; the largest is correlation_max_scale)
error_budget: false                # (bool) publish the error budget's covariance: the error the filter's gains leave, per noise source (odometry, lamp bias, lamp white noise), each source's size fitted to the lamps' innovations (needs bias_states; doc/localization.md#error-budget)
budget_window: 1000.0              # (lamps) forgetting window of that fit
budget_prior_weight: 1.0           # (lamps) the fit is ridged toward the configured noise sizes by this many lamps' worth
budget_min_scale: 0.01             # (1) smallest fitted factor on a noise source's configured variance
budget_max_scale: 400.0            # (1) largest one
budget_min_lamps: 20.0             # (lamps) evidence before the budget's covariance is published (the filter's until then)
pose_floor_sigma_xy: 0.00015        # (m) the posterior position 1-sigma is kept at least this: the lamp map's own error is the same at every sighting (0 = none)
pose_floor_sigma_yaw: 0.0           # (rad) the same for yaw
reset_reliability: 0.5             # (1) reset mode: reset only with a lamp at least this reliable (0 = not given counts as 1)

# --- health: OK / DEGRADED / LOST (doc/localization.md#health: the state machine) -----------------
# Worsening is immediate, improving needs evidence (recover_images) and dwell (min_dwell); each
# change is published with its reason. A single failed gate changes nothing.
image_margin: 0.08           # (1) a map lamp is "expected in view" when its predicted centre is this fraction inside the image
degraded_distance: 3.0       # (m) driven with lamps expected in view and none matched -> DEGRADED (longer than one dark lamp)
lost_distance: 8.0           # (m) same -> LOST
degraded_gate_failures: 3    # (count, >= 2) consecutive images whose usable lamps all fail the gate -> DEGRADED
lost_gate_failures: 10       # (count) same -> LOST (innovations too large); lamps failing by less than gate_min_offset (or ambiguous) this long -> DEGRADED
gate_min_offset: 0.03        # (m) a usable lamp that failed the gate contradicts the pose only when the pose puts it this far from the nearest map lamp: less is within the error the estimate is held to (the randomized-world bound: max 50 mm at 352x288) and says the covariance is too small, not that the pose is wrong
degraded_sigma: 0.10         # (m) position 1-sigma (largest axis) above this -> DEGRADED
recover_sigma: 0.07          # (m) DEGRADED -> OK needs the position 1-sigma below this (hysteresis)
lost_sigma: 0.60             # (m) above this -> LOST
recover_images: 3            # (count) DEGRADED -> OK needs lamps matched in this many consecutive images
min_dwell: 1.0               # (s) a state is held at least this long before it may improve
lost_inflate_sigma_xy: 0.35  # (m) entering LOST, the position sigma is raised to at least this
lost_inflate_sigma_yaw: 0.10 # (rad) and the yaw sigma to at least this

# --- global localization: pose hypotheses over the whole map (unknown start, kidnap) ---
global_on_lost: true            # entering LOST starts a global localization
global_gate_probability: 0.999  # chi-square quantile for a hypothesis to explain a lamp
global_process_inflation: 4.0   # factor on the odometry noise variance for the hypotheses
global_miss_penalty: 0.5        # (log likelihood) per image and expected lamp not seen
global_clutter_penalty: 3.0     # (log likelihood) per image and lamp a hypothesis cannot explain
global_prune_margin: 25.0       # (log likelihood) hypotheses this far below the best are dropped
global_commit_margin: 12.0      # (log likelihood) lead over the runner-up needed to commit
global_commit_min_lamps: 2      # distinct map lamps the winner must have matched
global_max_hypotheses: 5000     # at most this many hypotheses
global_miss_margin: 0.15        # fraction of the image a lamp must be inside to count as missed
global_reseed_images: 5         # images no hypothesis explains before seeding again
