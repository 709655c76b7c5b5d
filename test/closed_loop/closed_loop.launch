<!-- The closed loop of the tests: robot.launch capture:=false (vision, localization, odometry,
     navigator, base controller in one manager) against the SimNodelet driven by cmd_vel, under
     /clock faster than real time. Included by the closed_loop_*.test files. -->
<launch>
  <arg name="scenario" default="$(find ceiling_lamp_nav)/test/closed_loop/faculty_mission.yaml"/>
  <arg name="map" default="$(find ceiling_lamp_nav)/maps/faculty.yaml"/>
  <arg name="start_node" default="home"/>
  <arg name="rate" default="2.0"/>
  <arg name="cruise_speed" default=""/>
  <param name="use_sim_time" value="true"/>
  <include file="$(find ceiling_lamp_nav)/launch/robot.launch">
    <arg name="manager" value="robot_manager"/>
    <arg name="capture" value="false"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="start_node" value="$(arg start_node)"/>
    <arg name="cruise_speed" value="$(arg cruise_speed)"/>
    <arg name="output" value="log"/>
  </include>
  <include file="$(find ceiling_lamp_nav)/launch/sim.launch">
    <arg name="manager" value="robot_manager"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="scripted" value="false"/>
    <arg name="publish_clock" value="true"/>
    <arg name="rate" value="$(arg rate)"/>
  </include>
</launch>
