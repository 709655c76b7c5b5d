<library path="lib/libceiling_lamp_nav_nodelets">
  <class name="ceiling_lamp_nav/VisionNodelet" type="ceiling_lamp_nav::VisionNodelet" base_class_type="nodelet::Nodelet">
    <description>Lamp detection: camera/image_raw + camera/camera_info to vision/lamps (undistorted pixels), debug image on demand, diagnostics.</description>
  </class>
  <class name="ceiling_lamp_nav/CaptureNodelet" type="ceiling_lamp_nav::CaptureNodelet" base_class_type="nodelet::Nodelet">
    <description>V4L2 webcam capture (YUYV/UYVY/GREY, mmap, own thread): camera/image_raw (mono8 luminance or yuv422_yuy2) + camera/camera_info per resolution, camera/set_resolution (low/high), brightness min, contrast max, exposure from the measured background, reconnect, diagnostics.</description>
  </class>
  <class name="ceiling_lamp_nav/ImageSequenceNodelet" type="ceiling_lamp_nav::ImageSequenceNodelet" base_class_type="nodelet::Nodelet">
    <description>Publishes a sequence of image files (or synthetic ceiling frames) as a camera: camera/image_raw + camera/camera_info, zero copy.</description>
  </class>
  <class name="ceiling_lamp_nav/SimNodelet" type="ceiling_lamp_nav::SimNodelet" base_class_type="nodelet::Nodelet">
    <description>Simulator: unicycle base (cmd_vel or a scripted path), wheel encoders on joint_states, ceiling camera (camera/image_raw + camera_info, camera/set_resolution), ground truth; real time or faster under /clock.</description>
  </class>
  <class name="ceiling_lamp_nav/OdometryNodelet" type="ceiling_lamp_nav::OdometryNodelet" base_class_type="nodelet::Nodelet">
    <description>Wheel odometry: joint_states (wheel angles) to odom (nav_msgs/Odometry with covariance) and tf odom -> base_link; encoder wrap, jumps and stale data reported on /diagnostics.</description>
  </class>
  <class name="ceiling_lamp_nav/LocalizationNodelet" type="ceiling_lamp_nav::LocalizationNodelet" base_class_type="nodelet::Nodelet">
    <description>Lamp-based localization: vision/lamps + odom (or tf) + camera tf to tf map -> odom, localization/pose, graph_position, status, lamps with ids, markers, diagnostics.</description>
  </class>
  <class name="ceiling_lamp_nav/NavigatorNodelet" type="ceiling_lamp_nav::NavigatorNodelet" base_class_type="nodelet::Nodelet">
    <description>Navigation on the topological map: the navigate action (and navigate/goal_node, move_base_simple/goal), shortest path, hop-by-hop reference to the next lamp recomputed after every lamp correction, speed limit so every lamp is seen, low/high resolution stages, navigate/path and lamps ahead for rviz.</description>
  </class>
  <class name="ceiling_lamp_nav/BaseControllerNodelet" type="ceiling_lamp_nav::BaseControllerNodelet" base_class_type="nodelet::Nodelet">
    <description>Unicycle base controller: navigate/reference to cmd_vel at a fixed rate (Kanayama trajectory tracking, Aicardi posture stabilisation), limits applied last, stops on stale inputs, LOST or emergency_stop, reported on base_controller/status and /diagnostics.</description>
  </class>
  <class name="ceiling_lamp_nav/CalibrationNodelet" type="ceiling_lamp_nav::CalibrationNodelet" base_class_type="nodelet::Nodelet">
    <description>Live grid calibration (calibrate.launch): camera/image_raw (any accepted encoding) to the grid's nodes, throttled on a worker thread; calibration/nodes (markers), calibration/image (nodes and error vectors), calibration/status (running residuals); calibrate/save (std_srvs/Trigger) writes the error map E and the plumb_bob YAML per resolution; diagnostics.</description>
  </class>
</library>
