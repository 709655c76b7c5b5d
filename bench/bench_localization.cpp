// The localization update of one image: association of its lamps with the map and the filter
// update (LampLocalizer::processImage), with 2, 10 and 50 lamps in view. The map is a block of
// lamps (0.6 x 0.15 m, 0.9 m apart along x, 1.2 m across) under a wide camera looking up
// (640x480, f = 140 px, 2.5 m below the lamps: an 11 x 8.6 m view), so that every lamp of the
// block is in view, whole. The robot stands at a known pose; each iteration gives the odometry
// at the next 30 Hz stamp and processes one image (the lamps as the vision nodelet reports them,
// with 0.3 px noise), cycling through 30 pre-generated images. Counters: lamps given and used.
// BM_GlobalSeedImage: the seed image of a global localization over the same blocks.
// Run: scripts/bench.sh (or cmake --build build --target bench_localization and run it)

#include "ceiling_lamp_nav/localization/lamp_localizer.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "localization_test_support.h"

#include <benchmark/benchmark.h>

#include <stdexcept>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

constexpr double kCeiling = 2.9;
constexpr double kDt = 1.0 / 30.0;

//! A block of `n` lamps (columns of 5 across; n < 5 makes one row) centred on the origin,
//! between two nodes so that the map is a valid graph.
TopologicalMap lampBlock(int n)
{
  TopologicalMap m;
  m.source = "bench_lamp_block_" + std::to_string(n);
  m.ceiling_height = kCeiling;
  m.lamp_length = 0.6;
  m.lamp_width = 0.15;
  const int rows = n >= 5 ? 5 : 1;
  const int cols = (n + rows - 1) / rows;
  std::vector<std::string> ids;
  for (int k = 0; k < n; ++k)
  {
    MapLamp l;
    l.id = "L" + std::to_string(k + 1);
    l.x = (k / rows - 0.5 * (cols - 1)) * 0.9;
    l.y = (k % rows - 0.5 * (rows - 1)) * 1.2;
    l.z = kCeiling;
    l.yaw = M_PI / 2;
    l.length = 0.6;
    l.width = 0.15;
    m.lamps.push_back(l);
    ids.push_back(l.id);
  }
  m.nodes = { MapNode{ "west", NodeType::EndCorridor, -6.0, 0.0, 0.0, {} },
              MapNode{ "east", NodeType::EndCorridor, 6.0, 0.0, M_PI, {} } };
  MapEdge e;
  e.from = "west";
  e.to = "east";
  e.lamps = ids;
  m.edges = { e };
  computeDerived(m);
  return m;
}

//! One image of every lamp of the block seen from `robot` (0.3 px noise); throws unless all are
//! in view.
LampImage blockImage(const MapQueries& q, const CameraGeometry& cam, const Pose2d& robot, std::mt19937& rng)
{
  LampImage img;
  img.camera = cam;
  for (const MapLamp& l : q.map().lamps)
    if (const auto d = test::observe(cam, robot, test::CeilingThing{ l.x, l.y, l.z, l.yaw, l.length, l.width, l.id },
                                     0.3, rng))
      img.lamps.push_back(*d);
  if (img.lamps.size() != q.map().lamps.size())
    throw std::logic_error("bench_localization: " + std::to_string(img.lamps.size()) + " of " +
                           std::to_string(q.map().lamps.size()) + " lamps in view");
  return img;
}

void BM_LocalizationUpdate(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  const MapQueries q(lampBlock(n));
  const CameraGeometry cam = test::makeCamera(640, 480, 140.0);
  const Pose2d robot{ 0.03, -0.02, 0.01 };
  std::mt19937 rng(11);
  std::vector<LampImage> images(30);
  for (LampImage& img : images)
    img = blockImage(q, cam, robot, rng);
  LampLocalizer loc(q, test::honestParams());
  loc.addOdometry(0.0, Pose2d{ 0, 0, 0 });
  loc.initialize(0.0, robot, Eigen::Vector3d(0.02 * 0.02, 0.02 * 0.02, 0.01 * 0.01).asDiagonal());
  LocalizationResult res;
  double t = 0.0;
  size_t i = 0;
  int64_t used = 0, frames = 0;
  for (auto _ : state)
  {
    t += kDt;
    loc.addOdometry(t, Pose2d{ 0, 0, 0 });
    LampImage& img = images[i];
    img.stamp = t;
    if (!loc.processImage(img, &res))
      state.SkipWithError("processImage refused an image");
    used += res.used;
    ++frames;
    i = (i + 1) % images.size();
  }
  state.counters["lamps"] = n;
  state.counters["used_mean"] = frames ? static_cast<double>(used) / frames : 0.0;
}

//! The seed image of a global localization (start without a pose, kidnap): every map lamp of the
//! seed lamp's shape seeds hypotheses, each scored against every other lamp in view. Each
//! iteration starts a global localization and processes one image of the same block as above.
void BM_GlobalSeedImage(benchmark::State& state)
{
  const int n = static_cast<int>(state.range(0));
  const MapQueries q(lampBlock(n));
  const CameraGeometry cam = test::makeCamera(640, 480, 140.0);
  const Pose2d robot{ 0.03, -0.02, 0.01 };
  std::mt19937 rng(11);
  LampImage img = blockImage(q, cam, robot, rng);
  LampLocalizer loc(q, test::honestParams());
  LocalizationResult res;
  double t = 0.0;
  int64_t hyps = 0, frames = 0;
  loc.addOdometry(t, Pose2d{ 0, 0, 0 });
  for (auto _ : state)
  {
    t += kDt;
    loc.addOdometry(t, Pose2d{ 0, 0, 0 });
    loc.startGlobalLocalization(t);
    img.stamp = t;
    if (!loc.processImage(img, &res))
      state.SkipWithError("processImage refused an image");
    hyps += static_cast<int64_t>(loc.hypotheses());
    ++frames;
  }
  state.counters["lamps"] = n;
  state.counters["hypotheses_left"] = frames ? static_cast<double>(hyps) / frames : 0.0;
}

}  // namespace

BENCHMARK(BM_GlobalSeedImage)->Arg(2)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LocalizationUpdate)->Arg(2)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
