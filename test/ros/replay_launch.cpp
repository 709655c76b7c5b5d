// Runs the real replay.launch (as a user would, in a child roslaunch on this test's master) on the
// small committed bag test/data/replay_smoke.bag with record:=, and checks that the player ended
// by itself with status 0 after playing every image, and that the recorded bag is complete
// (closed, not .active) with one output per image on every output topic and the ground truth.
// Parameters: bag, map, localization (bool), timeout (wall s).
#include "ceiling_lamp_nav/LampArray.h"
#include "../regression/score_log.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace
{
std::map<std::string, std::size_t> topicCounts(const std::string& path)
{
  std::map<std::string, std::size_t> counts;
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  for (const rosbag::ConnectionInfo* c : view.getConnections())
  {
    std::string t = c->topic;
    if (!t.empty() && t[0] == '/')
      t = t.substr(1);
    rosbag::View one(bag, rosbag::TopicQuery(c->topic));
    counts[t] += one.size();
  }
  return counts;
}

std::set<ros::Time> stampsOf(const std::string& path, const std::string& topic)
{
  std::set<ros::Time> stamps;
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{topic, "/" + topic}));
  for (const rosbag::MessageInstance& m : view)
  {
    if (auto img = m.instantiate<sensor_msgs::Image>())
      stamps.insert(img->header.stamp);
    else if (auto lamps = m.instantiate<ceiling_lamp_nav::LampArray>())
      stamps.insert(lamps->header.stamp);
    else if (auto pose = m.instantiate<geometry_msgs::PoseWithCovarianceStamped>())
      stamps.insert(pose->header.stamp);
  }
  return stamps;
}

TEST(ReplayLaunch, PlaysEveryImageExitsAndRecordsEveryOutput)
{
  ros::NodeHandle pnh("~");
  std::string bag, map;
  ASSERT_TRUE(pnh.getParam("bag", bag)) << "~bag is required";
  ASSERT_TRUE(pnh.getParam("map", map)) << "~map is required";
  const bool localization = pnh.param("localization", true);
  const int timeout = pnh.param("timeout", 300);
  ASSERT_TRUE(std::filesystem::exists(bag)) << bag;

  char tmpl[] = "/tmp/cln_replay_launch_XXXXXX";
  const char* dir = mkdtemp(tmpl);
  ASSERT_NE(dir, nullptr);
  const std::string record = std::string(dir) + "/outputs.bag";
  const std::string log = std::string(dir) + "/roslaunch.log";
  // `timeout` bounds the child (the test must not hang); roslaunch uses this test's master.
  const std::string cmd = "timeout --signal=INT --kill-after=20 " + std::to_string(timeout) +
                          " roslaunch ceiling_lamp_nav replay.launch bag:=" + bag + " map:=" + map +
                          " record:=" + record + " localization:=" + (localization ? "true" : "false") +
                          " rate:=2 > " + log + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream out;
  out << in.rdbuf();
  const std::string text = out.str();
  std::printf("replay.launch output (last 3000 characters):\n%s\n",
              text.substr(text.size() > 3000 ? text.size() - 3000 : 0).c_str());
  ASSERT_TRUE(WIFEXITED(rc)) << "roslaunch did not exit normally";
  ASSERT_EQ(WEXITSTATUS(rc), 0) << "roslaunch (or its timeout) failed: " << cmd;
  // roslaunch itself exits 0 whatever its required node did: check the player's own result.
  // "REQUIRED process [replay_player-N] has died!" followed by "process has finished cleanly"
  // (exit status 0) or by "process has died [pid .., exit code N, ..]".
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(replay_player-\d+\] has died!\s*process has finished cleanly)")))
      << "replay_player did not exit with status 0";
  EXPECT_NE(text.find("replay_player: done:"), std::string::npos) << "the player did not finish the bag";

  ASSERT_TRUE(std::filesystem::exists(record)) << "record:= wrote no " << record;
  EXPECT_FALSE(std::filesystem::exists(record + ".active")) << "the recorded bag was left .active";
  const auto input_images = stampsOf(bag, "camera/image_raw");
  ASSERT_FALSE(input_images.empty());
  const auto counts = topicCounts(record);
  std::string listing;
  for (const auto& kv : counts)
    listing += " " + kv.first + "=" + std::to_string(kv.second);
  ceiling_lamp_nav::test::printScore("[score] replay.launch: " + std::to_string(input_images.size()) +
                                     " input images; recorded:" + listing + "\n");

  std::vector<std::string> outputs{"vision/lamps"};
  if (localization)
    outputs.insert(outputs.end(), {"lamps", "localization/pose"});
  for (const auto& topic : outputs)
  {
    EXPECT_EQ(stampsOf(record, topic), input_images) << topic << ": one output per input image, same stamps";
    EXPECT_EQ(counts.count(topic) ? counts.at(topic) : 0u, input_images.size()) << topic;
  }
  EXPECT_GT(counts.count("ground_truth/pose") ? counts.at("ground_truth/pose") : 0u, 0u) << "ground truth recorded";
  EXPECT_GT(counts.count("tf") ? counts.at("tf") : 0u, 0u) << "/tf recorded";
  if (localization)
  {
    EXPECT_GT(counts.count("localization/status") ? counts.at("localization/status") : 0u, 0u);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "replay_launch_test");
  ros::NodeHandle nh;
  const int result = RUN_ALL_TESTS();
  ceiling_lamp_nav::test::addScoreLogToXmlReport();
  return result;
}
