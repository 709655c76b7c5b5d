// The latency benchmark's test node (test/bench/latency.test): waits for the probe's result line,
// prints it, and checks that the probe ran and that (nearly) every image got its pose. The figures
// themselves are reported, not asserted: these machines are shared.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <cstdio>
#include <string>

namespace
{

TEST(LatencyBenchmark, EveryImageGetsItsPoseAndTheFiguresArePrinted)
{
  ros::NodeHandle nh;
  std::string line;
  ros::Subscriber sub =
      nh.subscribe<std_msgs::String>("latency_probe/result", 1, [&line](const std_msgs::StringConstPtr& m) { line = m->data; });
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(280.0);
  while (line.empty() && ros::ok() && ros::WallTime::now() < give_up)
  {
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
  }
  ASSERT_FALSE(line.empty()) << "no result on latency_probe/result";
  std::printf("[bench] %s\n", line.c_str());
  ASSERT_EQ(line.rfind("latency ", 0), 0u) << line;
  unsigned images = 0, missing = 0;
  const size_t over = line.find(" over ");
  ASSERT_NE(over, std::string::npos) << line;
  ASSERT_EQ(std::sscanf(line.c_str() + over, " over %u images (%u without a pose)", &images, &missing), 2) << line;
  EXPECT_GT(images, 20u) << line;
  EXPECT_LE(missing * 20, images) << "more than 5 % of the images got no pose: " << line;
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "latency_bench");
  return RUN_ALL_TESTS();
}
