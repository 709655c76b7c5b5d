// replay.launch on a bag with broken frames: the committed bag test/data/replay_smoke.bag (31
// frames, 5 s) is copied with one frame in nine broken (wrong encoding, truncated data, a size
// that disagrees with camera_info, in turn), then replayed by the real replay.launch (child
// roslaunch on this test's master, rate 1, record:=). Checks:
//  - the player ends by itself with status 0, and its wall time from the first message to the last
//    output is about the bag's own duration (each broken frame is announced on vision/dropped and
//    answered at once, instead of a sync_timeout wait of 5 s each);
//  - every input image got exactly one answer: vision/lamps for the good ones, vision/dropped (with
//    that image's header) for the broken ones; localization/pose for every good one.
// Parameters: bag, map, timeout (wall s), max_overrun (wall s the replay may take beyond the bag).
#include "ceiling_lamp_nav/DroppedFrame.h"
#include "ceiling_lamp_nav/LampArray.h"

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace
{
std::string stripSlash(const std::string& t)
{
  return (!t.empty() && t[0] == '/') ? t.substr(1) : t;
}

//! Copies `in` to `out`, breaking every `period`-th image (index % period == period / 2) in one of
//! three ways in turn; returns the stamps of the broken images.
std::set<ros::Time> writeBrokenBag(const std::string& in, const std::string& out, int period,
                                   std::set<ros::Time>* all_images)
{
  std::set<ros::Time> broken;
  rosbag::Bag src(in, rosbag::bagmode::Read);
  rosbag::Bag dst(out, rosbag::bagmode::Write);
  rosbag::View view(src);
  int index = 0;
  for (const rosbag::MessageInstance& m : view)
  {
    if (stripSlash(m.getTopic()) != "camera/image_raw")
    {
      dst.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
      continue;
    }
    auto image = boost::make_shared<sensor_msgs::Image>(*m.instantiate<sensor_msgs::Image>());
    all_images->insert(image->header.stamp);
    if (index % period == period / 2)
    {
      switch ((index / period) % 3)
      {
        case 0:
          image->encoding = "bayer_rggb8";  // not an accepted encoding
          break;
        case 1:
          image->data.resize(image->data.size() / 3);  // truncated
          break;
        default:
          image->height /= 2;  // disagrees with camera_info
          image->data.resize(static_cast<std::size_t>(image->step) * image->height);
          break;
      }
      broken.insert(image->header.stamp);
    }
    ++index;
    dst.write(m.getTopic(), m.getTime(), image);
  }
  dst.close();
  return broken;
}

template <typename Msg>
std::set<ros::Time> stampsOf(const std::string& path, const std::string& topic, std::size_t* count)
{
  std::set<ros::Time> stamps;
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{topic, "/" + topic}));
  *count = 0;
  for (const rosbag::MessageInstance& m : view)
    if (auto msg = m.instantiate<Msg>())
    {
      stamps.insert(msg->header.stamp);
      ++*count;
    }
  return stamps;
}

TEST(ReplayBrokenFrames, DroppedFramesAreAnsweredAtOnceAndTheReplayEnds)
{
  ros::NodeHandle pnh("~");
  std::string bag, map;
  ASSERT_TRUE(pnh.getParam("bag", bag)) << "~bag is required";
  ASSERT_TRUE(pnh.getParam("map", map)) << "~map is required";
  const int timeout = pnh.param("timeout", 200);
  const double max_overrun = pnh.param("max_overrun", 3.0);

  char tmpl[] = "/tmp/cln_replay_broken_XXXXXX";
  const char* dir = mkdtemp(tmpl);
  ASSERT_NE(dir, nullptr);
  const std::string broken_bag = std::string(dir) + "/broken.bag";
  const std::string record = std::string(dir) + "/outputs.bag";
  const std::string log = std::string(dir) + "/roslaunch.log";
  std::set<ros::Time> images;
  const std::set<ros::Time> broken = writeBrokenBag(bag, broken_bag, 9, &images);
  ASSERT_GE(broken.size(), 3u) << "the test bag should hold at least 3 broken frames";

  const std::string cmd = "timeout --signal=INT --kill-after=20 " + std::to_string(timeout) +
                          " roslaunch ceiling_lamp_nav replay.launch bag:=" + broken_bag + " map:=" + map +
                          " record:=" + record + " rate:=1 > " + log + " 2>&1";
  const ros::WallTime start = ros::WallTime::now();
  const int rc = std::system(cmd.c_str());
  const double launch_wall = (ros::WallTime::now() - start).toSec();
  std::ifstream in(log);
  std::stringstream out;
  out << in.rdbuf();
  const std::string text = out.str();
  std::printf("replay.launch output (last 3000 characters):\n%s\n",
              text.substr(text.size() > 3000 ? text.size() - 3000 : 0).c_str());
  ASSERT_TRUE(WIFEXITED(rc)) << "roslaunch did not exit normally";
  ASSERT_EQ(WEXITSTATUS(rc), 0) << "roslaunch (or its timeout) failed: " << cmd;
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(replay_player-\d+\] has died!\s*process has finished cleanly)")))
      << "replay_player did not exit with status 0";

  // "done: N images, M messages, S s of bag time in W s wall, ..., D images dropped by the stack"
  std::smatch done;
  ASSERT_TRUE(std::regex_search(text, done,
                                std::regex(R"(done: (\d+) images, \d+ messages, ([0-9.]+) s of bag time in ([0-9.]+) s )"
                                           R"(wall, \d+ map->odom transforms dropped; (\d+) images dropped)")))
      << "the player did not finish the bag";
  const double sim = std::stod(done[2]);
  const double wall = std::stod(done[3]);
  std::printf("[score] broken-frame replay: %zu images, %zu broken, %.2f s of bag in %.2f s wall (roslaunch %.1f s)\n",
              images.size(), broken.size(), sim, wall, launch_wall);
  EXPECT_EQ(std::stoul(done[1]), images.size());
  EXPECT_EQ(std::stoul(done[4]), broken.size()) << "every broken frame answered by its announcement";
  EXPECT_LT(wall, sim + max_overrun) << "the replay waited for the outputs of dropped frames";
  EXPECT_EQ(text.find("within ~sync_timeout"), std::string::npos) << "some output timed out";

  ASSERT_TRUE(std::filesystem::exists(record)) << "record:= wrote no " << record;
  std::size_t n_lamps = 0, n_dropped = 0, n_poses = 0;
  const auto lamps = stampsOf<ceiling_lamp_nav::LampArray>(record, "vision/lamps", &n_lamps);
  const auto dropped = stampsOf<ceiling_lamp_nav::DroppedFrame>(record, "vision/dropped", &n_dropped);
  const auto poses = stampsOf<geometry_msgs::PoseWithCovarianceStamped>(record, "localization/pose", &n_poses);
  EXPECT_EQ(dropped, broken) << "vision/dropped carries the broken images' headers";
  EXPECT_EQ(n_dropped, broken.size());
  std::set<ros::Time> good;
  for (const auto& t : images)
    if (!broken.count(t))
      good.insert(t);
  EXPECT_EQ(lamps, good) << "vision/lamps for every good image";
  EXPECT_EQ(n_lamps, good.size());
  EXPECT_EQ(poses, good) << "localization/pose for every good image";
  std::error_code ec;
  if (const char* keep = std::getenv("CLN_KEEP_BROKEN_BAG"))  // for measuring by hand (doc/reliability.md)
    std::filesystem::copy_file(broken_bag, keep, std::filesystem::copy_options::overwrite_existing, ec);
  std::filesystem::remove_all(dir, ec);
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "replay_broken_frames_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
