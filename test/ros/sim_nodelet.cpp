// rostest for the SimNodelet (see sim_nodelet.test). Waits are bounded; nothing passes or fails
// on wall-clock timing: rates are checked on the header stamps.

#include "ceiling_lamp_nav/SetResolution.h"

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <functional>
#include <mutex>
#include <vector>

namespace
{
struct Recorder
{
  std::mutex m;
  std::vector<sensor_msgs::ImageConstPtr> images;
  std::vector<sensor_msgs::CameraInfoConstPtr> infos;
  std::vector<sensor_msgs::JointStateConstPtr> joints;
  std::vector<geometry_msgs::PoseStampedConstPtr> truth;
  void clear()
  {
    std::lock_guard<std::mutex> l(m);
    images.clear();
    infos.clear();
  }
};

bool waitFor(const std::function<bool()>& done, double timeout)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    if (done())
      return true;
    ros::WallDuration(0.02).sleep();
  }
  return done();
}

const sensor_msgs::CameraInfoConstPtr* infoFor(Recorder& r, const ros::Time& stamp)
{
  for (const auto& i : r.infos)
    if (i->header.stamp == stamp)
      return &i;
  return nullptr;
}

void checkFrames(Recorder& r, int width, int height, double fps, const std::string& encoding, double fx)
{
  std::lock_guard<std::mutex> l(r.m);
  ASSERT_GE(r.images.size(), 4u);
  // The image and camera_info subscriptions connect (and the recorder is cleared) independently
  // of each other: the first images may come before the first camera_info recorded. Every image
  // from the first recorded camera_info's stamp on must have its own.
  ASSERT_FALSE(r.infos.empty()) << "no camera_info";
  ros::Time first_info = r.infos.front()->header.stamp;
  for (const auto& i : r.infos)
    first_info = std::min(first_info, i->header.stamp);
  size_t with_info = 0;
  for (size_t i = 0; i < r.images.size(); ++i)
  {
    const sensor_msgs::Image& im = *r.images[i];
    EXPECT_EQ(im.width, static_cast<uint32_t>(width));
    EXPECT_EQ(im.height, static_cast<uint32_t>(height));
    EXPECT_EQ(im.encoding, encoding);
    EXPECT_EQ(im.step, static_cast<uint32_t>(width * 2));
    EXPECT_EQ(im.data.size(), static_cast<size_t>(im.step) * im.height);
    EXPECT_EQ(im.header.frame_id, "camera_optical_frame");
    if (i > 0)
    {
      EXPECT_NEAR((im.header.stamp - r.images[i - 1]->header.stamp).toSec(), 1.0 / fps, 2e-3);
    }
    const sensor_msgs::CameraInfoConstPtr* info = infoFor(r, im.header.stamp);
    if (i + 1 < r.images.size() && im.header.stamp >= first_info)  // the last one's info may still be on its way
    {
      ASSERT_NE(info, nullptr) << "no camera_info with the stamp of image " << i;
      ++with_info;
      EXPECT_EQ((*info)->width, im.width);
      EXPECT_EQ((*info)->height, im.height);
      EXPECT_EQ((*info)->distortion_model, "plumb_bob");
      EXPECT_NEAR((*info)->K[0], fx, 1e-6);
      EXPECT_NEAR((*info)->P[0], fx, 1e-6);
    }
  }
  EXPECT_GE(with_info + 2, r.images.size()) << "images before the first camera_info: more than the first";
}
}  // namespace

TEST(SimNodelet, FramesSetResolutionJointStatesAndGroundTruth)
{
  ros::NodeHandle nh, pnh("~");
  double low_fps = 6.0, high_fps = 3.0;
  std::string encoding;
  pnh.param("low_fps", low_fps, low_fps);
  pnh.param("high_fps", high_fps, high_fps);
  pnh.param("encoding", encoding, std::string("mono8"));

  Recorder r;
  ros::Subscriber si = nh.subscribe<sensor_msgs::Image>("camera/image_raw", 50, [&r](const sensor_msgs::ImageConstPtr& m) {
    std::lock_guard<std::mutex> l(r.m);
    r.images.push_back(m);
  });
  ros::Subscriber sc = nh.subscribe<sensor_msgs::CameraInfo>(
      "camera/camera_info", 50, [&r](const sensor_msgs::CameraInfoConstPtr& m) {
        std::lock_guard<std::mutex> l(r.m);
        r.infos.push_back(m);
      });
  ros::Subscriber sj = nh.subscribe<sensor_msgs::JointState>("joint_states", 500, [&r](const sensor_msgs::JointStateConstPtr& m) {
    std::lock_guard<std::mutex> l(r.m);
    r.joints.push_back(m);
  });
  ros::Subscriber sg = nh.subscribe<geometry_msgs::PoseStamped>(
      "ground_truth/pose", 500, [&r](const geometry_msgs::PoseStampedConstPtr& m) {
        std::lock_guard<std::mutex> l(r.m);
        r.truth.push_back(m);
      });
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // Low resolution (the scenario's initial mode): 176x144, f scaled by 1/2.
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> l(r.m); return r.images.size() >= 7; }, 30.0))
      << "fewer than 7 frames on camera/image_raw within 30 s";
  checkFrames(r, 176, 144, low_fps, encoding, 156.0);

  ros::ServiceClient client = nh.serviceClient<ceiling_lamp_nav::SetResolution>("camera/set_resolution");
  ASSERT_TRUE(client.waitForExistence(ros::Duration(10.0)));
  ceiling_lamp_nav::SetResolution bad;
  bad.request.mode = "ultra";
  ASSERT_TRUE(client.call(bad));
  EXPECT_FALSE(bad.response.success);
  EXPECT_NE(bad.response.message.find("ultra"), std::string::npos);
  EXPECT_EQ(bad.response.width, 176u);

  ceiling_lamp_nav::SetResolution srv;
  srv.request.mode = "high";
  ASSERT_TRUE(client.call(srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.width, 352u);
  EXPECT_EQ(srv.response.height, 288u);
  EXPECT_DOUBLE_EQ(srv.response.frame_rate, high_fps);
  // Frames of the old mode may still be queued: drop what arrived so far and take new ones.
  ros::WallDuration(0.5).sleep();
  r.clear();
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> l(r.m); return r.images.size() >= 5; }, 30.0))
      << "fewer than 5 high-resolution frames within 30 s";
  checkFrames(r, 352, 288, high_fps, encoding, 312.0);

  {
    std::lock_guard<std::mutex> l(r.m);
    ASSERT_GT(r.joints.size(), 50u);
    const sensor_msgs::JointState& j = *r.joints.back();
    ASSERT_EQ(j.name.size(), 2u);
    EXPECT_EQ(j.name[0], "left_wheel_joint");
    EXPECT_EQ(j.name[1], "right_wheel_joint");
    ASSERT_EQ(j.position.size(), 2u);
    EXPECT_GT(j.position[0], r.joints.front()->position[0]) << "wheels did not turn on the scripted path";
    for (size_t i = 1; i < r.joints.size(); ++i)
      EXPECT_NEAR((r.joints[i]->header.stamp - r.joints[i - 1]->header.stamp).toSec(), 0.02, 1e-3);
    ASSERT_GT(r.truth.size(), 50u);
    EXPECT_EQ(r.truth.back()->header.frame_id, "map");
    EXPECT_GT(r.truth.back()->pose.position.x, r.truth.front()->pose.position.x + 0.5);
  }
  std::string err;
  EXPECT_TRUE(buffer.canTransform("base_link", "camera_optical_frame", ros::Time(0), ros::Duration(5.0), &err)) << err;
  if (buffer.canTransform("base_link", "camera_optical_frame", ros::Time(0)))
  {
    const auto t = buffer.lookupTransform("base_link", "camera_optical_frame", ros::Time(0));
    EXPECT_NEAR(t.transform.translation.z, 0.40, 1e-9);
  }
  EXPECT_TRUE(buffer.canTransform("map", "ground_truth", ros::Time(0), ros::Duration(5.0), &err)) << err;
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_nodelet_test");
  return RUN_ALL_TESTS();
}
