# Sourced by the scripts: the environment every build, test and demo runs in.
# ROS tools need Debian's python3 (the PATH's python3 may be a pyenv one without the ROS modules).
CLN_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
: "${CLN_BUILD:=$CLN_ROOT/build}"
export PATH=/usr/bin:$PATH
export ROS_HOME="${ROS_HOME:-$CLN_BUILD/ros_home}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$ROS_HOME/log}"
mkdir -p "$ROS_LOG_DIR"
cln_source_devel() {
  # shellcheck disable=SC1091
  set +u
  source "$CLN_BUILD/devel/setup.bash"
  set -u
  export ROS_PACKAGE_PATH="$CLN_ROOT:${ROS_PACKAGE_PATH:-}"
}
cln_random_port() { echo $(( 20000 + RANDOM % 20000 )); }
