// Instruction-count driver of the per-frame vision path (doc/performance.md): renders
// bench_vision's BM_Pipeline timing frame (the same scene, poses, seed and render order: the
// typical frame, the 48-frame accuracy grid, then the three-lamp frame), runs LampPipeline on it
// for five warm-up frames, then for the counted frames inside countedFrames(), and prints the
// last frame's detections with 17 digits (to compare builds bit for bit).
// Run: valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*countedFrames*'
//        count_vision <width> [frames]
// and divide the instructions by the frames; count_vision alone only prints the detections.

#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{
constexpr double kCameraZ = 0.4;

//! bench_vision's three-lamp frame at `width` (renders what bench_vision renders before it, so
//! that the noise is the same).
std::vector<uint8_t> timingFrame(const CameraModel& camera)
{
  CeilingRenderer renderer(camera);
  std::mt19937 rng(7);
  RenderOptions opt;
  std::vector<uint8_t> px(static_cast<size_t>(camera.width) * camera.height);
  CeilingScene scene;
  CeilingLamp a, b;
  b.x = 2.4;
  scene.lamps = { a, b };
  renderer.render(scene, upwardCameraPose(0.9, 0.2, 0.1, kCameraZ), opt, rng, px.data(), camera.width);
  for (double yaw : { 0.0, 0.7, 1.5708, 2.4 })
    for (double x : { -0.8, -0.3, 0.3, 0.8 })
      for (double y : { -0.6, 0.0, 0.6 })
        renderer.render(scene, upwardCameraPose(x, y, yaw, kCameraZ), opt, rng, px.data(), camera.width);
  CeilingScene row;
  CeilingLamp c, d, e;
  d.y = 0.8;
  e.y = 1.6;
  row.lamps = { c, d, e };
  renderer.render(row, upwardCameraPose(0.1, 0.22, 0.1, kCameraZ), opt, rng, px.data(), camera.width);
  return px;
}

__attribute__((noinline)) void countedFrames(LampPipeline& pipe, const FrameView& frame, const CameraModel& camera,
                                             double& stamp, int n)
{
  for (int i = 0; i < n; ++i)
  {
    pipe.process(frame, camera, stamp, std::nullopt);
    stamp += 1.0 / 30.0;
  }
}
}  // namespace

int main(int argc, char** argv)
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: count_vision <width: 176 | 352 | 640> [counted frames, default 10]\n");
    return 2;
  }
  const int width = std::atoi(argv[1]);
  const int n = argc > 2 ? std::atoi(argv[2]) : 10;
  if ((width != 176 && width != 352 && width != 640) || n < 1)
  {
    std::fprintf(stderr, "count_vision: width must be 176, 352 or 640 and frames >= 1 (got %s %s)\n", argv[1],
                 argc > 2 ? argv[2] : "");
    return 2;
  }
  const CameraModel camera = referenceWideLens(width, width == 640 ? 480 : width * 288 / 352);
  const std::vector<uint8_t> px = timingFrame(camera);
  LampPipeline pipe;
  pipe.setFallbackShape(1.2, 0.3, 2.9 - kCameraZ);
  const FrameView frame{ PixelFormat::Mono8, px.data(), camera.width, camera.height,
                         static_cast<size_t>(camera.width) };
  double stamp = 0.0;
  for (int i = 0; i < 5; ++i, stamp += 1.0 / 30.0)
    pipe.process(frame, camera, stamp, std::nullopt);
  countedFrames(pipe, frame, camera, stamp, n);
  const std::vector<LampDetection>& lamps = pipe.process(frame, camera, stamp, std::nullopt);
  const DetectorStats& st = pipe.detector().lastStats();
  std::printf("threshold %d components %d lamps %zu\n", st.threshold_used, st.components, lamps.size());
  for (const LampDetection& l : lamps)
    std::printf("%.17g %.17g %.17g %.17g %.17g %u %d %d %.17g %.17g %.17g %.17g %.17g %.17g %d %d %d %d %u\n", l.u,
                l.v, l.theta, l.cog_u, l.cog_v, l.area, l.partial, l.recovered, l.length, l.width, l.reliability,
                l.sigma_u, l.sigma_v, l.sigma_theta, l.bbox_x, l.bbox_y, l.bbox_w, l.bbox_h, l.track_id);
  return 0;
}
