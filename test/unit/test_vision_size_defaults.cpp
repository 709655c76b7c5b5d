// Detector defaults that carry to other cameras and ceilings, on rendered frames (truth from
// projectLamp()): with nothing known but camera_info, every fully visible lamp of a plausible
// size at a plausible distance is found (a 90 deg 640x480 webcam under a 3.1 m ceiling, the
// reference lens at 176x144 / 352x288 / 640x480 under 2.4-3.5 m ceilings); with the map's lamp
// sizes and the camera height, exit signs and skylights are rejected as well; and partial lamps
// cut by the image border that show at least 60 % of their area are completed (recovered) at a
// rate of at least 90 %, accurately.

#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "vision_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{
constexpr double kCameraZ = 0.4;  // (m) optical centre above the floor

//! A 640x480 webcam with a 90 deg horizontal field of view and strong barrel distortion.
CameraModel wideWebcam()
{
  CameraModel m;
  m.width = 640;
  m.height = 480;
  m.fx = m.fy = 320.0;  // 2 atan(320 / 320) = 90 deg
  m.cx = 319.5;
  m.cy = 239.5;
  m.k1 = -0.25;
  m.k2 = 0.06;
  m.pfx = m.pfy = 280.0;
  m.pcx = m.cx;
  m.pcy = m.cy;
  return m;
}

struct Case
{
  std::string name;
  CameraModel camera;
  double ceiling;  // (m) lamp plane above the floor
};

//! Lamps in twin rows along x (1.2 x 0.3 m, louvred) and a few branch lamps of another size
//! across, around the origin; exit signs and a skylight beside them.
CeilingScene officeScene(double ceiling, bool extras)
{
  CeilingScene s;
  s.ceiling_z = ceiling;
  for (int i = -3; i <= 3; ++i)
    for (double y : { -0.7, 0.7 })
    {
      CeilingLamp l;
      l.x = 2.4 * i;
      l.y = y;
      l.z = ceiling;
      s.lamps.push_back(l);
    }
  if (extras)
  {
    s.extras.push_back(exitSign(1.2, 1.8, ceiling, 0.0));
    s.extras.push_back(exitSign(-3.6, -1.8, ceiling, M_PI / 2));
    s.extras.push_back(skylight(3.6, 2.2, ceiling, 0.2, 1.0, 1.0));
  }
  return s;
}

struct Frame
{
  std::vector<uint8_t> px;
  Eigen::Isometry3d pose;
};

Frame renderAt(CeilingRenderer& r, const CeilingScene& scene, double x, double y, double yaw, unsigned seed)
{
  Frame f;
  f.pose = upwardCameraPose(x, y, yaw, kCameraZ);
  f.px.resize(static_cast<size_t>(r.camera().width) * r.camera().height);
  std::mt19937 rng(seed);
  r.render(scene, f.pose, RenderOptions(), rng, f.px.data(), static_cast<size_t>(r.camera().width));
  return f;
}

//! Fraction of `lamp`'s rectangle whose points project inside the raw image (and in front).
double visibleFraction(const CameraModel& cam, const Eigen::Isometry3d& world_T_camera, const CeilingLamp& lamp)
{
  const int n = 40;
  int inside = 0;
  const double c = std::cos(lamp.yaw), s = std::sin(lamp.yaw);
  const Eigen::Isometry3d cam_T_world = world_T_camera.inverse();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
    {
      const double a = ((i + 0.5) / n - 0.5) * lamp.length, b = ((j + 0.5) / n - 0.5) * lamp.width;
      const Eigen::Vector3d p = cam_T_world * Eigen::Vector3d(lamp.x + c * a - s * b, lamp.y + s * a + c * b, lamp.z);
      if (p.z() <= 0.0)
        continue;
      const Point2d raw = cam.normalizedToRaw({ p.x() / p.z(), p.y() / p.z() });
      inside += raw.x >= -0.5 && raw.y >= -0.5 && raw.x <= cam.width - 0.5 && raw.y <= cam.height - 0.5;
    }
  return static_cast<double>(inside) / (n * n);
}

struct Counts
{
  int full = 0, found = 0, extras_in_view = 0, extras_detected = 0, signs = 0, signs_detected = 0;
  int extras_whole_detected = 0;  //!< skylights detected as a whole lamp
};

//! Fully visible lamps found (not partial, within 3 px) over `frames` random poses.
//! The paper's pixel counts instead of the bounds from geometry (the detector as it was).
LampDetectorParams pixelAreas()
{
  LampDetectorParams p;
  p.area_from_geometry = false;
  return p;
}

Counts countFullLamps(const Case& c, bool known_sizes, int frames, bool pixel_areas = false)
{
  CeilingRenderer renderer(c.camera);
  const CeilingScene scene = officeScene(c.ceiling, true);
  LampPipeline pipeline;
  if (pixel_areas)
    pipeline.setDetectorParams(pixelAreas());
  if (known_sizes)
    pipeline.setMapLampSizes({ { 1.2, 0.3 } }, c.ceiling);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-4.0, 4.0), uy(-1.0, 1.0), uyaw(-M_PI, M_PI);
  Counts n;
  for (int k = 0; k < 30 * frames && (k < frames || n.full < 20); ++k)
  {
    const Frame f = renderAt(renderer, scene, ux(rng), uy(rng), uyaw(rng), 100 + k);
    const FrameView view{ PixelFormat::Mono8, f.px.data(), c.camera.width, c.camera.height,
                          static_cast<size_t>(c.camera.width) };
    const std::vector<LampDetection>& d =
        pipeline.process(view, c.camera, k, known_sizes ? std::optional<double>(kCameraZ) : std::nullopt);
    for (const CeilingLamp& l : scene.lamps)
    {
      const LampTruth t = projectLamp(c.camera, f.pose, l);
      if (!t.fully_visible)
        continue;
      ++n.full;
      const LampDetection* m = nearestDetection(d, t.u, t.v, 3.0);
      n.found += m && !m->partial;
    }
    for (const CeilingLamp& e : scene.extras)
    {
      const LampTruth t = projectLamp(c.camera, f.pose, e);
      if (!t.in_view)
        continue;
      const LampDetection* hit = nearestDetection(d, t.u, t.v, 0.5 * t.length_px + 5.0);
      const bool detected = hit != nullptr;
      const bool sign = e.length < 0.5;
      ++(sign ? n.signs : n.extras_in_view);
      (sign ? n.signs_detected : n.extras_detected) += detected;
      n.extras_whole_detected += !sign && hit && !hit->partial;
    }
  }
  return n;
}

std::vector<Case> cases()
{
  std::vector<Case> out = { { "640x480 hfov 90, 3.1 m", wideWebcam(), 3.1 } };
  for (const auto& wh : { std::pair<int, int>{ 176, 144 }, { 352, 288 }, { 640, 480 } })
    for (double ceiling : { 2.4, 2.9, 3.5 })
    {
      char name[64];
      std::snprintf(name, sizeof(name), "reference %dx%d, %.1f m", wh.first, wh.second, ceiling);
      out.push_back({ name, referenceWideLens(wh.first, wh.second), ceiling });
    }
  return out;
}
}  // namespace

TEST(DetectorDefaults, FullyVisibleLampsAreFoundWithNothingKnown)
{
  for (const Case& c : cases())
  {
    const Counts p = countFullLamps(c, false, 12, true);
    std::printf("[score] pixel areas    %-28s full lamps %3d found %3d | in view: skylights %2d detected %2d, exit signs %2d detected %2d\n",
                c.name.c_str(), p.full, p.found, p.extras_in_view, p.extras_detected, p.signs, p.signs_detected);
    const Counts n = countFullLamps(c, false, 12);
    std::printf("[score] nothing known  %-28s full lamps %3d found %3d | in view: skylights %2d detected %2d, exit signs %2d detected %2d\n",
                c.name.c_str(), n.full, n.found, n.extras_in_view, n.extras_detected, n.signs, n.signs_detected);
    ASSERT_GE(n.full, 20) << c.name;
    EXPECT_GE(n.found, n.full * 0.98) << c.name;
    // A square blob is no plausible lamp (skylights); a piece of one cut by the border, or an
    // exit sign, is a plausible lamp (farther away) until the sizes are known.
    EXPECT_EQ(n.extras_whole_detected, 0) << c.name;
  }
}

TEST(DetectorDefaults, KnownSizesFindTheLampsAndRejectBrightNonLamps)
{
  int extras = 0;
  for (const Case& c : cases())
  {
    const Counts n = countFullLamps(c, true, 12);
    std::printf("[score] known sizes    %-28s full lamps %3d found %3d | in view: skylights %2d detected %2d, exit signs %2d detected %2d\n",
                c.name.c_str(), n.full, n.found, n.extras_in_view, n.extras_detected, n.signs, n.signs_detected);
    ASSERT_GE(n.full, 20) << c.name;
    EXPECT_GE(n.found, n.full * 0.98) << c.name;
    EXPECT_EQ(n.extras_detected + n.signs_detected, 0) << c.name;
    extras += n.extras_in_view + n.signs;
  }
  EXPECT_GT(extras, 20);
}

namespace
{
//! Recovery of lamps cut by the image border (centre in view), map sizes and camera height known.
struct Recovery
{
  int cut = 0, cut_recovered = 0;  //!< all cut lamps
  int eligible = 0, recovered = 0; //!< those showing >= 60 % of their area
  std::vector<double> errors, theta_errors;  //!< (px, rad) of the recovered eligible ones
};

//! 40 cut lamps per ceiling height (2.4, 2.9, 3.5 m) at random positions and orientations.
Recovery measureRecovery(const CameraModel& camera, bool pixel_areas)
{
  CeilingRenderer renderer(camera);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0), uyaw(-M_PI, M_PI);
  Recovery r;
  for (double ceiling : { 2.4, 2.9, 3.5 })
  {
    CeilingScene scene;
    scene.ceiling_z = ceiling;
    CeilingLamp lamp;
    lamp.z = ceiling;
    scene.lamps = { lamp };
    LampPipeline pipeline;
    pipeline.setMapLampSizes({ { 1.2, 0.3 } }, ceiling);
    if (pixel_areas)
      pipeline.setDetectorParams(pixelAreas());
    int frames = 0;
    for (int k = 0; k < 4000 && frames < 40; ++k)
    {
      // a camera pose that puts the lamp's centre anywhere, kept when it is cut by the border
      const double yaw = uyaw(rng), span = 3.0 * (ceiling - kCameraZ);
      const double x = (u01(rng) - 0.5) * span, y = (u01(rng) - 0.5) * span;
      const Eigen::Isometry3d pose = upwardCameraPose(x, y, yaw, kCameraZ);
      const LampTruth t = projectLamp(camera, pose, lamp);
      if (!t.in_view || t.fully_visible)
        continue;
      // (lamps within projectLamp's 1.5 px margin but all inside the image are whole)
      const double visible = visibleFraction(camera, pose, lamp);
      if (visible > 0.995)
        continue;
      ++frames;
      const Frame f = renderAt(renderer, scene, x, y, yaw, 500 + k);
      const FrameView view{ PixelFormat::Mono8, f.px.data(), camera.width, camera.height,
                            static_cast<size_t>(camera.width) };
      const LampDetection* m = nearestDetection(pipeline.process(view, camera, frames, kCameraZ), t.u, t.v, t.length_px);
      const bool ok = m && m->recovered;
      ++r.cut;
      r.cut_recovered += ok;
      if (visible < 0.6)
        continue;
      ++r.eligible;
      r.recovered += ok;
      if (ok)
      {
        r.errors.push_back(std::hypot(m->u - t.u, m->v - t.v));
        r.theta_errors.push_back(std::abs(wrapAxisAngle(m->theta - t.theta)));
      }
    }
  }
  return r;
}
}  // namespace

TEST(DetectorDefaults, CutLampsShowingMostOfTheirAreaAreRecovered)
{
  struct Res
  {
    CameraModel camera;
    const char* name;
  };
  const Res res[] = { { referenceWideLens(176, 144), "176x144" },
                      { referenceWideLens(352, 288), "352x288" },
                      { referenceWideLens(640, 480), "640x480" },
                      { wideWebcam(), "640x480 hfov 90" } };
  int total_eligible = 0, total_recovered = 0;
  std::vector<double> errors, theta_errors;
  for (const bool pixel_areas : { true, false })
    for (const Res& res_i : res)
    {
      const Recovery r = measureRecovery(res_i.camera, pixel_areas);
      std::printf("[score] recovery%s %-16s cut lamps with centre in view %3d recovered %3d | >= 60 %% visible %3d "
                  "recovered %3d (%.0f %%)\n",
                  pixel_areas ? " (pixel areas)" : "", res_i.name, r.cut, r.cut_recovered, r.eligible, r.recovered,
                  100.0 * r.recovered / std::max(1, r.eligible));
      if (pixel_areas)
        continue;  // the paper's 4000 px gate, for comparison
      total_eligible += r.eligible;
      total_recovered += r.recovered;
      EXPECT_GE(r.recovered, 0.9 * r.eligible) << res_i.name;
      errors.insert(errors.end(), r.errors.begin(), r.errors.end());
      theta_errors.insert(theta_errors.end(), r.theta_errors.begin(), r.theta_errors.end());
    }
  double sum = 0.0, max = 0.0, tmax = 0.0;
  for (double e : errors)
  {
    sum += e;
    max = std::max(max, e);
  }
  for (double e : theta_errors)
    tmax = std::max(tmax, e);
  const double mean = errors.empty() ? 0.0 : sum / errors.size();
  std::printf("[score] recovery total %d of %d; centre error mean %.3f max %.3f px, theta max %.3f deg\n",
              total_recovered, total_eligible, mean, max, tmax * 180.0 / M_PI);
  EXPECT_GT(total_eligible, 300);
  EXPECT_GE(total_recovered, 0.9 * total_eligible);
  // the accuracy bounds of the recovered partial lamps elsewhere (test_sim_vision_accuracy: mean
  // < 2 px), tighter
  EXPECT_LT(mean, 0.5);
  EXPECT_LT(max, 2.0);
  EXPECT_LT(tmax, 1.0 * M_PI / 180.0);
}
