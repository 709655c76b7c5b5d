<!-- The demo: the whole stack drives the simulator's robot on the shipped faculty map from home to
     the goal (the paper's mission: along the corridor counting lamps, right after the 5th, through
     the lab door), all in one nodelet manager under /clock from the simulator.
       roslaunch ceiling_lamp_nav demo.launch [rviz:=false] [goal:=lab_door] [rate:=1]
         [cruise_speed:=M/S] [scenario:=ABS_PATH]
     The simulator is driven by cmd_vel from the base controller (robot.launch capture:=false);
     mission_runner sends the goal to the navigate action, prints the lamps passed, behaviour
     changes and resolution switches, and ends the demo with
       reached <goal>: position error X mm, yaw error Y deg, lamps passed N, mislabelled M, time T s
     measured against the simulator's ground truth. -->
<launch>
  <arg name="rviz" default="false" doc="open rviz with rviz/ceiling_lamp_nav.rviz"/>
  <arg name="goal" default="lab_door" doc="goal node of the mission"/>
  <arg name="scenario" default="$(find ceiling_lamp_nav)/test/closed_loop/faculty_mission.yaml" doc="the simulated world and robot (scenario YAML, no path: cmd_vel drives)"/>
  <arg name="map" default="$(find ceiling_lamp_nav)/maps/faculty.yaml" doc="the map the stack localizes and plans on (the scenario's)"/>
  <arg name="start_node" default="home" doc="graph node the robot starts at (the scenario's start)"/>
  <arg name="start_pose" default="" doc="[x, y, yaw] instead of start_node (a start node without a yaw); empty: start_node"/>
  <arg name="rate" default="1.0" doc="sim seconds per wall second (>= 1: at or faster than real time)"/>
  <arg name="cruise_speed" default="" doc="navigation cruise speed (m/s); empty: config/navigation.yaml"/>
  <arg name="seed" default="-1" doc="simulator seed (-1: the scenario's)"/>
  <arg name="max_position_error" default="0.01" doc="(m) mission_runner's bound on the final position error"/>
  <arg name="max_yaw_error_deg" default="1.0" doc="(deg) ... and on the final yaw error"/>
  <arg name="status_file" default="" doc="mission_runner writes its exit status and final line here"/>
  <arg name="manager" default="demo_manager"/>

  <param name="use_sim_time" value="true"/>

  <include file="$(find ceiling_lamp_nav)/launch/robot.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="capture" value="false"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="start_node" value="$(arg start_node)"/>
    <arg name="required" value="true"/>
    <arg name="cruise_speed" value="$(arg cruise_speed)"/>
  </include>

  <rosparam if="$(eval start_pose != '')" param="/localization/start_pose" subst_value="true">$(arg start_pose)</rosparam>

  <include file="$(find ceiling_lamp_nav)/launch/sim.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="scripted" value="false"/>
    <arg name="publish_clock" value="true"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <node pkg="ceiling_lamp_nav" type="mission_runner" name="mission_runner" output="screen" required="true">
    <param name="goal" value="$(arg goal)"/>
    <param name="map_file" value="$(arg map)"/>
    <param name="status_file" value="$(arg status_file)"/>
    <param name="max_position_error" value="$(arg max_position_error)"/>
    <param name="max_yaw_error_deg" value="$(arg max_yaw_error_deg)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find ceiling_lamp_nav)/rviz/ceiling_lamp_nav.rviz"/>
</launch>
