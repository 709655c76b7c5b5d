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

#include <algorithm>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>

namespace ceiling_lamp_nav
{
namespace
{

//! The newest values of one nodelet's /diagnostics status (the status whose name contains
//! `name`), by key.
class NodeletDiagnostics
{
public:
  NodeletDiagnostics(ros::NodeHandle& nh, const std::string& name)
    : name_(name), sub_(nh.subscribe("/diagnostics", 20, &NodeletDiagnostics::cb, this))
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
      if (s.name.find(name_) != std::string::npos)
        for (const auto& kv : s.values)
          values_[kv.key] = kv.value;
  }
  std::string name_;
  ros::Subscriber sub_;
  mutable std::mutex m_;
  std::map<std::string, std::string> values_;
};

TEST(Overload, FramesThatCannotBeProcessedAreDroppedAndCountedAndThePoseStaysCorrect)
{
  ros::NodeHandle nh, pnh("~");
  const double run_time = pnh.param("run_time", 20.0);  // sim seconds to count over
  const double delay = pnh.param("/vision/test_processing_delay", 0.0);  // s per frame, vision's
  ASSERT_GT(delay, 0.0) << "/vision/test_processing_delay is not set";
  RunCollector collector(nh);
  NodeletDiagnostics diagnostics(nh, "vision");
  NodeletDiagnostics localization(nh, "localization");
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // Wait for the simulator's clock and a warm-up, then count over run_time seconds of sim time.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(60.0 + 6.0 * run_time);
  while (ros::ok() && ros::WallTime::now() < give_up && ros::Time::now().isZero())
    ros::WallDuration(0.05).sleep();
  ASSERT_FALSE(ros::Time::now().isZero()) << "no /clock from the simulator";
  ros::WallDuration(3.0).sleep();  // the first vision diagnostics (1 s period)
  const double received0 = diagnostics.number("Images received");
  const double processed0 = diagnostics.number("Frames processed");
  const double superseded0 = std::max(0.0, diagnostics.number("Dropped: superseded"));
  ASSERT_GE(received0, 0.0) << "no vision diagnostics with 'Images received'";
  const ros::Time start = ros::Time::now();
  const ros::WallTime wall0 = ros::WallTime::now();
  while (ros::ok() && ros::WallTime::now() < give_up && (ros::Time::now() - start).toSec() < run_time)
    ros::WallDuration(0.1).sleep();
  ASSERT_GE((ros::Time::now() - start).toSec(), run_time) << "the simulation did not run " << run_time << " s";
  const double wall = (ros::WallTime::now() - wall0).toSec();
  ros::WallDuration(1.5).sleep();  // the diagnostics of the last frames (1 s period)
  spinner.stop();

  const double received = diagnostics.number("Images received") - received0;
  const double processed = diagnostics.number("Frames processed") - processed0;
  const double superseded = diagnostics.number("Dropped: superseded") - superseded0;
  // Frames the slowed nodelet can take in that wall time. The counts are /diagnostics snapshots
  // (1 s period) taken up to 1 s late, the last one after a 1.5 s wait: up to 2.5 s more.
  const double capacity = wall / delay;
  const double capacity_max = (wall + 2.5) / delay;
  std::printf("[score] overload: in %.1f s wall (%.0f s sim) vision received %.0f images, processed %.0f "
              "(capacity %.0f), superseded %.0f\n",
              wall, run_time, received, processed, capacity, superseded);
  ASSERT_GE(superseded, 0.0) << "the vision diagnostics do not count superseded frames ('Dropped: superseded')";
  ASSERT_GE(received, 1.9 * capacity) << "images did not arrive at least twice as fast as they can be processed "
                                         "(the simulator fell behind real time): the scenario does not hold";
  EXPECT_LE(processed, capacity_max + 1.0) << "more frames processed than the delay allows";
  EXPECT_GE(processed, 0.6 * capacity) << "the nodelet idled while frames were waiting";
  // Every frame is accounted for: processed, or dropped and counted; none waits in a queue.
  EXPECT_GE(processed + superseded, received - 3.0) << "frames neither processed nor counted as dropped";
  EXPECT_LE(processed + superseded, received + 3.0) << "frames counted twice";
  EXPECT_GT(superseded, 0.3 * received) << "superseded " << superseded << " of " << received;

  // How the localization got its odometry: images that had to use the newest odometry (forced),
  // stalls. Printed to tell a timing cause from an estimator one when the pose bounds fail.
  std::printf("[score] overload: localization images processed %.0f, newer than odometry (forced) %.0f, "
              "odometry stalls %.0f, pending %.0f\n",
              localization.number("images processed"), localization.number("images newer than odometry (forced)"),
              localization.number("odometry stalls"), localization.number("images pending"));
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
