#!/bin/bash
# The main job: installs what is missing, builds, and runs the paper's mission in simulation,
# headless (launch/demo.launch: the whole stack, navigator and base controller included, drives
# the simulated robot from home to the goal on the faculty map), printing the lamps passed with
# their ids, the resolution switches and the behaviour changes, then one line
#   reached <goal>: position error X mm, yaw error Y deg, lamps passed N, mislabelled M, time T s
# (X, Y against the simulator's ground truth). Exits 0 on arrival within the bounds (10 mm, 1 deg,
# no mislabelled lamp), non-zero otherwise or when it did not build.
# Usage: scripts/demo.sh [demo.launch arguments, e.g. goal:=robotics_lab rate:=2 cruise_speed:=0.8]
# Runs its own ROS master on a random port (never 11311); the full log is in build/demo.log.
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
scripts/install_deps.sh || exit 1
scripts/build.sh mission_runner || { echo "demo: build failed"; exit 1; }
cln_source_devel

port_in_use() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
PORT=$(cln_random_port)
while [ "$PORT" -eq 11311 ] || port_in_use "$PORT"; do PORT=$(cln_random_port); done
export ROS_MASTER_URI="http://localhost:$PORT"
STATUS_FILE=$(mktemp /tmp/cln_demo_status.XXXXXX)
LOG="$CLN_BUILD/demo.log"
echo "demo: ROS master on port $PORT, log $LOG"
# roslaunch -p starts the master on that port; mission_runner (required) ends the launch when the
# goal ends; the outer timeout only guards against a hang.
timeout --signal=INT --kill-after=30 "${CLN_DEMO_TIMEOUT:-900}" \
  roslaunch -p "$PORT" ceiling_lamp_nav demo.launch rviz:=false status_file:="$STATUS_FILE" "$@" 2>&1 | tee "$LOG"
launch_rc=${PIPESTATUS[0]}
status=$(head -n 1 "$STATUS_FILE" 2>/dev/null)
summary=$(sed -n 2p "$STATUS_FILE" 2>/dev/null)
rm -f "$STATUS_FILE"
if [ -z "$status" ]; then
  echo "demo: FAILED: mission_runner wrote no result (roslaunch exit status $launch_rc); see $LOG"
  exit 1
fi
echo "$summary"
exit "$status"
