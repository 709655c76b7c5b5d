// The per-frame vision path against the stock OpenCV pipelines, on rendered ceiling frames with
// the reference wide lens (k1 = -0.28), vignetting, halo, louvre bars and noise, at 176x144,
// 352x288 and 640x480. Also: the memory-read floor, ViSP vs OpenCV remap, ViSP vs OpenCV vs our
// run-based connected components. Each pipeline benchmark carries accuracy counters measured on
// a grid of frames (err_mean_px, err_max_px, theta_max_deg for fully visible lamps).
// BM_Pipeline is the per-frame vision path the nodelet runs (LampPipeline: detector + tracker,
// recovery on) on a frame with two full lamps and one partial lamp; scripts/bench.sh puts it
// against BM_ReadFrame (the floor) and BM_OpenCvComposition on its summary lines.
// Run: scripts/bench.sh

#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/lens_tables.h"
#include "opencv_baselines.h"
#include "ceiling_lamp_nav/vision/run_components.h"
#include "ceiling_lamp_nav/vision/shape_recovery.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImageTools.h>
#ifdef CLN_HAVE_VISP_IMGPROC
#include <visp3/imgproc/vpImgproc.h>
#endif

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

constexpr double kCameraZ = 0.4;

//! The reference lens at 176x144, 352x288 or 640x480 (a 4:3 sensor of the same lens).
CameraModel cameraFor(int width)
{
  return referenceWideLens(width, width == 640 ? 480 : width * 288 / 352);
}

struct Truthed
{
  std::vector<uint8_t> pixels;
  std::vector<LampTruth> truth;
};

//! Frames of one resolution: a "typical" frame (one full lamp, one lamp cut by the border) for
//! timing, and a grid of poses for the accuracy counters. Rendered once per process.
struct FrameSet
{
  CameraModel camera;
  CeilingScene scene;
  Truthed typical;
  std::vector<Truthed> grid;
  //! Three lamps side by side (0.8 m apart): two fully visible, the third cut by the image's
  //! right border (the pipeline's timing frame).
  CeilingScene row_scene;
  Truthed three;
};

//! The pipeline's timing frame of `fs`; throws when it is not two full lamps and a partial one.
void renderThreeLamps(FrameSet& fs, CeilingRenderer& renderer, std::mt19937& rng, const RenderOptions& opt)
{
  CeilingLamp a, b, c;
  b.y = 0.8;
  c.y = 1.6;
  fs.row_scene.lamps = { a, b, c };
  const Eigen::Isometry3d pose = upwardCameraPose(0.1, 0.22, 0.1, kCameraZ);
  fs.three.pixels.resize(static_cast<size_t>(fs.camera.width) * fs.camera.height);
  renderer.render(fs.row_scene, pose, opt, rng, fs.three.pixels.data(), fs.camera.width);
  int full = 0, cut = 0;
  for (const CeilingLamp& l : fs.row_scene.lamps)
  {
    fs.three.truth.push_back(projectLamp(fs.camera, pose, l));
    full += fs.three.truth.back().fully_visible ? 1 : 0;
    cut += fs.three.truth.back().in_view && !fs.three.truth.back().fully_visible ? 1 : 0;
  }
  if (full != 2 || cut != 1)
    throw std::logic_error("bench_vision: the pipeline frame at width " + std::to_string(fs.camera.width) +
                           " shows " + std::to_string(full) + " full and " + std::to_string(cut) +
                           " partial lamps, not 2 and 1");
}

FrameSet& frames(int width)
{
  static std::map<int, std::unique_ptr<FrameSet>> cache;
  auto& slot = cache[width];
  if (slot)
    return *slot;
  slot = std::make_unique<FrameSet>();
  FrameSet& fs = *slot;
  fs.camera = cameraFor(width);
  CeilingLamp a, b;
  b.x = 2.4;  // next lamp along the corridor
  fs.scene.lamps = { a, b };
  CeilingRenderer renderer(fs.camera);
  std::mt19937 rng(7);
  RenderOptions opt;
  const size_t n = static_cast<size_t>(fs.camera.width) * fs.camera.height;
  auto render = [&](const Eigen::Isometry3d& pose) {
    Truthed t;
    t.pixels.resize(n);
    renderer.render(fs.scene, pose, opt, rng, t.pixels.data(), fs.camera.width);
    for (const CeilingLamp& l : fs.scene.lamps)
      t.truth.push_back(projectLamp(fs.camera, pose, l));
    return t;
  };
  fs.typical = render(upwardCameraPose(0.9, 0.2, 0.1, kCameraZ));
  for (double yaw : { 0.0, 0.7, 1.5708, 2.4 })
    for (double x : { -0.8, -0.3, 0.3, 0.8 })
      for (double y : { -0.6, 0.0, 0.6 })
        fs.grid.push_back(render(upwardCameraPose(x, y, yaw, kCameraZ)));
  renderThreeLamps(fs, renderer, rng, opt);
  return fs;
}

GrayView view(const FrameSet& fs, const Truthed& t)
{
  return GrayView{ t.pixels.data(), fs.camera.width, fs.camera.height, static_cast<size_t>(fs.camera.width) };
}

template <class Fn>
void accuracyCounters(benchmark::State& state, const FrameSet& fs, Fn detect)
{
  std::vector<LampDetection> lamps;
  double sum = 0, worst = 0, worst_theta = 0;
  int n = 0;
  for (const Truthed& t : fs.grid)
  {
    detect(view(fs, t), lamps);
    for (const LampTruth& tr : t.truth)
    {
      if (!tr.fully_visible)
        continue;
      const LampDetection* best = nullptr;
      double bd = 0.25 * tr.length_px;
      for (const LampDetection& l : lamps)
      {
        const double d = std::hypot(l.u - tr.u, l.v - tr.v);
        if (d < bd)
        {
          bd = d;
          best = &l;
        }
      }
      if (!best)
        continue;
      sum += bd;
      worst = std::max(worst, bd);
      worst_theta = std::max(worst_theta, std::abs(wrapAxisAngle(best->theta - tr.theta)));
      ++n;
    }
  }
  state.counters["err_mean_px"] = n ? sum / n : 0.0;
  state.counters["err_max_px"] = worst;
  state.counters["theta_max_deg"] = worst_theta * 180.0 / M_PI;
  state.counters["lamps"] = n;
}

void BM_Ours(benchmark::State& state)
{
  FrameSet& fs = frames(static_cast<int>(state.range(0)));
  LampDetector det;
  det.setCamera(fs.camera);
  det.setLampShape(LampShape{ fs.camera.pfx * 1.2 / (2.9 - kCameraZ), fs.camera.pfy * 0.3 / (2.9 - kCameraZ) });
  std::vector<LampDetection> lamps;
  lamps.reserve(16);
  const GrayView v = view(fs, fs.typical);
  for (auto _ : state)
  {
    det.detect(v, lamps);
    benchmark::DoNotOptimize(lamps.data());
  }
  accuracyCounters(state, fs, [&](const GrayView& g, std::vector<LampDetection>& l) { det.detect(g, l); });
}

//! The nodelet's per-frame path: LampPipeline (mono8 read in place, detector, LampTracker) with
//! the lamp size and distance known (recovery on), one 30 Hz frame per iteration.
void BM_Pipeline(benchmark::State& state)
{
  FrameSet& fs = frames(static_cast<int>(state.range(0)));
  LampPipeline pipe;
  pipe.setFallbackShape(1.2, 0.3, 2.9 - kCameraZ);
  const FrameView frame{ PixelFormat::Mono8, fs.three.pixels.data(), fs.camera.width, fs.camera.height,
                         static_cast<size_t>(fs.camera.width) };
  double stamp = 0.0;
  for (auto _ : state)
  {
    const std::vector<LampDetection>& lamps = pipe.process(frame, fs.camera, stamp, std::nullopt);
    benchmark::DoNotOptimize(lamps.data());
    stamp += 1.0 / 30.0;
  }
  const std::vector<LampDetection>& lamps = pipe.process(frame, fs.camera, stamp, std::nullopt);
  int partial = 0, recovered = 0;
  for (const LampDetection& l : lamps)
  {
    partial += l.partial ? 1 : 0;
    recovered += l.recovered ? 1 : 0;
  }
  state.counters["found"] = static_cast<double>(lamps.size());
  state.counters["partial"] = partial;
  state.counters["recovered"] = recovered;
  accuracyCounters(state, fs, [&](const GrayView& g, std::vector<LampDetection>& l) {
    stamp += 1.0 / 30.0;
    l = pipe.process(FrameView{ PixelFormat::Mono8, g.data, g.width, g.height, g.step }, fs.camera, stamp,
                     std::nullopt);
  });
}

void runOpenCvBaseline(benchmark::State& state, OpenCvBaseline::Kind kind)
{
  FrameSet& fs = frames(static_cast<int>(state.range(0)));
  OpenCvBaseline base(kind, fs.camera, LampDetectorParams());
  std::vector<LampDetection> lamps;
  const GrayView v = view(fs, fs.typical);
  for (auto _ : state)
  {
    base.detect(v, lamps);
    benchmark::DoNotOptimize(lamps.data());
  }
  accuracyCounters(state, fs, [&](const GrayView& g, std::vector<LampDetection>& l) { base.detect(g, l); });
}

void BM_OpenCvNaive(benchmark::State& state)
{
  runOpenCvBaseline(state, OpenCvBaseline::Kind::kNaive);
}

void BM_OpenCvComposition(benchmark::State& state)
{
  runOpenCvBaseline(state, OpenCvBaseline::Kind::kComposition);
}

//! Floor: reading every byte of the frame once.
void BM_ReadFrame(benchmark::State& state)
{
  FrameSet& fs = frames(static_cast<int>(state.range(0)));
  const std::vector<uint8_t>& px = fs.typical.pixels;
  for (auto _ : state)
  {
    uint64_t sum = 0;
    for (uint8_t p : px)
      sum += p;
    benchmark::DoNotOptimize(sum);
  }
}

void BM_RemapOpenCv(benchmark::State& state)
{
  FrameSet& fs = frames(static_cast<int>(state.range(0)));
  LampDetector det;
  det.setCamera(fs.camera);
  std::vector<uint8_t> out(fs.typical.pixels.size());
  const GrayView v = view(fs, fs.typical);
  for (auto _ : state)
  {
    det.rectify(v, out.data(), static_cast<size_t>(fs.camera.width));  // cv::remap, CV_16SC2 maps
    benchmark::DoNotOptimize(out.data());
  }
}

void BM_RemapViSP(benchmark::State& state)
{
  FrameSet& fs = frames(static_cast<int>(state.range(0)));
  const CameraModel& cam = fs.camera;
  // ViSP's own model has one radial coefficient: maps from our plumb_bob model, applied by ViSP
  vpArray2D<int> mu(cam.height, cam.width), mv(cam.height, cam.width);
  vpArray2D<float> du(cam.height, cam.width), dv(cam.height, cam.width);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
    {
      const Point2d r = cam.rectifiedToRaw({ double(x), double(y) });
      const double fx = std::floor(r.x), fy = std::floor(r.y);
      mu[y][x] = static_cast<int>(fx);
      mv[y][x] = static_cast<int>(fy);
      du[y][x] = static_cast<float>(r.x - fx);
      dv[y][x] = static_cast<float>(r.y - fy);
    }
  vpImage<unsigned char> in(const_cast<uint8_t*>(fs.typical.pixels.data()), cam.height, cam.width, false);
  vpImage<unsigned char> out(cam.height, cam.width);
  for (auto _ : state)
  {
    vpImageTools::remap(in, mu, mv, du, dv, out);
    benchmark::DoNotOptimize(out.bitmap);
  }
}

int benchThreshold(const FrameSet& fs)
{
  std::array<uint32_t, 256> h{};
  return chooseThreshold(view(fs, fs.typical), LampDetectorParams(), h.data());
}

void BM_ComponentsOpenCvGrana(benchmark::State& state)
{
  FrameSet& fs = frames(static_cast<int>(state.range(0)));
  const cv::Mat src(fs.camera.height, fs.camera.width, CV_8UC1, fs.typical.pixels.data());
  cv::Mat bin, labels, stats, centroids;
  const int t = benchThreshold(fs);
  for (auto _ : state)
  {
    cv::threshold(src, bin, t, 255, cv::THRESH_BINARY);
    const int n = cv::connectedComponentsWithStats(bin, labels, stats, centroids, 8, CV_32S, cv::CCL_GRANA);
    benchmark::DoNotOptimize(n);
  }
}

#ifdef CLN_HAVE_VISP_IMGPROC
void BM_ComponentsViSP(benchmark::State& state)
{
  FrameSet& fs = frames(static_cast<int>(state.range(0)));
  const int t = benchThreshold(fs);
  vpImage<unsigned char> bin(fs.camera.height, fs.camera.width);
  vpImage<int> labels;
  for (auto _ : state)
  {
    for (unsigned int i = 0; i < bin.getSize(); ++i)
      bin.bitmap[i] = fs.typical.pixels[i] > t ? 255 : 0;
    int n = 0;
    vp::connectedComponents(bin, labels, n, vpImageMorphology::CONNEXITY_8);
    benchmark::DoNotOptimize(n);
  }
}
BENCHMARK(BM_ComponentsViSP)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
#endif

void BM_ComponentsRuns(benchmark::State& state)
{
  FrameSet& fs = frames(static_cast<int>(state.range(0)));
  const int t = benchThreshold(fs);
  RunLabeler labeler;
  labeler.reserve(fs.camera.width, fs.camera.height);
  const GrayView v = view(fs, fs.typical);
  for (auto _ : state)
  {
    labeler.label(v, t);  // threshold included: runs are extracted from the grey frame
    benchmark::DoNotOptimize(labeler.components().data());
  }
}

}  // namespace

BENCHMARK(BM_Pipeline)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Ours)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvComposition)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvNaive)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReadFrame)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RemapOpenCv)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RemapViSP)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ComponentsOpenCvGrana)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ComponentsRuns)->Arg(176)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
