// readRunFromBags on small bags written here: conversions, topic-name normalisation, optional
// topics, and the errors for a missing topic or a wrong type. Then the scorer on what was read.
#include "ceiling_lamp_nav/bag/bag_trajectories.h"

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <unistd.h>

using namespace ceiling_lamp_nav;

namespace
{
std::string tempBag(const std::string& tag)
{
  return "/tmp/cln_bag_trajectories_" + std::to_string(::getpid()) + "_" + tag + ".bag";
}

geometry_msgs::Quaternion yawQuat(double yaw)
{
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

// Truth at 50 Hz along x (0.5 m/s, yaw 0.2), estimates at 5 Hz 1 cm to the left, lamps.
void writeBags(const std::string& truth_path, const std::string& est_path, bool with_truth_lamps)
{
  rosbag::Bag truth(truth_path, rosbag::bagmode::Write);
  for (int i = 0; i <= 100; ++i)
  {
    geometry_msgs::PoseStamped p;
    p.header.stamp = ros::Time(10.0 + 0.02 * i);
    p.header.frame_id = "map";
    p.pose.position.x = 0.01 * i;
    p.pose.orientation = yawQuat(0.2);
    truth.write("/ground_truth/pose", p.header.stamp, p);
  }
  if (with_truth_lamps)
  {
    ceiling_lamp_nav::LampArray la;
    la.header.stamp = ros::Time(10.2);
    la.lamps.resize(1);
    la.lamps[0].id = "L01";
    la.lamps[0].u = 100.0;
    la.lamps[0].v = 50.0;
    truth.write("ground_truth/lamps", la.header.stamp, la);  // without the leading '/'
  }
  truth.close();

  rosbag::Bag est(est_path, rosbag::bagmode::Write);
  for (int i = 1; i < 10; ++i)
  {
    geometry_msgs::PoseWithCovarianceStamped p;
    p.header.stamp = ros::Time(10.0 + 0.2 * i + 0.001);
    p.header.frame_id = "map";
    p.pose.pose.position.x = 0.5 * (p.header.stamp.toSec() - 10.0);
    p.pose.pose.position.y = 0.01;
    p.pose.pose.orientation = yawQuat(0.2);
    p.pose.covariance[0] = 1e-4;
    p.pose.covariance[7] = 1e-4;
    p.pose.covariance[35] = 1e-3;
    p.pose.covariance[1] = p.pose.covariance[6] = 2e-5;
    est.write("/localization/pose", p.header.stamp, p);
  }
  ceiling_lamp_nav::LampArray la;
  la.header.stamp = ros::Time(10.2);
  la.lamps.resize(1);
  la.lamps[0].id = "L01";
  la.lamps[0].u = 101.0;
  la.lamps[0].v = 50.0;
  est.write("/lamps", la.header.stamp, la);
  est.close();
}
}  // namespace

TEST(BagTrajectories, ReadsAndScores)
{
  const std::string truth = tempBag("truth"), est = tempBag("est");
  writeBags(truth, est, true);
  RunData data;
  const BagReadInfo info = readRunFromBags(truth, est, BagTopics{}, data);
  EXPECT_TRUE(info.has_truth_lamps);
  EXPECT_TRUE(info.has_lamps);
  ASSERT_EQ(data.truth.size(), 101u);
  ASSERT_EQ(data.estimate.size(), 9u);
  ASSERT_EQ(data.lamps.size(), 1u);
  ASSERT_EQ(data.truth_lamps.size(), 1u);
  EXPECT_NEAR(data.truth[0].yaw, 0.2, 1e-12);
  EXPECT_TRUE(data.estimate[0].has_covariance);
  EXPECT_DOUBLE_EQ(data.estimate[0].covariance(0, 1), 2e-5);
  EXPECT_DOUBLE_EQ(data.estimate[0].covariance(2, 2), 1e-3);
  EXPECT_EQ(data.lamps[0].lamps[0].id, "L01");

  const RunScore score = scoreRun(data);
  EXPECT_EQ(score.trajectory.n_matched, 9u);
  EXPECT_NEAR(score.trajectory.position.rmse, 0.01, 1e-9);
  EXPECT_EQ(score.lamps.right, 1u);
  EXPECT_NEAR(score.lamps.pixel_error_mean, 1.0, 1e-12);
  std::remove(truth.c_str());
  std::remove(est.c_str());
}

TEST(BagTrajectories, LampTruthIsOptional)
{
  const std::string truth = tempBag("t2"), est = tempBag("e2");
  writeBags(truth, est, false);
  RunData data;
  const BagReadInfo info = readRunFromBags(truth, est, BagTopics{}, data);
  EXPECT_FALSE(info.has_truth_lamps);
  EXPECT_TRUE(data.truth_lamps.empty());
  EXPECT_FALSE(scoreRun(data).lamps.has_truth);
  std::remove(truth.c_str());
  std::remove(est.c_str());
}

TEST(BagTrajectories, ErrorsNameBagTopicAndType)
{
  const std::string truth = tempBag("t3"), est = tempBag("e3");
  writeBags(truth, est, false);
  RunData data;
  // The truth bag has no localization/pose.
  try
  {
    readRunFromBags(truth, truth, BagTopics{}, data);
    FAIL() << "no error for a missing topic";
  }
  catch (const std::runtime_error& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find(truth), std::string::npos) << what;
    EXPECT_NE(what.find("localization/pose"), std::string::npos) << what;
    EXPECT_NE(what.find("geometry_msgs/PoseWithCovarianceStamped"), std::string::npos) << what;
    EXPECT_NE(what.find("/ground_truth/pose (geometry_msgs/PoseStamped)"), std::string::npos) << what;
  }
  // A topic with the wrong type.
  BagTopics wrong;
  wrong.truth_pose = "localization/pose";
  try
  {
    readRunFromBags(est, est, wrong, data);
    FAIL() << "no error for a wrong type";
  }
  catch (const std::runtime_error& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("has type geometry_msgs/PoseWithCovarianceStamped, expected geometry_msgs/PoseStamped"),
              std::string::npos)
        << what;
  }
  EXPECT_THROW(readRunFromBags("/nonexistent/x.bag", est, BagTopics{}, data), std::runtime_error);
  std::remove(truth.c_str());
  std::remove(est.c_str());
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::Time::init();
  return RUN_ALL_TESTS();
}
