<!-- Replays a bag through the stack and exits by itself (status 0) once the last image's outputs
     are published.
       roslaunch ceiling_lamp_nav replay.launch bag:=ABS_PATH map:=ABS_PATH [start_node:=home] [global_localization:=false]
                 [rate:=1] [record:=ABS_PATH] [localization:=true]
     Sets use_sim_time; the player (replay_player) publishes /clock and the bag's camera/*, odom,
     joint_states, /tf (without any transform into odom, e.g. a recorded map -> odom) and
     /tf_static, but only once the stack has subscribed, and never an image before the previous
     image's outputs were seen, so no frame is lost to queueing at any rate; a frame the stack
     drops is announced on vision/dropped and answered at once (no sync_timeout wait, so a bag
     with broken frames replays at full speed and still ends by itself). record:= writes the
     stack's outputs and the bag's ground truth (for score_run) to a bag; the recorder is
     subscribed before the first message and closes the bag when the launch ends. -->
<launch>
  <arg name="bag" doc="bag to replay (absolute path)"/>
  <arg name="map" default="$(find ceiling_lamp_nav)/maps/faculty.yaml" doc="map file (absolute path)"/>
  <arg name="start_node" default="home" doc="graph node whose pose the robot starts at"/>
  <arg name="global_localization" default="false" doc="true: no start pose at all; the robot localizes globally from the ceiling (start_node is then ignored)"/>
  <arg name="rate" default="1" doc="playback speed (bag seconds per wall second; 0: as fast as the stack goes)"/>
  <arg name="record" default="" doc="write the stack's outputs (+ ground truth) to this bag (absolute path)"/>
  <arg name="localization" default="true" doc="run the localization nodelet (false: vision only)"/>
  <arg name="manager" default="replay_manager"/>
  <arg name="output" default="screen"/>
  <arg name="start_pose" default="" doc="optional start pose '[x, y, yaw]' (m, m, rad) given to the localization instead of start_node's"/>

  <param name="use_sim_time" value="true"/>
  <rosparam if="$(eval start_pose != '')" param="/localization/start_pose" subst_value="true">$(arg start_pose)</rosparam>

  <include file="$(find ceiling_lamp_nav)/launch/stack.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="start_node" value="$(arg start_node)"/>
    <arg name="global_localization" value="$(arg global_localization)"/>
    <arg name="localization" value="$(arg localization)"/>
    <arg name="required" value="true"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <node if="$(eval record != '')" pkg="rosbag" type="record" name="replay_recorder" output="$(arg output)"
        args="--output-name=$(arg record) --tcpnodelay /vision/lamps /vision/dropped /lamps /localization/pose /localization/graph_position /localization/status /localization/markers /tf /tf_static /odom /ground_truth/pose /ground_truth/lamps /diagnostics"/>

  <node pkg="ceiling_lamp_nav" type="replay_player" name="replay_player" required="true" output="$(arg output)">
    <rosparam command="load" file="$(find ceiling_lamp_nav)/config/replay.yaml"/>
    <param name="bag" value="$(arg bag)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="publish_ground_truth" value="$(eval record != '')"/>
    <param if="$(eval record != '')" name="wait_for_node" value="/replay_recorder"/>
    <rosparam if="$(arg localization)">
      required_topics: [camera/image_raw, camera/camera_info, odom]
      wait_for_subscribers: [camera/image_raw, camera/camera_info, odom]
      sync_topics: [vision/lamps, lamps, localization/pose]
    </rosparam>
    <rosparam unless="$(arg localization)">
      required_topics: [camera/image_raw, camera/camera_info]
      wait_for_subscribers: [camera/image_raw, camera/camera_info]
      sync_topics: [vision/lamps]
    </rosparam>
  </node>
</launch>
