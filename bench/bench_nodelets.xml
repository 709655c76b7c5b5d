<library path="lib/libceiling_lamp_nav_bench_nodelets">
  <class name="ceiling_lamp_nav/LatencyProbe" type="ceiling_lamp_nav::LatencyProbeNodelet" base_class_type="nodelet::Nodelet">
    <description>Benchmark only (test/bench/latency.test): plays a rendered drive as camera/image_raw + camera_info and odom at the camera's rate, measures the latency from each image's publication to its localization/pose and the manager's CPU; result on ~result.</description>
  </class>
</library>
