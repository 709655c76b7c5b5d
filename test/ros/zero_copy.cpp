// rostest node for test/ros/zero_copy.test. The publisher nodelet reports, per frame, the address
// of the sensor_msgs/Image object it published and of its pixel buffer; the vision nodelet
// reports the address of the Image object it processed and of the pixels its detector read. In
// one manager the two objects must be the same (roscpp hands the shared pointer over); a
// `publish(*msg)` anywhere on the way, or a copy of the pixels of a packed mono8 frame, makes
// this test fail.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/UInt64MultiArray.h>

#include <functional>
#include <map>
#include <mutex>
#include <string>

namespace
{

constexpr int kFrames = 10;        // matched frames required per pair
constexpr double kTimeout = 60.0;  // (s) bounded wait for them

struct Report
{
  uint64_t object = 0, pixels = 0, in_place = 0;
};

struct Pair
{
  std::mutex mutex;
  std::map<uint64_t, Report> published, processed;  // by stamp (ns)
  ros::Subscriber pub_sub, vis_sub;

  Pair(ros::NodeHandle& nh, const std::string& ns)
  {
    pub_sub = nh.subscribe<std_msgs::UInt64MultiArray>(
        ns + "/camera/published_address", 200,
        [this](const std_msgs::UInt64MultiArrayConstPtr& m) { store(published, *m); });
    vis_sub = nh.subscribe<std_msgs::UInt64MultiArray>(
        ns + "/vision/frame_address", 200,
        [this](const std_msgs::UInt64MultiArrayConstPtr& m) { store(processed, *m); });
  }

  void store(std::map<uint64_t, Report>& into, const std_msgs::UInt64MultiArray& m)
  {
    ASSERT_EQ(m.data.size(), 4u) << "address report must be [stamp ns, object, pixels, in_place]";
    std::lock_guard<std::mutex> l(mutex);
    into[m.data[0]] = Report{ m.data[1], m.data[2], m.data[3] };
  }

  int matched()
  {
    std::lock_guard<std::mutex> l(mutex);
    int n = 0;
    for (const auto& p : processed)
      n += published.count(p.first) ? 1 : 0;
    return n;
  }

  bool waitMatched()
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(kTimeout);
    while (ros::ok() && ros::WallTime::now() < end && matched() < kFrames)
      ros::WallDuration(0.01).sleep();
    return matched() >= kFrames;
  }

  //! Checks every matched frame; `in_place`: whether the detector must read the message's pixels.
  void check(bool in_place)
  {
    std::lock_guard<std::mutex> l(mutex);
    int n = 0;
    for (const auto& [stamp, vis] : processed)
    {
      auto it = published.find(stamp);
      if (it == published.end())
        continue;
      ++n;
      const Report& pub = it->second;
      EXPECT_NE(pub.object, 0u);
      EXPECT_EQ(vis.object, pub.object) << "frame " << stamp << " ns: the vision nodelet got a copy of the image";
      if (in_place)
      {
        EXPECT_EQ(vis.in_place, 1u) << "frame " << stamp << " ns: packed mono8 not read in place";
        EXPECT_EQ(vis.pixels, pub.pixels) << "frame " << stamp << " ns: the detector read a copy of the pixels";
      }
      else
      {
        EXPECT_EQ(vis.in_place, 0u) << "frame " << stamp << " ns";
        EXPECT_NE(vis.pixels, pub.pixels) << "frame " << stamp << " ns: needs conversion but was read raw";
      }
    }
    EXPECT_GE(n, kFrames);
  }
};

ros::NodeHandle* g_nh = nullptr;

}  // namespace

TEST(ZeroCopy, PackedMono8IsTheSameObjectAndReadInPlace)
{
  Pair p(*g_nh, "/packed");
  ASSERT_TRUE(p.waitMatched()) << "fewer than " << kFrames << " frames reported by both nodelets";
  p.check(true);
}

TEST(ZeroCopy, PaddedMono8IsTheSameObjectConvertedOnce)
{
  Pair p(*g_nh, "/padded");
  ASSERT_TRUE(p.waitMatched()) << "fewer than " << kFrames << " frames reported by both nodelets";
  p.check(false);
}

TEST(ZeroCopy, Yuv422IsTheSameObjectConvertedOnce)
{
  Pair p(*g_nh, "/yuv");
  ASSERT_TRUE(p.waitMatched()) << "fewer than " << kFrames << " frames reported by both nodelets";
  p.check(false);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "zero_copy_test");
  ros::NodeHandle nh;
  g_nh = &nh;
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  g_nh = nullptr;
  return rc;
}
