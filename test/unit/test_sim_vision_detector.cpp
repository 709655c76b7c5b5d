// Behaviour of the lamp detector on rendered frames (truth from projectLamp()): partial lamps at
// each border and their recovery, two lamps, reflections below the area threshold, heavy noise,
// fringes, fixed and adaptive thresholds, the rectified debug image, bad input.

#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/shape_recovery.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{
constexpr double kCameraZ = 0.4;

struct Rendered
{
  CameraModel cam;
  std::vector<uint8_t> px;
  std::vector<LampTruth> truth;
  GrayView view() const { return GrayView{ px.data(), cam.width, cam.height, static_cast<size_t>(cam.width) }; }
};

Rendered render(const CeilingScene& scene, const Eigen::Isometry3d& pose, const RenderOptions& opt = RenderOptions(),
                const CameraModel& cam = referenceWideLens(), unsigned seed = 5)
{
  Rendered r;
  r.cam = cam;
  r.px.resize(static_cast<size_t>(cam.width) * cam.height);
  CeilingRenderer renderer(cam);
  std::mt19937 rng(seed);
  renderer.render(scene, pose, opt, rng, r.px.data(), cam.width);
  for (const CeilingLamp& l : scene.lamps)
    r.truth.push_back(projectLamp(cam, pose, l));
  return r;
}

CeilingScene lamps(std::initializer_list<CeilingLamp> l)
{
  CeilingScene s;
  s.lamps = l;
  return s;
}

CeilingLamp at(double x, double y, double yaw = 0.0)
{
  CeilingLamp l;
  l.x = x;
  l.y = y;
  l.yaw = yaw;
  return l;
}

LampShape shape(const CameraModel& cam)
{
  return LampShape{ cam.pfx * 1.2 / (2.9 - kCameraZ), cam.pfy * 0.3 / (2.9 - kCameraZ) };
}

const LampDetection* near(const std::vector<LampDetection>& d, const LampTruth& t, double gate)
{
  const LampDetection* best = nullptr;
  for (const LampDetection& l : d)
    if (std::hypot(l.u - t.u, l.v - t.v) < gate)
    {
      gate = std::hypot(l.u - t.u, l.v - t.v);
      best = &l;
    }
  return best;
}
}  // namespace

TEST(LampDetectorSim, FullLampIsMeasuredAtItsGeometricCentre)
{
  const Rendered r = render(lamps({ at(0.3, -0.2, 0.4) }), upwardCameraPose(0, 0, 0, kCameraZ));
  ASSERT_TRUE(r.truth[0].fully_visible);
  LampDetector det;
  det.setCamera(r.cam);
  std::vector<LampDetection> out;
  det.detect(r.view(), out);
  ASSERT_EQ(out.size(), 1u);
  const LampDetection& l = out[0];
  EXPECT_NEAR(l.u, r.truth[0].u, 0.3);
  EXPECT_NEAR(l.v, r.truth[0].v, 0.3);
  EXPECT_NEAR(wrapAxisAngle(l.theta - r.truth[0].theta), 0.0, 0.5 * M_PI / 180);
  EXPECT_NEAR(l.length, r.truth[0].length_px, 2.0);
  EXPECT_NEAR(l.width, r.truth[0].width_px, 1.5);
  EXPECT_FALSE(l.partial);
  EXPECT_FALSE(l.recovered);
  EXPECT_GT(l.reliability, 0.5);
  EXPECT_GT(l.sigma_u, 0.0);
  EXPECT_LT(l.sigma_u, 0.5);
  EXPECT_GT(l.area, 3500u);
  // eq. 6 is kept, and it is biased by the halo and vignetting (see README)
  EXPECT_GT(std::hypot(l.cog_u - r.truth[0].u, l.cog_v - r.truth[0].v), 0.5);
  EXPECT_EQ(det.lastStats().lamps, 1);
  EXPECT_GT(det.lastStats().background, 30.0);
}

TEST(LampDetectorSim, PartialLampsAtEachBorderAreFlaggedAndRecovered)
{
  // camera displacements that push the lamp across the top, bottom, left and right borders
  struct Case
  {
    double x, y, yaw;
    const char* name;
  };
  const Case cases[] = { { -0.85, 0.0, 0.0, "top" },          { 0.85, 0.0, 0.0, "bottom" },
                         { -1.1, 0.0, 1.5708, "left" },        { 1.1, 0.0, 1.5708, "right" },
                         { 0.0, -1.05, 1.5708, "top, long side" }, { 0.0, -1.1, 1.5708, "top, long side, small" },
                         { -0.7, 0.9, 0.6, "left, oblique" } };
  int recovered = 0;
  for (const Case& c : cases)
  {
    const Rendered r = render(lamps({ at(0, 0) }), upwardCameraPose(c.x, c.y, c.yaw, kCameraZ));
    ASSERT_TRUE(r.truth[0].in_view) << c.name;
    ASSERT_FALSE(r.truth[0].fully_visible) << c.name;
    LampDetector det;
    det.setCamera(r.cam);
    std::vector<LampDetection> out;
    det.detect(r.view(), out);
    const LampDetection* l = near(out, r.truth[0], 80.0);
    ASSERT_NE(l, nullptr) << c.name;
    EXPECT_TRUE(l->partial) << c.name;
    EXPECT_FALSE(l->recovered) << c.name << ": no shape known";
    det.setLampShape(shape(r.cam));
    det.detect(r.view(), out);
    l = near(out, r.truth[0], 80.0);
    ASSERT_NE(l, nullptr) << c.name;
    EXPECT_TRUE(l->partial) << c.name;
    if (l->area >= 4000)
    {
      EXPECT_TRUE(l->recovered) << c.name;
      EXPECT_LT(std::hypot(l->u - r.truth[0].u, l->v - r.truth[0].v), 2.0) << c.name;
      EXPECT_NEAR(wrapAxisAngle(l->theta - r.truth[0].theta), 0.0, 1.0 * M_PI / 180) << c.name;
      EXPECT_LT(l->reliability, 0.9) << c.name;
      ++recovered;
    }
    else
      EXPECT_FALSE(l->recovered) << c.name << " area " << l->area;
  }
  EXPECT_GE(recovered, 5);
}

TEST(LampDetectorSim, TwoLampsAndReflectionsBelowTheAreaThreshold)
{
  CeilingScene s = lamps({ at(0.0, -0.45, 0.2), at(0.1, 0.5, 0.2) });
  CeilingLamp glint;  // small bright reflections: rejected by area
  glint.x = 0.6;
  glint.y = 0.9;
  glint.length = 0.2;
  glint.width = 0.1;
  glint.halo = false;
  s.extras = { glint };
  glint.x = -0.7;
  glint.y = -0.8;
  s.extras.push_back(glint);
  const Rendered r = render(s, upwardCameraPose(0, 0, 0, kCameraZ));
  LampDetector det;
  det.setCamera(r.cam);
  std::vector<LampDetection> out;
  det.detect(r.view(), out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_GE(det.lastStats().rejected_small, 2);
  for (const LampTruth& t : r.truth)
  {
    ASSERT_TRUE(t.fully_visible);
    const LampDetection* l = near(out, t, 20.0);
    ASSERT_NE(l, nullptr);
    EXPECT_LT(std::hypot(l->u - t.u, l->v - t.v), 0.5);
  }
}

TEST(LampDetectorSim, HeavyNoiseStrongHaloAndFringesStayAccurate)
{
  CeilingScene s = lamps({ at(0.2, 0.3, -0.3) });
  // fringes: thin bright strips along the tube's long sides (reflections on the metal grid)
  for (double side : { -1.0, 1.0 })
  {
    CeilingLamp f = at(0.2 + side * 0.16 * std::sin(0.3), 0.3 + side * 0.16 * std::cos(0.3), -0.3);
    f.length = 0.9;
    f.width = 0.012;
    f.halo = false;
    f.louvre_bars = 0;
    f.radiance = 0.9;
    s.extras.push_back(f);
  }
  RenderOptions opt;
  opt.noise_sigma = 3.0;
  opt.halo_strength = 0.35;
  opt.vignetting = 0.45;
  const Rendered r = render(s, upwardCameraPose(0, 0, 0, kCameraZ), opt);
  LampDetector det;
  det.setCamera(r.cam);
  std::vector<LampDetection> out;
  det.detect(r.view(), out);
  const LampDetection* l = near(out, r.truth[0], 20.0);
  ASSERT_NE(l, nullptr);
  EXPECT_LT(std::hypot(l->u - r.truth[0].u, l->v - r.truth[0].v), 1.0);
  EXPECT_NEAR(wrapAxisAngle(l->theta - r.truth[0].theta), 0.0, 0.5 * M_PI / 180);
}

TEST(LampDetectorSim, FixedThresholdAndResolutions)
{
  for (double s : { 0.5, 1.0 })
  {
    const CameraModel cam = referenceWideLens().scaled(s);
    const Rendered r = render(lamps({ at(-0.2, 0.4, 1.0) }), upwardCameraPose(0, 0, 0, kCameraZ), RenderOptions(), cam);
    LampDetector det;
    LampDetectorParams p;
    p.adaptive_threshold = false;
    p.threshold = 170;
    det.setParams(p);
    det.setCamera(cam);
    std::vector<LampDetection> out;
    det.detect(r.view(), out);
    EXPECT_EQ(det.lastStats().threshold_used, 170);
    const LampDetection* l = near(out, r.truth[0], 20.0);
    ASSERT_NE(l, nullptr) << s;
    EXPECT_LT(std::hypot(l->u - r.truth[0].u, l->v - r.truth[0].v), 0.5) << s;
    // area filter scales with (width / 352)^2: a threshold above the lamp's area rejects it
    p.min_area = 9000;
    det.setParams(p);
    det.detect(r.view(), out);
    EXPECT_TRUE(out.empty()) << s;
    EXPECT_GE(det.lastStats().rejected_small, 1) << s;
  }
}

TEST(LampDetectorSim, EmptyCeilingGivesNoLamp)
{
  CeilingScene s;
  const Rendered r = render(s, upwardCameraPose(0, 0, 0, kCameraZ));
  LampDetector det;
  det.setCamera(r.cam);
  std::vector<LampDetection> out(3);
  det.detect(r.view(), out);
  EXPECT_TRUE(out.empty());
}

TEST(LampDetectorSim, RectifiedDebugImageMatchesOpenCvUndistort)
{
  const Rendered r = render(lamps({ at(0.1, 0.2, 0.5) }), upwardCameraPose(0, 0, 0, kCameraZ));
  LampDetector det;
  det.setCamera(r.cam);
  std::vector<uint8_t> out(r.px.size() + 16 * r.cam.height);
  const size_t step = r.cam.width + 16;  // padded rows
  det.rectify(r.view(), out.data(), step);
  const CameraModel& c = r.cam;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << c.k1, c.k2, c.p1, c.p2, c.k3);
  const cv::Mat P = (cv::Mat_<double>(3, 3) << c.pfx, 0, c.pcx, 0, c.pfy, c.pcy, 0, 0, 1);
  cv::Mat ref;
  cv::undistort(cv::Mat(c.height, c.width, CV_8UC1, const_cast<uint8_t*>(r.px.data())), ref, K, D, P);
  const cv::Mat ours(c.height, c.width, CV_8UC1, out.data(), step);
  cv::Mat diff;
  cv::absdiff(ours, ref, diff);
  // compare away from the borders (OpenCV's iterative inverse differs where the lens folds)
  const cv::Rect inner(20, 20, c.width - 40, c.height - 40);
  EXPECT_LT(cv::mean(diff(inner))[0], 2.0);
}

TEST(LampDetectorSim, BadInputIsRefusedWithAReason)
{
  LampDetector det;
  std::vector<LampDetection> out;
  std::vector<uint8_t> px(352 * 288, 0);
  const GrayView v{ px.data(), 352, 288, 352 };
  EXPECT_THROW(det.detect(v, out), std::logic_error);
  CameraModel bad = referenceWideLens();
  bad.fx = 0;
  try
  {
    det.setCamera(bad);
    FAIL() << "degenerate camera accepted";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos) << e.what();
  }
  det.setCamera(referenceWideLens());
  const GrayView small{ px.data(), 176, 144, 176 };
  EXPECT_THROW(det.detect(small, out), std::invalid_argument);
  const GrayView short_step{ px.data(), 352, 288, 100 };
  EXPECT_THROW(det.detect(short_step, out), std::invalid_argument);
  det.detect(v, out);  // a black frame is fine
  EXPECT_TRUE(out.empty());
}
