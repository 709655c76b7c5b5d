<!-- The real robot: V4L2 webcam capture, vision, localization, wheel odometry, the navigator and
     the unicycle base controller in one nodelet manager.
       roslaunch ceiling_lamp_nav robot.launch [map:=ABS_PATH] [start_node:=home] [global_localization:=false] [capture:=true]
         [device:=/dev/video0] [wheel_radius:=M] [wheel_base:=M] [camera_frame:=camera_optical_frame]
         [cam_x:=0.10 cam_y:=0 cam_z:=0.40 cam_roll:=0 cam_pitch:=0 cam_yaw:=1.5708]
         [odometry:=true] [manager:=robot_manager start_manager:=true]
     The camera looks up at the ceiling. The base_link -> camera optical frame transform is static
     (tf2_ros static_transform_publisher on /tf_static): translation in m, rotation as roll, pitch,
     yaw in rad of the optical frame in base_link. The default yaw pi/2 with zero roll and pitch is
     the simulator's zero mount: optical z = base +z (up), optical x = base +y, optical y = base -x
     (the top of the image is the robot's front). Measure and set yours.
     capture:=false starts everything but the capture: camera/* then come from elsewhere (a
     simulator, another machine); camera_frame must equal their images' frame_id.
     Odometry: the robot's base driver publishes the wheel angles on joint_states; with
     odometry:=true the OdometryNodelet turns them into odom + tf odom -> base_link (parameters in
     config/odometry.yaml; wheel_radius:= and wheel_base:= override it). When the base driver
     publishes odom and tf odom -> base_link itself, set odometry:=false.
     Navigation: send a goal node on the navigate action, on navigate/goal_node (std_msgs/String)
     or with rviz's 2D Nav Goal; the base controller publishes cmd_vel (config/navigation.yaml).
     Every argument given on the command line takes effect: roslaunch refuses undeclared ones. -->
<launch>
  <arg name="manager" default="robot_manager" doc="nodelet manager everything loads into"/>
  <arg name="start_manager" default="true" doc="start the manager here (false: it runs already)"/>
  <arg name="capture" default="true" doc="run the V4L2 capture (false: camera/* come from elsewhere)"/>
  <arg name="device" default="/dev/video0" doc="V4L2 device node of the ceiling webcam"/>
  <arg name="map" default="$(find ceiling_lamp_nav)/maps/faculty.yaml" doc="map file (absolute path)"/>
  <arg name="start_node" default="home" doc="graph node whose pose the robot starts at"/>
  <arg name="global_localization" default="false" doc="true: no start pose at all; the robot localizes globally from the ceiling (start_node is then ignored)"/>
  <arg name="odometry" default="true" doc="run the odometry nodelet on the base's joint_states"/>
  <arg name="wheel_radius" default="" doc="wheel radius of both wheels (m); empty: config/odometry.yaml"/>
  <arg name="wheel_base" default="" doc="wheel base (m); empty: config/odometry.yaml"/>
  <arg name="navigation" default="true" doc="run the navigator and the base controller"/>
  <arg name="navigation_config" default="$(find ceiling_lamp_nav)/config/navigation.yaml" doc="navigation parameters"/>
  <arg name="cruise_speed" default="" doc="navigation cruise speed (m/s); empty: the config's"/>
  <arg name="base_frame" default="base_link" doc="robot base frame"/>
  <arg name="camera_frame" default="camera_optical_frame" doc="camera optical frame (frame_id of the images)"/>
  <arg name="cam_x" default="0.10" doc="camera position in base_link (m)"/>
  <arg name="cam_y" default="0.0"/>
  <arg name="cam_z" default="0.40"/>
  <arg name="cam_roll" default="0.0" doc="camera optical frame orientation in base_link (rad)"/>
  <arg name="cam_pitch" default="0.0"/>
  <arg name="cam_yaw" default="1.5708"/>
  <arg name="required" default="false" doc="roslaunch ends when the manager dies"/>
  <arg name="output" default="screen"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="$(arg output)" required="$(arg required)"/>

  <!-- static_transform_publisher takes x y z yaw pitch roll parent child -->
  <node pkg="tf2_ros" type="static_transform_publisher" name="camera_mount_tf"
        args="$(arg cam_x) $(arg cam_y) $(arg cam_z) $(arg cam_yaw) $(arg cam_pitch) $(arg cam_roll) $(arg base_frame) $(arg camera_frame)"/>

  <include if="$(arg capture)" file="$(find ceiling_lamp_nav)/launch/capture.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="device" value="$(arg device)"/>
    <arg name="frame_id" value="$(arg camera_frame)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <!-- vision + localization (stack.launch includes vision.launch and localization.launch) -->
  <include file="$(find ceiling_lamp_nav)/launch/stack.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="start_node" value="$(arg start_node)"/>
    <arg name="global_localization" value="$(arg global_localization)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <include if="$(arg odometry)" file="$(find ceiling_lamp_nav)/launch/odometry.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="wheel_radius" value="$(arg wheel_radius)"/>
    <arg name="wheel_base" value="$(arg wheel_base)"/>
  </include>

  <include if="$(arg navigation)" file="$(find ceiling_lamp_nav)/launch/navigation.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="config" value="$(arg navigation_config)"/>
    <arg name="cruise_speed" value="$(arg cruise_speed)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
