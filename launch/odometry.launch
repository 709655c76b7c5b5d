<!-- Wheel odometry: joint_states -> odom + tf odom -> base_link.
     roslaunch ceiling_lamp_nav odometry.launch [manager:=NAME] [start_manager:=true] [wheel_radius:=M] [wheel_base:=M]
     With manager:= naming an existing nodelet manager (e.g. the robot's), the nodelet loads into it
     and no manager is started (set start_manager:=false). -->
<launch>
  <arg name="manager" default="cln_manager" doc="nodelet manager to load into"/>
  <arg name="start_manager" default="true" doc="start the manager here (false when it runs elsewhere)"/>
  <arg name="config" default="$(find ceiling_lamp_nav)/config/odometry.yaml" doc="parameter file"/>
  <arg name="joint_states" default="joint_states" doc="input topic"/>
  <arg name="odom" default="odom" doc="output topic"/>
  <arg name="wheel_radius" default="" doc="radius of both wheels (m); empty: the config's wheel_radius_left/right"/>
  <arg name="wheel_base" default="" doc="distance between the wheel contact points (m); empty: the config's"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <node pkg="nodelet" type="nodelet" name="odometry" args="load ceiling_lamp_nav/OdometryNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param if="$(eval wheel_radius != '')" name="wheel_radius_left" value="$(arg wheel_radius)"/>
    <param if="$(eval wheel_radius != '')" name="wheel_radius_right" value="$(arg wheel_radius)"/>
    <param if="$(eval wheel_base != '')" name="wheel_base" value="$(arg wheel_base)"/>
    <remap from="joint_states" to="$(arg joint_states)"/>
    <remap from="odom" to="$(arg odom)"/>
  </node>
</launch>
