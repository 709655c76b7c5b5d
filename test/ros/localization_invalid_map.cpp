// The localization nodelet loaded with an invalid map (the .test's map arg) must refuse to start:
// it is loaded in the manager (~manager's list service names ~nodelet), yet for ~observe_time wall
// seconds nobody subscribes to the inputs this test advertises (vision/lamps, odom,
// camera/camera_info, initialpose) and nobody advertises localization/pose or status.
// Waits are bounded; the manager's list proves the nodelet's onInit ran, so a stack that never
// started cannot pass.
#include "ceiling_lamp_nav/LampArray.h"

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/NodeletList.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>

#include <algorithm>
#include <string>
#include <vector>

namespace
{
TEST(LocalizationInvalidMap, RefusesToStart)
{
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const std::string manager = pnh.param<std::string>("manager", "/locnode_invalid_manager");
  const std::string nodelet = pnh.param<std::string>("nodelet", "/localization");
  const double observe_time = pnh.param("observe_time", 3.0);

  ros::Publisher lamps_pub = nh.advertise<ceiling_lamp_nav::LampArray>("vision/lamps", 1);
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("odom", 1);
  ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>("camera/camera_info", 1);
  ros::Publisher initial_pub = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 1);

  // 1. The nodelet is loaded (its onInit has run: load returns only after it).
  const std::string list_service = manager + "/list";
  ASSERT_TRUE(ros::service::waitForService(list_service, ros::Duration(30.0))) << list_service << " never came up";
  bool loaded = false;
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(30.0);
  std::vector<std::string> names;
  while (!loaded && ros::ok() && ros::WallTime::now() < until)
  {
    nodelet::NodeletList list;
    if (ros::service::call(list_service, list))
    {
      names = list.response.nodelets;
      loaded = std::find(names.begin(), names.end(), nodelet) != names.end();
    }
    if (!loaded)
      ros::WallDuration(0.1).sleep();
  }
  ASSERT_TRUE(loaded) << nodelet << " is not loaded in " << manager << " (" << names.size() << " nodelets)";

  // 2. It subscribes to nothing and advertises nothing, for a while.
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(observe_time);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    ASSERT_EQ(lamps_pub.getNumSubscribers(), 0u) << "someone subscribes to vision/lamps despite the invalid map";
    ASSERT_EQ(odom_pub.getNumSubscribers(), 0u) << "someone subscribes to odom despite the invalid map";
    ASSERT_EQ(info_pub.getNumSubscribers(), 0u) << "someone subscribes to camera/camera_info despite the invalid map";
    ASSERT_EQ(initial_pub.getNumSubscribers(), 0u) << "someone subscribes to initialpose despite the invalid map";
    ros::WallDuration(0.1).sleep();
  }
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const auto& t : topics)
  {
    EXPECT_NE(t.name, nh.resolveName("localization/pose")) << "localization/pose is advertised";
    EXPECT_NE(t.name, nh.resolveName("localization/status")) << "localization/status is advertised";
    EXPECT_NE(t.name, nh.resolveName("lamps")) << "lamps is advertised";
  }
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "localization_invalid_map_test");
  return RUN_ALL_TESTS();
}
