<!-- Navigation: the navigator and the unicycle base controller, loaded into a nodelet manager.
     Included by robot.launch and demo.launch.
       roslaunch ceiling_lamp_nav navigation.launch manager:=NAME map:=ABS_PATH [config:=...]
     In:  navigate (action), navigate/goal_node, move_base_simple/goal, localization/pose,
          localization/status, lamps, vision/lamps, camera/camera_info, odom, emergency_stop, tf.
     Out: cmd_vel (the base controller only), navigate/path, navigate/markers, navigate/reference,
          base_controller/status, camera/set_resolution calls, /diagnostics.
     Parameters: config/navigation.yaml (both nodelets read the same file). -->
<launch>
  <arg name="manager" default="cln_manager" doc="nodelet manager to load into"/>
  <arg name="start_manager" default="false" doc="start the manager here"/>
  <arg name="map" default="$(find ceiling_lamp_nav)/maps/faculty.yaml" doc="map file (the localization's)"/>
  <arg name="config" default="$(find ceiling_lamp_nav)/config/navigation.yaml" doc="parameter file"/>
  <arg name="cruise_speed" default="" doc="override hop.cruise_speed (m/s); empty: the config's"/>
  <arg name="output" default="screen"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="$(arg output)"/>
  <node pkg="nodelet" type="nodelet" name="navigator" args="load ceiling_lamp_nav/NavigatorNodelet $(arg manager)"
        output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="map_file" value="$(arg map)"/>
    <param if="$(eval cruise_speed != '')" name="cruise_speed" value="$(arg cruise_speed)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="base_controller" args="load ceiling_lamp_nav/BaseControllerNodelet $(arg manager)"
        output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="map_file" value="$(arg map)"/>
  </node>
</launch>
