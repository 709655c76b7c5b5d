<!-- V4L2 webcam capture nodelet in a nodelet manager.
     Own manager:              roslaunch ceiling_lamp_nav capture.launch [device:=/dev/video0]
     Join an existing manager: roslaunch ceiling_lamp_nav capture.launch manager:=robot_manager start_manager:=false
     Out: $(arg camera)/image_raw (mono8 luminance, or yuv422_yuy2 with output_mono8:=false),
          $(arg camera)/camera_info, service $(arg camera)/set_resolution (low | high), /diagnostics.
     Parameters in config/capture.yaml; intrinsics in config/camera_low.yaml, config/camera_high.yaml. -->
<launch>
  <arg name="manager" default="capture_manager" doc="nodelet manager to load into"/>
  <arg name="start_manager" default="true" doc="start the manager here (false: it runs already)"/>
  <arg name="nodelet_name" default="capture" doc="name of the capture nodelet (its private namespace)"/>
  <arg name="device" default="/dev/video0" doc="V4L2 device node (ls /dev/video*)"/>
  <arg name="camera" default="camera" doc="camera namespace: publishes CAMERA/image_raw, CAMERA/camera_info, serves CAMERA/set_resolution"/>
  <arg name="frame_id" default="camera_optical_frame" doc="frame_id of the images (camera optical frame in tf)"/>
  <arg name="output_mono8" default="true" doc="publish luminance as mono8 (true) or the device's YUV 4:2:2 (false)"/>
  <arg name="initial_mode" default="low" doc="resolution at start: low or high"/>
  <arg name="config" default="$(find ceiling_lamp_nav)/config/capture.yaml" doc="parameter file"/>
  <arg name="output" default="screen"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="$(arg output)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg nodelet_name)" output="$(arg output)"
        args="load ceiling_lamp_nav/CaptureNodelet $(arg manager)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="device" value="$(arg device)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="output_mono8" value="$(arg output_mono8)"/>
    <param name="initial_mode" value="$(arg initial_mode)"/>
    <remap from="camera/image_raw" to="$(arg camera)/image_raw"/>
    <remap from="camera/camera_info" to="$(arg camera)/camera_info"/>
    <remap from="camera/set_resolution" to="$(arg camera)/set_resolution"/>
  </node>
</launch>
