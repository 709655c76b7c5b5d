// Offline scenario runs (eval/offline_run.h): a short drive under the lamps of the L corridor
// localizes to the centimetre with every frame answered and no wrong label; the config readers
// map the shipped YAML keys and reject unknown keys and wrong types naming them.
#include "ceiling_lamp_nav/eval/offline_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace ceiling_lamp_nav
{
namespace
{

const std::string kSource = CLN_SOURCE_DIR;

// Along y under L06..L07 of maps/l_corridor.yaml (the first experiment of the paper's Table I,
// cut short), yuv422 so that the luminance extraction runs, odometry drifting 0.5 deg/m.
std::string shortScenario(double to_y)
{
  return "name: offline_short\n"
         "map: " + kSource + "/maps/l_corridor.yaml\n"
         "seed: 61\n"
         "start: {x: 12.0, y: 1.0, yaw_deg: 90}\n"
         "odometry_errors: {yaw_drift_deg_per_m: 0.5, slip_sigma: 0.001, ticks_per_rev: 4096}\n"  // the shipped config's robot
         "camera:\n"
         "  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 5}}\n"
         "  mode: high\n"
         "  encoding: yuv422\n"
         "  delay: 0.05\n"
         "  exposure: {auto: true}\n"
         "path:\n"
         "  - {x: 12.0, y: " + std::to_string(to_y) + ", speed: 0.3}\n";
}

class TempDir
{
public:
  TempDir()
  {
    char tmpl[] = "/tmp/cln_offline_test_XXXXXX";
    const char* d = mkdtemp(tmpl);
    if (d)
      path_ = d;
  }
  ~TempDir()
  {
    std::error_code ec;
    if (!path_.empty())
      std::filesystem::remove_all(path_, ec);
  }
  std::string write(const std::string& name, const std::string& text) const
  {
    const std::string p = path_ + "/" + name;
    std::ofstream(p) << text;
    return p;
  }
  bool ok() const { return !path_.empty(); }

private:
  std::string path_;
};

OfflineRunOptions shippedOptions(const Scenario& sc)
{
  OfflineRunOptions o;
  o.scenario = &sc;
  YamlProblems lp(kSource + "/config/localization.yaml"), vp(kSource + "/config/vision.yaml");
  o.localization = loadLocalizationParams(lp.file(), lp);
  o.vision = loadVisionParams(vp.file(), vp);
  EXPECT_TRUE(lp.ok() && vp.ok()) << lp.joinedErrors() << vp.joinedErrors();
  return o;
}

TEST(OfflineRun, ShortDriveLocalizesEveryFrameToTheCentimetre)
{
  const Scenario sc = loadScenarioFromString(shortScenario(4.6), "offline_short.yaml", kSource + "/test");
  const OfflineRunOptions options = shippedOptions(sc);
  const OfflineRunResult run = runOffline(options);
  const OfflineRunCounts& c = run.counts;

  EXPECT_TRUE(c.path_done) << "the 3.6 m path was not completed in " << c.sim_seconds << " s";
  ASSERT_GT(c.frames, 40u);
  EXPECT_EQ(run.data.estimate.size(), c.frames) << "one estimate per frame";
  EXPECT_EQ(run.data.lamps.size(), c.frames) << "one labelled-lamp image per frame";
  EXPECT_EQ(run.data.truth_lamps.size(), c.frames);
  EXPECT_EQ(c.processed, c.frames) << c.unprocessed << " frames were not processed by the localizer";
  EXPECT_EQ(c.lost_frames, 0u);
  EXPECT_GT(c.encoder_samples, c.frames * 5);
  for (const StampedPose2d& e : run.data.estimate)
  {
    ASSERT_TRUE(e.has_covariance) << "estimate at " << e.t << " without covariance";
    ASSERT_GT(e.covariance(0, 0), 0.0);
  }
  // Stamps of estimates and truth lamps pair image by image.
  for (std::size_t i = 0; i < run.data.estimate.size(); ++i)
    ASSERT_EQ(run.data.estimate[i].t, run.data.truth_lamps[i].t);

  EXPECT_GT(c.lamps_detected, c.frames / 2) << "lamps are in view most of the time";
  EXPECT_GT(c.lamps_labelled, c.lamps_detected / 2);

  const RunScore score = scoreRun(run.data);
  EXPECT_EQ(score.trajectory.n_matched, c.frames);
  EXPECT_LT(score.trajectory.position.rmse, 0.02) << formatReport(score);
  EXPECT_LT(score.trajectory.position.max_abs, 0.05) << formatReport(score);
  EXPECT_LT(score.trajectory.yaw.max_abs, 2.0 * M_PI / 180.0);
  EXPECT_EQ(score.lamps.wrong, 0u) << formatReport(score);
  EXPECT_GT(score.lamps.right, c.frames / 2);
  EXPECT_GT(score.trajectory.nees.n, 0u);
  EXPECT_TRUE(std::isfinite(score.trajectory.nees.average));
}

// With degraded_sigma (0.5 mm) between the filter's sigma under a lamp (~0.3 mm) and its start
// sigma, the state starts DEGRADED, goes OK under the lamps and DEGRADED again as the sigma grows: each change is logged once, in order, with the reason
// of the state entered (none for OK), as scoreStates() counts them.
TEST(OfflineRun, StateChangesAreLoggedWithTheirReasons)
{
  const Scenario sc = loadScenarioFromString(shortScenario(4.6), "offline_short.yaml", kSource + "/test");
  OfflineRunOptions options = shippedOptions(sc);
  options.localization.filter.health.degraded_sigma = 0.0005;
  options.localization.filter.health.recover_sigma = 0.0004;
  options.localization.filter.health.min_dwell = 0.0;
  const OfflineRunResult run = runOffline(options);
  const StateScore states = scoreStates(run.data.states);
  std::string log;
  for (const std::string& change : run.state_changes)
    log += change + "\n";
  double lo = 1e9, hi = 0.0;
  for (const StampedPose2d& e : run.data.estimate)
  {
    const double sg = std::sqrt(std::max(e.covariance(0, 0), e.covariance(1, 1)));
    lo = std::min(lo, sg);
    hi = std::max(hi, sg);
  }
  ASSERT_GE(states.changes, 2u) << "expected DEGRADED and OK again (sigma " << lo << " .. " << hi << "):\n" << log;
  ASSERT_EQ(run.state_changes.size(), states.changes) << log;
  bool degraded_with_reason = false, ok_without_reason = false;
  for (const std::string& change : run.state_changes)
  {
    degraded_with_reason |= change.find("OK -> DEGRADED: position uncertainty") != std::string::npos;
    ok_without_reason |= change.size() >= 14 && change.compare(change.size() - 14, 14, "DEGRADED -> OK") == 0;
  }
  EXPECT_TRUE(degraded_with_reason) << log;
  EXPECT_TRUE(ok_without_reason) << log;
}

TEST(OfflineRun, SeedOverrideChangesTheRunAndSameSeedRepeatsIt)
{
  const Scenario sc = loadScenarioFromString(shortScenario(2.2), "offline_short.yaml", kSource + "/test");
  OfflineRunOptions options = shippedOptions(sc);
  options.seed = 5;
  const OfflineRunResult a = runOffline(options);
  const OfflineRunResult b = runOffline(options);
  options.seed = 6;
  const OfflineRunResult c = runOffline(options);
  ASSERT_FALSE(a.data.estimate.empty());
  ASSERT_EQ(a.data.estimate.size(), b.data.estimate.size());
  for (std::size_t i = 0; i < a.data.estimate.size(); ++i)
  {
    EXPECT_EQ(a.data.estimate[i].x, b.data.estimate[i].x);
    EXPECT_EQ(a.data.estimate[i].y, b.data.estimate[i].y);
  }
  // The seed drives the wheel slip and the image noise (the true path is scripted): the estimate moves.
  ASSERT_EQ(a.data.estimate.size(), c.data.estimate.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.data.estimate.size(); ++i)
    differs = differs || a.data.estimate[i].x != c.data.estimate[i].x || a.data.estimate[i].y != c.data.estimate[i].y;
  EXPECT_TRUE(differs) << "seeds 5 and 6 gave the same estimate";
}

TEST(OfflineRun, NoScenarioIsAnError)
{
  OfflineRunOptions options;
  EXPECT_THROW(runOffline(options), std::invalid_argument);
}

TEST(OfflineConfig, LocalizationKeysMapToTheirFields)
{
  TempDir dir;
  ASSERT_TRUE(dir.ok());
  const std::string f = dir.write("loc.yaml",
                                  "mode: reset\n"
                                  "map_frame: world\n"             // ROS-only: read, unused offline
                                  "gate_probability: 0.95\n"
                                  "iterations: 2\n"
                                  "estimate_odometry_bias: false\n"
                                  "reliability_floor: 0.3\n"       // key differs from the field name
                                  "height_sigma: 0.004\n"
                                  "initial_sigma_xy: 0.05\n");
  YamlProblems p(f);
  const LocalizationNodeParams c = loadLocalizationParams(f, p);
  EXPECT_TRUE(p.ok()) << p.joinedErrors();
  EXPECT_EQ(c.filter.mode, CorrectionMode::Reset);
  EXPECT_EQ(c.map_frame, "world");
  EXPECT_DOUBLE_EQ(c.filter.association.gate_probability, 0.95);
  EXPECT_EQ(c.filter.iterations, 2);
  EXPECT_FALSE(c.filter.estimate_odometry_bias);
  EXPECT_DOUBLE_EQ(c.filter.noise.min_reliability, 0.3);
  EXPECT_DOUBLE_EQ(c.filter.noise.height_sigma, 0.004);
  EXPECT_DOUBLE_EQ(c.front_end.initial_sigma_xy, 0.05);
  // untouched keys keep the defaults
  EXPECT_DOUBLE_EQ(c.filter.association.candidate_radius, LocalizerParams{}.association.candidate_radius);

  LocalizationNodeParams s = c;
  YamlProblems sets("--set");
  localizationParamTable().applyText("candidate_radius", "2.5", s, sets);
  localizationParamTable().applyText("mode", "filter", s, sets);
  EXPECT_TRUE(sets.ok()) << sets.joinedErrors();
  EXPECT_DOUBLE_EQ(s.filter.association.candidate_radius, 2.5);
  EXPECT_EQ(s.filter.mode, CorrectionMode::Filter);
}

TEST(OfflineConfig, UnknownKeysAndBadValuesAreRejectedNamingFileKeyAndLine)
{
  TempDir dir;
  ASSERT_TRUE(dir.ok());
  const std::string f = dir.write("loc.yaml", "gate_probability: 0.99\nodom_sigma_bogus_per_sqrt_m: 0.01\n"
                                              "iterations: three\nmode: kalman\n");
  YamlProblems p(f);
  loadLocalizationParams(f, p);
  ASSERT_EQ(p.errors().size(), 3u) << p.joinedErrors();
  EXPECT_EQ(p.errors()[0].rfind(f + ": odom_sigma_bogus_per_sqrt_m: unknown key", 0), 0u) << p.errors()[0];
  EXPECT_NE(p.errors()[0].find("(line 2)"), std::string::npos) << p.errors()[0];
  EXPECT_EQ(p.errors()[1], f + ": iterations: expected an integer, got \"three\" (line 3)");
  EXPECT_EQ(p.errors()[2], f + ": mode: must be one of filter, reset, got \"kalman\" (line 4)");

  LocalizationNodeParams c;
  YamlProblems sets("--set");
  localizationParamTable().applyText("no_such_key", "1", c, sets);
  ASSERT_EQ(sets.errors().size(), 1u);
  EXPECT_EQ(sets.errors()[0].rfind("--set: no_such_key: unknown key", 0), 0u) << sets.errors()[0];

  const std::string v = dir.write("vision.yaml", "min_area: 100\ntracker_gate_pixels: 12\n");
  YamlProblems vp(v);
  loadVisionParams(v, vp);
  ASSERT_EQ(vp.errors().size(), 1u) << vp.joinedErrors();
  EXPECT_EQ(vp.errors()[0].rfind(v + ": tracker_gate_pixels: unknown key (expected one of: queue_size, ", 0), 0u)
      << vp.errors()[0];
  EXPECT_NE(vp.errors()[0].find("tracker_gate_px"), std::string::npos) << vp.errors()[0];

  YamlProblems missing("/nonexistent_cln_dir/localization.yaml");
  loadLocalizationParams(missing.file(), missing);
  EXPECT_FALSE(missing.ok());
}

TEST(OfflineConfig, VisionKeysAsTheNodeletReadsThem)
{
  TempDir dir;
  ASSERT_TRUE(dir.ok());
  const std::string f = dir.write("vision.yaml",
                                  "queue_size: 9\n"            // ROS-only
                                  "threshold: 999\n"           // dynamic_reconfigure clamps to 255
                                  "adaptive_threshold: false\n"
                                  "min_area: 5000\n"
                                  "max_area: 100\n"            // put in order: max(min_area, max_area)
                                  "tracker_gate_px: 12\n"
                                  "tracker_max_coast_frames: 4\n");
  YamlProblems p(f);
  const VisionNodeParams c = loadVisionParams(f, p);
  EXPECT_TRUE(p.ok()) << p.joinedErrors();
  ASSERT_EQ(p.warnings().size(), 1u);
  EXPECT_EQ(p.warnings()[0], f + ": threshold: 999 is outside in [1, 255], clamped to 255 (line 2)");
  EXPECT_EQ(c.queue_size, 9);
  EXPECT_EQ(c.detector.threshold, 255);
  EXPECT_FALSE(c.detector.adaptive_threshold);
  EXPECT_DOUBLE_EQ(c.detector.min_area, 5000.0);
  EXPECT_DOUBLE_EQ(c.detector.max_area, 5000.0);
  EXPECT_DOUBLE_EQ(c.tracker.gate_px, 12.0);
  EXPECT_EQ(c.tracker.max_coast_frames, 4);
}

}  // namespace
}  // namespace ceiling_lamp_nav
