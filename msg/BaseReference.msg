# Navigator -> base controller (topic navigate/reference): what to follow now. Re-sent at the
# navigator's rate while a goal is active; a controller that hears nothing for
# ~reference_timeout stops the base.
uint8 HOLD=0       # no goal: stand still (zero cmd_vel while holding)
uint8 TRACK=1      # follow `path` (trajectory tracking)
uint8 APPROACH=2   # posture stabilisation to `goal` (the fine approach)
std_msgs/Header header          # frame: the map frame; stamp: when computed
uint8 mode
geometry_msgs/Pose2D[] path     # reference poses in travel order (m, rad)
float64[] speed                 # allowed speed at each pose (m/s), same length as path
geometry_msgs/Pose2D goal       # the goal pose
float64 speed_limit             # (m/s) overall limit now (lamp visibility, behaviour)
float64 position_tolerance      # (m) arrived within this ...
float64 yaw_tolerance           # (rad) ... and this
