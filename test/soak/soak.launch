<!-- The soak run (scripts/soak.sh): the robot's whole stack (robot.launch without the webcam) in one
     manager, fed by the simulator driving a long scripted path under /clock as fast as asked, and
     the monitor (scripts/soak_monitor.py) sampling the manager's memory and CPU, the pose's lag
     behind the clock and its error against the ground truth. -->
<launch>
  <arg name="scenario" doc="the generated scenario (scripts/soak.sh writes it)"/>
  <arg name="rate" default="4.0" doc="sim seconds per wall second"/>
  <arg name="out" doc="folder for samples.csv, the plots and summary.txt"/>
  <arg name="sim_seconds" default="3600" doc="simulated time the monitor waits for before it ends the run"/>
  <arg name="period" default="10" doc="wall seconds between samples"/>
  <arg name="manager" default="soak_manager"/>
  <param name="use_sim_time" value="true"/>
  <include file="$(find ceiling_lamp_nav)/launch/robot.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="capture" value="false"/>
    <arg name="map" value="$(find ceiling_lamp_nav)/maps/faculty.yaml"/>
    <arg name="start_node" value="home"/>
    <arg name="output" value="log"/>
  </include>
  <include file="$(find ceiling_lamp_nav)/launch/sim.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="scripted" value="true"/>
    <arg name="publish_clock" value="true"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="wait_for" value="joint_states camera/image_raw /odom /vision/lamps"/>
  </include>
  <node pkg="ceiling_lamp_nav" type="soak_monitor.py" name="soak_monitor" output="screen" required="true"
        args="--manager $(arg manager) --out $(arg out) --sim-seconds $(arg sim_seconds) --period $(arg period)"/>
</launch>
