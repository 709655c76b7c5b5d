<!-- The lamp-based stack: vision and localization nodelets in one nodelet manager. Included by
     replay.launch, demo.launch, the regression tests and robot.launch.
       roslaunch ceiling_lamp_nav stack.launch map:=ABS_PATH [start_node:=home] [global_localization:=false] [localization:=true]
       join a running manager: ... manager:=robot_manager start_manager:=false
     In:  camera/image_raw + camera/camera_info, odom, tf (odom -> base_link -> camera).
     Out: vision/lamps, vision/debug_image (on demand), and with localization lamps,
          localization/pose, localization/graph_position, localization/status,
          localization/markers, tf map -> odom, /diagnostics. -->
<launch>
  <arg name="manager" default="cln_manager" doc="nodelet manager the nodelets load into"/>
  <arg name="start_manager" default="true" doc="start the manager here (false: it runs already)"/>
  <arg name="map" default="$(find ceiling_lamp_nav)/maps/faculty.yaml" doc="map file (absolute path)"/>
  <arg name="start_node" default="home" doc="graph node whose pose the robot starts at"/>
  <arg name="global_localization" default="false" doc="true: no start pose at all; the robot localizes globally from the ceiling (start_node is then ignored)"/>
  <arg name="localization" default="true" doc="also run the localization nodelet"/>
  <arg name="required" default="false" doc="roslaunch ends when the manager dies"/>
  <arg name="output" default="screen"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="$(arg output)" required="$(arg required)"/>

  <include file="$(find ceiling_lamp_nav)/launch/vision.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="map_file" value="$(arg map)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <include if="$(arg localization)" file="$(find ceiling_lamp_nav)/launch/localization.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="start_node" value="$(arg start_node)"/>
    <arg name="global_localization" value="$(arg global_localization)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
