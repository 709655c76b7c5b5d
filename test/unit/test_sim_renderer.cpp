// Unit tests of the ceiling camera renderer (no ROS): geometry against projectLamp() and the
// CameraModel, appearance (louvre bars, halo, saturation, switched-off lamps, extras) and sensor
// effects (vignetting, noise determinism, motion blur, response curve).
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

constexpr double kCeiling = 2.9;
constexpr double kCameraZ = 0.4;  // camera 2.5 m below the lamps

CameraModel pinholeCamera()
{
  CameraModel m = referenceWideLens();
  m.k1 = m.k2 = 0.0;
  m.pfx = m.fx;
  m.pfy = m.fy;
  m.pcx = m.cx;
  m.pcy = m.cy;
  return m;
}

//! Noise-free, unvignetted, unsaturated (exposure 0.8: tube 224, ceiling 56) options.
RenderOptions cleanOptions()
{
  RenderOptions o;
  o.exposure = 0.8;
  o.vignetting = 0.0;
  o.noise_sigma = 0.0;
  return o;
}

CeilingScene flatScene()
{
  CeilingScene s;
  s.ceiling_z = kCeiling;
  s.tile_size = 0.0;
  return s;
}

CeilingLamp lampAt(double x, double y, double yaw)
{
  CeilingLamp l;
  l.x = x;
  l.y = y;
  l.z = kCeiling;
  l.yaw = yaw;
  return l;
}

struct Frame
{
  int width = 0, height = 0;
  std::vector<uint8_t> data;
  int at(int u, int v) const { return data[static_cast<size_t>(v) * width + u]; }
};

Frame render(CeilingRenderer& r, const CeilingScene& scene, const Eigen::Isometry3d& pose, const RenderOptions& opt,
             unsigned seed = 1)
{
  Frame f;
  f.width = r.camera().width;
  f.height = r.camera().height;
  f.data.assign(static_cast<size_t>(f.width) * f.height, 0);
  std::mt19937 rng(seed);
  r.render(scene, pose, opt, rng, f.data.data(), static_cast<size_t>(f.width));
  return f;
}

//! Number of 8-connected components of pixels above `threshold` with at least `min_area` pixels.
int countComponents(const Frame& f, int threshold, int min_area)
{
  std::vector<int> label(f.data.size(), 0);
  std::vector<int> stack;
  int count = 0;
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u)
    {
      const size_t i = static_cast<size_t>(v) * f.width + u;
      if (label[i] != 0 || f.data[i] <= threshold)
        continue;
      int area = 0;
      label[i] = 1;
      stack.assign(1, static_cast<int>(i));
      while (!stack.empty())
      {
        const int k = stack.back();
        stack.pop_back();
        ++area;
        const int ku = k % f.width, kv = k / f.width;
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du)
          {
            const int nu = ku + du, nv = kv + dv;
            if (nu < 0 || nv < 0 || nu >= f.width || nv >= f.height)
              continue;
            const size_t j = static_cast<size_t>(nv) * f.width + nu;
            if (label[j] == 0 && f.data[j] > threshold)
            {
              label[j] = 1;
              stack.push_back(static_cast<int>(j));
            }
          }
      }
      if (area >= min_area)
        ++count;
    }
  return count;
}

}  // namespace

//! Renderers are costly to build (one undistorted ray per sub-sample): the tests share one per
//! camera and sampling, built on first use, dropped after the suite.
class SimRenderer : public ::testing::Test
{
protected:
  static CeilingRenderer& reference(int supersample) { return cached(referenceCache(), referenceWideLens(), supersample); }
  static CeilingRenderer& pinhole(int supersample) { return cached(pinholeCache(), pinholeCamera(), supersample); }
  static void TearDownTestSuite()
  {
    for (auto& r : referenceCache())
      r.reset();
    for (auto& r : pinholeCache())
      r.reset();
  }

private:
  using Cache = std::array<std::unique_ptr<CeilingRenderer>, 4>;
  static Cache& referenceCache()
  {
    static Cache c;
    return c;
  }
  static Cache& pinholeCache()
  {
    static Cache c;
    return c;
  }
  static CeilingRenderer& cached(Cache& c, const CameraModel& cam, int supersample)
  {
    auto& slot = c.at(static_cast<size_t>(supersample));
    if (!slot)
      slot = std::make_unique<CeilingRenderer>(cam, supersample);
    return *slot;
  }
};

TEST_F(SimRenderer, LampRendersAtProjectedCentreWithPinholeLens)
{
  CeilingRenderer& renderer = pinhole(3);
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  const RenderOptions opt = cleanOptions();
  const double background = opt.exposure * kGreyPerRadiance * 0.25;  // flat ceiling grey
  const CeilingLamp lamps[] = { lampAt(0.0, 0.0, 0.0), lampAt(0.37, -0.21, 0.4), lampAt(-0.3, 0.45, 1.9) };
  for (const CeilingLamp& lamp : lamps)
  {
    CeilingScene scene = flatScene();
    scene.lamps.push_back(lamp);
    const Frame f = render(renderer, scene, pose, opt);
    double sw = 0.0, su = 0.0, sv = 0.0;
    for (int v = 0; v < f.height; ++v)
      for (int u = 0; u < f.width; ++u)
      {
        const double w = f.at(u, v) - background;
        if (w > 0.0)
        {
          sw += w;
          su += w * u;
          sv += w * v;
        }
      }
    ASSERT_GT(sw, 0.0);
    const LampTruth t = projectLamp(renderer.camera(), pose, lamp);
    ASSERT_TRUE(t.fully_visible);
    EXPECT_NEAR(su / sw, t.u, 0.05) << "lamp at " << lamp.x << ", " << lamp.y;
    EXPECT_NEAR(sv / sw, t.v, 0.05) << "lamp at " << lamp.x << ", " << lamp.y;
  }
}

TEST_F(SimRenderer, ProjectLampAgreesWithCameraModel)
{
  const CameraModel cam = referenceWideLens();
  const Eigen::Isometry3d pose = upwardCameraPose(1.0, 2.0, 0.3, kCameraZ);
  const CeilingLamp lamp = lampAt(1.4, 2.2, 1.0);
  const LampTruth t = projectLamp(cam, pose, lamp);

  const Eigen::Isometry3d cam_T_world = pose.inverse();
  auto rectified = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector3d c = cam_T_world * w;
    return cam.normalizedToRectified({ c.x() / c.z(), c.y() / c.z() });
  };
  const Eigen::Vector3d centre(lamp.x, lamp.y, lamp.z);
  const Eigen::Vector3d along(std::cos(lamp.yaw), std::sin(lamp.yaw), 0.0);
  const Point2d c = rectified(centre);
  EXPECT_NEAR(t.u, c.x, 1e-9);
  EXPECT_NEAR(t.v, c.y, 1e-9);
  const Point2d e0 = rectified(centre - 0.6 * along), e1 = rectified(centre + 0.6 * along);
  double theta = std::atan2(e1.y - e0.y, e1.x - e0.x);
  while (theta > M_PI / 2)
    theta -= M_PI;
  while (theta <= -M_PI / 2)
    theta += M_PI;
  EXPECT_NEAR(t.theta, theta, 1e-9);
  EXPECT_GT(t.theta, -M_PI / 2);
  EXPECT_LE(t.theta, M_PI / 2);
  EXPECT_NEAR(t.length_px, std::hypot(e1.x - e0.x, e1.y - e0.y), 1e-9);
  // 2.5 m away: 1.2 m x 0.3 m at P's 285 px focal length
  EXPECT_NEAR(t.length_px, 1.2 * 285.0 / 2.5, 0.5);
  EXPECT_NEAR(t.width_px, 0.3 * 285.0 / 2.5, 0.2);
  const Eigen::Vector3d cc = cam_T_world * centre;
  const Point2d raw = cam.normalizedToRaw({ cc.x() / cc.z(), cc.y() / cc.z() });
  EXPECT_NEAR(t.raw_u, raw.x, 1e-9);
  EXPECT_NEAR(t.raw_v, raw.y, 1e-9);
  EXPECT_TRUE(t.in_view);
  EXPECT_TRUE(t.fully_visible);

  // Behind the camera: nothing is in view.
  CeilingLamp below = lamp;
  below.z = 0.0;
  const LampTruth tb = projectLamp(cam, pose, below);
  EXPECT_FALSE(tb.in_view);
  EXPECT_FALSE(tb.fully_visible);
}

TEST_F(SimRenderer, UpwardCameraImageIsNotMirrored)
{
  const CameraModel cam = referenceWideLens();
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  // forward (+x) appears toward the image top, left (+y) toward the image right
  const LampTruth ahead = projectLamp(cam, pose, lampAt(0.5, 0.0, 0.0));
  EXPECT_NEAR(ahead.u, cam.pcx, 1e-9);
  EXPECT_LT(ahead.v, cam.pcy - 30.0);
  const LampTruth left = projectLamp(cam, pose, lampAt(0.0, 0.5, 0.0));
  EXPECT_GT(left.u, cam.pcx + 30.0);
  EXPECT_NEAR(left.v, cam.pcy, 1e-9);
  // a lamp along the robot's heading is vertical in the image
  EXPECT_NEAR(std::abs(projectLamp(cam, pose, lampAt(0.0, 0.0, 0.0)).theta), M_PI / 2, 1e-9);
  // the pose helper is base pose * mount
  const Eigen::Isometry3d p2 = upwardCameraPose(1.0, -2.0, 0.7, 0.35);
  EXPECT_NEAR((p2.linear().col(2) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((p2.translation() - Eigen::Vector3d(1.0, -2.0, 0.35)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(p2.linear().determinant(), 1.0, 1e-12);
}

TEST_F(SimRenderer, DistortedOutlineMatchesProjection)
{
  CeilingRenderer& renderer = reference(3);
  const CameraModel& cam = renderer.camera();
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.2, kCameraZ);
  RenderOptions opt = cleanOptions();
  opt.halo_strength = 0.0;
  CeilingLamp lamp = lampAt(0.35, 0.55, 0.7);  // off-centre: distortion matters
  lamp.louvre_bars = 0;
  CeilingScene scene = flatScene();
  scene.lamps.push_back(lamp);
  const Frame f = render(renderer, scene, pose, opt);
  const LampTruth t = projectLamp(cam, pose, lamp);
  ASSERT_TRUE(t.fully_visible);

  const Eigen::Isometry3d cam_T_world = pose.inverse();
  const Eigen::Vector3d centre(lamp.x, lamp.y, lamp.z);
  const Eigen::Vector3d along(std::cos(lamp.yaw), std::sin(lamp.yaw), 0.0);
  const Eigen::Vector3d across(-std::sin(lamp.yaw), std::cos(lamp.yaw), 0.0);
  int checked = 0;
  // points along each edge (away from the corners), 3 cm (about 4 px) inside and outside it
  const double half[2] = { 0.6, 0.15 };
  for (int edge = 0; edge < 4; ++edge)
  {
    const bool long_edge = edge < 2;
    const double sign = (edge % 2 == 0) ? 1.0 : -1.0;
    const Eigen::Vector3d normal = (long_edge ? across : along) * sign;
    const Eigen::Vector3d tangent = long_edge ? along : across;
    const double normal_half = long_edge ? half[1] : half[0];
    const double tangent_half = long_edge ? half[0] : half[1];
    for (int i = 0; i <= 16; ++i)
    {
      const double s = (-0.8 + 1.6 * i / 16.0) * tangent_half;
      for (int side = -1; side <= 1; side += 2)
      {
        const Eigen::Vector3d w = centre + s * tangent + (normal_half + side * 0.03) * normal;
        const Eigen::Vector3d pc = cam_T_world * w;
        const Point2d raw = cam.normalizedToRaw({ pc.x() / pc.z(), pc.y() / pc.z() });
        const int u = static_cast<int>(std::lround(raw.x)), v = static_cast<int>(std::lround(raw.y));
        ASSERT_TRUE(u >= 0 && v >= 0 && u < f.width && v < f.height);
        if (side < 0)
          EXPECT_EQ(f.at(u, v), 224) << "inside the outline at " << u << "," << v;
        else
          EXPECT_EQ(f.at(u, v), 56) << "outside the outline at " << u << "," << v;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 4 * 17 * 2);
}

TEST_F(SimRenderer, SwitchedOffLampIsInvisible)
{
  CeilingRenderer& renderer = reference(2);
  RenderOptions opt;  // defaults: noise, vignetting, textured ceiling below
  opt.supersample = 2;
  const Eigen::Isometry3d pose = upwardCameraPose(0.3, 0.1, 0.2, kCameraZ);
  CeilingScene off;
  CeilingLamp lamp = lampAt(0.3, 0.1, 0.5);
  lamp.radiance = 0.0;
  off.lamps.push_back(lamp);
  CeilingScene none;
  none.lamps.clear();
  const Frame a = render(renderer, off, pose, opt, 7);
  const Frame b = render(renderer, none, pose, opt, 7);
  EXPECT_EQ(a.data, b.data);
  lamp.radiance = 1.0;
  CeilingScene on;
  on.lamps.push_back(lamp);
  const Frame c = render(renderer, on, pose, opt, 7);
  EXPECT_NE(a.data, c.data);
}

TEST_F(SimRenderer, ExtrasRenderLikeLamps)
{
  CeilingRenderer& renderer = reference(2);
  RenderOptions opt = cleanOptions();
  opt.supersample = 2;
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  CeilingScene scene = flatScene();
  CeilingLamp sign = lampAt(-0.4, 0.3, 0.2);  // an exit sign, 0.35 x 0.15 m, no louvre
  sign.length = 0.35;
  sign.width = 0.15;
  sign.louvre_bars = 0;
  sign.radiance = 0.9;
  sign.halo = false;
  scene.extras.push_back(sign);
  const Frame f = render(renderer, scene, pose, opt);
  const LampTruth t = projectLamp(renderer.camera(), pose, sign);
  ASSERT_TRUE(t.in_view);
  EXPECT_EQ(f.at(static_cast<int>(std::lround(t.raw_u)), static_cast<int>(std::lround(t.raw_v))),
            static_cast<int>(std::lround(0.9 * 224)));
  EXPECT_EQ(countComponents(f, 140, 20), 1);
  EXPECT_EQ(f.at(5, 5), 56);  // the rest is ceiling
}

TEST_F(SimRenderer, NoiseIsDeterministicPerSeed)
{
  CeilingRenderer& renderer = reference(1);
  RenderOptions opt = cleanOptions();
  opt.supersample = 1;
  opt.noise_sigma = 2.5;
  opt.brightness = 60.0;  // ceiling at mid grey: no clipping of the noise
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  const CeilingScene scene = flatScene();
  const Frame a = render(renderer, scene, pose, opt, 42);
  const Frame b = render(renderer, scene, pose, opt, 42);
  const Frame c = render(renderer, scene, pose, opt, 43);
  EXPECT_EQ(a.data, b.data);
  EXPECT_NE(a.data, c.data);
  RenderOptions clean = opt;
  clean.noise_sigma = 0.0;
  const Frame d = render(renderer, scene, pose, clean, 42);
  double s = 0.0, s2 = 0.0;
  for (size_t i = 0; i < a.data.size(); ++i)
  {
    const double e = static_cast<double>(a.data[i]) - d.data[i];
    s += e;
    s2 += e * e;
  }
  const double n = static_cast<double>(a.data.size());
  const double mean = s / n;
  const double sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.05);
  EXPECT_NEAR(sd, std::sqrt(2.5 * 2.5 + 1.0 / 12.0), 0.1);  // gaussian + rounding
}

TEST_F(SimRenderer, LouvreBarsAreVisibleButDoNotSplitTheLamp)
{
  CeilingRenderer& renderer = reference(3);
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  RenderOptions opt = cleanOptions();
  opt.vignetting = 0.35;
  opt.noise_sigma = 2.5;
  const CeilingLamp lamp = lampAt(0.1, -0.2, 0.0);  // long axis vertical in the image
  CeilingScene scene = flatScene();
  scene.lamps.push_back(lamp);
  const Frame f = render(renderer, scene, pose, opt);
  const LampTruth t = projectLamp(renderer.camera(), pose, lamp);
  ASSERT_TRUE(t.fully_visible);
  // profile along the tube: bright segments and darker bars
  const int u = static_cast<int>(std::lround(t.raw_u));
  int lo = 255, hi = 0, dips = 0;
  bool in_bar = false;
  const int v0 = static_cast<int>(std::lround(t.raw_v - 0.4 * t.length_px));
  const int v1 = static_cast<int>(std::lround(t.raw_v + 0.4 * t.length_px));
  for (int v = v0; v <= v1; ++v)
  {
    lo = std::min(lo, f.at(u, v));
    hi = std::max(hi, f.at(u, v));
  }
  for (int v = v0; v <= v1; ++v)
  {
    const bool dark = f.at(u, v) < (lo + hi) / 2;
    if (dark && !in_bar)
      ++dips;
    in_bar = dark;
  }
  EXPECT_LT(lo, 0.9 * hi);
  EXPECT_GE(dips, 4);  // 6 bars, 4 or more inside the central 80 % of the length
  // at thresholds from 30 % to 60 % of the way from background to tube: one lamp (noise makes
  // isolated specks in the halo's tail at low thresholds, which any area filter removes)
  const double background = 56.0, tube = hi;
  for (double frac : { 0.3, 0.4, 0.5, 0.6 })
  {
    const int thr = static_cast<int>(background + frac * (tube - background));
    EXPECT_EQ(countComponents(f, thr, 30), 1) << "threshold " << thr;
  }
  EXPECT_EQ(countComponents(f, static_cast<int>(background + 0.5 * (tube - background)), 1), 1);
  // saturated default exposure: still one lamp at a mid threshold
  RenderOptions sat = opt;
  sat.exposure = 1.0;
  const Frame g = render(renderer, scene, pose, sat);
  EXPECT_EQ(countComponents(g, (70 + 255) / 2, 1), 1);
}

TEST_F(SimRenderer, SaturationAndResponseCurve)
{
  CeilingRenderer& renderer = reference(1);
  RenderOptions opt = cleanOptions();
  opt.supersample = 1;
  opt.exposure = 1.0;
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  CeilingLamp lamp = lampAt(0.0, 0.0, 0.0);
  lamp.louvre_bars = 0;
  CeilingScene scene = flatScene();
  scene.lamps.push_back(lamp);
  const Frame f = render(renderer, scene, pose, opt);
  const LampTruth t = projectLamp(renderer.camera(), pose, lamp);
  EXPECT_EQ(f.at(static_cast<int>(t.raw_u), static_cast<int>(t.raw_v)), 255);  // 280 clips
  EXPECT_EQ(f.at(3, 3), 70);
  RenderOptions bright = opt;
  bright.brightness = 20.0;
  EXPECT_EQ(render(renderer, scene, pose, bright).at(3, 3), 90);
  RenderOptions contrast = opt;
  contrast.contrast = 2.0;
  EXPECT_EQ(render(renderer, scene, pose, contrast).at(3, 3), 12);  // 128 + 2 (70 - 128)
  RenderOptions dark = opt;
  dark.exposure = 0.5;
  EXPECT_EQ(render(renderer, scene, pose, dark).at(3, 3), 35);
}

TEST_F(SimRenderer, VignettingDarkensCorners)
{
  CeilingRenderer& renderer = reference(1);
  RenderOptions opt = cleanOptions();
  opt.supersample = 1;
  opt.brightness = 100.0;   // offset after the vignetted radiance: remove it below
  opt.exposure = 2.0;       // ceiling at 140 + 100 = 240 on axis
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  const CeilingScene scene = flatScene();
  const Frame flat = render(renderer, scene, pose, opt);
  EXPECT_EQ(flat.at(0, 0), flat.at(175, 143));
  opt.vignetting = 0.35;
  const Frame f = render(renderer, scene, pose, opt);
  const double centre = f.at(175, 143) - 100.0, corner = f.at(0, 0) - 100.0;
  EXPECT_NEAR(centre, 140.0, 1.0);
  EXPECT_NEAR(corner / centre, 0.65, 0.01);  // the corner pixel has the widest field angle
  EXPECT_GT(f.at(0, 143), f.at(0, 0));       // monotonic toward the corner
  EXPECT_GT(f.at(100, 143), f.at(0, 143));
}

TEST_F(SimRenderer, FullyVisibleMatchesTheBorder)
{
  CeilingRenderer& renderer = reference(1);
  RenderOptions opt = cleanOptions();
  opt.supersample = 1;
  opt.halo_strength = 0.0;
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  const int mid = (56 + 224) / 2;
  int seen_full = 0, seen_cut = 0;
  // slide a lamp (long axis along the image v axis) toward the image's right border
  for (double left = 0.0; left < 2.0; left += 0.03)
  {
    CeilingLamp lamp = lampAt(0.0, left, 0.0);
    lamp.louvre_bars = 0;
    const LampTruth t = projectLamp(renderer.camera(), pose, lamp);
    if (!t.in_view)
      break;
    CeilingScene scene = flatScene();
    scene.lamps.push_back(lamp);
    const Frame f = render(renderer, scene, pose, opt);
    bool touches = false;
    for (int v = 0; v < f.height; ++v)
      touches = touches || f.at(f.width - 1, v) > mid;
    if (t.fully_visible)
    {
      EXPECT_FALSE(touches) << "fully visible lamp touches the border at y=" << left;
      ++seen_full;
    }
    else if (touches)
      ++seen_cut;
    else
    {
      // not fully visible yet not touching: only within a pixel or two of the border
      EXPECT_GT(t.raw_u + 0.5 * t.width_px, f.width - 6.0) << "y=" << left;
    }
  }
  EXPECT_GT(seen_full, 8);
  EXPECT_GT(seen_cut, 2);
}

TEST_F(SimRenderer, MotionBlurSpreadsEdgesAndKeepsTheCentre)
{
  CeilingRenderer& renderer = pinhole(2);
  RenderOptions opt = cleanOptions();
  opt.supersample = 2;
  opt.halo_strength = 0.0;
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  CeilingLamp lamp = lampAt(0.05, 0.1, 0.0);
  lamp.louvre_bars = 0;
  CeilingScene scene = flatScene();
  scene.lamps.push_back(lamp);
  const Frame sharp = render(renderer, scene, pose, opt);
  opt.motion_blur_px = Eigen::Vector2d(8.0, 0.0);
  const Frame blurred = render(renderer, scene, pose, opt);
  const LampTruth t = projectLamp(renderer.camera(), pose, lamp);
  auto stats = [&](const Frame& f, double& cu, int& ramp) {
    double sw = 0.0, su = 0.0;
    for (int v = 0; v < f.height; ++v)
      for (int u = 0; u < f.width; ++u)
      {
        const double w = f.at(u, v) - 56.0;
        sw += w;
        su += w * u;
      }
    cu = su / sw;
    ramp = 0;
    const int v = static_cast<int>(std::lround(t.raw_v));
    for (int u = 0; u < f.width; ++u)
      ramp += f.at(u, v) > 60 && f.at(u, v) < 220;
  };
  double cu_sharp = 0.0, cu_blur = 0.0;
  int ramp_sharp = 0, ramp_blur = 0;
  stats(sharp, cu_sharp, ramp_sharp);
  stats(blurred, cu_blur, ramp_blur);
  EXPECT_NEAR(cu_blur, cu_sharp, 0.05);
  EXPECT_LE(ramp_sharp, 2);
  EXPECT_GE(ramp_blur, 12);  // two edges, each smeared over ~8 px
}

TEST_F(SimRenderer, TexturedCeilingShowsSeams)
{
  CeilingRenderer& renderer = pinhole(2);
  RenderOptions opt = cleanOptions();
  opt.supersample = 2;
  CeilingScene scene = flatScene();
  scene.tile_size = 0.6;
  scene.seam_width = 0.02;
  scene.texture_variation = 0.0;
  // camera centred on a tile corner: seams along the image's central row and column
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  const Frame f = render(renderer, scene, pose, opt);
  EXPECT_LT(f.at(175, 60), f.at(160, 60) - 8);  // seam darker than the tile
  EXPECT_LT(f.at(100, 143), f.at(100, 130) - 8);
  EXPECT_EQ(f.at(160, 60), 56);
  scene.texture_variation = 0.04;
  const Frame g = render(renderer, scene, pose, opt);
  int differing = 0;
  for (size_t i = 0; i < g.data.size(); ++i)
    differing += g.data[i] != f.data[i];
  EXPECT_GT(differing, static_cast<int>(g.data.size() / 4));
  EXPECT_EQ(render(renderer, scene, pose, opt).data, g.data);  // deterministic
}

TEST_F(SimRenderer, RaysPointingDownSeeBlack)
{
  CeilingRenderer& renderer = reference(1);
  RenderOptions opt = cleanOptions();
  opt.supersample = 1;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.0, 0.0, kCameraZ);  // optical z = world up
  // tilt by 90 deg about the optical x axis: the lower half of the image looks below the horizon
  pose.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Frame f = render(renderer, flatScene(), pose, opt);
  int black_top = 0, black_bottom = 0;
  for (int u = 0; u < f.width; ++u)
  {
    black_top += f.at(u, 10) == 0;
    black_bottom += f.at(u, f.height - 10) == 0;
  }
  // rotation about x by +90 deg maps optical y (image down) to world +z: the bottom sees the ceiling
  EXPECT_EQ(black_top, f.width);
  EXPECT_EQ(black_bottom, 0);
}

TEST_F(SimRenderer, RejectsBadInput)
{
  CameraModel bad = referenceWideLens();
  bad.fx = 0.0;
  EXPECT_THROW(CeilingRenderer{ bad }, std::invalid_argument);
  EXPECT_THROW(CeilingRenderer(referenceWideLens(), 0), std::invalid_argument);
  CeilingRenderer& renderer = reference(1);
  RenderOptions opt;
  opt.supersample = 1;
  std::mt19937 rng(1);
  std::vector<uint8_t> img(352 * 288);
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  EXPECT_THROW(renderer.render(flatScene(), pose, opt, rng, nullptr, 352), std::invalid_argument);
  EXPECT_THROW(renderer.render(flatScene(), pose, opt, rng, img.data(), 351), std::invalid_argument);
  opt.exposure = std::nan("");
  EXPECT_THROW(renderer.render(flatScene(), pose, opt, rng, img.data(), 352), std::invalid_argument);
  opt.exposure = 1.0;
  opt.supersample = 9;
  EXPECT_THROW(renderer.render(flatScene(), pose, opt, rng, img.data(), 352), std::invalid_argument);
}

TEST_F(SimRenderer, PaddedRowsAreLeftUntouched)
{
  CeilingRenderer& renderer = reference(1);
  RenderOptions opt = cleanOptions();
  opt.supersample = 1;
  std::mt19937 rng(1);
  const size_t step = 360;
  std::vector<uint8_t> img(step * 288, 0xAB);
  renderer.render(flatScene(), upwardCameraPose(0.0, 0.0, 0.0, kCameraZ), opt, rng, img.data(), step);
  for (int v = 0; v < 288; ++v)
  {
    EXPECT_EQ(img[v * step + 351], 56);
    for (size_t u = 352; u < step; ++u)
      ASSERT_EQ(img[v * step + u], 0xAB);
  }
}

TEST_F(SimRenderer, FlickerIsDeterministicAndBounded)
{
  CeilingLamp lamp = lampAt(1.2, 0.0, 0.0);
  EXPECT_EQ(lampRadianceAt(lamp, 3.7), 1.0);  // steady by default
  lamp.flicker = 0.8;
  lamp.flicker_rate = 10.0;
  double lo = 1.0, hi = 0.0;
  int changes = 0;
  double prev = lampRadianceAt(lamp, 0.0);
  for (int i = 0; i < 200; ++i)
  {
    const double t = 0.05 * i;
    const double r = lampRadianceAt(lamp, t);
    EXPECT_EQ(r, lampRadianceAt(lamp, t));
    EXPECT_GE(r, 0.2 - 1e-12);
    EXPECT_LE(r, 1.0);
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    changes += r != prev;
    prev = r;
  }
  EXPECT_LT(lo, 0.4);
  EXPECT_GT(hi, 0.8);
  EXPECT_GT(changes, 50);  // a new level every 0.1 s
  // neighbouring lamps flicker independently
  CeilingLamp other = lamp;
  other.x += 2.4;
  int same = 0;
  for (int i = 0; i < 50; ++i)
    same += lampRadianceAt(lamp, 0.1 * i + 0.05) == lampRadianceAt(other, 0.1 * i + 0.05);
  EXPECT_LT(same, 5);

  // the renderer uses it: a fully dark moment renders as ceiling
  CeilingRenderer& renderer = reference(1);
  RenderOptions opt = cleanOptions();
  opt.supersample = 1;
  CeilingScene scene = flatScene();
  CeilingLamp l = lampAt(0.0, 0.0, 0.0);
  l.flicker = 1.0;
  scene.lamps.push_back(l);
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  const LampTruth t = projectLamp(renderer.camera(), pose, l);
  for (double time : { 0.0, 0.13, 0.26, 0.39 })
  {
    opt.time = time;
    const Frame f = render(renderer, scene, pose, opt);
    const double expected = 56.0 + (lampRadianceAt(l, time) * 224.0 - 56.0);
    EXPECT_NEAR(f.at(static_cast<int>(t.raw_u), static_cast<int>(t.raw_v)), std::max(expected, 56.0), 1.0)
        << "t=" << time;
  }
}

TEST_F(SimRenderer, ShotNoiseGrowsWithSignal)
{
  CeilingRenderer& renderer = pinhole(1);
  RenderOptions opt = cleanOptions();
  opt.supersample = 1;
  opt.noise_sigma = 1.0;
  opt.shot_noise = 0.1;
  CeilingScene scene = flatScene();
  CeilingLamp big = lampAt(0.0, 0.0, 0.0);  // large unsaturated patch at 200
  big.length = 1.0;
  big.width = 0.8;
  big.louvre_bars = 0;
  big.halo = false;
  big.radiance = 200.0 / 224.0;
  scene.lamps.push_back(big);
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  const Frame f = render(renderer, scene, pose, opt, 3);
  auto sd = [&](int u0, int v0) {
    double s = 0.0, s2 = 0.0;
    int n = 0;
    for (int v = v0; v < v0 + 30; ++v)
      for (int u = u0; u < u0 + 30; ++u)
      {
        s += f.at(u, v);
        s2 += static_cast<double>(f.at(u, v)) * f.at(u, v);
        ++n;
      }
    const double m = s / n;
    return std::sqrt(s2 / n - m * m);
  };
  EXPECT_NEAR(sd(160, 128), std::sqrt(1.0 + 0.1 * 200.0), 0.6);  // lamp patch
  EXPECT_NEAR(sd(5, 5), std::sqrt(1.0 + 0.1 * 56.0), 0.4);       // ceiling
}

TEST_F(SimRenderer, MotionBlurFromPoses)
{
  const CameraModel cam = referenceWideLens();
  // forward by 2 cm during the exposure, 2.5 m below the ceiling: 330 * 0.02 / 2.5 = 2.64 px
  const Eigen::Vector2d b = motionBlurPx(cam, upwardCameraPose(0.0, 0.0, 0.0, kCameraZ),
                                         upwardCameraPose(0.02, 0.0, 0.0, kCameraZ), kCeiling);
  EXPECT_NEAR(b.x(), 0.0, 1e-9);
  EXPECT_NEAR(b.y(), 2.64, 0.01);  // the ceiling moves toward the image bottom (backward)
  // turning in place about the optical axis moves nothing at the centre
  const Eigen::Vector2d r = motionBlurPx(cam, upwardCameraPose(0.0, 0.0, 0.0, kCameraZ),
                                         upwardCameraPose(0.0, 0.0, 0.05, kCameraZ), kCeiling);
  EXPECT_NEAR(r.norm(), 0.0, 1e-9);
  EXPECT_EQ(motionBlurPx(cam, upwardCameraPose(0.0, 0.0, 0.0, 3.0), upwardCameraPose(0.0, 0.0, 0.0, 3.0), kCeiling),
            Eigen::Vector2d::Zero());
}

TEST_F(SimRenderer, FactoryExtras)
{
  CeilingRenderer& renderer = reference(2);
  RenderOptions opt = cleanOptions();
  opt.supersample = 2;
  CeilingScene scene = flatScene();
  scene.extras.push_back(exitSign(0.3, -0.4, kCeiling, 0.0));
  scene.extras.push_back(skylight(-0.5, 0.5, kCeiling, 0.3, 0.8, 0.6));
  const Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, kCameraZ);
  const Frame f = render(renderer, scene, pose, opt);
  EXPECT_EQ(countComponents(f, 160, 20), 2);
  const LampTruth sky = projectLamp(renderer.camera(), pose, scene.extras[1]);
  EXPECT_EQ(f.at(static_cast<int>(sky.raw_u), static_cast<int>(sky.raw_v)), 255);  // 1.6 x 224 saturates
  EXPECT_NEAR(projectLamp(renderer.camera(), pose, scene.extras[0]).length_px, 0.36 * 285.0 / 2.5, 0.1);
}

TEST_F(SimRenderer, ReferenceCameraAtOtherSizes)
{
  const CameraModel a = referenceWideLens(352, 288);
  EXPECT_EQ(a, referenceWideLens());
  const CameraModel vga = referenceWideLens(640, 480);
  EXPECT_EQ(vga.validate(), "");
  EXPECT_NEAR(vga.fx, 600.0, 1e-9);
  EXPECT_NEAR(vga.cx, 319.5, 1e-9);
  EXPECT_NEAR(vga.cy, 239.5, 1e-9);
  const CameraModel qcif = referenceWideLens(176, 144);
  EXPECT_NEAR(qcif.fx, referenceWideLens().scaled(0.5).fx, 1e-9);
  EXPECT_NEAR(qcif.cx, referenceWideLens().scaled(0.5).cx, 1e-9);
  EXPECT_THROW(referenceWideLens(0, 10), std::invalid_argument);
  // a lamp 2.5 m above the centre covers about the paper's 6300 px at 352x288
  RenderOptions opt = cleanOptions();
  CeilingScene scene = flatScene();
  scene.lamps.push_back(lampAt(0.0, 0.0, 0.0));
  const Frame f = render(reference(3), scene, upwardCameraPose(0.0, 0.0, 0.0, kCameraZ), opt);
  int area = 0;
  for (uint8_t g : f.data)
    area += g > 140;
  EXPECT_NEAR(area, 6300, 250);
}
