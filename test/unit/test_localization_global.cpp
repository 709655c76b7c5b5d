// Global localization and kidnap (GlobalLocalizer through LampLocalizer) on the L corridor of
// evenly spaced lamps: start without a pose, carried along the corridor by a non-multiple of the
// lamp spacing with a lateral offset and a turn, carried onto the other corridor. Bounds: LOST
// within 3 lamps of the kidnap, no wrong label at any time, re-localized within 2 lamps after the
// first distinguishing feature of the ceiling, then the normal accuracy.
#include "localization_test_support.h"

#include <gtest/gtest.h>

#include <cstdio>

using namespace ceiling_lamp_nav;
using namespace ceiling_lamp_nav::test;

namespace
{

struct GlobalRun
{
  int wrong = 0, labelled = 0, labelled_while_global = 0, ok_while_global = 0;
  double lost_at = -1.0, commit_at = -1.0, max_err_after = 0.0, max_yaw_after = 0.0;
  double max_err_when_ok = 0.0;
  std::size_t max_hypotheses = 0;
  Pose2d truth_at_commit;
  std::string last_reason;
};

//! Feeds `sim` to `loc` in arrival order; `settle` s after the commit the accuracy is scored.
GlobalRun run(LampLocalizer& loc, const DriveSim& sim, double kidnap_t, double settle)
{
  GlobalRun g;
  std::size_t io = 0;
  for (const auto& im : sim.images)
  {
    while (io < sim.odom.size() && sim.odom[io].t <= im.arrival)
    {
      loc.addOdometry(sim.odom[io].t, sim.odom[io].odom);
      ++io;
    }
    LampImage in;
    in.stamp = im.stamp;
    in.camera = sim.camera;
    in.lamps = im.lamps;
    const bool global_before = loc.globalActive();
    LocalizationResult r;
    if (!loc.processImage(in, &r, true))
      continue;
    g.max_hypotheses = std::max(g.max_hypotheses, loc.hypotheses());
    for (std::size_t k = 0; k < r.labels.size(); ++k)
      if (!r.labels[k].id.empty())
      {
        ++g.labelled;
        g.wrong += r.labels[k].id != im.truth_ids[k] ? 1 : 0;
        g.labelled_while_global += global_before ? 1 : 0;
      }
    if (global_before && r.state == LocalizationState::Ok)
      ++g.ok_while_global;
    if (im.stamp >= kidnap_t && g.lost_at < 0 && r.state == LocalizationState::Lost)
      g.lost_at = im.stamp;
    if (global_before && !loc.globalActive() && g.commit_at < 0)
    {
      g.commit_at = im.stamp;
      g.truth_at_commit = im.truth;
      std::printf("committed at t %.2f (truth %.2f %.2f): %s\n", im.stamp, im.truth.x, im.truth.y, r.reason.c_str());
    }
    const double e = std::hypot(r.pose.x - im.truth.x, r.pose.y - im.truth.y);
    if (r.state == LocalizationState::Ok && im.stamp >= kidnap_t + 1.0)
      g.max_err_when_ok = std::max(g.max_err_when_ok, e);
    if (g.commit_at >= 0 && im.stamp > g.commit_at + settle)
    {
      g.max_err_after = std::max(g.max_err_after, e);
      g.max_yaw_after = std::max(g.max_yaw_after, std::abs(wrapAngle(r.pose.yaw - im.truth.yaw)));
    }
    g.last_reason = r.reason;
  }
  std::printf("lost at %.2f, committed at %.2f, hypotheses max %zu, labels %d (wrong %d), after: max %.1f mm, yaw "
              "%.2f deg\n",
              g.lost_at, g.commit_at, g.max_hypotheses, g.labelled, g.wrong, 1e3 * g.max_err_after,
              g.max_yaw_after * 180 / M_PI);
  return g;
}

//! The corridor leg and back: +x along leg 1 to the corner, a left turn, +y along leg 2.
DriveSim corridorDrive(const Pose2d& start, double leg1_time, double leg2_time)
{
  DriveSim sim;
  sim.start = start;
  sim.segments = { { 0.5, 0.0, leg1_time }, { 0.0, 0.5, M_PI }, { 0.5, 0.0, leg2_time } };
  sim.delay_min = 0.05;
  sim.delay_max = 0.15;
  return sim;
}

}  // namespace

TEST(GlobalLocalization, StartsWithoutAPoseAndCommitsAfterTheCorner)
{
  const TopologicalMap map = makeLCorridor();
  const MapQueries q(map);
  LampLocalizer loc(q, honestParams());
  // At (3, 0.05) facing +x; the localizer is told nothing.
  DriveSim sim = corridorDrive({ 3.0, 0.05, 0.0 }, 41.0, 18.0);
  std::mt19937 rng(3);
  sim.run(map, rng);
  loc.startGlobalLocalization(0.0);
  EXPECT_TRUE(loc.globalActive());
  const GlobalRun g = run(loc, sim, 0.0, 2.0);
  EXPECT_EQ(g.wrong, 0);
  EXPECT_EQ(g.labelled_while_global, 0);
  EXPECT_EQ(g.ok_while_global, 0);
  ASSERT_GE(g.commit_at, 0.0) << g.last_reason;
  // The corridor's lamps are evenly spaced: only the corner tells where the robot is. Committed
  // within 2 lamps after the first lamp of the second leg (y = 1.2) comes into view.
  EXPECT_LT(g.truth_at_commit.y, 1.2 + 2 * 2.4);
  EXPECT_GT(g.labelled, 50);
  EXPECT_LT(g.max_err_after, 0.05);
  EXPECT_LT(g.max_yaw_after, 1.0 * M_PI / 180.0);
}

TEST(GlobalLocalization, KidnapAlongTheCorridorIsDetectedAndNeverMislabelled)
{
  const TopologicalMap map = makeLCorridor();
  const MapQueries q(map);
  LampLocalizer loc(q, honestParams());
  // Known start; past the dark lamp L7 (x = 15.6) to x = 17, then carried 4.1 m back, put down
  // 0.15 m aside and turned by 10 deg; it steers back along the corridor (1 s), drives on to the
  // corner and up the second leg.
  const double kidnap_t = 32.0;
  DriveSim sim = corridorDrive({ 1.0, 0.0, 0.0 }, 40.0, 16.0);
  const double back = 10.0 * M_PI / 180.0;
  sim.segments = { { 0.5, 0.0, kidnap_t }, { 0.5, -back, 1.0 }, { 0.5, 0.0, 21.0 }, { 0.0, 0.5, M_PI },
                   { 0.5, 0.0, 16.0 } };
  sim.dark = { "L7" };
  sim.kidnaps = { { kidnap_t, { 17.0 - 4.1, 0.15, 10.0 * M_PI / 180.0 } } };
  std::mt19937 rng(5);
  sim.run(map, rng);
  const Eigen::Matrix3d P0 = Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
  loc.initialize(0.0, sim.start, P0);
  const GlobalRun g = run(loc, sim, kidnap_t, 2.0);
  EXPECT_EQ(g.wrong, 0);
  EXPECT_EQ(g.ok_while_global, 0);
  EXPECT_EQ(g.labelled_while_global, 0);
  ASSERT_GE(g.lost_at, 0.0);
  // LOST within 3 lamps (7.2 m at 0.5 m/s: 14 s) of the kidnap; here within seconds.
  EXPECT_LT(g.lost_at - kidnap_t, 3 * 2.4 / 0.5);
  ASSERT_GE(g.commit_at, 0.0) << g.last_reason;
  // The dark lamp L7, learnt before the kidnap, fixes the position along the corridor but not the
  // direction: the corridor is mirror-symmetric about a dark lamp (the hypothesis facing -x at
  // 15.6 - (x - 15.6) sees the same ceiling). The first feature that tells these two apart is the
  // corner (the first lamp of leg 2, at y = 1.2, coming into view): committed within 2 lamps of it,
  // and not before the dark lamp.
  EXPECT_GT(g.truth_at_commit.x, 15.6);
  EXPECT_LT(g.truth_at_commit.y, 1.2 + 2 * 2.4);
  EXPECT_LT(g.max_err_after, 0.05);
  EXPECT_LT(g.max_err_when_ok, 0.10);
}

TEST(GlobalLocalization, KidnapOntoTheOtherCorridor)
{
  const TopologicalMap map = makeLCorridor();
  const MapQueries q(map);
  LampLocalizer loc(q, honestParams());
  // Along leg 1 to x = 11, then carried to leg 2 at y = 2, facing +y less 5 deg; it steers back
  // along the corridor (1 s), drives up to the lab (y = 11.5), turns round, drives back down to
  // the corner, turns into leg 1 and drives along it.
  DriveSim sim;
  sim.start = { 1.0, 0.0, 0.0 };
  const double kidnap_t = 20.0;
  sim.segments = { { 0.5, 0.0, kidnap_t }, { 0.5, 0.09, 1.0 }, { 0.5, 0.0, 18.0 }, { 0.0, 0.5, 2 * M_PI },
                   { 0.5, 0.0, 22.6 },       { 0.0, -0.5, M_PI }, { 0.5, 0.0, 16.0 } };
  sim.kidnaps = { { kidnap_t, { 24.05, 2.0, M_PI / 2 - 0.09 } } };
  sim.delay_min = 0.05;
  sim.delay_max = 0.15;
  std::mt19937 rng(7);
  sim.run(map, rng);
  const Eigen::Matrix3d P0 = Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
  loc.initialize(0.0, sim.start, P0);
  const GlobalRun g = run(loc, sim, kidnap_t, 2.0);
  EXPECT_EQ(g.wrong, 0);
  EXPECT_EQ(g.ok_while_global, 0);
  ASSERT_GE(g.lost_at, 0.0);
  EXPECT_LT(g.lost_at - kidnap_t, 3 * 2.4 / 0.5);
  // Leg 2 (5 lamps) looks like any 5 lamps of leg 1 turned by 90 deg, and like itself turned
  // round; its end at the lab tells little (a lamp that is not there ahead is only a miss). The
  // corner does: committed before the robot is 2 lamps into leg 1 (x = 24 - 2 * 2.4).
  ASSERT_GE(g.commit_at, 0.0) << g.last_reason;
  EXPECT_GT(g.truth_at_commit.x, 24.0 - 2 * 2.4 - 0.5);
  EXPECT_LT(g.max_err_after, 0.05);
}

TEST(GlobalLocalization, AnInitialPoseEndsTheSearch)
{
  const TopologicalMap map = makeLCorridor();
  const MapQueries q(map);
  LampLocalizer loc(q, honestParams());
  loc.startGlobalLocalization(0.0);
  EXPECT_TRUE(loc.globalActive());
  EXPECT_EQ(loc.state(), LocalizationState::Lost);
  loc.initialize(0.0, Pose2d{ 1.0, 0.0, 0.0 }, Eigen::Matrix3d::Identity() * 1e-4);
  EXPECT_FALSE(loc.globalActive());
  EXPECT_EQ(loc.state(), LocalizationState::Ok);
}
