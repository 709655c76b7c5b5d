#!/bin/bash
# The main job: installs what is missing, builds, and runs the simulated mission headless
# (launch/demo.launch: the simulator drives the scripted faculty tour while the stack localizes),
# printing the lamps seen and identified, the corrections and the pose error against ground truth,
# then a final summary line. Exits 0 when the stack did its job, non-zero when it clearly failed
# (no frame, no lamp, no pose, pose error over demo_monitor's ~max_pose_error) or did not build.
# Usage: scripts/demo.sh [demo.launch arguments, e.g. rate:=2 localization:=false]
# Runs its own ROS master on a random port (never 11311); the full log is in build/demo.log.
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
scripts/install_deps.sh || exit 1
scripts/build.sh demo_monitor || { echo "demo: build failed"; exit 1; }
cln_source_devel

port_in_use() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
PORT=$(cln_random_port)
while [ "$PORT" -eq 11311 ] || port_in_use "$PORT"; do PORT=$(cln_random_port); done
export ROS_MASTER_URI="http://localhost:$PORT"
STATUS_FILE=$(mktemp /tmp/cln_demo_status.XXXXXX)
LOG="$CLN_BUILD/demo.log"
echo "demo: ROS master on port $PORT, log $LOG"
# roslaunch -p starts the master on that port; demo_monitor (required) ends the launch when the
# tour is over; the outer timeout only guards against a hang.
timeout --signal=INT --kill-after=30 "${CLN_DEMO_TIMEOUT:-900}" \
  roslaunch -p "$PORT" ceiling_lamp_nav demo.launch rviz:=false status_file:="$STATUS_FILE" "$@" 2>&1 | tee "$LOG"
launch_rc=${PIPESTATUS[0]}
status=$(head -n 1 "$STATUS_FILE" 2>/dev/null)
summary=$(sed -n 2p "$STATUS_FILE" 2>/dev/null)
rm -f "$STATUS_FILE"
if [ -z "$status" ]; then
  echo "demo: FAILED: the monitor wrote no result (roslaunch exit status $launch_rc); see $LOG"
  exit 1
fi
echo "$summary"
exit "$status"
