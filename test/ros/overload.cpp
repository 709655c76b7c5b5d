// Overload: images arrive twice as fast as the vision nodelet can process them (a test-only
// per-frame processing delay stands in for a slow computer). The simulator runs live under /clock
// (test/ros/overload.test); this node collects the stack's outputs and the ground truth, then
// checks that the frames the vision nodelet could not take are dropped and counted on
// /diagnostics (not queued: the pose keeps up with the clock), and that the pose stays correct
// with the frames it did process: golden bounds and zero wrong labels.
#include "ceiling_lamp_nav/bag/run_collector.h"
#include "ceiling_lamp_nav/eval/run_score.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <cstdio>
#include <map>
#include <mutex>
#include <string>

namespace ceiling_lamp_nav
{
namespace
{

//! The newest values of the vision nodelet's /diagnostics status, by key.
class VisionDiagnostics
{
public:
  explicit VisionDiagnostics(ros::NodeHandle& nh)
    : sub_(nh.subscribe("/diagnostics", 20, &VisionDiagnostics::cb, this))
  {
  }
  std::map<std::string, std::string> values() const
  {
    std::lock_guard<std::mutex> lock(m_);
    return values_;
  }
  double number(const std::string& key) const
  {
    const auto v = values();
    const auto it = v.find(key);
    return it == v.end() ? -1.0 : std::stod(it->second);
  }

private:
  void cb(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(m_);
    for (const auto& s : msg->status)
      if (s.name.find("vision") != std::string::npos)
        for (const auto& kv : s.values)
          values_[kv.key] = kv.value;
  }
  ros::Subscriber sub_;
  mutable std::mutex m_;
  std::map<std::string, std::string> values_;
};

TEST(Overload, FramesThatCannotBeProcessedAreDroppedAndCountedAndThePoseStaysCorrect)
{
  ros::NodeHandle nh, pnh("~");
  const double run_time = pnh.param("run_time", 20.0);  // sim seconds to collect
  RunCollector collector(nh);
  VisionDiagnostics diagnostics(nh);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // Wait for the simulator's clock, then collect run_time seconds of sim time.
  ros::Time start;
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(60.0 + 4.0 * run_time);
  while (ros::ok() && ros::WallTime::now() < give_up && (start = ros::Time::now()).isZero())
    ros::WallDuration(0.05).sleep();
  ASSERT_FALSE(start.isZero()) << "no /clock from the simulator";
  while (ros::ok() && ros::WallTime::now() < give_up && (ros::Time::now() - start).toSec() < run_time)
    ros::WallDuration(0.1).sleep();
  ASSERT_GE((ros::Time::now() - start).toSec(), run_time) << "the simulation did not run " << run_time << " s";
  ros::WallDuration(1.5).sleep();  // the last diagnostics (1 s period) and outputs
  spinner.stop();

  const double received = diagnostics.number("Images received");
  const double processed = diagnostics.number("Frames processed");
  const double skipped = diagnostics.number("Dropped: superseded");
  std::printf("[score] overload: vision received %.0f images, processed %.0f, superseded %.0f\n", received,
              processed, skipped);
  ASSERT_GT(received, 0.0) << "no vision diagnostics with 'Images received'";
  ASSERT_GE(skipped, 0.0) << "the vision diagnostics do not count superseded frames";
  // Twice as fast as they can be processed: about half are taken, the rest dropped and counted.
  EXPECT_GT(processed, 0.3 * received) << "processed " << processed << " of " << received;
  EXPECT_LT(processed, 0.7 * received) << "processed " << processed << " of " << received
                                       << ": the processing delay did not slow the nodelet down";
  EXPECT_GT(skipped, 0.3 * received) << "skipped " << skipped << " of " << received;
  EXPECT_LE(processed + skipped, received + 2) << "frames counted twice";

  const RunScore score = scoreRun(collector.runData());
  std::printf("%s", formatReport(score).c_str());
  ScoreBounds bounds;
  bounds.max_rmse = pnh.param("max_rmse", 0.010);
  bounds.max_error = pnh.param("max_error", 0.050);
  bounds.max_yaw_error = pnh.param("max_yaw_error_deg", 1.0) * M_PI / 180.0;
  bounds.max_wrong_labels = 0;
  bounds.min_matched = static_cast<std::size_t>(pnh.param("min_matched", 50));
  for (const std::string& violation : checkBounds(score, bounds))
    ADD_FAILURE() << violation;
}

}  // namespace
}  // namespace ceiling_lamp_nav

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "overload");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
