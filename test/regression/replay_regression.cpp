// Regression test node for bag replays (test/regression/<scenario>.test).
//
// Generates the scenario's bag at test time in-process (scenario_recorder.h) into a temporary
// directory, plays it with /clock through the stack that the .test file launches (stack.launch),
// in lock-step so that every image is processed, collects the outputs live, scores them with the
// eval library (the same code as score_run), prints the figures on lines starting "[score] " and
// asserts the golden bounds given as private parameters. Only the bounds given are asserted:
//   max_rmse, max_p95, max_error (m, position)   max_yaw_error_deg, max_yaw_rmse_deg (deg)
//   max_abs_x, max_abs_y (m)   max_rpe_trans_pct (%)   max_wrong_labels, max_not_labelled (count)
//   nees_within_bounds (bool)  max_nees   min_matched (poses with truth)
//   min_lamps_detected (vision/lamps detections paired with a true lamp)
//   max_centre_error_px, max_centre_error_max_px (vision/lamps centres vs ground_truth/lamps, px)
// Other parameters: scenario (path, required), package_dir (roots for the scenario's relative
// paths), seed (-1: the scenario's), duration (s, 0: the scenario's), rate (0: as fast as
// lock-step allows), localization (true: wait for and score lamps + localization/pose),
// sync_timeout (wall s per image), keep_bag (keep the temporary bag, its path is printed),
// publish_initial_pose (publish the scenario's start pose on initialpose before playing, for
// scenarios that do not start at the .test's start_node), map_frame (map), trace_file (path: one
// CSV line per estimate with the interpolated truth, errors, sigmas, NEES and the lamp ids, for
// looking into a failure; `rostest ... trace_file:=...` does not pass it, set it in the .test).
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/ros/bag_replayer.h"
#include "ceiling_lamp_nav/ros/run_collector.h"
#include "ceiling_lamp_nav/ros/scenario_recorder.h"
#include "ceiling_lamp_nav/sim/scenario.h"
#include "score_log.h"

#include <Eigen/Cholesky>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

namespace
{
using namespace ceiling_lamp_nav;

template <typename T>
std::optional<T> optionalParam(const ros::NodeHandle& pnh, const std::string& name)
{
  T v{};
  if (pnh.getParam(name, v))
    return v;
  if (pnh.hasParam(name))
    ADD_FAILURE() << "parameter " << pnh.resolveName(name) << " has the wrong type";
  return std::nullopt;
}

//! One CSV line per estimate: t, truth, estimate, errors (mm, deg), sigmas, NEES, lamp ids.
bool writeTrace(const std::string& path, const RunData& data)
{
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f)
    return false;
  std::fprintf(f, "t,true_x,true_y,true_yaw_deg,x,y,yaw_deg,err_along_mm,err_cross_mm,err_yaw_deg,sigma_x_mm,"
                  "sigma_y_mm,sigma_yaw_deg,nees,ids\n");
  std::size_t k = 0;
  for (const StampedPose2d& e : data.estimate)
  {
    StampedPose2d t;
    if (!interpolatePose(data.truth, e.t, 0.5, t))
      continue;
    const double dx = e.x - t.x, dy = e.y - t.y, dyaw = wrapAngle(e.yaw - t.yaw);
    const double c = std::cos(t.yaw), s = std::sin(t.yaw);
    double nees = std::nan("");
    if (e.has_covariance)
    {
      const Eigen::Vector3d err(dx, dy, dyaw);
      nees = err.dot(e.covariance.ldlt().solve(err));
    }
    while (k < data.lamps.size() && data.lamps[k].t < e.t - 1e-6)
      ++k;
    std::string ids;
    if (k < data.lamps.size() && std::abs(data.lamps[k].t - e.t) < 1e-6)
      for (const ImageLamp& l : data.lamps[k].lamps)
        ids += (ids.empty() ? "" : " ") + (l.id.empty() ? std::string("?") : l.id);
    std::fprintf(f, "%.4f,%.4f,%.4f,%.3f,%.4f,%.4f,%.3f,%.2f,%.2f,%.3f,%.2f,%.2f,%.3f,%.3f,%s\n", e.t, t.x, t.y,
                 t.yaw * 180.0 / M_PI, e.x, e.y, e.yaw * 180.0 / M_PI, 1e3 * (c * dx + s * dy), 1e3 * (-s * dx + c * dy),
                 dyaw * 180.0 / M_PI, 1e3 * std::sqrt(e.covariance(0, 0)), 1e3 * std::sqrt(e.covariance(1, 1)),
                 std::sqrt(e.covariance(2, 2)) * 180.0 / M_PI, nees, ids.c_str());
  }
  return std::fclose(f) == 0;
}

std::optional<std::size_t> countParam(const ros::NodeHandle& pnh, const std::string& name)
{
  auto v = optionalParam<int>(pnh, name);
  if (!v)
    return std::nullopt;
  if (*v < 0)
  {
    ADD_FAILURE() << "parameter " << pnh.resolveName(name) << " must be >= 0, is " << *v;
    return std::nullopt;
  }
  return static_cast<std::size_t>(*v);
}

std::string format(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* f, ...)
{
  char buffer[1024];
  va_list args;
  va_start(args, f);
  std::vsnprintf(buffer, sizeof buffer, f, args);
  va_end(args);
  return buffer;
}
using ceiling_lamp_nav::test::printScore;

TEST(ReplayRegression, ScenarioWithinGoldenBounds)
{
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string scenario_path;
  ASSERT_TRUE(pnh.getParam("scenario", scenario_path)) << "parameter ~scenario (scenario YAML) is required";
  const std::string package_dir = pnh.param<std::string>("package_dir", "");
  const int seed = pnh.param("seed", -1);
  const double duration = pnh.param("duration", 0.0);
  const bool localization = pnh.param("localization", true);
  const bool keep_bag = pnh.param("keep_bag", false);

  // 1. The bag, generated now (deterministic for a scenario and seed).
  Scenario scenario;
  try
  {
    std::vector<std::string> roots;
    if (!package_dir.empty())
      roots.push_back(package_dir);
    scenario = loadScenario(scenario_path, roots, seed);
  }
  catch (const std::exception& e)
  {
    FAIL() << "cannot load scenario " << scenario_path << ": " << e.what();
  }
  char tmpl[] = "/tmp/cln_regression_XXXXXX";
  const char* dir = mkdtemp(tmpl);
  ASSERT_NE(dir, nullptr) << "cannot create a temporary directory under /tmp";
  const std::string bag_path = std::string(dir) + "/" + scenario.name + ".bag";
  RecordOptions record_options;
  record_options.duration = duration;
  RecordResult recorded;
  try
  {
    recorded = recordScenario(scenario, bag_path, record_options);
  }
  catch (const std::exception& e)
  {
    FAIL() << "recording scenario " << scenario.name << " into " << bag_path << " failed: " << e.what();
  }
  printScore(format("[score] scenario %s: %zu frames, %.2f s simulated, %.2f m driven%s, recorded in %.2f s wall\n",
              scenario.name.c_str(), recorded.frames, recorded.sim_seconds, recorded.distance,
              recorded.path_done ? "" : " (path NOT completed)", recorded.wall_seconds));
  ASSERT_GT(recorded.frames, 0u) << "the scenario produced no image";

  // 2. Replay through the stack, collecting its outputs (and the ground truth) live.
  RunCollector collector(nh);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  // A scenario that starts away from the .test's start_node: tell localization where it starts,
  // as a user would with rviz's "2D Pose Estimate" (latched, before the first image).
  ros::Publisher initial_pose_pub;
  if (localization && pnh.param("publish_initial_pose", false))
  {
    initial_pose_pub = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 1, true);
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(60.0);
    while (initial_pose_pub.getNumSubscribers() == 0 && ros::WallTime::now() < until && ros::ok())
      ros::WallDuration(0.05).sleep();
    ASSERT_GT(initial_pose_pub.getNumSubscribers(), 0u) << "nobody subscribes to initialpose (localization running?)";
    auto msg = boost::make_shared<geometry_msgs::PoseWithCovarianceStamped>();
    msg->header.frame_id = pnh.param<std::string>("map_frame", "map");
    msg->header.stamp = ros::Time(scenario.start_time);
    msg->pose.pose.position.x = scenario.start.x;
    msg->pose.pose.position.y = scenario.start.y;
    msg->pose.pose.orientation.z = std::sin(scenario.start.yaw / 2.0);
    msg->pose.pose.orientation.w = std::cos(scenario.start.yaw / 2.0);
    const double sigma_xy = 0.01, sigma_yaw = 0.01;  // m, rad: the start is known (scenario)
    msg->pose.covariance[0] = msg->pose.covariance[7] = sigma_xy * sigma_xy;
    msg->pose.covariance[35] = sigma_yaw * sigma_yaw;
    initial_pose_pub.publish(msg);
    printScore(format("[score] initial pose published: (%.3f, %.3f) m %.1f deg\n", scenario.start.x, scenario.start.y,
                      scenario.start.yaw * 180.0 / M_PI));
  }
  BagReplayOptions options;
  options.bag_path = bag_path;
  options.rate = pnh.param("rate", 0.0);
  options.publish_ground_truth = true;
  options.sync_timeout = pnh.param("sync_timeout", 10.0);
  options.wait_timeout = pnh.param("wait_timeout", 120.0);
  options.required_topics = {"camera/image_raw", "camera/camera_info", "odom", "ground_truth/pose"};
  options.wait_for_subscribers = {"camera/image_raw", "camera/camera_info"};
  options.sync_topics = {"vision/lamps"};
  if (localization)
  {
    options.wait_for_subscribers.push_back("odom");
    options.sync_topics.push_back("lamps");
    options.sync_topics.push_back("localization/pose");
  }
  options.linger_time = 0.0;
  BagReplayResult played;
  std::string replay_error;
  ASSERT_TRUE(replayBag(nh, options, &played, &replay_error)) << "replay of " << bag_path << " failed: " << replay_error;
  ASSERT_TRUE(ros::ok()) << "interrupted";
  EXPECT_EQ(played.images, recorded.frames) << "every recorded image must be played";
  EXPECT_TRUE(played.sync_topics_skipped.empty())
      << "nobody published some of the outputs; is the stack (stack.launch) running?";
  for (const auto& kv : played.outputs_missing)
    EXPECT_EQ(kv.second, 0u) << kv.first << ": " << kv.second << " of " << played.images
                             << " images got no output within the sync timeout";

  // The collector's subscriptions get the last outputs at about the time the player's did; wait
  // (bounded) until it has them all.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
  auto complete = [&] {
    const auto c = collector.counts();
    return c.vision_lamps >= played.images && (!localization || (c.poses >= played.images && c.lamps_msgs >= played.images));
  };
  while (!complete() && ros::WallTime::now() < deadline)
    ros::WallDuration(0.02).sleep();
  ros::WallDuration(0.2).sleep();  // the last ground-truth samples
  spinner.stop();
  const auto counts = collector.counts();
  printScore(format("[score] replay: %zu images in %.2f s wall (%.2f s of bag time); received vision/lamps %zu, lamps %zu, "
              "localization/pose %zu, ground_truth/pose %zu, ground_truth/lamps %zu\n",
              played.images, played.wall_duration, played.sim_duration, counts.vision_lamps, counts.lamps_msgs,
              counts.poses, counts.truth_poses, counts.truth_lamps_msgs));
  EXPECT_EQ(counts.vision_lamps, played.images) << "one vision/lamps per image";

  // 3. Vision: lamp centres against the true ones (all images, no ids involved).
  RunData data = collector.runData();
  ASSERT_FALSE(data.truth.empty()) << "no ground_truth/pose received";
  const LampScore vision = scoreLamps(collector.visionLamps(), data.truth_lamps);
  const std::size_t vision_paired = vision.pixel_pairs;
  printScore(format("[score] vision: %zu images, %zu detections, %zu paired with a true lamp, %zu false, %zu true lamps "
              "missed, centre error mean %.3f px max %.3f px\n",
              vision.images, vision.detections, vision_paired, vision.false_detections, vision.missed,
              vision.pixel_error_mean, vision.pixel_error_max));

  // 4. Localization: trajectory and labels.
  RunScore score;
  if (localization)
  {
    score = scoreRun(data);
    printScore(formatReport(score));
    EXPECT_EQ(counts.poses, played.images) << "one localization/pose per image";
    EXPECT_EQ(counts.lamps_msgs, played.images) << "one lamps message per image";
  }

  const std::string trace_file = pnh.param("trace_file", std::string());
  if (!trace_file.empty() && localization)
  {
    if (writeTrace(trace_file, data))
      printScore(format("[score] trace written: %s\n", trace_file.c_str()));
    else
      ADD_FAILURE() << "~trace_file " << trace_file << ": cannot write";
  }

  // 5. Golden bounds (only those given).
  ScoreBounds bounds;
  bounds.max_rmse = optionalParam<double>(pnh, "max_rmse");
  bounds.max_p95 = optionalParam<double>(pnh, "max_p95");
  bounds.max_error = optionalParam<double>(pnh, "max_error");
  bounds.max_abs_x = optionalParam<double>(pnh, "max_abs_x");
  bounds.max_abs_y = optionalParam<double>(pnh, "max_abs_y");
  if (auto d = optionalParam<double>(pnh, "max_yaw_error_deg"))
    bounds.max_yaw_error = *d * M_PI / 180.0;
  if (auto d = optionalParam<double>(pnh, "max_yaw_rmse_deg"))
    bounds.max_yaw_rmse = *d * M_PI / 180.0;
  bounds.max_rpe_trans_pct = optionalParam<double>(pnh, "max_rpe_trans_pct");
  bounds.max_wrong_labels = countParam(pnh, "max_wrong_labels");
  bounds.max_not_labelled = countParam(pnh, "max_not_labelled");
  bounds.require_nees_consistent = pnh.param("nees_within_bounds", false);
  bounds.max_nees = optionalParam<double>(pnh, "max_nees");
  bounds.min_matched = countParam(pnh, "min_matched");
  const bool localization_bounds = bounds.max_rmse || bounds.max_p95 || bounds.max_error || bounds.max_abs_x ||
                                   bounds.max_abs_y || bounds.max_yaw_error || bounds.max_yaw_rmse ||
                                   bounds.max_rpe_trans_pct || bounds.max_wrong_labels || bounds.max_not_labelled ||
                                   bounds.require_nees_consistent || bounds.max_nees || bounds.min_matched;
  if (localization_bounds)
  {
    ASSERT_TRUE(localization) << "localization bounds given with ~localization false";
    for (const auto& violation : checkBounds(score, bounds))
      ADD_FAILURE() << scenario.name << ": " << violation;
  }
  if (auto min_lamps = countParam(pnh, "min_lamps_detected"))
  {
    EXPECT_GE(vision_paired, *min_lamps) << "min_lamps_detected: " << vision_paired
                                         << " detections paired with a true lamp";
  }
  if (auto max_px = optionalParam<double>(pnh, "max_centre_error_px"))
  {
    EXPECT_GT(vision.pixel_pairs, 0u) << "max_centre_error_px: no detection to measure";
    EXPECT_LE(vision.pixel_error_mean, *max_px) << "max_centre_error_px: mean lamp-centre error";
  }
  if (auto max_px = optionalParam<double>(pnh, "max_centre_error_max_px"))
  {
    EXPECT_GT(vision.pixel_pairs, 0u) << "max_centre_error_max_px: no detection to measure";
    EXPECT_LE(vision.pixel_error_max, *max_px) << "max_centre_error_max_px: largest lamp-centre error";
  }

  if (keep_bag)
    printScore(format("[score] bag kept: %s\n", bag_path.c_str()));
  else
  {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "replay_regression");
  ros::NodeHandle nh;  // keeps the node alive for the whole test
  const int result = RUN_ALL_TESTS();
  ceiling_lamp_nav::test::addScoreLogToXmlReport();
  return result;
}
