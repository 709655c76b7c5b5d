<!-- Vision nodelet (lamp detection) in a nodelet manager.
     Own manager:              roslaunch ceiling_lamp_nav vision.launch
     Join an existing manager: roslaunch ceiling_lamp_nav vision.launch manager:=robot_manager start_manager:=false
     Topics: $(arg camera)/image_raw + $(arg camera)/camera_info in, $(arg lamps) and
     $(arg debug_image) out; parameters in config/vision.yaml. -->
<launch>
  <arg name="manager" default="vision_manager" doc="nodelet manager to load into"/>
  <arg name="start_manager" default="true" doc="start the manager here (false: it runs already)"/>
  <arg name="nodelet_name" default="vision" doc="name of the vision nodelet (its private namespace)"/>
  <arg name="camera" default="camera" doc="camera namespace: subscribes CAMERA/image_raw and CAMERA/camera_info"/>
  <arg name="lamps" default="vision/lamps" doc="output LampArray topic"/>
  <arg name="debug_image" default="vision/debug_image" doc="rectified frame with the detections drawn (published only while subscribed)"/>
  <arg name="config" default="$(find ceiling_lamp_nav)/config/vision.yaml" doc="parameter file"/>
  <arg name="map_file" default="" doc="map giving lamp size and ceiling height for partial-lamp recovery (empty: parameters)"/>
  <arg name="output" default="screen"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="$(arg output)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg nodelet_name)" output="$(arg output)"
        args="load ceiling_lamp_nav/VisionNodelet $(arg manager)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="map_file" value="$(arg map_file)" if="$(eval map_file != '')"/>
    <remap from="camera/image_raw" to="$(arg camera)/image_raw"/>
    <remap from="camera/camera_info" to="$(arg camera)/camera_info"/>
    <remap from="vision/lamps" to="$(arg lamps)"/>
    <remap from="vision/debug_image" to="$(arg debug_image)"/>
  </node>
</launch>
