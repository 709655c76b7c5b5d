#!/bin/bash
# The core libraries are ROS-free (STYLE.md rule 1): no ROS, message or tf header may be included
# from src/<core area>/ or include/ceiling_lamp_nav/<core area>/. (Debian installs the ROS headers
# in /usr/include, so the compiler alone cannot refuse them.) Prints every offending line.
root="${1:-$(dirname "$0")/../..}"
areas="geometry config capture vision calibration map control localization navigation sim eval"
dirs=()
for a in $areas; do
  for d in "$root/src/$a" "$root/include/ceiling_lamp_nav/$a"; do
    [ -d "$d" ] && dirs+=("$d")
  done
done
[ ${#dirs[@]} -gt 0 ] || { echo "core_without_ros: no core directory found under $root"; exit 1; }
pattern='#[[:space:]]*include[[:space:]]*[<"](ros/|rosbag/|nodelet/|pluginlib/|tf2_ros/|tf2/|image_transport/|cv_bridge/|camera_info_manager/|diagnostic_updater/|dynamic_reconfigure/|xmlrpcpp/|actionlib/|message_filters/|(std|sensor|geometry|nav|visualization|diagnostic|tf2|rosgraph|actionlib)_msgs/|ceiling_lamp_nav/ros/|ceiling_lamp_nav/bag/|ceiling_lamp_nav/[A-Z])'
hits=$(grep -rnE "$pattern" "${dirs[@]}" --include='*.h' --include='*.hpp' --include='*.cpp')
if [ -n "$hits" ]; then
  echo "core_without_ros: ROS headers in the core libraries (move the code to src/ros/ or src/bag/):"
  echo "$hits"
  exit 1
fi
echo "core_without_ros: ${#dirs[@]} core directories, no ROS header"
