#!/bin/bash
# The one list of the Debian 12 packages that ceiling_lamp_nav needs to build, test, demo and
# benchmark (rosdep has no online sources on these machines). Installs only what is missing.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake git pkg-config
  # ROS 1 (Debian's own packaging): build system, client library, tools
  catkin python3-catkin-pkg python3-empy ros-base-dev ros-message-generation ros-message-runtime
  python3-roslaunch python3-rostest librostest-dev python3-rosbag python3-rosnode python3-rostopic
  python3-rosservice python3-rosparam python3-rosmsg libroscpp-dev librosbag-dev libtopic-tools-dev
  libnodeletlib-dev libnodelet-dev libnodeletlib-tools pluginlib-dev
  libtf2-dev libtf2-ros-dev libtf2-geometry-msgs-dev python3-tf2-ros tf2-tools
  libactionlib-dev libactionlib-msgs-dev ros-actionlib-msgs python3-actionlib python3-actionlib-msgs
  libstd-srvs-dev ros-std-srvs python3-std-srvs
  libimage-transport-dev libcamera-info-manager-dev
  libdiagnostic-updater-dev libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  ros-std-msgs ros-sensor-msgs ros-geometry-msgs ros-nav-msgs ros-visualization-msgs
  ros-diagnostic-msgs ros-tf2-msgs ros-rosgraph-msgs
  # the commands the README tells users to type: rosrun (rosbash), and the Python message modules
  # that rostopic echo / rosbag need for the topics of the contract
  rosbash python3-std-msgs python3-sensor-msgs python3-geometry-msgs python3-nav-msgs
  python3-visualization-msgs python3-diagnostic-msgs python3-tf2-msgs python3-rosgraph-msgs
  # vision and maths
  libvisp-dev libopencv-dev libeigen3-dev libyaml-cpp-dev
  # tests and benchmarks (python3-venv: scripts/test.sh puts the lizard linter in build/venv)
  libgtest-dev googletest libbenchmark-dev python3-venv
  # sanitizer and fuzzing builds (scripts/test.sh --sanitize, scripts/fuzz.sh): clang with libFuzzer
  # and the sanitizer runtimes, and clang's OpenMP for the vision library
  clang-14 libclang-rt-14-dev libomp-14-dev
  # rviz and screenshots (headless)
  rviz xvfb xauth imagemagick
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} Debian packages present"
  exit 0
fi
echo "install_deps: installing ${#missing[@]} missing packages: ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/ceiling_lamp_nav_apt.log 2>&1 || {
  tail -n 30 /tmp/ceiling_lamp_nav_apt.log
  echo "install_deps: apt-get install failed (log above, full log /tmp/ceiling_lamp_nav_apt.log)" >&2
  exit 1
}
echo "install_deps: done"
