// The estimator on worlds the stack was not tuned on (test/regression/hard_*.yaml): wheel radius
// and wheel base errors of 1-2 %, heading drift 1 deg/m, twice the modelled wheel slip, wide
// distorted lenses turned 90 deg on their mounts, late images, and twin rows of evenly spaced
// lamps. The shipped configs, one odometry-noise set for all worlds. Each run prints its figures
// (RMSE, max, yaw max, labels, NEES, state changes per minute) and must keep the bounds below.
#include "ceiling_lamp_nav/eval/offline_run.h"
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/localization/localization_params.h"
#include "ceiling_lamp_nav/vision/vision_params.h"
#include "ceiling_lamp_nav/sim/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace ceiling_lamp_nav
{
namespace hard
{

const std::string kSource = CLN_SOURCE_DIR;

struct Figures
{
  double rmse = 0, max = 0, yaw_max_deg = 0, nees = 0, changes_per_min = 0;
  std::size_t wrong = 0, right = 0, lost_frames = 0;
  bool nees_consistent = false;
  uint64_t changes = 0;
};

//! Per estimate: stamp, position and yaw error against the nearest truth sample, published sigmas.
void printErrors(const RunData& d)
{
  std::size_t k = 0;
  for (const auto& e : d.estimate)
  {
    while (k + 1 < d.truth.size() && std::abs(d.truth[k + 1].t - e.t) <= std::abs(d.truth[k].t - e.t))
      ++k;
    const auto& g = d.truth[k];
    const double dyaw = std::remainder(e.yaw - g.yaw, 2 * M_PI);
    std::printf("err t %.2f true %.3f %.3f %.2f err %.1f mm yaw %.3f deg sig %.1f mm %.3f deg\n", e.t, g.x,
                g.y, g.yaw * 180 / M_PI, 1e3 * std::hypot(e.x - g.x, e.y - g.y),
                dyaw * 180 / M_PI, 1e3 * std::sqrt(e.covariance(0, 0) + e.covariance(1, 1)),
                std::sqrt(e.covariance(2, 2)) * 180 / M_PI);
  }
}

Figures runHard(const std::string& name)
{
  YamlProblems lp("localization"), vp("vision");
  OfflineRunOptions o;
  o.localization = loadLocalizationParams(kSource + "/config/localization.yaml", lp);
  o.vision = loadVisionParams(kSource + "/config/vision.yaml", vp);
  o.vision.detector = orderedDetectorParams(o.vision.detector);
  EXPECT_TRUE(lp.ok() && vp.ok());
  const Scenario s = loadScenario(kSource + "/test/regression/" + name + ".yaml", { kSource });
  o.scenario = &s;
  const OfflineRunResult run = runOffline(o);
  const RunScore score = scoreRun(run.data);
  if (std::getenv("CLN_ERRORS"))
    printErrors(run.data);
  Figures f;
  f.rmse = score.trajectory.position.rmse;
  f.max = score.trajectory.position.max_abs;
  f.yaw_max_deg = score.trajectory.yaw.max_abs * 180.0 / M_PI;
  f.nees = score.trajectory.nees.average;
  f.nees_consistent = score.trajectory.nees.consistent_effective;
  f.wrong = score.lamps.wrong;
  f.right = score.lamps.right;
  f.lost_frames = run.counts.lost_frames;
  f.changes = run.counts.localizer.state_changes;
  f.changes_per_min = run.counts.sim_seconds > 0 ? 60.0 * f.changes / run.counts.sim_seconds : 0.0;
  std::printf("[hard] %s: RMSE %.2f mm, max %.2f mm, yaw max %.3f deg, labels right %zu wrong %zu, NEES %.3f (%s), "
              "%zu lost frames, %llu state changes (%.1f/min) in %.1f s\n",
              name.c_str(), f.rmse * 1e3, f.max * 1e3, f.yaw_max_deg, f.right, f.wrong, f.nees,
              f.nees_consistent ? "consistent" : "NOT consistent", f.lost_frames,
              static_cast<unsigned long long>(f.changes), f.changes_per_min, run.counts.sim_seconds);
  return f;
}

//! The robustness bounds of a resolution class: 0 wrong labels, at most 4 state changes per
//! minute, and RMSE / max (m) / yaw max (deg).
void expectWithinClassBounds(const Figures& f, double rmse, double max, double yaw_max_deg)
{
  EXPECT_EQ(f.wrong, 0u);
  EXPECT_LE(f.rmse, rmse);
  EXPECT_LE(f.max, max);
  EXPECT_LE(f.yaw_max_deg, yaw_max_deg);
  EXPECT_LE(f.changes_per_min, 4.0);
}
constexpr double kRmse352 = 0.010, kMax352 = 0.050, kYaw352 = 1.0;  // 352x288-class
constexpr double kRmse176 = 0.020, kMax176 = 0.100, kYaw176 = 2.0;  // 176x144 at 1.2 m/s

}  // namespace hard
using hard::runHard;
using hard::Figures;
using hard::expectWithinClassBounds;

TEST(HardWorlds, LCorridorHigh)
{
  expectWithinClassBounds(runHard("hard_l_corridor_high"), hard::kRmse352, hard::kMax352, hard::kYaw352);
}

TEST(HardWorlds, LCorridorFastLow)
{
  expectWithinClassBounds(runHard("hard_l_corridor_fast_low"), hard::kRmse176, hard::kMax176, hard::kYaw176);
}

TEST(HardWorlds, TJunction)
{
  expectWithinClassBounds(runHard("hard_t_junction"), hard::kRmse352, hard::kMax352, hard::kYaw352);
}

TEST(HardWorlds, TwinRowsNeverMislabel)
{
  const Figures f = runHard("hard_twin_row");
  EXPECT_GT(f.right, 200u);
  expectWithinClassBounds(f, hard::kRmse352, hard::kMax352, hard::kYaw352);
}

}  // namespace ceiling_lamp_nav

// Figures only, for before/after tables: CLN_FIGURES="l_corridor_high t_junction ..." (scenario
// names in test/regression) prints one [hard] line per scenario; without it the test is skipped.
TEST(HardWorlds, FiguresOfNamedScenarios)
{
  const char* names = std::getenv("CLN_FIGURES");
  if (!names)
    GTEST_SKIP() << "set CLN_FIGURES to print the figures of named scenarios";
  std::istringstream in(names);
  for (std::string n; in >> n;)
    ceiling_lamp_nav::hard::runHard(n);
}
