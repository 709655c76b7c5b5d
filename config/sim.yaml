# Parameters of the SimNodelet (ceiling_lamp_nav/SimNodelet, src/ros/sim_ros.cpp), loaded into its
# private namespace by launch/sim.launch. The world, the robot, its odometry errors and the camera
# (modes, rate, encoding, delay, lens, exposure, mount) come from the scenario file (schema at the
# top of test/regression/faculty_corridor.yaml); these parameters choose it and run it.

# Scenario file (absolute, or relative to the working directory). Required; sim.launch sets it
# from its scenario:= argument. Without it the nodelet logs an error and publishes nothing.
scenario: ""
# Folder searched first for the scenario's relative paths (map: maps/..., camera.lens); default
# "" = only the scenario's folder and its parents. sim.launch sets $(find ceiling_lamp_nav).
package_root: ""
# Random seed; -1 = the scenario's own `seed`.
seed: -1
# true: the base follows the scenario's scripted path (waypoints, turns, pauses); false: it obeys
# cmd_vel (geometry_msgs/Twist, linear.x in m/s, angular.z in rad/s).
scripted: false
# (s of sim time) a cmd_vel older than this stops the base (cmd_vel mode only).
cmd_vel_timeout: 0.5
# Sim seconds per wall second (1 = real time; 4 = four times faster, as far as rendering allows).
rate: 1.0
# true: publish /clock with the simulated time and stamp everything with it (launch files then set
# /use_sim_time); false: stamps are ros::Time::now() at start plus the simulated time elapsed.
publish_clock: false
# Topics (space-separated, relative to the sim's namespace) that must have a subscriber before the
# simulation starts: time, /clock and the scripted path wait for them, so that a robot does not
# drive off its start pose while the stack is still loading (a slow or busy computer). The sim's
# own topics (joint_states, camera/image_raw) need a connected subscriber, others one registered
# at the master. Default "" = start at once. sim.launch sets it from wait_for:=.
wait_for_subscribers: ""
# (wall s) after this long without them the simulation starts anyway, with a warning naming them.
wait_timeout: 30.0
# (wall s) period of the simulation timer; events (encoder samples, frames) between ticks are
# still simulated at their exact times.
tick_period: 0.01
# Frame and joint names (REP-105 names by default).
map_frame: map                       # parent of ground_truth/pose and of the ground-truth tf
base_frame: base_link                # parent of the camera mount on /tf_static
camera_frame: camera_optical_frame   # frame_id of camera/image_raw and camera_info
ground_truth_frame: ground_truth     # child of map -> ground_truth (for rviz)
left_wheel_joint: left_wheel_joint   # joint_states names
right_wheel_joint: right_wheel_joint
