<!-- The real robot: V4L2 webcam capture, vision, localization (and wheel odometry from the base's
     encoders) in one nodelet manager.
       roslaunch ceiling_lamp_nav robot.launch [device:=/dev/video0] [map:=ABS_PATH] [start_node:=home]
         [cam_x:=0.10 cam_y:=0 cam_z:=0.40 cam_roll:=0 cam_pitch:=0 cam_yaw:=1.5708]
         [odometry:=true] [manager:=robot_manager start_manager:=true]
     The camera looks up at the ceiling. The base_link -> camera optical frame transform is static
     (tf2_ros static_transform_publisher on /tf_static): translation in m, rotation as roll, pitch,
     yaw in rad of the optical frame in base_link. The default yaw pi/2 with zero roll and pitch is
     the simulator's zero mount: optical z = base +z (up), optical x = base +y, optical y = base -x
     (the top of the image is the robot's front). Measure and set yours.
     Odometry: the robot's base driver publishes the wheel angles on joint_states; with
     odometry:=true the OdometryNodelet turns them into odom + tf odom -> base_link (parameters in
     config/odometry.yaml). When the base driver publishes odom and tf odom -> base_link itself,
     set odometry:=false.
     NOT YET IN HERE: the navigator (graph planning, camera/set_resolution low/high) and the base
     controller (cmd_vel) do not exist yet in this package; until they do, drive the robot with
     its own teleoperation and switch resolutions by hand:
       rosservice call /camera/set_resolution high -->
<launch>
  <arg name="manager" default="robot_manager" doc="nodelet manager everything loads into"/>
  <arg name="start_manager" default="true" doc="start the manager here (false: it runs already)"/>
  <arg name="device" default="/dev/video0" doc="V4L2 device node of the ceiling webcam"/>
  <arg name="map" default="$(find ceiling_lamp_nav)/maps/faculty.yaml" doc="map file (absolute path)"/>
  <arg name="start_node" default="home" doc="graph node whose pose the robot starts at"/>
  <arg name="odometry" default="true" doc="run the odometry nodelet on the base's joint_states"/>
  <arg name="base_frame" default="base_link" doc="robot base frame"/>
  <arg name="camera_frame" default="camera_optical_frame" doc="camera optical frame (frame_id of the images)"/>
  <arg name="cam_x" default="0.10" doc="camera position in base_link (m)"/>
  <arg name="cam_y" default="0.0"/>
  <arg name="cam_z" default="0.40"/>
  <arg name="cam_roll" default="0.0" doc="camera optical frame orientation in base_link (rad)"/>
  <arg name="cam_pitch" default="0.0"/>
  <arg name="cam_yaw" default="1.5708"/>
  <arg name="output" default="screen"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="$(arg output)" required="true"/>

  <!-- static_transform_publisher takes x y z yaw pitch roll parent child -->
  <node pkg="tf2_ros" type="static_transform_publisher" name="camera_mount_tf"
        args="$(arg cam_x) $(arg cam_y) $(arg cam_z) $(arg cam_yaw) $(arg cam_pitch) $(arg cam_roll) $(arg base_frame) $(arg camera_frame)"/>

  <include file="$(find ceiling_lamp_nav)/launch/capture.launch">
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
    <arg name="output" value="$(arg output)"/>
  </include>

  <include if="$(arg odometry)" file="$(find ceiling_lamp_nav)/launch/odometry.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
  </include>
</launch>
