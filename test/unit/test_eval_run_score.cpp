// Scoring library on synthetic trajectories and lamp labels with known answers.
#include "ceiling_lamp_nav/eval/run_score.h"

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

using namespace ceiling_lamp_nav;

namespace
{
// Straight drive along heading `yaw` at `speed` m/s, sampled at `rate` Hz for `duration` s.
Trajectory2d straightTruth(double yaw, double speed = 0.5, double rate = 50.0, double duration = 20.0)
{
  Trajectory2d truth;
  const int n = static_cast<int>(std::lround(duration * rate));
  for (int i = 0; i <= n; ++i)
  {
    StampedPose2d p;
    p.t = 100.0 + i / rate;
    p.x = 1.0 + speed * (p.t - 100.0) * std::cos(yaw);
    p.y = -2.0 + speed * (p.t - 100.0) * std::sin(yaw);
    p.yaw = yaw;
    truth.push_back(p);
  }
  return truth;
}

// Estimates at `rate` Hz (between the truth samples), truth plus an offset in the map frame.
Trajectory2d offsetEstimate(const Trajectory2d& truth, double dx, double dy, double dyaw, double rate = 7.0)
{
  Trajectory2d est;
  for (double t = truth.front().t + 0.013; t < truth.back().t; t += 1.0 / rate)
  {
    StampedPose2d g;
    EXPECT_TRUE(interpolatePose(truth, t, 1.0, g));
    g.x += dx;
    g.y += dy;
    g.yaw = wrapAngle(g.yaw + dyaw);
    est.push_back(g);
  }
  return est;
}

RunScore withTrajectory(const TrajectoryScore& t)
{
  RunScore r;
  r.trajectory = t;
  return r;
}

RunScore withLamps(const LampScore& l)
{
  RunScore r;
  r.lamps = l;
  return r;
}
}  // namespace

TEST(RunScore, PercentileInterpolatesLikeNumpy)
{
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 50), 3.0);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4}, 50), 2.5);
  EXPECT_NEAR(percentile({0, 10}, 95), 9.5, 1e-12);
  EXPECT_DOUBLE_EQ(percentile({5, 1, 4}, 100), 5.0);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

TEST(RunScore, AxisStatsConventions)
{
  const AxisStats s = axisStats({-3.0, 1.0, 2.0});
  EXPECT_EQ(s.n, 3u);
  EXPECT_DOUBLE_EQ(s.min_abs, 1.0);  // of |e|
  EXPECT_DOUBLE_EQ(s.max_abs, 3.0);
  EXPECT_DOUBLE_EQ(s.mean, 0.0);  // signed
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(14.0 / 2.0));  // sample standard deviation (N-1)
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(14.0 / 3.0));
}

TEST(RunScore, InterpolationSlerpsYawAcrossPi)
{
  Trajectory2d truth(2);
  truth[0].t = 0.0;
  truth[0].yaw = M_PI - 0.1;
  truth[1].t = 1.0;
  truth[1].x = 2.0;
  truth[1].yaw = -M_PI + 0.1;  // 0.2 rad further, across the +-pi seam
  StampedPose2d g;
  ASSERT_TRUE(interpolatePose(truth, 0.75, 2.0, g));
  EXPECT_NEAR(g.x, 1.5, 1e-12);
  EXPECT_NEAR(wrapAngle(g.yaw - (M_PI + 0.05)), 0.0, 1e-12);
  EXPECT_FALSE(interpolatePose(truth, 0.5, 0.5, g));   // gap of 1 s > 0.5 s
  EXPECT_FALSE(interpolatePose(truth, -0.1, 2.0, g));  // before the span
  EXPECT_FALSE(interpolatePose(truth, 1.1, 2.0, g));   // after it
  EXPECT_TRUE(interpolatePose(truth, 1.0, 0.5, g));    // exact stamp: always
}

TEST(RunScore, ConstantOffsetGivesKnownErrors)
{
  const double heading = M_PI / 2.0;  // driving along +y: along-track is +y, cross-track (left) is -x
  const Trajectory2d truth = straightTruth(heading);
  const Trajectory2d est = offsetEstimate(truth, 0.010, -0.020, 0.01);
  const TrajectoryScore s = scoreTrajectory(est, truth);
  ASSERT_EQ(s.n_matched, est.size());
  EXPECT_EQ(s.n_unmatched, 0u);
  const double norm = std::hypot(0.010, 0.020);
  EXPECT_NEAR(s.position.rmse, norm, 1e-12);
  EXPECT_NEAR(s.position.p95_abs, norm, 1e-12);
  EXPECT_NEAR(s.position.max_abs, norm, 1e-12);
  EXPECT_NEAR(s.x.mean, 0.010, 1e-12);
  EXPECT_NEAR(s.x.std, 0.0, 1e-12);
  EXPECT_NEAR(s.y.mean, -0.020, 1e-12);
  EXPECT_NEAR(s.y.min_abs, 0.020, 1e-12);
  EXPECT_NEAR(s.along.mean, -0.020, 1e-12);
  EXPECT_NEAR(s.cross.mean, -0.010, 1e-12);
  EXPECT_NEAR(s.yaw.mean, 0.01, 1e-12);
  EXPECT_NEAR(s.path_length, 0.5 * s.duration, 1e-9);
  // A constant position offset has no relative error; the constant yaw offset of 0.01 rad turns
  // the relative motion, seen in the estimate's frame, by 0.01 rad: 2 sin(0.005) = 1.0% of it.
  ASSERT_EQ(s.rpe.size(), 2u);
  for (const RpeStats& r : s.rpe)
  {
    EXPECT_GT(r.n, 0u);
    EXPECT_NEAR(r.trans_mean_pct, 100.0 * 2.0 * std::sin(0.005), 1e-6) << r.segment;
    EXPECT_NEAR(r.rot_mean_deg_per_m, 0.0, 1e-9) << r.segment;
  }
}

TEST(RunScore, UnmatchedEstimatesAreCountedNotScored)
{
  const Trajectory2d truth = straightTruth(0.0, 0.5, 50.0, 5.0);
  Trajectory2d est = offsetEstimate(truth, 0.0, 0.0, 0.0);
  StampedPose2d before = est.front(), after = est.back();
  before.t = truth.front().t - 1.0;
  after.t = truth.back().t + 1.0;
  before.x += 100.0;  // would ruin the RMSE if it were scored
  est.insert(est.begin(), before);
  est.push_back(after);
  const TrajectoryScore s = scoreTrajectory(est, truth);
  EXPECT_EQ(s.n_unmatched, 2u);
  EXPECT_EQ(s.n_matched, est.size() - 2);
  EXPECT_NEAR(s.position.max_abs, 0.0, 1e-12);
  ScoreBounds b;
  b.max_unmatched_fraction = 0.01;
  EXPECT_EQ(checkBounds(withTrajectory(s), b).size(), 1u);
}

TEST(RunScore, RelativePoseErrorOfScaleAndHeadingDrift)
{
  const Trajectory2d truth = straightTruth(0.3, 0.5, 50.0, 40.0);  // 20 m
  // Estimate 1% too long (odometry scale error): translation RPE 1% for any segment.
  Trajectory2d est;
  for (const StampedPose2d& g : truth)
  {
    StampedPose2d e = g;
    e.x = truth.front().x + 1.01 * (g.x - truth.front().x);
    e.y = truth.front().y + 1.01 * (g.y - truth.front().y);
    est.push_back(e);
  }
  TrajectoryScore s = scoreTrajectory(est, truth);
  ASSERT_EQ(s.rpe.size(), 2u);
  for (const RpeStats& r : s.rpe)
  {
    EXPECT_NEAR(r.trans_mean_pct, 1.0, 0.03) << r.segment;
    EXPECT_NEAR(r.rot_mean_deg_per_m, 0.0, 1e-9) << r.segment;
  }
  // A yaw drift of 1 deg per metre of travel shows as 1 deg/m.
  for (std::size_t i = 0; i < est.size(); ++i)
  {
    est[i] = truth[i];
    const double s_travelled = 0.5 * (truth[i].t - truth.front().t);
    est[i].yaw = wrapAngle(truth[i].yaw + s_travelled * M_PI / 180.0);
  }
  s = scoreTrajectory(est, truth);
  for (const RpeStats& r : s.rpe)
    EXPECT_NEAR(r.rot_mean_deg_per_m, 1.0, 0.02) << r.segment;
}

namespace
{
// Estimates whose errors are drawn from N(0, P_true) while reporting covariance P_reported.
Trajectory2d gaussianEstimate(const Trajectory2d& truth, const Eigen::Matrix3d& P_true, const Eigen::Matrix3d& P_reported,
                              unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Matrix3d L = P_true.llt().matrixL();
  Trajectory2d est;
  for (const StampedPose2d& g : truth)
  {
    const Eigen::Vector3d e = L * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    StampedPose2d p = g;
    p.x += e(0);
    p.y += e(1);
    p.yaw = wrapAngle(p.yaw + e(2));
    p.has_covariance = true;
    p.covariance = P_reported;
    est.push_back(p);
  }
  return est;
}

Eigen::Matrix3d testCovariance()
{
  Eigen::Matrix3d P;
  P << 1e-4, 3e-5, 1e-5,  //
      3e-5, 4e-4, -2e-5,  //
      1e-5, -2e-5, 3e-4;
  return P;
}
}  // namespace

TEST(RunScore, ConsistentGaussianNeesWithinBounds)
{
  const Trajectory2d truth = straightTruth(1.0, 0.5, 50.0, 20.0);  // 1001 samples
  const Eigen::Matrix3d P = testCovariance();
  int consistent = 0;
  for (unsigned seed = 1; seed <= 20; ++seed)
  {
    const TrajectoryScore s = scoreTrajectory(gaussianEstimate(truth, P, P, seed), truth);
    ASSERT_EQ(s.nees.n, truth.size());
    EXPECT_NEAR(s.nees.average, 3.0, 0.35);
    EXPECT_NEAR(s.nees.lower, 2.850, 0.005);  // chi2inv(0.025, 3003) / 1001
    EXPECT_NEAR(s.nees.upper, 3.154, 0.005);  // chi2inv(0.975, 3003) / 1001
    consistent += s.nees.consistent ? 1 : 0;
  }
  // 95% bounds: about 19 of 20 runs inside; fewer than 16 would be very unlikely (p < 0.3%).
  EXPECT_GE(consistent, 16);
}

TEST(RunScore, AutocorrelationTimeOfWhiteAndAr1Series)
{
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  std::vector<double> white(20000), ar(20000);
  const double phi = 0.8;  // AR(1): tau = (1 + phi) / (1 - phi) = 9
  double a = 0.0;
  for (std::size_t i = 0; i < white.size(); ++i)
  {
    white[i] = n01(rng);
    a = phi * a + n01(rng);
    ar[i] = a;
  }
  EXPECT_NEAR(integratedAutocorrelationTime(white), 1.0, 0.15);
  EXPECT_NEAR(integratedAutocorrelationTime(ar), 9.0, 1.2);
  EXPECT_EQ(integratedAutocorrelationTime({ 1.0, 2.0 }), 1.0);           // too short
  EXPECT_EQ(integratedAutocorrelationTime({ 2.0, 2.0, 2.0, 2.0, 2.0 }), 1.0);  // constant
}

TEST(RunScore, CorrelatedErrorsWidenTheEffectiveNeesBounds)
{
  // A consistent estimator whose errors persist over many samples (slowly varying, as a lamp's
  // detection error over the frames it is seen in): the samples are chi-square(3) each, but far
  // from independent, so the iid bounds are too narrow and the effective ones are not.
  const Trajectory2d truth = straightTruth(1.0, 0.5, 50.0, 20.0);  // 1001 samples
  const Eigen::Matrix3d P = testCovariance();
  const Eigen::LLT<Eigen::Matrix3d> llt(P);
  std::mt19937 rng(11);
  std::normal_distribution<double> n01;
  const double phi = 0.95;
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  int iid_ok = 0, eff_ok = 0, runs = 0;
  for (int run = 0; run < 20; ++run, ++runs)
  {
    Trajectory2d est = truth;
    for (std::size_t i = 0; i < est.size(); ++i)
    {
      const Eigen::Vector3d z(n01(rng), n01(rng), n01(rng));
      w = i == 0 ? z : Eigen::Vector3d(phi * w + std::sqrt(1.0 - phi * phi) * z);  // unit-variance AR(1)
      const Eigen::Vector3d e = llt.matrixL() * w;
      est[i].x += e(0);
      est[i].y += e(1);
      est[i].yaw += e(2);
      est[i].has_covariance = true;
      est[i].covariance = P;
    }
    const TrajectoryScore s = scoreTrajectory(est, truth);
    EXPECT_GT(s.nees.autocorrelation_time, 5.0);
    EXPECT_LT(s.nees.effective_n, 0.2 * static_cast<double>(s.nees.n));
    EXPECT_LT(s.nees.lower_effective, s.nees.lower);
    EXPECT_GT(s.nees.upper_effective, s.nees.upper);
    iid_ok += s.nees.consistent ? 1 : 0;
    eff_ok += s.nees.consistent_effective ? 1 : 0;
  }
  EXPECT_GE(eff_ok, runs - 3) << "the effective bounds hold a consistent estimator";
  EXPECT_LT(iid_ok, eff_ok) << "the iid bounds reject it more often";
}

TEST(RunScore, OverAndUnderconfidentNeesOutsideBounds)
{
  const Trajectory2d truth = straightTruth(1.0);
  const Eigen::Matrix3d P = testCovariance();
  const TrajectoryScore over = scoreTrajectory(gaussianEstimate(truth, P, 0.5 * P, 7), truth);
  EXPECT_NEAR(over.nees.average, 6.0, 0.6);
  EXPECT_FALSE(over.nees.consistent);
  EXPECT_FALSE(over.nees.consistent_effective);
  EXPECT_GT(over.nees.average, over.nees.upper);
  const TrajectoryScore under = scoreTrajectory(gaussianEstimate(truth, P, 2.0 * P, 7), truth);
  EXPECT_NEAR(under.nees.average, 1.5, 0.2);
  EXPECT_FALSE(under.nees.consistent);
  EXPECT_FALSE(under.nees.consistent_effective);
  EXPECT_LT(under.nees.average, under.nees.lower);
  ScoreBounds b;
  b.require_nees_consistent = true;
  const auto v = checkBounds(withTrajectory(over), b);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].find("nees_consistent"), std::string::npos) << v[0];
}

TEST(RunScore, SingularAndMissingCovarianceAreSkippedAndCounted)
{
  const Trajectory2d truth = straightTruth(0.0, 0.5, 50.0, 2.0);
  Trajectory2d est = gaussianEstimate(truth, testCovariance(), testCovariance(), 3);
  est[0].covariance.setZero();
  est[1].covariance(2, 2) = 0.0;
  est[1].covariance(0, 2) = est[2].covariance(2, 0) = 0.0;
  est[1].covariance(1, 2) = est[1].covariance(2, 1) = 0.0;
  est[2].covariance(0, 0) = NAN;
  est[3].has_covariance = false;
  const TrajectoryScore s = scoreTrajectory(est, truth);
  EXPECT_EQ(s.nees.n_singular, 3u);
  EXPECT_EQ(s.nees.n_without_covariance, 1u);
  EXPECT_EQ(s.nees.n, est.size() - 4);
  EXPECT_TRUE(std::isfinite(s.nees.average));
}

TEST(RunScore, LampLabelsWithPixelTruth)
{
  std::vector<ImageLamps> truth = {
      {1.0, {{"L01", 100, 80}, {"L02", 250, 90}}},
      {2.0, {{"L02", 120, 70}}},
      {3.0, {{"L03", 60, 60}}},
      {4.0, {{"L04", 60, 60}}},  // no output for this image
  };
  std::vector<ImageLamps> labelled = {
      {1.0, {{"L01", 101, 80}, {"", 250, 93}}},           // right (1 px), not labelled (3 px)
      {2.0, {{"L03", 120, 72}, {"L09", 300, 200}}},        // wrong (2 px), a non-lamp labelled: wrong + false
      {3.0, {{"", 10, 10}}},                               // an unlabelled false detection; L03 missed
      {5.0, {{"L05", 10, 10}}},                            // no truth for this stamp
  };
  const LampScore s = scoreLamps(labelled, truth);
  EXPECT_TRUE(s.has_truth);
  EXPECT_TRUE(s.has_pixel_truth);
  EXPECT_EQ(s.images, 4u);
  EXPECT_EQ(s.detections, 6u);
  EXPECT_EQ(s.labelled, 4u);
  EXPECT_EQ(s.right, 1u);
  EXPECT_EQ(s.wrong, 2u);
  EXPECT_EQ(s.not_labelled, 1u);
  EXPECT_EQ(s.false_detections, 2u);
  EXPECT_EQ(s.missed, 1u);
  EXPECT_EQ(s.images_without_truth, 1u);
  EXPECT_EQ(s.truth_images_without_output, 1u);
  EXPECT_EQ(s.pixel_pairs, 3u);
  EXPECT_NEAR(s.pixel_error_mean, 2.0, 1e-12);
  EXPECT_NEAR(s.pixel_error_max, 3.0, 1e-12);
  ASSERT_EQ(s.wrong_examples.size(), 2u);
  EXPECT_NE(s.wrong_examples[0].find("labelled L03, truth L02"), std::string::npos) << s.wrong_examples[0];
  ScoreBounds b;
  b.max_wrong_labels = 0;
  const auto v = checkBounds(withLamps(s), b);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], "max_wrong_labels: wrongly labelled lamps 2 > 0");
}

TEST(RunScore, LampLabelsWithIdTruthOnly)
{
  std::vector<ImageLamps> truth = {{1.0, {{"L01"}, {"L02"}}}, {2.0, {{"L02"}}}};
  std::vector<ImageLamps> labelled = {{1.0, {{"L02", 5, 5}, {"", 50, 5}}}, {2.0, {{"L02", 5, 5}, {"L02", 9, 9}}}};
  const LampScore s = scoreLamps(labelled, truth);
  EXPECT_FALSE(s.has_pixel_truth);
  EXPECT_EQ(s.right, 2u);
  EXPECT_EQ(s.wrong, 1u);  // L02 claimed twice in image 2
  EXPECT_EQ(s.not_labelled, 1u);
  EXPECT_EQ(s.pixel_pairs, 0u);
}

TEST(RunScore, NoLampTruthCountsOnlyLabels)
{
  const LampScore s = scoreLamps({{1.0, {{"L01", 1, 1}, {"", 2, 2}}}}, {});
  EXPECT_FALSE(s.has_truth);
  EXPECT_EQ(s.labelled, 1u);
  EXPECT_EQ(s.right + s.wrong, 0u);
  ScoreBounds b;
  b.max_wrong_labels = 0;
  ASSERT_EQ(checkBounds(withLamps(s), b).size(), 1u);  // a bound on labels without truth cannot pass
}

TEST(RunScore, BoundsNameWhatIsViolated)
{
  const Trajectory2d truth = straightTruth(0.0);
  RunScore score;
  score.trajectory = scoreTrajectory(offsetEstimate(truth, 0.012, 0.0, 0.0), truth);
  ScoreBounds b;
  b.max_rmse = 0.010;
  b.max_error = 0.050;
  b.max_yaw_error = 1.0 * M_PI / 180.0;
  const auto v = checkBounds(score, b);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], "max_rmse: position RMSE 12 mm > 10 mm");
  b.max_rmse = 0.013;
  EXPECT_TRUE(checkBounds(score, b).empty());
  // An empty run fails every bound it is given.
  EXPECT_EQ(checkBounds(RunScore{}, b).size(), 3u);
  EXPECT_EQ(checkBounds(withTrajectory(scoreTrajectory({}, truth)), b).size(), 3u);
}

TEST(RunScore, ReportLinesAreTaggedAndJsonHasTheFigures)
{
  const Trajectory2d truth = straightTruth(0.0);
  RunData data;
  data.truth = truth;
  data.estimate = gaussianEstimate(truth, testCovariance(), testCovariance(), 5);
  data.lamps = {{100.0, {{"L01", 10, 10}}}};
  data.truth_lamps = {{100.0, {{"L01", 10.5, 10}}}};
  const RunScore score = scoreRun(data);
  const std::string report = formatReport(score);
  std::istringstream lines(report);
  std::string line;
  int n = 0;
  while (std::getline(lines, line))
  {
    EXPECT_EQ(line.rfind("[score] ", 0), 0u) << line;
    ++n;
  }
  EXPECT_GE(n, 12);
  EXPECT_NE(report.find("NEES (3 DOF)"), std::string::npos);
  EXPECT_NE(report.find("1 right, 0 wrong"), std::string::npos) << report;
  const std::string json = toJson(score, {"max_rmse: \"quoted\""});
  EXPECT_NE(json.find("\"rmse\": "), std::string::npos);
  EXPECT_NE(json.find("\"passed\": false"), std::string::npos);
  EXPECT_NE(json.find("\\\"quoted\\\""), std::string::npos);
  EXPECT_EQ(json.find("nan"), std::string::npos);
}

TEST(RunScore, TumLineFormat)
{
  StampedPose2d p;
  p.t = 1234.5;
  p.x = 1.25;
  p.y = -0.5;
  p.yaw = M_PI / 2.0;
  EXPECT_EQ(tumLine(p), "1234.500000000 1.250000000 -0.500000000 0 0 0 0.707106781 0.707106781");
  std::ostringstream out;
  writeTum(out, {p, p});
  const std::string s = out.str();
  EXPECT_EQ(s.rfind("# timestamp tx ty tz qx qy qz qw\n", 0), 0u);
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 3);
}

TEST(RunScore, StateChangesCountEveryChangeAndPerMinute)
{
  using ceiling_lamp_nav::StampedState;
  std::vector<StampedState> s = { { 0.0, "OK" },  { 10.0, "OK" },   { 20.0, "DEGRADED" }, { 30.0, "OK" },
                                  { 40.0, "LOST" }, { 50.0, "LOST" }, { 60.0, "OK" } };
  const ceiling_lamp_nav::StateScore a = ceiling_lamp_nav::scoreStates(s);
  EXPECT_TRUE(a.has_states);
  EXPECT_EQ(a.changes, 4u);
  EXPECT_DOUBLE_EQ(a.duration, 60.0);
  EXPECT_DOUBLE_EQ(a.changes_per_minute, 4.0);
  EXPECT_EQ(a.ok, 4u);
  EXPECT_EQ(a.degraded, 1u);
  EXPECT_EQ(a.lost, 2u);
  EXPECT_FALSE(ceiling_lamp_nav::scoreStates({}).has_states);

  ceiling_lamp_nav::RunData data;
  data.states = s;
  ceiling_lamp_nav::RunScore score = ceiling_lamp_nav::scoreRun(data);
  ceiling_lamp_nav::ScoreBounds b;
  b.max_state_changes = 4;
  b.max_state_changes_per_minute = 4.0;
  std::vector<std::string> v = ceiling_lamp_nav::checkBounds(score, b);
  EXPECT_TRUE(v.empty()) << v.front();
  b.max_state_changes = 3;
  b.max_state_changes_per_minute = 3.5;
  v = ceiling_lamp_nav::checkBounds(score, b);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NE(v[0].find("max_state_changes"), std::string::npos);
  EXPECT_NE(v[1].find("per minute"), std::string::npos);
  EXPECT_NE(ceiling_lamp_nav::formatReport(score).find("4 changes in 60.00 s (4.00 per minute)"), std::string::npos);
  EXPECT_NE(ceiling_lamp_nav::toJson(score).find("\"changes_per_minute\": 4"), std::string::npos);
  data.states.clear();
  score = ceiling_lamp_nav::scoreRun(data);
  EXPECT_EQ(ceiling_lamp_nav::checkBounds(score, b).size(), 1u);  // no states to count
}
