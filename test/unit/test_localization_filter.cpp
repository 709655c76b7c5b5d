// The estimator on synthetic drives: accuracy with drifting odometry and late frames, NEES
// consistency, a dark lamp, a non-lamp, turning under a lamp, the reset mode, the pi ambiguity.
#include "localization_test_support.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

using namespace ceiling_lamp_nav;
using namespace ceiling_lamp_nav::test;

namespace
{
Eigen::Matrix3d startCov()
{
  return Eigen::Vector3d(0.02 * 0.02, 0.02 * 0.02, 0.01 * 0.01).asDiagonal();
}

//! Down the L corridor's first leg, around the corner, up the second leg.
DriveSim lDrive(double speed, double fps, int width, int height, double f)
{
  DriveSim sim;
  sim.start = { 0.0, 0.0, 0.0 };
  sim.fps = fps;
  sim.camera = makeCamera(width, height, f, 0.01);
  const double turn_w = 0.6;
  sim.segments = { { speed, 0.0, 23.6 / speed },
                   { 0.2, turn_w, (M_PI / 2) / turn_w },
                   { speed, 0.0, 10.0 / speed } };
  sim.dark = { "L5" };
  return sim;
}

}  // namespace

TEST(LampLocalizer, LCorridorHighResolutionIsAccurateDespiteDrift)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(42);
  DriveSim sim = lDrive(0.5, 10.0, 352, 288, 312.0);
  sim.run(q.map(), rng);
  LampLocalizer loc(q, honestParams());
  const RunScore sc = replay(loc, sim, startCov());
  ASSERT_GT(sc.n, 500);
  EXPECT_EQ(sc.wrong, 0);
  EXPECT_GT(sc.labelled, 500);
  EXPECT_GT(sc.final_dr_error, 0.5) << "the odometry must drift for this test to mean anything";
  EXPECT_LT(sc.rmse, 0.010);
  EXPECT_LT(sc.max_err, 0.050);
  EXPECT_LT(sc.yaw_max, 1.0 * M_PI / 180);
  EXPECT_EQ(loc.state(), LocalizationState::Ok) << loc.reason();
  std::cout << "high: rmse " << sc.rmse * 1000 << " mm, max " << sc.max_err * 1000 << " mm, yaw max "
            << sc.yaw_max * 180 / M_PI << " deg, NEES " << sc.nees_sum / sc.n << ", DR error " << sc.final_dr_error
            << " m\n";
}

TEST(LampLocalizer, LCorridorLowResolutionFast)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(7);
  DriveSim sim = lDrive(1.2, 6.0, 176, 144, 156.0);
  sim.pixel_sigma = 0.3;
  sim.run(q.map(), rng);
  LampLocalizer loc(q, honestParams());
  const RunScore sc = replay(loc, sim, startCov());
  EXPECT_EQ(sc.wrong, 0);
  EXPECT_GT(sc.labelled, 60);
  EXPECT_LT(sc.rmse, 0.020);
  EXPECT_LT(sc.max_err, 0.100);
  EXPECT_LT(sc.yaw_max, 2.0 * M_PI / 180);
  std::cout << "low: rmse " << sc.rmse * 1000 << " mm, max " << sc.max_err * 1000 << " mm, yaw max "
            << sc.yaw_max * 180 / M_PI << " deg, NEES " << sc.nees_sum / sc.n << "\n";
}

TEST(LampLocalizer, NeesIsConsistentOverMonteCarloRuns)
{
  const MapQueries q(makeLCorridor());
  double nees = 0.0;
  int n = 0;
  for (int run = 0; run < 8; ++run)
  {
    std::mt19937 rng(100 + run);
    DriveSim sim = lDrive(0.5, 10.0, 352, 288, 312.0);
    sim.segments.resize(1);
    sim.segments[0].duration = 20.0;
    sim.run(q.map(), rng);
    LampLocalizer loc(q, honestParams());
    const RunScore sc = replay(loc, sim, startCov(), 10);
    nees += sc.nees_sum;
    n += sc.n;
  }
  const double avg = nees / n;
  std::cout << "average NEES " << avg << " over " << n << " samples (3 dof)\n";
  // The samples of one run are correlated, so the per-sample bounds are not tight; the average
  // must still sit near the state dimension (3): neither overconfident nor needlessly timid.
  EXPECT_GT(avg, 1.0);
  EXPECT_LT(avg, 6.0);
}

TEST(LampLocalizer, DarkLampDoesNotShiftTheFollowingLabels)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(3);
  DriveSim sim = lDrive(0.5, 10.0, 352, 288, 312.0);
  sim.segments.resize(1);
  sim.dark = { "L3", "L4" };  // two in a row out of order: a 7.2 m gap between lamps
  sim.run(q.map(), rng);
  LampLocalizer loc(q, honestParams());
  const RunScore sc = replay(loc, sim, startCov());
  EXPECT_EQ(sc.wrong, 0);
  // The lamps after the gap carry their own ids, not the dark ones'.
  std::set<std::string> seen;
  for (const auto& r : sc.results)
    for (const auto& l : r.labels)
      if (!l.id.empty())
        seen.insert(l.id);
  EXPECT_FALSE(seen.count("L3"));
  EXPECT_FALSE(seen.count("L4"));
  EXPECT_TRUE(seen.count("L5"));
  EXPECT_TRUE(seen.count("L9"));
  EXPECT_LT(sc.max_err, 0.10);
  // During the gap the state says so: DEGRADED, and back to OK afterwards.
  bool degraded = false;
  for (const auto& r : sc.results)
    degraded |= r.state == LocalizationState::Degraded && r.reason.find("no lamp matched") != std::string::npos;
  EXPECT_TRUE(degraded);
  EXPECT_EQ(sc.results.back().state, LocalizationState::Ok);
}

TEST(LampLocalizer, NonMapBrightThingsAreRejected)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(5);
  DriveSim sim = lDrive(0.5, 10.0, 352, 288, 312.0);
  sim.segments.resize(1);
  // A skylight (too big), an exit sign (too small), and a lamp-shaped light midway between two
  // map lamps (right shape, wrong place).
  sim.extras = { { 6.0, 0.6, 2.9, 0.0, 1.8, 1.0, "" },
                 { 10.0, -0.5, 2.9, 0.0, 0.35, 0.15, "" },
                 { 14.4, 0.0, 2.9, M_PI / 2, 1.2, 0.3, "" } };
  sim.run(q.map(), rng);
  LampLocalizer loc(q, honestParams());
  const RunScore sc = replay(loc, sim, startCov());
  EXPECT_EQ(sc.non_map_labelled, 0);
  EXPECT_EQ(sc.wrong, 0);
  EXPECT_GT(loc.stats().shape_mismatch, 0u);
  EXPECT_LT(sc.max_err, 0.05);
}

TEST(LampLocalizer, TurningUnderALampResolvesThePiAmbiguity)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(11);
  DriveSim sim;
  sim.start = { 3.6, 0.0, 0.0 };  // under L2
  sim.camera = makeCamera(352, 288, 312.0, 0.0, 0.0, 0.4);  // camera on the rotation axis
  sim.segments = { { 0.0, 0.5, 4.0 * M_PI / 0.5 } };  // two full turns
  sim.run(q.map(), rng);
  LampLocalizer loc(q, honestParams());
  const RunScore sc = replay(loc, sim, startCov());
  EXPECT_EQ(sc.wrong, 0);
  EXPECT_LT(sc.yaw_max, 0.5 * M_PI / 180);
  EXPECT_LT(sc.max_err, 0.01);
}

TEST(LampLocalizer, DrivingBackwardsKeepsLabelsAndYaw)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(13);
  DriveSim sim;
  sim.start = { 12.0, 0.0, M_PI };  // facing -x: lamp axes look the same, yaw differs by pi
  sim.segments = { { -0.5, 0.0, 10.0 }, { 0.5, 0.0, 10.0 } };
  sim.run(q.map(), rng);
  LampLocalizer loc(q, honestParams());
  const RunScore sc = replay(loc, sim, startCov());
  EXPECT_EQ(sc.wrong, 0);
  EXPECT_LT(sc.yaw_max, 1.0 * M_PI / 180);
  EXPECT_LT(sc.max_err, 0.05);
}

TEST(LampLocalizer, LateFramesAreAppliedAtTheirOwnStampAndCarriedForward)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(17);
  DriveSim sim = lDrive(0.5, 10.0, 352, 288, 312.0);
  sim.segments.resize(1);
  sim.segments[0].duration = 16.0;
  sim.delay_min = sim.delay_max = 0.021;  // just after the next odometry sample (50 Hz)
  sim.run(q.map(), rng);
  DriveSim late = sim;
  for (auto& im : late.images)
    im.arrival = im.stamp + 0.45;
  LampLocalizer a(q, honestParams()), b(q, honestParams());
  const RunScore on_time = replay(a, sim, startCov());
  const RunScore delayed = replay(b, late, startCov());
  ASSERT_EQ(on_time.results.size(), delayed.results.size());
  // Same estimates whether a frame comes at once or 0.45 s late: each uses the odometry at its stamp.
  for (std::size_t i = 0; i < on_time.results.size(); ++i)
  {
    EXPECT_NEAR(on_time.results[i].pose.x, delayed.results[i].pose.x, 1e-9);
    EXPECT_NEAR(on_time.results[i].pose.y, delayed.results[i].pose.y, 1e-9);
  }
  // map->odom carries the correction to the newest odometry (0.45 s after the last image).
  const auto& last = late.odom.back();
  const Pose2d now = composePose(b.mapToOdom(), last.odom);
  EXPECT_LT(std::hypot(now.x - last.truth.x, now.y - last.truth.y), 0.02);
  EXPECT_LT(delayed.max_err, 0.05);
}

TEST(LampLocalizer, ResetModeSetsThePoseFromTheLampAndItsCovariance)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(19);
  DriveSim sim = lDrive(0.5, 10.0, 352, 288, 312.0);
  sim.segments.resize(1);
  sim.segments[0].duration = 20.0;
  sim.run(q.map(), rng);
  LocalizerParams p = honestParams();
  p.mode = CorrectionMode::Reset;
  LampLocalizer loc(q, p);
  const RunScore sc = replay(loc, sim, startCov());
  EXPECT_EQ(sc.wrong, 0);
  EXPECT_LT(sc.max_err, 0.05);
  // A reset image: its covariance is the single-lamp measurement's (mm level, independent of the prior).
  int resets = 0;
  for (const auto& r : sc.results)
    if (r.corrected)
    {
      ++resets;
      EXPECT_LT(std::sqrt(r.covariance(0, 0)), 0.02);
    }
  EXPECT_GT(resets, 100);

  // The filter does better than the paper's reset on the same data.
  LampLocalizer f(q, honestParams());
  const RunScore fs = replay(f, sim, startCov());
  EXPECT_LT(fs.rmse, sc.rmse);
  std::cout << "reset rmse " << sc.rmse * 1000 << " mm vs filter " << fs.rmse * 1000 << " mm\n";
}

TEST(LampLocalizer, ResetModeHonoursTheReliabilityThreshold)
{
  const MapQueries q(makeLCorridor());
  LocalizerParams p;
  p.mode = CorrectionMode::Reset;
  p.reset_reliability = 0.95;  // above what the synthetic detector gives (0.9)
  LampLocalizer loc(q, p);
  std::mt19937 rng(23);
  DriveSim sim = lDrive(0.5, 10.0, 352, 288, 312.0);
  sim.segments.resize(1);
  sim.segments[0].duration = 4.0;
  sim.run(q.map(), rng);
  const RunScore sc = replay(loc, sim, startCov());
  for (const auto& r : sc.results)
    EXPECT_FALSE(r.corrected);
  EXPECT_GT(sc.labelled, 10);  // still labelled
}

TEST(LampLocalizer, SeveralLampsInOneImageFuse)
{
  const MapQueries q(makeLCorridor());
  const CameraGeometry cam = makeCamera(352, 288, 250.0, 0.0, 0.0, 0.4);
  std::mt19937 rng(29);
  const Pose2d truth{ 2.4, 0.0, 0.0 };  // between L1 and L2: both in view
  LampImage img;
  img.stamp = 1.0;
  img.camera = cam;
  for (int k : { 0, 1 })
  {
    const MapLamp& l = q.map().lamps[k];
    img.lamps.push_back(*observe(cam, truth, { l.x, l.y, l.z, l.yaw, l.length, l.width, l.id }, 0.0, rng));
  }
  auto run = [&](std::size_t n) {
    LampLocalizer loc(q, honestParams());
    loc.addOdometry(0.0, { 0, 0, 0 });
    loc.addOdometry(2.0, { 0, 0, 0 });
    loc.initialize(0.0, { 2.43, 0.02, 0.01 }, Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.02 * 0.02).asDiagonal());
    LampImage one = img;
    one.lamps.resize(n);
    LocalizationResult r;
    EXPECT_TRUE(loc.processImage(one, &r));
    EXPECT_EQ(r.used, static_cast<int>(n));
    return r;
  };
  const auto r1 = run(1), r2 = run(2);
  EXPECT_LT(r2.covariance.trace(), r1.covariance.trace());
  EXPECT_LT(std::hypot(r2.pose.x - truth.x, r2.pose.y - truth.y), 0.003);
  EXPECT_LT(std::abs(r2.pose.yaw - truth.yaw), 0.002);
}

TEST(LampLocalizer, PoseFloorBoundsTheConfidenceOfAStandingRobot)
{
  // A robot standing under a lamp sees it in every frame; without a floor the position sigma
  // shrinks as 1/sqrt(frames), although the lamp map's error is the same in all of them.
  const MapQueries q(makeLCorridor());
  const CameraGeometry cam = makeCamera();
  std::mt19937 rng(31);
  const Pose2d truth{ 1.15, 0.05, 0.2 };  // under L1 (x = 1.2)
  const MapLamp& l = q.map().lamps[0];
  auto run = [&](double floor_xy, double floor_yaw) {
    LocalizerParams p = honestParams();
    p.pose_floor_sigma_xy = floor_xy;
    p.pose_floor_sigma_yaw = floor_yaw;
    LampLocalizer loc(q, p);
    loc.addOdometry(0.0, { 0, 0, 0 });
    loc.initialize(0.0, truth, Eigen::Vector3d(0.01 * 0.01, 0.01 * 0.01, 0.01 * 0.01).asDiagonal());
    LocalizationResult r;
    for (int k = 1; k <= 300; ++k)
    {
      loc.addOdometry(0.1 * k, { 0, 0, 0 });
      LampImage img;
      img.stamp = 0.1 * k;
      img.camera = cam;
      img.lamps.push_back(*observe(cam, truth, { l.x, l.y, l.z, l.yaw, l.length, l.width, l.id }, 0.05, rng));
      EXPECT_TRUE(loc.processImage(img, &r));
      EXPECT_EQ(r.used, 1);
    }
    return r.covariance;
  };
  const Eigen::Matrix3d none = run(0.0, 0.0);
  const Eigen::Matrix3d floored = run(0.0005, 0.0004);
  EXPECT_LT(std::sqrt(none(0, 0)), 0.0003) << "the unfloored sigma keeps shrinking";
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(floored.topLeftCorner<2, 2>());
  EXPECT_GE(es.eigenvalues().minCoeff(), 0.0005 * 0.0005 * (1.0 - 1e-9));
  EXPECT_GE(floored(2, 2), 0.0004 * 0.0004 * (1.0 - 1e-9));
  EXPECT_LT(std::sqrt(floored(0, 0)), 0.002) << "the floor is a floor, not an inflation";
}

TEST(LampLocalizer, BiasStatesLearnWheelRadiusAndWheelBaseErrorsWithinAFewLamps)
{
  // Odometry 2 % long in distance (wheel radius mismatch) and 2 % long in rotation (wheel base
  // error), drifting 1 deg/m: along the first leg past three lamps, then one turn in place under
  // L3 and on. The shipped priors and walks (LocalizerParams defaults of the bias block, as in
  // config/localization.yaml) must be wide enough for the bias states to learn both.
  const MapQueries q(makeLCorridor());
  LocalizerParams p = honestParams();
  p.bias_yaw_per_m_walk = p.bias_scale_walk = p.bias_rot_scale_walk = 0.0005;  // config/localization.yaml
  auto drive = [&](const std::vector<DriveSim::Segment>& segments, Eigen::Vector3d* bias, Eigen::Matrix3d* cov) {
    std::mt19937 rng(5);
    DriveSim sim;
    sim.start = { 0.0, 0.0, 0.0 };
    sim.scale_error = 0.02;
    sim.rot_scale_error = 0.02;
    sim.segments = segments;
    sim.run(q.map(), rng);
    LampLocalizer loc(q, p);
    const RunScore sc = replay(loc, sim, startCov());
    EXPECT_EQ(sc.wrong, 0);
    *bias = loc.odometryBias();
    *cov = loc.odometryBiasCovariance();
    return sc;
  };
  const double expected = 1.0 / 1.02 - 1.0;  // the correction of a 2 % long odometry
  Eigen::Vector3d b;
  Eigen::Matrix3d C;
  // Three lamps (L1, L2, L3 at 1.2, 3.6, 6.0 m): 6 m at 0.5 m/s.
  const DriveSim::Segment straight{ 0.5, 0.0, 12.0 };
  drive({ straight }, &b, &C);
  EXPECT_NEAR(b(1), expected, 0.004) << "distance scale after three lamps";
  EXPECT_NEAR(b(0), -1.0 * M_PI / 180.0 / 1.02, 0.003) << "heading drift per metre";
  EXPECT_LT(std::sqrt(C(1, 1)), 0.005);
  const DriveSim::Segment turn{ 0.0, 0.5, 2.0 * M_PI / 0.5 };
  const RunScore sc = drive({ straight, turn, { 0.5, 0.0, 6.0 } }, &b, &C);
  EXPECT_NEAR(b(2), expected, 0.004) << "rotation scale after one turn in place";
  EXPECT_NEAR(b(1), expected, 0.004);
  EXPECT_LT(sc.yaw_max, 0.5 * M_PI / 180.0);
  EXPECT_LT(sc.max_err, 0.02);
  std::cout << "learned: drift " << b(0) << " rad/m, scale " << b(1) << ", rotation scale " << b(2) << " (expected "
            << expected << "), sigmas " << std::sqrt(C(0, 0)) << ", " << std::sqrt(C(1, 1)) << ", " << std::sqrt(C(2, 2))
            << "\n";
}

namespace
{
//! One straight drive down the first leg; with `scale` != 0 every lamp centre is off by that
//! fraction of its offset from the principal point (a radial error of the detector, as a halo or
//! vignetting makes it): the error of a lamp changes slowly along its track and persists there.
RunScore persistentErrorRun(const MapQueries& q, double scale, double correlation_window, double* c_scale)
{
  std::mt19937 rng(57);
  DriveSim sim = lDrive(0.5, 10.0, 352, 288, 312.0);
  sim.pixel_sigma = 0.05;
  sim.segments.resize(1);
  sim.segments[0].duration = 40.0;
  sim.run(q.map(), rng);
  const CameraModel& k = sim.camera.intrinsics;
  for (auto& im : sim.images)
    for (auto& d : im.lamps)
    {
      d.u += scale * (d.u - k.pcx);
      d.v += scale * (d.v - k.pcy);
    }
  // The simulated odometry's own noise (its heading noise, 0.0005 rad/sqrt(s) at 0.5 m/s; no slip),
  // so that with white lamp errors the filter is consistent and its innovations white.
  LocalizerParams p = honestParams();
  p.odom_sigma_along_per_sqrt_m = 0.0003;
  p.odom_sigma_cross_per_sqrt_m = 0.0003;
  p.odom_sigma_yaw_per_sqrt_m = 0.0008;
  p.correlation_window = correlation_window;
  LampLocalizer loc(q, p);
  const RunScore sc = replay(loc, sim, startCov(), 10);
  *c_scale = loc.correlationScale();
  return sc;
}
}  // namespace

TEST(LampLocalizer, CorrelatedLampErrorsInflateTheLampVarianceAndWhiteOnesDoNot)
{
  // A lamp's error that persists over its track is not averaged out by seeing it in 20 images:
  // the track's innovations are correlated, and the lamp variance is scaled by what they show.
  const MapQueries q(makeLCorridor());
  double c_white = 0.0, c_off = 0.0, c_on = 0.0;
  const RunScore white = persistentErrorRun(q, 0.0, 10.0, &c_white);
  const RunScore off = persistentErrorRun(q, 0.01, 0.0, &c_off);
  const RunScore on = persistentErrorRun(q, 0.01, 10.0, &c_on);
  const double nees_white = white.nees_sum / white.n, nees_off = off.nees_sum / off.n, nees_on = on.nees_sum / on.n;
  std::cout << "white: scale " << c_white << " NEES " << nees_white << "; persistent error, model off: NEES "
            << nees_off << " (RMSE " << off.rmse * 1e3 << " mm); on: scale " << c_on << " NEES " << nees_on
            << " (RMSE " << on.rmse * 1e3 << " mm)\n";
  EXPECT_LT(c_white, 1.5) << "white innovations keep the configured noise";
  EXPECT_EQ(c_off, 1.0);
  EXPECT_GT(c_on, 2.0) << "the correlated tracks raise the lamp variance";
  EXPECT_LT(nees_on, 0.97 * nees_off) << "and the covariance is less overconfident";
  EXPECT_EQ(on.wrong, 0);
  EXPECT_LT(on.rmse, 1.5 * off.rmse) << "at no real cost in accuracy";
}
