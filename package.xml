<?xml version="1.0"?>
<package format="3">
  <name>ceiling_lamp_nav</name>
  <version>0.1.0</version>
  <description>
    Localization and navigation of an indoor mobile robot with an upward-looking webcam, wheel
    encoders and the ceiling lamps of the building as landmarks, on an augmented topological map.
  </description>
  <maintainer email="dev@ceiling-lamp-nav.example">ceiling_lamp_nav developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- ROS packages the code includes and links (CMakeLists.txt: CLN_CATKIN_COMPONENTS) -->
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>std_srvs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>image_transport</depend>
  <depend>camera_info_manager</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>rosbag</depend>
  <depend>topic_tools</depend>
  <depend>rosgraph_msgs</depend>
  <!-- system libraries (public headers include Eigen, yaml-cpp, OpenCV and ViSP) -->
  <depend>visp</depend>
  <depend>libopencv-dev</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>

  <!-- what the launch files start -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rviz</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>benchmark</test_depend>
  <!-- scripts/fuzz.sh: libFuzzer targets (clang-14, libclang-rt-14-dev, libomp-14-dev on Debian 12) -->
  <test_depend>clang</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
    <nodelet plugin="${prefix}/bench/bench_nodelets.xml"/>
  </export>
</package>
