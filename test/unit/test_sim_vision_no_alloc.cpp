// The per-frame path allocates nothing once warm: LampDetector::detect() and LampTracker::update()
// are run under a counting global operator new on rendered frames (two lamps, one cut by the
// border, reflections and noise).

#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/lamp_tracker.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

namespace
{
std::atomic<long> g_allocations{ 0 };
}

void* operator new(std::size_t n)
{
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1))
    return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n)
{
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1))
    return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace ceiling_lamp_nav;

TEST(VisionNoAlloc, DetectAndTrackAllocateNothingOnceWarm)
{
  const CameraModel cam = referenceWideLens();
  CeilingScene scene;
  CeilingLamp a, b, glint;
  b.x = 2.4;
  glint.x = 0.9;
  glint.y = 0.8;
  glint.length = 0.1;
  glint.width = 0.05;  // a reflection: far below the area threshold
  scene.lamps = { a, b };
  scene.extras = { glint };
  CeilingRenderer renderer(cam);
  std::mt19937 rng(3);
  RenderOptions opt;
  std::vector<std::vector<uint8_t>> frames;
  for (int k = 0; k < 6; ++k)
  {
    frames.emplace_back(static_cast<size_t>(cam.width) * cam.height);
    renderer.render(scene, upwardCameraPose(0.2 + 0.12 * k, 0.1, 0.05 * k, 0.4), opt, rng, frames.back().data(),
                    cam.width);
  }
  LampDetector det;
  det.setCamera(cam);
  det.setLampShape(LampShape{ cam.pfx * 1.2 / 2.5, cam.pfy * 0.3 / 2.5 });
  LampTracker tracker;
  tracker.setImageSize(cam.width, cam.height);
  std::vector<LampDetection> lamps;
  lamps.reserve(16);
  std::vector<TrackEvent> events;
  events.reserve(32);
  auto run = [&](const std::vector<uint8_t>& f, double t) {
    det.detect(GrayView{ f.data(), cam.width, cam.height, static_cast<size_t>(cam.width) }, lamps);
    tracker.update(lamps, t, &events);
  };
  run(frames[0], 0.0);  // warm-up
  size_t seen = 0;
  const long before = g_allocations.load();
  for (int rep = 0; rep < 3; ++rep)
    for (size_t k = 0; k < frames.size(); ++k)
    {
      Eigen::Isometry2d motion = Eigen::Isometry2d::Identity();
      motion.translation() = Eigen::Vector2d(0.0, 3.0);
      tracker.setPrediction(motion);
      run(frames[k], 0.1 * (k + 1));
      seen += lamps.size();
    }
  const long after = g_allocations.load();
  EXPECT_GE(seen, 18u);  // the frames do contain lamps: the path under test ran
  EXPECT_EQ(after - before, 0) << "allocations in the warm per-frame path";
}

TEST(VisionNoAlloc, CounterSeesAllocations)
{
  // the counting allocator itself works (a test that could not fail would prove nothing)
  const long before = g_allocations.load();
  std::vector<int>* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(g_allocations.load() - before, 2);
}
