// Accuracy of the lamp detector on frames of the ceiling renderer (truth from projectLamp()), at
// the three webcam resolutions with the reference wide lens (k1 = -0.28), vignetting, halo,
// louvre bars and sensor noise; the two stock OpenCV pipelines are measured on the same frames
// and printed for comparison (README accuracy table).

#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "opencv_baselines.h"
#include "ceiling_lamp_nav/vision/shape_recovery.h"
#include "vision_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

constexpr double kCameraZ = 0.4;  // lamps 2.5 m above the camera, as in referenceWideLens()

//! The reference lens at 176x144, 352x288 or 640x480 (a 4:3 sensor of the same lens).
CameraModel cameraFor(int width)
{
  return referenceWideLens(width, width == 640 ? 480 : width * 288 / 352);
}

struct ErrorStats
{
  std::vector<double> centre;  // px
  std::vector<double> theta;   // rad
  int missed = 0;
  double mean() const
  {
    double s = 0;
    for (double e : centre)
      s += e;
    return centre.empty() ? 0.0 : s / centre.size();
  }
  double max() const { return centre.empty() ? 0.0 : *std::max_element(centre.begin(), centre.end()); }
  double maxTheta() const { return theta.empty() ? 0.0 : *std::max_element(theta.begin(), theta.end()); }
};

struct Frame
{
  std::vector<uint8_t> pixels;
  std::vector<LampTruth> truth;
};

struct Scenario
{
  RenderOptions options;
  CeilingScene scene;  // lamps at the origin region; the camera moves
};

//! Poses putting one lamp at a grid of image positions and angles.
std::vector<Eigen::Isometry3d> poseGrid(int nx, int ny, const std::vector<double>& yaws, double reach_x,
                                        double reach_y)
{
  std::vector<Eigen::Isometry3d> poses;
  for (double yaw : yaws)
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j)
      {
        const double x = -reach_x + 2.0 * reach_x * i / std::max(1, nx - 1);
        const double y = -reach_y + 2.0 * reach_y * j / std::max(1, ny - 1);
        poses.push_back(upwardCameraPose(x, y, yaw, kCameraZ));
      }
  return poses;
}

struct Evaluation
{
  ErrorStats full, recovered, cog;
  int frames = 0, full_lamps = 0, partial_lamps = 0, false_positives = 0;
};

using DetectFn = std::function<void(const GrayView&, std::vector<LampDetection>&)>;

//! Renders each pose once and runs every pipeline on the same frame.
std::vector<Evaluation> evaluate(const CameraModel& cam, const CeilingScene& scene, const RenderOptions& opt,
                                 const std::vector<Eigen::Isometry3d>& poses, const std::vector<DetectFn>& pipelines,
                                 unsigned seed = 1)
{
  CeilingRenderer renderer(cam);
  std::mt19937 rng(seed);
  std::vector<uint8_t> img(static_cast<size_t>(cam.width) * cam.height);
  std::vector<LampDetection> lamps;
  std::vector<Evaluation> evs(pipelines.size());
  for (const Eigen::Isometry3d& pose : poses)
  {
    renderer.render(scene, pose, opt, rng, img.data(), cam.width);
    const GrayView view{ img.data(), cam.width, cam.height, static_cast<size_t>(cam.width) };
    for (size_t k = 0; k < pipelines.size(); ++k)
    {
      Evaluation& ev = evs[k];
      pipelines[k](view, lamps);
      ++ev.frames;
      for (const CeilingLamp& lamp : scene.lamps)
      {
        const LampTruth t = projectLamp(cam, pose, lamp);
        if (!t.in_view)
          continue;
        const LampDetection* d = nearestDetection(lamps, t.u, t.v, (t.fully_visible ? 0.25 : 0.6) * t.length_px);
        if (t.fully_visible)
        {
          ++ev.full_lamps;
          if (!d)
          {
            ++ev.full.missed;
            continue;
          }
          ev.full.centre.push_back(std::hypot(d->u - t.u, d->v - t.v));
          ev.full.theta.push_back(std::abs(wrapAxisAngle(d->theta - t.theta)));
          ev.cog.centre.push_back(std::hypot(d->cog_u - t.u, d->cog_v - t.v));
        }
        else
        {
          ++ev.partial_lamps;
          if (d && d->recovered)
          {
            ev.recovered.centre.push_back(std::hypot(d->u - t.u, d->v - t.v));
            ev.recovered.theta.push_back(std::abs(wrapAxisAngle(d->theta - t.theta)));
          }
        }
      }
    }
  }
  return evs;
}

CeilingScene oneLamp()
{
  CeilingScene s;
  CeilingLamp l;
  s.lamps.push_back(l);
  return s;
}

LampShape shapeFor(const CameraModel& cam)
{
  const double dz = 2.9 - kCameraZ;
  return LampShape{ cam.pfx * 1.2 / dz, cam.pfy * 0.3 / dz };
}

void printRow(const char* name, int width, const Evaluation& e)
{
  std::printf("[accuracy] %-12s %4d px: full %3d lamps (missed %d) centre mean %.3f max %.3f px, theta max %.3f deg;"
              " recovered %3zu/%3d mean %.3f max %.3f px\n",
              name, width, e.full_lamps, e.full.missed, e.full.mean(), e.full.max(), e.full.maxTheta() * 180 / M_PI,
              e.recovered.centre.size(), e.partial_lamps, e.recovered.mean(), e.recovered.max());
}

class Accuracy : public ::testing::TestWithParam<int>
{
};

}  // namespace

TEST_P(Accuracy, FullAndPartialLampsAcrossTheFieldOfView)
{
  const int width = GetParam();
  const CameraModel cam = cameraFor(width);
  const CeilingScene scene = oneLamp();
  RenderOptions opt;  // defaults: vignetting, halo, louvre bars, noise 2.5
  const std::vector<double> yaws = { 0.0, 0.35, 0.8, 1.2, M_PI / 2, 2.1, 2.7 };
  // rendering dominates the run time: fewer poses at 640x480
  const std::vector<Eigen::Isometry3d> poses =
      width >= 640 ? poseGrid(6, 5, { 0.0, 0.8, M_PI / 2, 2.3 }, 1.3, 1.0) : poseGrid(8, 6, yaws, 1.7, 1.4);

  LampDetector det;
  det.setCamera(cam);
  det.setLampShape(shapeFor(cam));
  OpenCvBaseline naive(OpenCvBaseline::Kind::kNaive, cam, det.params());
  OpenCvBaseline comp(OpenCvBaseline::Kind::kComposition, cam, det.params());
  const std::vector<Evaluation> evs =
      evaluate(cam, scene, opt, poses,
               { [&](const GrayView& v, std::vector<LampDetection>& l) { det.detect(v, l); },
                 [&](const GrayView& v, std::vector<LampDetection>& l) { naive.detect(v, l); },
                 [&](const GrayView& v, std::vector<LampDetection>& l) { comp.detect(v, l); } });
  const Evaluation& ours = evs[0];
  printRow("ours", width, ours);
  std::printf("[accuracy] %-12s %4d px: eq.6 CoG of the same lamps: mean %.3f max %.3f px\n", "ours-eq6", width,
              ours.cog.mean(), ours.cog.max());
  printRow("naive", width, evs[1]);
  printRow("composition", width, evs[2]);

  EXPECT_GE(ours.full_lamps, 30);
  EXPECT_EQ(ours.full.missed, 0);
  EXPECT_LT(ours.full.mean(), 0.3);
  EXPECT_LT(ours.full.max(), 1.0);
  EXPECT_LT(ours.full.maxTheta(), 0.5 * M_PI / 180.0);
  EXPECT_GT(ours.recovered.centre.size(), 10u);
  EXPECT_LT(ours.recovered.mean(), 2.0);
}

INSTANTIATE_TEST_SUITE_P(Resolutions, Accuracy, ::testing::Values(176, 352, 640));
