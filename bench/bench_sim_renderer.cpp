// Speed of the ceiling camera renderer (the scenario recorder renders thousands of frames per bag),
// the fast path (BM_Render*) against the reference path it replaced (BM_Reference*) in one run.
// Run: /tmp/build/devel/lib/ceiling_lamp_nav/bench_sim_renderer (or scripts/bench.sh)
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <benchmark/benchmark.h>

#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

//! A corridor of lamps every 2.4 m along x, two exit signs, tiled ceiling.
CeilingScene corridor()
{
  CeilingScene s;
  for (int i = 0; i < 40; ++i)
  {
    CeilingLamp l;
    l.x = 2.4 * i;
    l.y = 0.0;
    l.yaw = 1.5708;
    s.lamps.push_back(l);
  }
  CeilingLamp sign;
  sign.x = 1.2;
  sign.y = 0.8;
  sign.length = 0.35;
  sign.width = 0.15;
  sign.louvre_bars = 0;
  s.extras.push_back(sign);
  return s;
}

//! `reference`: CeilingRenderer::renderReference (every sub-sample of every pixel, the renderer
//! before the fast path), shown in the same run as the baseline of the speed-up.
void renderFrame(benchmark::State& state, const CameraModel& cam, int supersample, double blur, bool reference = false)
{
  CeilingRenderer renderer(cam, supersample);
  const CeilingScene scene = corridor();
  RenderOptions opt;
  opt.supersample = supersample;
  opt.motion_blur_px = Eigen::Vector2d(blur, 0.0);
  std::vector<uint8_t> img(static_cast<size_t>(cam.width) * cam.height);
  std::mt19937 rng(1);
  double x = 0.0;
  for (auto _ : state)
  {
    // the robot drives under the lamps: one or two lamps and their halos in view
    const Eigen::Isometry3d pose = upwardCameraPose(x, 0.05, 0.02, 0.4);
    if (reference)
      renderer.renderReference(scene, pose, opt, rng, img.data(), cam.width);
    else
      renderer.render(scene, pose, opt, rng, img.data(), cam.width);
    benchmark::DoNotOptimize(img.data());
    x += 0.05;
    if (x > 90.0)
      x = 0.0;
  }
}

void BM_Render176x144_ss3(benchmark::State& s) { renderFrame(s, referenceWideLens().scaled(0.5), 3, 0.0); }
void BM_Render352x288_ss1(benchmark::State& s) { renderFrame(s, referenceWideLens(), 1, 0.0); }
void BM_Render352x288_ss2(benchmark::State& s) { renderFrame(s, referenceWideLens(), 2, 0.0); }
void BM_Render352x288_ss3(benchmark::State& s) { renderFrame(s, referenceWideLens(), 3, 0.0); }
void BM_Render352x288_ss3_blur6(benchmark::State& s) { renderFrame(s, referenceWideLens(), 3, 6.0); }
void BM_Render640x480_ss3(benchmark::State& s) { renderFrame(s, referenceWideLens(640, 480), 3, 0.0); }
void BM_Reference176x144_ss3(benchmark::State& s) { renderFrame(s, referenceWideLens().scaled(0.5), 3, 0.0, true); }
void BM_Reference352x288_ss1(benchmark::State& s) { renderFrame(s, referenceWideLens(), 1, 0.0, true); }
void BM_Reference352x288_ss3(benchmark::State& s) { renderFrame(s, referenceWideLens(), 3, 0.0, true); }
void BM_Reference352x288_ss3_blur6(benchmark::State& s) { renderFrame(s, referenceWideLens(), 3, 6.0, true); }
void BM_Reference640x480_ss3(benchmark::State& s) { renderFrame(s, referenceWideLens(640, 480), 3, 0.0, true); }

void BM_BuildRays352x288_ss3(benchmark::State& state)
{
  for (auto _ : state)
  {
    CeilingRenderer r(referenceWideLens(), 3);
    benchmark::DoNotOptimize(&r);
  }
}

}  // namespace

BENCHMARK(BM_Render176x144_ss3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render352x288_ss1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render352x288_ss2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render352x288_ss3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render352x288_ss3_blur6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render640x480_ss3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reference176x144_ss3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reference352x288_ss1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reference352x288_ss3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reference352x288_ss3_blur6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reference640x480_ss3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildRays352x288_ss3)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
