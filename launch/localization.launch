<!-- Localization nodelet (lamp-based, publishes tf map -> odom) in a nodelet manager, normally
     the vision nodelet's.
     Own manager:              roslaunch ceiling_lamp_nav localization.launch map:=ABS_PATH [start_node:=home] [global_localization:=false]
     Join an existing manager: ... manager:=cln_manager start_manager:=false
     In: vision/lamps, odom (or tf), camera/camera_info, tf base_link -> camera, initialpose.
     Out: lamps, localization/pose, localization/graph_position, localization/status,
          localization/markers (latched), tf map -> odom, /diagnostics.
     Parameters in config/localization.yaml. -->
<launch>
  <arg name="manager" default="localization_manager" doc="nodelet manager to load into"/>
  <arg name="start_manager" default="true" doc="start the manager here (false: it runs already)"/>
  <arg name="nodelet_name" default="localization" doc="name of the nodelet (its private namespace)"/>
  <arg name="map" default="$(find ceiling_lamp_nav)/maps/faculty.yaml" doc="map file (absolute path)"/>
  <arg name="start_node" default="home" doc="graph node (with a yaw) whose pose the robot starts at"/>
  <arg name="global_localization" default="false" doc="true: no start pose at all; the robot localizes globally from the ceiling (start_node is then ignored)"/>
  <arg name="mode" default="filter" doc="filter (EKF) or reset (the paper's odometry reset)"/>
  <arg name="odom_source" default="topic" doc="topic (odom) or tf (odom -> base_link)"/>
  <arg name="config" default="$(find ceiling_lamp_nav)/config/localization.yaml" doc="parameter file"/>
  <arg name="output" default="screen"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="$(arg output)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg nodelet_name)" output="$(arg output)"
        args="load ceiling_lamp_nav/LocalizationNodelet $(arg manager)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="map_file" value="$(arg map)"/>
    <param name="start_node" value="$(arg start_node)"/>
    <param name="global_localization" value="$(arg global_localization)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="odom_source" value="$(arg odom_source)"/>
  </node>
</launch>
