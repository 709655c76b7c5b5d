// rostest (no master actually needed) for recordScenario: determinism and bag contents.

#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/bag/scenario_recorder.h"

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include <fstream>
#include <iterator>
#include <map>
#include <unistd.h>

using namespace ceiling_lamp_nav;

namespace
{
std::string g_scenario, g_root;

std::string readAll(const std::string& p)
{
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string tmpBag(const std::string& tag)
{
  return "/tmp/sim_recorder_" + std::to_string(::getpid()) + "_" + tag + ".bag";
}
}  // namespace

TEST(SimRecorder, SameSeedSameBytesOtherSeedOtherBytes)
{
  RecordOptions opt;
  opt.duration = 3.0;
  const std::string a = tmpBag("a"), b = tmpBag("b"), c = tmpBag("c");
  const RecordResult ra = recordScenario(loadScenario(g_scenario, { g_root }), a, opt);
  recordScenario(loadScenario(g_scenario, { g_root }), b, opt);
  recordScenario(loadScenario(g_scenario, { g_root }, 12345), c, opt);
  const std::string da = readAll(a), db = readAll(b), dc = readAll(c);
  EXPECT_GT(ra.frames, 10u);
  ASSERT_GT(da.size(), 100000u);
  EXPECT_TRUE(da == db) << "two recordings with the same seed differ";
  EXPECT_FALSE(da == dc) << "another seed gave the same bag";
  std::printf("[sim_recorder] %zu frames in %.2f s wall: %.1f frames/s\n", ra.frames, ra.wall_seconds,
              ra.frames / ra.wall_seconds);
  for (const std::string& p : { a, b, c })
    ::unlink(p.c_str());
}

TEST(SimRecorder, BagHoldsTheContractTopicsWithConsistentStamps)
{
  const Scenario sc = loadScenario(g_scenario, { g_root });
  RecordOptions opt;
  opt.duration = 4.0;
  const std::string p = tmpBag("contents");
  const RecordResult res = recordScenario(sc, p, opt);
  rosbag::Bag bag(p, rosbag::bagmode::Read);
  std::map<std::string, size_t> count;
  std::map<uint64_t, sensor_msgs::ImageConstPtr> images;
  std::map<uint64_t, sensor_msgs::CameraInfoConstPtr> infos;
  std::map<uint64_t, ceiling_lamp_nav::LampArrayConstPtr> truths;
  double last_js = -1.0;
  size_t lamps_seen = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag))
  {
    ++count[m.getTopic()];
    if (auto im = m.instantiate<sensor_msgs::Image>())
    {
      images[im->header.stamp.toNSec()] = im;
      const double delay = (m.getTime() - im->header.stamp).toSec();
      EXPECT_GE(delay, sc.camera.delay_min - 1e-6);
      EXPECT_LE(delay, sc.camera.delay_max + 1e-3);
      EXPECT_EQ(im->encoding, "yuv422");
    }
    else if (auto ci = m.instantiate<sensor_msgs::CameraInfo>())
    {
      infos[ci->header.stamp.toNSec()] = ci;
    }
    else if (auto la = m.instantiate<ceiling_lamp_nav::LampArray>())
    {
      truths[la->header.stamp.toNSec()] = la;
      lamps_seen += la->lamps.size();
      for (const auto& l : la->lamps)
        EXPECT_FALSE(l.id.empty());
    }
    else if (auto js = m.instantiate<sensor_msgs::JointState>())
    {
      EXPECT_EQ(m.getTime(), js->header.stamp);
      if (last_js > 0)
      {
        EXPECT_NEAR(js->header.stamp.toSec() - last_js, 1.0 / sc.encoder_rate, 1e-6);
      }
      last_js = js->header.stamp.toSec();
    }
    else if (auto tf = m.instantiate<tf2_msgs::TFMessage>())
    {
      ASSERT_EQ(tf->transforms.size(), 1u);
      if (m.getTopic() == "/tf_static")
      {
        EXPECT_EQ(tf->transforms[0].header.frame_id, "base_link");
        EXPECT_EQ(tf->transforms[0].child_frame_id, "camera_optical_frame");
      }
      else
      {
        EXPECT_EQ(tf->transforms[0].header.frame_id, "odom");
        EXPECT_EQ(tf->transforms[0].child_frame_id, "base_link");
      }
    }
  }
  for (const char* t : { "/camera/image_raw", "/camera/camera_info", "/joint_states", "/odom", "/tf", "/tf_static",
                         "/ground_truth/pose", "/ground_truth/lamps" })
    EXPECT_GT(count[t], 0u) << t;
  EXPECT_EQ(count["/camera/image_raw"], res.frames);
  EXPECT_EQ(count["/tf_static"], 1u);
  EXPECT_EQ(count["/odom"], count["/joint_states"]);
  EXPECT_EQ(count["/ground_truth/pose"], count["/joint_states"]);
  EXPECT_GT(lamps_seen, 0u);
  for (const auto& kv : images)
  {
    ASSERT_TRUE(infos.count(kv.first)) << "no camera_info for image at " << kv.second->header.stamp;
    EXPECT_EQ(infos[kv.first]->width, kv.second->width);
    ASSERT_TRUE(truths.count(kv.first));
    EXPECT_EQ(truths[kv.first]->header.frame_id, kv.second->header.frame_id);
  }
  bag.close();
  ::unlink(p.c_str());
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_recorder_test");
  ros::NodeHandle pnh("~");
  pnh.param("scenario", g_scenario, std::string());
  pnh.param("package_root", g_root, std::string());
  return RUN_ALL_TESTS();
}
