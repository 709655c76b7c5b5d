// The simulator's ~wait_for_subscribers (test/ros/sim_wait.test): while a listed topic has no
// subscriber nothing is published and time stands still; once both have one, the run starts at
// the scenario's first instant, so the robot's first wheel angles are those of its start pose.
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Empty.h>

#include <atomic>
#include <functional>
#include <mutex>

namespace ceiling_lamp_nav
{
namespace
{

using ClockCb = boost::function<void(const rosgraph_msgs::Clock::ConstPtr&)>;
using TruthCb = boost::function<void(const geometry_msgs::PoseStamped::ConstPtr&)>;
using JointCb = boost::function<void(const sensor_msgs::JointState::ConstPtr&)>;
using EmptyCb = boost::function<void(const std_msgs::Empty::ConstPtr&)>;

struct Counts
{
  std::atomic<int> clocks{ 0 }, joints{ 0 }, truths{ 0 };
  std::mutex m;
  double first_clock = -1.0, first_truth_x = 0.0, first_truth_y = 0.0;
  double first_truth_t = -1.0;
};

bool waitFor(const std::function<bool()>& done, double seconds)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end && !done())
    ros::WallDuration(0.02).sleep();
  return done();
}

TEST(SimWait, NothingIsPublishedUntilTheListedTopicsHaveSubscribers)
{
  ros::NodeHandle nh;
  Counts c;
  ros::AsyncSpinner spinner(2);
  spinner.start();
  // Only /clock and the ground truth first: joint_states and /stack_ready have no subscriber.
  ros::Subscriber clock_sub = nh.subscribe<rosgraph_msgs::Clock>("/clock", 10, ClockCb([&](const rosgraph_msgs::Clock::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(c.m);
    if (c.clocks++ == 0)
      c.first_clock = m->clock.toSec();
  }));
  ros::Subscriber truth_sub = nh.subscribe<geometry_msgs::PoseStamped>(
      "ground_truth/pose", 10, TruthCb([&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(c.m);
        if (c.truths++ == 0)
        {
          c.first_truth_t = m->header.stamp.toSec();
          c.first_truth_x = m->pose.position.x;
          c.first_truth_y = m->pose.position.y;
        }
      }));
  ASSERT_TRUE(waitFor([&] { return clock_sub.getNumPublishers() > 0; }, 20.0)) << "the simulator never advertised /clock";
  ros::WallDuration(2.0).sleep();
  EXPECT_EQ(c.clocks.load(), 0) << "/clock published while joint_states and /stack_ready had no subscriber";
  EXPECT_EQ(c.truths.load(), 0) << "ground truth published before the start";

  // One of the two: still waiting.
  ros::Subscriber joint_sub = nh.subscribe<sensor_msgs::JointState>(
      "joint_states", 10, JointCb([&](const sensor_msgs::JointState::ConstPtr&) { ++c.joints; }));
  ros::WallDuration(1.5).sleep();
  EXPECT_EQ(c.clocks.load(), 0) << "/clock published while /stack_ready had no subscriber";

  // Both: the run starts at the scenario's start, with the robot still at its start pose.
  ros::Subscriber ready_sub = nh.subscribe<std_msgs::Empty>("/stack_ready", 1, EmptyCb([](const std_msgs::Empty::ConstPtr&) {}));
  ASSERT_TRUE(waitFor([&] { return c.clocks.load() > 10 && c.joints.load() > 0 && c.truths.load() > 0; }, 10.0))
      << "the simulation did not start once both topics had subscribers (clocks " << c.clocks.load() << ", joint_states "
      << c.joints.load() << ")";
  std::lock_guard<std::mutex> lock(c.m);
  EXPECT_LT(c.first_truth_t - c.first_clock, 0.05) << "the first ground truth is not from the run's start";
  // l_corridor_fast_low starts at (1.5, 0), at standstill.
  EXPECT_NEAR(c.first_truth_x, 1.5, 1e-3);
  EXPECT_NEAR(c.first_truth_y, 0.0, 1e-3);
}

}  // namespace
}  // namespace ceiling_lamp_nav

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_wait");
  return RUN_ALL_TESTS();
}
