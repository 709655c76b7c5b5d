<!-- The vision pipeline on a sequence of ceiling frames, in one nodelet manager, printing per
     frame what it found.
       roslaunch ceiling_lamp_nav vision_demo.launch                  (synthetic frames, 40 of them)
       roslaunch ceiling_lamp_nav vision_demo.launch frames:=0        (until Ctrl-C)
       roslaunch ceiling_lamp_nav vision_demo.launch pattern:='/data/ceiling/*.png' camera_info_file:=/data/cam.yaml
     Exits by itself (status 0) once `frames` frames have been printed. -->
<launch>
  <arg name="manager" default="vision_demo_manager"/>
  <arg name="frames" default="40" doc="frames to process before exiting (0 = run forever)"/>
  <arg name="rate" default="10" doc="frames per second"/>
  <arg name="pattern" default="" doc="glob of image files (empty: synthetic ceiling frames)"/>
  <arg name="camera_info_file" default="" doc="camera_calibration YAML for the files (empty: distortion-free)"/>
  <arg name="encoding" default="mono8" doc="published encoding: mono8, yuv422, yuv422_yuy2, rgb8, bgr8"/>
  <arg name="lamp_distance" default="2.2" doc="camera to lamp plane (m) for partial-lamp recovery"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true"/>

  <node pkg="nodelet" type="nodelet" name="camera" output="screen"
        args="load ceiling_lamp_nav/ImageSequenceNodelet $(arg manager)">
    <rosparam command="load" file="$(find ceiling_lamp_nav)/config/image_sequence.yaml"/>
    <param name="pattern" value="$(arg pattern)"/>
    <param name="camera_info_file" value="$(arg camera_info_file)"/>
    <param name="encoding" value="$(arg encoding)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="loop" value="true"/>
    <param name="wait_for_subscribers" value="true"/>
  </node>

  <include file="$(find ceiling_lamp_nav)/launch/vision.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
  </include>
  <param name="vision/lamp_distance" value="$(arg lamp_distance)"/>

  <node pkg="ceiling_lamp_nav" type="lamp_printer" name="lamp_printer" output="screen" required="true">
    <param name="max_frames" value="$(arg frames)"/>
  </node>
</launch>
