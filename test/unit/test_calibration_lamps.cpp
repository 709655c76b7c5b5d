// End to end, as a user would do it: calibrate the webcam from grid images (calibrate_grid's
// core), then measure lamps through the error map E it produced. The bound: lamp centres
// through E within 0.3 px mean and 1 px max of the truth in the true camera's pixel frame (the
// truth projects through the true K; E's lamps are in E's ideal intrinsics, which the calibration
// recovers). The same lamps through the plumb_bob fit of the same calibration are printed beside.
#include "ceiling_lamp_nav/calibration/grid_calibration.h"
#include "ceiling_lamp_nav/calibration/grid_synth.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "calibration_test_support.h"
#include "vision_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

struct Figures
{
  std::vector<double> err;
  int missed = 0;
  double mean() const
  {
    double s = 0.0;
    for (double e : err)
      s += e;
    return err.empty() ? 0.0 : s / err.size();
  }
  double max() const { return err.empty() ? 0.0 : *std::max_element(err.begin(), err.end()); }
};

}  // namespace

TEST(CalibrationEndToEnd, LampsThroughTheCalibratedErrorMapAreWithinAThirdOfAPixel)
{
  const CameraModel lens = trueLens(1.0);
  const GridSpec spec = paperGrid();
  // Three views, the board about 1 deg off and a few cm off-centre, blur, noise, vignetting.
  std::vector<cv::Mat> views;
  for (int k = 0; k < 3; ++k)
    views.push_back(renderGridImage(spec, lens, calibrationView(k)));
  const GridCalibration cal = calibrateGrid(views, spec);
  ASSERT_TRUE(cal.problem.empty()) << cal.problem;
  const auto map = std::make_shared<const ErrorMap>(cal.error_map);
  std::printf("[calib->lamps] ideal intrinsics f %.3f %.3f c %.3f %.3f (true %.1f, %.1f %.1f)\n", map->fx, map->fy,
              map->cx, map->cy, lens.fx, lens.cx, lens.cy);

  LampDetector through_e, through_fit;
  through_e.setErrorMap(map);
  through_fit.setCamera(cal.plumb_bob);
  const double dz = 2.5;
  for (LampDetector* d : { &through_e, &through_fit })
    d->setLampShape(LampShape{ lens.fx * 1.2 / dz, lens.fx * 0.3 / dz });
  CeilingRenderer renderer(lens);
  CeilingScene scene;
  scene.lamps.push_back(CeilingLamp{});
  RenderOptions opt;
  std::mt19937 rng(5);
  std::vector<uint8_t> img(static_cast<std::size_t>(lens.width) * lens.height);
  std::vector<LampDetection> lamps;
  Figures e_fig, fit_fig;
  int whole = 0;
  for (double yaw : { 0.0, 0.8, M_PI / 2, 2.3 })
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 5; ++j)
      {
        const Eigen::Isometry3d pose = upwardCameraPose(-1.0 + 0.4 * i, -0.8 + 0.4 * j, yaw, 0.4);
        renderer.render(scene, pose, opt, rng, img.data(), lens.width);
        const LampTruth t = projectLamp(lens, pose, scene.lamps[0]);
        if (!t.in_view || !t.fully_visible)
          continue;
        ++whole;
        const GrayView view{ img.data(), lens.width, lens.height, static_cast<std::size_t>(lens.width) };
        for (auto [det, fig] : { std::pair{ &through_e, &e_fig }, std::pair{ &through_fit, &fit_fig } })
        {
          det->detect(view, lamps);
          const LampDetection* d = nearestDetection(lamps, t.u, t.v, 0.25 * t.length_px);
          if (!d)
            ++fig->missed;
          else
            fig->err.push_back(std::hypot(d->u - t.u, d->v - t.v));
        }
      }
  std::printf("[calib->lamps] %d whole lamps; through E: missed %d, centre mean %.3f max %.3f px; through the "
              "plumb_bob fit: missed %d, mean %.3f max %.3f px\n",
              whole, e_fig.missed, e_fig.mean(), e_fig.max(), fit_fig.missed, fit_fig.mean(), fit_fig.max());
  EXPECT_GE(whole, 30);
  EXPECT_EQ(e_fig.missed, 0);
  EXPECT_LT(e_fig.mean(), 0.3);
  EXPECT_LT(e_fig.max(), 1.0);
}
