<!-- The simulator alone: roslaunch ceiling_lamp_nav sim.launch [scenario:=ABS_PATH] [scripted:=true]
     [publish_clock:=false] [rate:=1] [manager:=NAME] [wait_for:="TOPIC ..."]. With manager:= naming an existing nodelet
     manager the SimNodelet is loaded into it (zero-copy images for the vision nodelet); otherwise
     a manager named sim_manager is started here. Topics in the current namespace:
     camera/image_raw, camera/camera_info, camera/set_resolution, joint_states, cmd_vel,
     ground_truth/pose, ground_truth/lamps, tf map->ground_truth, /tf_static mount. -->
<launch>
  <arg name="scenario" default="$(find ceiling_lamp_nav)/test/regression/faculty_corridor.yaml"/>
  <arg name="scripted" default="true"/>
  <arg name="publish_clock" default="false"/>
  <arg name="rate" default="1.0"/>
  <arg name="seed" default="-1"/>
  <arg name="manager" default=""/>
  <!-- topics that need a subscriber before the simulation starts (config/sim.yaml) -->
  <arg name="wait_for" default=""/>
  <arg name="start_manager" value="$(eval manager == '')"/>
  <arg name="manager_name" value="$(eval 'sim_manager' if manager == '' else manager)"/>

  <param if="$(arg publish_clock)" name="/use_sim_time" value="true"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="sim_manager" args="manager" output="screen"/>
  <node pkg="nodelet" type="nodelet" name="sim" args="load ceiling_lamp_nav/SimNodelet $(arg manager_name)"
        output="screen">
    <rosparam command="load" file="$(find ceiling_lamp_nav)/config/sim.yaml"/>
    <param name="scenario" value="$(arg scenario)"/>
    <param name="package_root" value="$(find ceiling_lamp_nav)"/>
    <param name="scripted" value="$(arg scripted)"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="wait_for_subscribers" value="$(arg wait_for)"/>
  </node>
</launch>
