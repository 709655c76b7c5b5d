# Parameters of the wheel-odometry nodelet (ceiling_lamp_nav/OdometryNodelet), private namespace.
# Defaults shown; units in brackets. Loaded by launch/odometry.launch.

# --- topics and frames ---
left_joint: left_wheel_joint     # name of the left wheel in joint_states (position in rad)
right_joint: right_wheel_joint   # name of the right wheel in joint_states (position in rad)
odom_frame: odom                 # frame_id of odom and parent of the published tf
base_frame: base_link            # child_frame_id of odom and child of the published tf
publish_tf: true                 # publish tf odom -> base_link (false when another node owns it, e.g. an EKF)

# --- kinematics ---
# wheel_radius: 0.05             # [m] sets both radii at once when given; the two below override it
wheel_radius_left: 0.05          # [m] calibrated radius of the left wheel
wheel_radius_right: 0.05         # [m] calibrated radius of the right wheel
wheel_base: 0.40                 # [m] distance between the wheel contact points

# --- encoder faults ---
encoder_wrap: 0.0                # [rad] the reading wraps modulo this (e.g. 6.283185 for an absolute encoder); 0 = never wraps
max_wheel_speed: 60.0            # [rad/s] (3 m/s on 5 cm wheels; keep above the fastest wheel speed) a step between readings larger than max_wheel_speed*dt is a jump: not integrated, taken as the new reference, counted
stale_timeout: 0.5               # [s] no usable joint_states for longer than this: odometry reported stale (log + /diagnostics)
backwards_reset: 1.0             # [s] a stamp older than the last one by more than this (bag restart, clock reset) resets the encoder reference; smaller steps back are ignored as out of order
min_rate: 0.0                    # [Hz] /diagnostics warns below this integration rate; 0 = not checked

# --- covariance (random walk per metre / radian, independent of the encoder rate) ---
k_distance: 0.01                 # [m/sqrt(m)] x,y variance grows by k_distance^2 * |ds| (isotropic: slip along and across the track)
k_rotation: 0.02                 # [rad/sqrt(rad)] yaw variance grows by k_rotation^2 * |dyaw|
k_rot_per_m: 0.02                # [rad/sqrt(m)] yaw variance grows by k_rot_per_m^2 * |ds| (wheel-radius mismatch, uneven floor)
unobserved_variance: 1.0e6       # [m^2, rad^2] variance put on z, roll, pitch (pose) and their rates (twist): not observed by a planar odometry

# diagnostic_period: 1.0         # [s] diagnostic_updater's own parameter: /diagnostics publication period
