#include "ceiling_lamp_nav/bag/scenario_recorder.h"

#include <rosbag/bag.h>
#include <geometry_msgs/PoseStamped.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ceiling_lamp_nav
{

RecordResult recordScenario(const Scenario& scenario, const std::string& bag_path, const RecordOptions& options)
{
  const auto wall0 = std::chrono::steady_clock::now();
  Scenario sc = scenario;
  if (options.duration > 0.0)
    sc.duration = options.duration;
  Simulator sim(sc);
  sim.setScripted(true);

  WheelOdometry odom(scenarioOdometryParams(sc, options.odometry));
  const SimNames& n = options.names;

  rosbag::Bag bag;
  try
  {
    bag.open(bag_path, rosbag::bagmode::Write);
  }
  catch (const rosbag::BagException& e)
  {
    throw std::runtime_error("cannot write bag '" + bag_path + "': " + e.what());
  }

  const ros::Time t0(sim.startTime());
  {
    tf2_msgs::TFMessage st;
    st.transforms.push_back(isometryToTransform(sim.camera().baseTCamera(), t0, n.base_frame, n.camera_frame));
    bag.write("/tf_static", t0, st);
  }

  RecordResult result;
  sensor_msgs::JointState js;
  nav_msgs::Odometry od;
  geometry_msgs::PoseStamped gt;
  gt.header.frame_id = n.map_frame;
  while (true)
  {
    const Simulator::NextEvents next = sim.nextEvents();
    if (next.t > sim.endTime() + 1e-9)
      break;
    sim.advanceTo(next.t);
    if (next.encoder)
    {
      const EncoderSample s = sim.sampleEncoders();
      const ros::Time stamp(s.t);
      encoderToMsg(s, stamp, n, js);
      bag.write("/joint_states", stamp, js);
      odom.update(s.t, s.left, s.right);
      odometryToMsg(odom, stamp, n, od);
      bag.write("/odom", stamp, od);
      tf2_msgs::TFMessage tfm;
      geometry_msgs::TransformStamped ts;
      ts.header = od.header;
      ts.child_frame_id = n.base_frame;
      ts.transform.translation.x = od.pose.pose.position.x;
      ts.transform.translation.y = od.pose.pose.position.y;
      ts.transform.translation.z = od.pose.pose.position.z;
      ts.transform.rotation = od.pose.pose.orientation;
      tfm.transforms.push_back(ts);
      bag.write("/tf", stamp, tfm);
      gt.header.stamp = stamp;
      gt.header.seq = js.header.seq;
      poseToMsg(s.truth, gt.pose);
      bag.write("/ground_truth/pose", stamp, gt);
      ++result.encoder_samples;
    }
    if (next.frame)
    {
      sensor_msgs::ImagePtr img = newImageMsg(sim.camera(), n.camera_frame);
      const FrameInfo f = sim.captureFrame(img->data.data(), img->step);
      if (f.dropped)
        continue;  // lost on the camera link: neither the image nor its truth is recorded
      img->header.stamp = ros::Time(f.capture_time);
      img->header.seq = static_cast<uint32_t>(f.seq);
      const ros::Time pub(f.publish_time);
      bag.write("/camera/image_raw", pub, img);
      bag.write("/camera/camera_info", pub, cameraInfoMsg(sim.camera().model(f.mode), img->header));
      LampArray lamps;
      frameTruthToMsg(f, img->header, lamps);
      bag.write("/ground_truth/lamps", pub, lamps);
      ++result.frames;
    }
  }
  bag.close();
  result.sim_seconds = sim.time() - sim.startTime();
  result.distance = sim.base().distance();
  result.path_done = sim.pathDone();
  result.final_truth = sim.base().pose();
  result.final_odometry = odom.pose();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace ceiling_lamp_nav
