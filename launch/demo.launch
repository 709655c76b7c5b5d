<!-- The demo: the simulator drives a scripted tour of the shipped faculty map (the paper's run:
     along the corridor counting lamps, right after the 5th into the lab) while the stack
     localizes on its output, all in one nodelet manager under /clock from the simulator.
       roslaunch ceiling_lamp_nav demo.launch [rviz:=false] [rate:=1] [localization:=true]
     demo_monitor prints the lamps seen and identified, the pose error against the simulator's
     ground truth and a final summary line, and ends the demo when the tour is over (exit_when_done). -->
<launch>
  <arg name="rviz" default="false" doc="open rviz with rviz/ceiling_lamp_nav.rviz"/>
  <arg name="scenario" default="$(find ceiling_lamp_nav)/test/regression/faculty_corridor.yaml" doc="scripted tour (scenario YAML)"/>
  <arg name="map" default="$(find ceiling_lamp_nav)/maps/faculty.yaml" doc="the map the stack localizes on (the scenario's)"/>
  <arg name="start_node" default="home" doc="graph node the tour starts at"/>
  <arg name="rate" default="1.0" doc="sim seconds per wall second (>= 1: at or faster than real time)"/>
  <arg name="localization" default="true" doc="run the localization nodelet"/>
  <arg name="exit_when_done" default="true" doc="end the launch when the tour is over"/>
  <arg name="status_file" default="" doc="demo_monitor writes its exit status and summary here"/>
  <arg name="manager" default="demo_manager"/>

  <param name="use_sim_time" value="true"/>

  <include file="$(find ceiling_lamp_nav)/launch/stack.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="start_node" value="$(arg start_node)"/>
    <arg name="localization" value="$(arg localization)"/>
    <arg name="required" value="true"/>
  </include>

  <include file="$(find ceiling_lamp_nav)/launch/sim.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="scripted" value="true"/>
    <arg name="publish_clock" value="true"/>
    <arg name="rate" value="$(arg rate)"/>
  </include>

  <include file="$(find ceiling_lamp_nav)/launch/odometry.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
  </include>

  <node pkg="ceiling_lamp_nav" type="demo_monitor" name="demo_monitor" output="screen" required="$(arg exit_when_done)">
    <rosparam command="load" file="$(find ceiling_lamp_nav)/config/demo.yaml"/>
    <param name="status_file" value="$(arg status_file)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find ceiling_lamp_nav)/rviz/ceiling_lamp_nav.rviz"/>
</launch>
