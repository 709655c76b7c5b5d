<!-- Live grid calibration (paper, section III-A): the webcam (or image files) into the
     CalibrationNodelet, which finds the grid's nodes, shows them and their error vectors in rviz
     and, on `rosservice call /calibrate/save`, writes the error map E, the plumb_bob
     camera_calibration YAML and ViSP's camera XML of every resolution seen.
       roslaunch ceiling_lamp_nav calibrate.launch spacing:=0.05 distance:=0.60 [rows:=8 cols:=12]
         [device:=/dev/video0] [rviz:=true] [error_map_path:=ABS_PATH] [plumb_bob_path:=ABS_PATH]
         [visp_camera_path:=ABS_PATH]
       roslaunch ceiling_lamp_nav calibrate.launch capture:=false images:='/data/grid/*.png' spacing:=... distance:=...
     The board: rows x cols straight dark lines on a light board, `spacing` m apart, fronto-parallel
     at `distance` m from the camera. capture:=true runs the V4L2 capture nodelet (capture.launch,
     as robot.launch does); switch resolution with camera/set_resolution to calibrate the other
     one (views are kept per resolution). capture:=false with images:= (a directory or a glob)
     publishes those files as the camera instead (ImageSequenceNodelet, looping); with neither,
     camera/image_raw comes from elsewhere. `{size}` in a path becomes WIDTHxHEIGHT; by default
     the files go to $ROS_HOME/ceiling_lamp_nav/. Parameters: config/calibration.yaml. -->
<launch>
  <arg name="manager" default="calibration_manager" doc="nodelet manager everything loads into"/>
  <arg name="start_manager" default="true" doc="start the manager here (false: it runs already)"/>
  <arg name="capture" default="true" doc="run the V4L2 capture (false: images:= or camera/* from elsewhere)"/>
  <arg name="device" default="/dev/video0" doc="V4L2 device node of the webcam"/>
  <arg name="camera_frame" default="camera_optical_frame" doc="frame_id of the images (rviz's fixed frame)"/>
  <arg name="images" default="" doc="with capture:=false: directory or glob of image files published as the camera"/>
  <arg name="rate" default="5" doc="frames per second of the image files"/>
  <arg name="encoding" default="mono8" doc="encoding the image files are published in (mono8, yuv422, yuv422_yuy2, rgb8, bgr8)"/>
  <arg name="rows" default="8" doc="horizontal lines of the grid"/>
  <arg name="cols" default="12" doc="vertical lines of the grid"/>
  <arg name="spacing" doc="line spacing S (m)"/>
  <arg name="distance" doc="camera to board Z (m)"/>
  <arg name="max_images" default="10" doc="good views kept per resolution"/>
  <arg name="detect_rate" default="2" doc="frames per second searched for the grid (the rest are skipped)"/>
  <arg name="error_map_path" default="" doc="where calibrate/save writes E ({size} = WIDTHxHEIGHT; empty: $ROS_HOME/ceiling_lamp_nav/error_map_{size}.yaml)"/>
  <arg name="plumb_bob_path" default="" doc="where it writes the plumb_bob YAML (empty: $ROS_HOME/ceiling_lamp_nav/camera_plumb_bob_{size}.yaml)"/>
  <arg name="visp_camera_path" default="" doc="where it writes ViSP's camera XML (empty: $ROS_HOME/ceiling_lamp_nav/camera_visp_{size}.xml)"/>
  <arg name="rviz" default="false" doc="open rviz with rviz/calibrate.rviz"/>
  <arg name="required" default="false" doc="roslaunch ends when the manager dies"/>
  <arg name="output" default="screen"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="$(arg output)" required="$(arg required)"/>

  <include if="$(arg capture)" file="$(find ceiling_lamp_nav)/launch/capture.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="device" value="$(arg device)"/>
    <arg name="frame_id" value="$(arg camera_frame)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <group unless="$(arg capture)">
    <node if="$(eval images != '')" pkg="nodelet" type="nodelet" name="camera"
          output="$(arg output)" args="load ceiling_lamp_nav/ImageSequenceNodelet $(arg manager)">
      <rosparam command="load" file="$(find ceiling_lamp_nav)/config/image_sequence.yaml"/>
      <param name="pattern" value="$(arg images)"/>
      <param name="encoding" value="$(arg encoding)"/>
      <param name="rate" value="$(arg rate)"/>
      <param name="frame_id" value="$(arg camera_frame)"/>
      <param name="loop" value="true"/>
      <param name="wait_for_subscribers" value="true"/>
    </node>
  </group>

  <node pkg="nodelet" type="nodelet" name="calibration" output="$(arg output)"
        args="load ceiling_lamp_nav/CalibrationNodelet $(arg manager)">
    <rosparam command="load" file="$(find ceiling_lamp_nav)/config/calibration.yaml"/>
    <param name="rows" value="$(arg rows)"/>
    <param name="cols" value="$(arg cols)"/>
    <param name="spacing" value="$(arg spacing)"/>
    <param name="distance" value="$(arg distance)"/>
    <param name="max_images" value="$(arg max_images)"/>
    <param name="detect_rate" value="$(arg detect_rate)"/>
    <param name="error_map_path" value="$(arg error_map_path)"/>
    <param name="plumb_bob_path" value="$(arg plumb_bob_path)"/>
    <param name="visp_camera_path" value="$(arg visp_camera_path)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find ceiling_lamp_nav)/rviz/calibrate.rviz"/>
</launch>
