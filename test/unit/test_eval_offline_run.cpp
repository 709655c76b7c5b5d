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
  o.localization = loadLocalizationConfig(kSource + "/config/localization.yaml");
  o.vision = loadVisionConfig(kSource + "/config/vision.yaml");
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

TEST(OfflineConfig, ShippedFilesLoad)
{
  EXPECT_NO_THROW(loadLocalizationConfig(kSource + "/config/localization.yaml"));
  EXPECT_NO_THROW(loadVisionConfig(kSource + "/config/vision.yaml"));
}

TEST(OfflineConfig, LocalizationKeysMapToTheirFields)
{
  TempDir dir;
  ASSERT_TRUE(dir.ok());
  const std::string f = dir.write("loc.yaml",
                                  "mode: reset\n"
                                  "map_frame: world\n"             // ROS-only: accepted, ignored
                                  "gate_probability: 0.95\n"
                                  "iterations: 2\n"
                                  "estimate_odometry_bias: false\n"
                                  "reliability_floor: 0.3\n"       // key differs from the field name
                                  "height_sigma: 0.004\n"
                                  "initial_sigma_xy: 0.05\n");
  const LocalizationConfig c = loadLocalizationConfig(f);
  EXPECT_EQ(c.params.mode, CorrectionMode::Reset);
  EXPECT_DOUBLE_EQ(c.params.gate_probability, 0.95);
  EXPECT_EQ(c.params.iterations, 2);
  EXPECT_FALSE(c.params.estimate_odometry_bias);
  EXPECT_DOUBLE_EQ(c.params.noise.min_reliability, 0.3);
  EXPECT_DOUBLE_EQ(c.params.noise.height_sigma, 0.004);
  EXPECT_DOUBLE_EQ(c.initial_sigma_xy, 0.05);
  // untouched keys keep the LocalizerParams defaults
  EXPECT_DOUBLE_EQ(c.params.candidate_radius, LocalizerParams{}.candidate_radius);

  LocalizationConfig s = c;
  setLocalizationKey(s, "candidate_radius", "2.5");
  EXPECT_DOUBLE_EQ(s.params.candidate_radius, 2.5);
  setLocalizationKey(s, "mode", "filter");
  EXPECT_EQ(s.params.mode, CorrectionMode::Filter);
}

TEST(OfflineConfig, UnknownKeyIsRejectedNamingFileAndKey)
{
  TempDir dir;
  ASSERT_TRUE(dir.ok());
  const std::string f = dir.write("loc.yaml", "gate_probability: 0.99\nodom_sigma_bogus_per_sqrt_m: 0.01\n");
  try
  {
    loadLocalizationConfig(f);
    FAIL() << "an unknown key was accepted";
  }
  catch (const ConfigError& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find(f), std::string::npos) << what;
    EXPECT_NE(what.find("'odom_sigma_bogus_per_sqrt_m'"), std::string::npos) << what;
  }
  LocalizationConfig c;
  try
  {
    setLocalizationKey(c, "no_such_key", "1", "--set");
    FAIL() << "an unknown --set key was accepted";
  }
  catch (const ConfigError& e)
  {
    EXPECT_NE(std::string(e.what()).find("'no_such_key'"), std::string::npos) << e.what();
  }

  const std::string v = dir.write("vision.yaml", "min_area: 100\ntracker_gate_pixels: 12\n");
  try
  {
    loadVisionConfig(v);
    FAIL() << "an unknown vision key was accepted";
  }
  catch (const ConfigError& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find(v), std::string::npos) << what;
    EXPECT_NE(what.find("'tracker_gate_pixels'"), std::string::npos) << what;
  }
}

TEST(OfflineConfig, WrongTypesAndInvalidValuesAreRejected)
{
  TempDir dir;
  ASSERT_TRUE(dir.ok());
  try
  {
    loadLocalizationConfig(dir.write("a.yaml", "iterations: three\n"));
    FAIL() << "a non-integer iterations was accepted";
  }
  catch (const ConfigError& e)
  {
    EXPECT_NE(std::string(e.what()).find("'iterations'"), std::string::npos) << e.what();
  }
  try
  {
    loadLocalizationConfig(dir.write("b.yaml", "mode: kalman\n"));
    FAIL() << "mode kalman was accepted";
  }
  catch (const ConfigError& e)
  {
    EXPECT_NE(std::string(e.what()).find("kalman"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadLocalizationConfig(dir.write("c.yaml", "gate_probability: 1.5\n")), ConfigError);
  EXPECT_THROW(loadLocalizationConfig("/nonexistent_cln_dir/localization.yaml"), ConfigError);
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
                                  "max_area: 100\n"            // paramsFromConfig: max(min_area, max_area)
                                  "tracker_gate_px: 12\n"
                                  "tracker_max_coast_frames: 4\n");
  const VisionOfflineConfig c = loadVisionConfig(f);
  EXPECT_EQ(c.detector.threshold, 255);
  EXPECT_FALSE(c.detector.adaptive_threshold);
  EXPECT_DOUBLE_EQ(c.detector.min_area, 5000.0);
  EXPECT_DOUBLE_EQ(c.detector.max_area, 5000.0);
  EXPECT_DOUBLE_EQ(c.tracker.gate_px, 12.0);
  EXPECT_EQ(c.tracker.max_coast_frames, 4);
}

}  // namespace
}  // namespace ceiling_lamp_nav
