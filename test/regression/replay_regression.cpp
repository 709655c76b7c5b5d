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
// offline_parity (also run the scenario through the offline pipeline, eval/offline_run.h, and
// require the same pose for every image within parity_tolerance_m / parity_tolerance_rad, and
// the same lamp ids), wait_timeout (wall s for the stack to come up),
// publish_initial_pose (publish the scenario's start pose on initialpose before playing, for
// scenarios that do not start at the .test's start_node), map_frame (map), trace_file (path: one
// CSV line per estimate with the interpolated truth, errors, sigmas, NEES and the lamp ids, for
// looking into a failure; `rostest ... trace_file:=...` does not pass it, set it in the .test).
// A parameter not in these lists fails the test (a misspelt bound would silently assert nothing).
#include "ceiling_lamp_nav/eval/offline_run.h"
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/bag/bag_replayer.h"
#include "ceiling_lamp_nav/bag/run_collector.h"
#include "ceiling_lamp_nav/bag/scenario_recorder.h"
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
#include <set>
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

const std::set<std::string> kKnownParams = {
  "scenario", "package_dir", "seed", "duration", "rate", "localization", "sync_timeout", "wait_timeout", "keep_bag",
  "publish_initial_pose", "map_frame", "trace_file", "offline_parity", "parity_tolerance_m", "parity_tolerance_rad",
  "max_rmse", "max_p95", "max_error", "max_abs_x", "max_abs_y", "max_yaw_error_deg", "max_yaw_rmse_deg",
  "max_rpe_trans_pct", "max_wrong_labels", "max_not_labelled", "nees_within_bounds", "max_nees", "min_matched",
  "min_lamps_detected", "max_centre_error_px", "max_centre_error_max_px",
};

//! Every private parameter must be one this node reads.
void checkParameterNames(const ros::NodeHandle& pnh)
{
  std::vector<std::string> all;
  ASSERT_TRUE(ros::param::getParamNames(all)) << "cannot list the parameter server";
  const std::string prefix = pnh.getNamespace() + "/";
  for (const std::string& name : all)
  {
    if (name.rfind(prefix, 0) != 0)
      continue;
    const std::string key = name.substr(prefix.size());
    if (!kKnownParams.count(key.substr(0, key.find('/'))))
    {
      std::string known;
      for (const auto& k : kKnownParams)
        known += (known.empty() ? "" : ", ") + k;
      ADD_FAILURE() << "unknown parameter " << name << " (a misspelt bound asserts nothing); known: " << known;
    }
  }
}

//! The scenario's bag, generated now in a temporary directory (deterministic for a scenario and seed).
struct RecordedBag
{
  std::string dir, path;
  RecordResult result;
};

RecordedBag recordBag(const Scenario& scenario, double duration)
{
  RecordedBag bag;
  char tmpl[] = "/tmp/cln_regression_XXXXXX";
  const char* dir = mkdtemp(tmpl);
  if (!dir)
  {
    ADD_FAILURE() << "cannot create a temporary directory under /tmp";
    return bag;
  }
  bag.dir = dir;
  bag.path = bag.dir + "/" + scenario.name + ".bag";
  RecordOptions record_options;
  record_options.duration = duration;
  try
  {
    bag.result = recordScenario(scenario, bag.path, record_options);
  }
  catch (const std::exception& e)
  {
    ADD_FAILURE() << "recording scenario " << scenario.name << " into " << bag.path << " failed: " << e.what();
  }
  printScore(format("[score] scenario %s: %zu frames, %.2f s simulated, %.2f m driven%s, recorded in %.2f s wall\n",
                    scenario.name.c_str(), bag.result.frames, bag.result.sim_seconds, bag.result.distance,
                    bag.result.path_done ? "" : " (path NOT completed)", bag.result.wall_seconds));
  return bag;
}

//! A scenario that starts away from the .test's start_node: tell localization where it starts, as a
//! user would with rviz's "2D Pose Estimate" (latched, before the first image).
void publishInitialPose(ros::NodeHandle& nh, const ros::NodeHandle& pnh, const Scenario& scenario, ros::Publisher* pub)
{
  *pub = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 1, true);
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(60.0);
  while (pub->getNumSubscribers() == 0 && ros::WallTime::now() < until && ros::ok())
    ros::WallDuration(0.05).sleep();
  ASSERT_GT(pub->getNumSubscribers(), 0u) << "nobody subscribes to initialpose (localization running?)";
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
  pub->publish(msg);
  printScore(format("[score] initial pose published: (%.3f, %.3f) m %.1f deg\n", scenario.start.x, scenario.start.y,
                    scenario.start.yaw * 180.0 / M_PI));
}

//! Plays the bag through the stack in lock-step; false (with failures added) when the replay failed.
bool replay(ros::NodeHandle& nh, const ros::NodeHandle& pnh, const RecordedBag& bag, bool localization,
            BagReplayResult* played)
{
  BagReplayOptions options;
  options.bag_path = bag.path;
  options.rate = pnh.param("rate", 0.0);
  options.publish_ground_truth = true;
  options.sync_timeout = pnh.param("sync_timeout", 10.0);
  options.wait_timeout = pnh.param("wait_timeout", 120.0);
  options.required_topics = { "camera/image_raw", "camera/camera_info", "odom", "ground_truth/pose" };
  options.wait_for_subscribers = { "camera/image_raw", "camera/camera_info" };
  options.sync_topics = { "vision/lamps" };
  if (localization)
  {
    options.wait_for_subscribers.push_back("odom");
    options.sync_topics.push_back("lamps");
    options.sync_topics.push_back("localization/pose");
  }
  options.linger_time = 0.0;
  std::string replay_error;
  if (!replayBag(nh, options, played, &replay_error))
  {
    ADD_FAILURE() << "replay of " << bag.path << " failed: " << replay_error;
    return false;
  }
  EXPECT_EQ(played->images, bag.result.frames) << "every recorded image must be played";
  EXPECT_TRUE(played->sync_topics_skipped.empty())
      << "nobody published some of the outputs; is the stack (stack.launch) running?";
  for (const auto& kv : played->outputs_missing)
    EXPECT_EQ(kv.second, 0u) << kv.first << ": " << kv.second << " of " << played->images
                             << " images got no output within the sync timeout";
  return ros::ok();
}

//! The collector's subscriptions get the last outputs at about the time the player's did; waits
//! (bounded) until it has them all.
void waitForCollector(const RunCollector& collector, std::size_t images, bool localization)
{
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
  auto complete = [&] {
    const auto c = collector.counts();
    return c.vision_lamps >= images && (!localization || (c.poses >= images && c.lamps_msgs >= images));
  };
  while (!complete() && ros::WallTime::now() < deadline)
    ros::WallDuration(0.02).sleep();
  ros::WallDuration(0.2).sleep();  // the last ground-truth samples
}

ScoreBounds boundsFrom(const ros::NodeHandle& pnh)
{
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
  return bounds;
}

bool anyLocalizationBound(const ScoreBounds& b)
{
  return b.max_rmse || b.max_p95 || b.max_error || b.max_abs_x || b.max_abs_y || b.max_yaw_error || b.max_yaw_rmse ||
         b.max_rpe_trans_pct || b.max_wrong_labels || b.max_not_labelled || b.require_nees_consistent || b.max_nees ||
         b.min_matched;
}

void checkVisionBounds(const ros::NodeHandle& pnh, const LampScore& vision)
{
  if (auto min_lamps = countParam(pnh, "min_lamps_detected"))
  {
    EXPECT_GE(vision.pixel_pairs, *min_lamps) << "min_lamps_detected: " << vision.pixel_pairs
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
}

//! The same scenario through the offline pipeline: the same pose and ids for every image.
void checkOfflineParity(const ros::NodeHandle& pnh, const Scenario& scenario, double duration, const RunData& ros_run)
{
  const std::string package_dir = pnh.param<std::string>("package_dir", "");
  const double tol_m = pnh.param("parity_tolerance_m", 1e-9), tol_rad = pnh.param("parity_tolerance_rad", 1e-9);
  OfflineRunOptions options;
  YamlProblems lp(package_dir + "/config/localization.yaml"), vp(package_dir + "/config/vision.yaml");
  options.localization = loadLocalizationParams(lp.file(), lp);
  options.vision = loadVisionParams(vp.file(), vp);
  ASSERT_TRUE(lp.ok() && vp.ok()) << lp.joinedErrors() << vp.joinedErrors();
  options.scenario = &scenario;
  options.duration = duration;
  const OfflineRunResult offline = runOffline(options);
  const Trajectory2d& a = ros_run.estimate;
  const Trajectory2d& b = offline.data.estimate;
  ASSERT_EQ(a.size(), b.size()) << "nodelets and offline pipeline give different numbers of poses";
  double worst_m = 0.0, worst_rad = 0.0;
  std::size_t id_differences = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    ASSERT_NEAR(a[i].t, b[i].t, 1e-9) << "image " << i << ": stamps differ";
    worst_m = std::max({ worst_m, std::abs(a[i].x - b[i].x), std::abs(a[i].y - b[i].y) });
    worst_rad = std::max(worst_rad, std::abs(wrapAngle(a[i].yaw - b[i].yaw)));
    EXPECT_LE(std::max(std::abs(a[i].x - b[i].x), std::abs(a[i].y - b[i].y)), tol_m)
        << "image " << i << " at " << a[i].t << " s: nodelets (" << a[i].x << ", " << a[i].y << "), offline ("
        << b[i].x << ", " << b[i].y << ")";
    EXPECT_LE(std::abs(wrapAngle(a[i].yaw - b[i].yaw)), tol_rad) << "image " << i << " at " << a[i].t << " s: yaw";
  }
  ASSERT_EQ(ros_run.lamps.size(), offline.data.lamps.size());
  for (std::size_t i = 0; i < ros_run.lamps.size(); ++i)
  {
    ASSERT_EQ(ros_run.lamps[i].lamps.size(), offline.data.lamps[i].lamps.size()) << "image " << i << ": lamp count";
    for (std::size_t k = 0; k < ros_run.lamps[i].lamps.size(); ++k)
      id_differences += ros_run.lamps[i].lamps[k].id != offline.data.lamps[i].lamps[k].id ? 1 : 0;
  }
  EXPECT_EQ(id_differences, 0u) << "lamp ids differ between the nodelets and the offline pipeline";
  printScore(format("[score] parity with the offline pipeline: %zu poses, largest difference %.3g m, %.3g rad, %zu "
                    "lamp ids differ\n",
                    a.size(), worst_m, worst_rad, id_differences));
}

TEST(ReplayRegression, ScenarioWithinGoldenBounds)
{
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  checkParameterNames(pnh);
  std::string scenario_path;
  ASSERT_TRUE(pnh.getParam("scenario", scenario_path)) << "parameter ~scenario (scenario YAML) is required";
  const std::string package_dir = pnh.param<std::string>("package_dir", "");
  const double duration = pnh.param("duration", 0.0);
  const bool localization = pnh.param("localization", true);

  // 1. The bag, generated now.
  Scenario scenario;
  try
  {
    std::vector<std::string> roots;
    if (!package_dir.empty())
      roots.push_back(package_dir);
    scenario = loadScenario(scenario_path, roots, pnh.param("seed", -1));
  }
  catch (const std::exception& e)
  {
    FAIL() << "cannot load scenario " << scenario_path << ": " << e.what();
  }
  const RecordedBag bag = recordBag(scenario, duration);
  ASSERT_GT(bag.result.frames, 0u) << "the scenario produced no image";

  // 2. Replay through the stack, collecting its outputs (and the ground truth) live.
  RunCollector collector(nh);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ros::Publisher initial_pose_pub;
  if (localization && pnh.param("publish_initial_pose", false))
    publishInitialPose(nh, pnh, scenario, &initial_pose_pub);
  BagReplayResult played;
  ASSERT_TRUE(replay(nh, pnh, bag, localization, &played)) << "interrupted or failed";
  waitForCollector(collector, played.images, localization);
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
  printScore(format("[score] vision: %zu images, %zu detections, %zu paired with a true lamp, %zu false, %zu true lamps "
                    "missed, centre error mean %.3f px max %.3f px\n",
                    vision.images, vision.detections, vision.pixel_pairs, vision.false_detections, vision.missed,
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

  // 5. Golden bounds (only those given), and parity with the offline pipeline.
  const ScoreBounds bounds = boundsFrom(pnh);
  if (anyLocalizationBound(bounds))
  {
    ASSERT_TRUE(localization) << "localization bounds given with ~localization false";
    for (const auto& violation : checkBounds(score, bounds))
      ADD_FAILURE() << scenario.name << ": " << violation;
  }
  checkVisionBounds(pnh, vision);
  if (pnh.param("offline_parity", false))
  {
    EXPECT_TRUE(localization) << "~offline_parity compares localization outputs";
    checkOfflineParity(pnh, scenario, duration, data);
  }

  if (pnh.param("keep_bag", false))
    printScore(format("[score] bag kept: %s\n", bag.path.c_str()));
  else
  {
    std::error_code ec;
    std::filesystem::remove_all(bag.dir, ec);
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
