#!/bin/bash
# Every robot.launch argument of the contract takes effect: roslaunch silently ignores an
# undeclared top-level argument, so each one is declared and must reach its node.
# Checked on what roslaunch would start (--dump-params, --args, --nodes), without a master.
# Usage: robot_launch_args.sh [DEVEL_SPACE] (sourced first when given).
set -uo pipefail
export PATH=/usr/bin:$PATH
if [ -n "${1:-}" ]; then
  set +u
  source "$1/setup.bash"
  set -u
fi
fail=0
check() {  # what, haystack, needle
  if grep -qF -- "$3" <<<"$2"; then echo "ok: $1"; else echo "FAIL: $1: '$3' not in:"; echo "$2" | head -20; fail=1; fi
}
params=$(roslaunch --dump-params ceiling_lamp_nav robot.launch capture:=false wheel_radius:=0.061 wheel_base:=0.42 \
  map:=/tmp/some_map.yaml start_node:=lab_door cruise_speed:=0.3 2>&1)
check "wheel_radius sets both odometry radii" "$params" "/odometry/wheel_radius_left: 0.061"
check "wheel_radius sets both odometry radii" "$params" "/odometry/wheel_radius_right: 0.061"
check "wheel_base" "$params" "/odometry/wheel_base: 0.42"
check "map reaches the localization" "$params" "/localization/map_file: /tmp/some_map.yaml"
check "map reaches the navigator" "$params" "/navigator/map_file: /tmp/some_map.yaml"
check "map reaches the base controller" "$params" "/base_controller/map_file: /tmp/some_map.yaml"
check "start_node" "$params" "/localization/start_node: lab_door"
check "cruise_speed" "$params" "/navigator/cruise_speed: 0.3"
global=$(roslaunch --dump-params ceiling_lamp_nav robot.launch capture:=false global_localization:=true 2>&1)
check "global_localization reaches the localization" "$global" "/localization/global_localization: true"
for launch in replay.launch stack.launch; do
  g=$(roslaunch --dump-params ceiling_lamp_nav $launch bag:=/tmp/x.bag map:=/tmp/some_map.yaml global_localization:=true 2>&1)
  check "$launch global_localization" "$g" "/localization/global_localization: true"
done
defaults=$(roslaunch --dump-params ceiling_lamp_nav robot.launch capture:=false 2>&1)
check "without wheel_radius the config's radius" "$defaults" "/odometry/wheel_radius_left: 0.05"
check "without global_localization a start pose" "$defaults" "/localization/global_localization: false"
mount=$(roslaunch --args camera_mount_tf ceiling_lamp_nav robot.launch camera_frame:=cam_opt cam_x:=0.2 cam_y:=-0.05 \
  cam_z:=0.5 cam_roll:=0.01 cam_pitch:=0.02 cam_yaw:=0.03 2>&1)
check "camera_frame and cam_* reach the mount transform" "$mount" "0.2 -0.05 0.5 0.03 0.02 0.01 base_link cam_opt"
nodes=$(roslaunch --nodes ceiling_lamp_nav robot.launch capture:=false 2>&1)
for n in /vision /localization /odometry /navigator /base_controller /robot_manager /camera_mount_tf; do
  check "capture:=false starts $n" "$nodes" "$n"
done
if grep -q "^/capture$" <<<"$nodes"; then echo "FAIL: capture:=false still starts /capture"; fail=1; else echo "ok: capture:=false starts no capture"; fi
with=$(roslaunch --nodes ceiling_lamp_nav robot.launch 2>&1)
check "capture:=true (default) starts the capture" "$with" "/capture"
frame=$(roslaunch --dump-params ceiling_lamp_nav robot.launch camera_frame:=cam_opt 2>&1)
check "camera_frame sets the capture's frame_id" "$frame" "cam_opt"
exit $fail
