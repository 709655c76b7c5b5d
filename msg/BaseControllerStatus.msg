# Base controller -> navigator and anyone (topic base_controller/status), at the control rate.
uint8 HOLDING=0     # no goal or arrived: zero command
uint8 TRACKING=1    # following the path
uint8 APPROACHING=2 # fine approach to the goal pose
uint8 STOPPING=3    # stopping or stopped for `reason` (the goal stays active)
std_msgs/Header header
uint8 state
string reason                   # StopReason name: emergency_stop, odometry_stale, localization_lost, ...
string message                  # human-readable detail
float64 linear                  # command sent (m/s)
float64 angular                 # command sent (rad/s)
float64 distance_to_go          # (m) along the reference path, or to the goal while approaching
bool at_goal                    # within the tolerances of the goal and stopped
float64 speed_factor            # 1, the DEGRADED factor, or 0
