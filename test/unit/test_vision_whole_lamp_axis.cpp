// A whole lamp's axis, centre and size at every angle in the image, and the sigmas of a whole lamp
// whose size is not the map's.
//
// A two-tube lamp whose dim gap runs out to its short sides (random_world seed 30: 0.83x0.36 m,
// gap 0.36 of the width, four louvre bars, seen from 2.95 m below at 480x360) was measured with
// its axis turned by up to 1.2 deg when it lay 10-25 deg off the image rows, and 7 px short and
// 6 px wide: the outline, trimmed row by row to the outermost bright pixels, had a notch where
// the gap meets each short side. The localizer took that axis at a sigma of 0.03 deg during a
// turn in place under the lamp (yaw error 1.18 deg, 47.7 mm after the next 3.5 m).
//
// A whole lamp shorter than the map's lamp (random_world seed 21: a lamp in a corner whose dim
// end, under strong vignetting, stopped short of the image border, so that it was not partial:
// 56 of 70 px long, its centre 6.6 px off) reported sigmas of 0.1 px; its centre may be half
// the missing length off, and its sigmas now say so.

#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "vision_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{
constexpr double kCameraZ = 0.39;  // (m) optical centre above the floor
constexpr double kDeg = M_PI / 180.0;

//! One lamp of random_world seed 30's style above the origin.
CeilingScene twoTubeLamp(double length, double width)
{
  CeilingScene s;
  s.ceiling_z = 3.34;
  CeilingLamp l;
  l.z = s.ceiling_z;
  l.length = length;
  l.width = width;
  l.tubes = 2;
  l.tube_gap = 0.36;
  l.louvre_bars = 4;
  s.lamps.push_back(l);
  return s;
}

struct AxisErrors
{
  int views = 0, found = 0;
  double theta_max = 0.0;   // (rad)
  double centre_max = 0.0;  // (px)
  double size_max = 0.0;    // (px) of length and width
};

//! The camera turned in place under the lamp of `sc`, 5 cm off its centre, at yaws 0, step_deg,
//! .. views * step_deg (noise seeds seed + k): `fn(truth, detection nearest it or null)` for each
//! view in which the lamp is fully visible.
template <typename Fn>
void turnInPlace(const CeilingScene& sc, const std::vector<std::pair<double, double>>& map_sizes, int views,
                 double step_deg, unsigned seed, Fn fn)
{
  const CameraModel cam = referenceWideLens(480, 360);
  CeilingRenderer renderer(cam);
  LampPipeline pipeline;
  pipeline.setMapLampSizes(map_sizes, sc.ceiling_z);
  std::vector<uint8_t> px(static_cast<size_t>(cam.width) * cam.height);
  for (int k = 0; k <= views; ++k)
  {
    const Eigen::Isometry3d pose = upwardCameraPose(0.05, -0.03, step_deg * k * kDeg, kCameraZ);
    std::mt19937 noise(seed + static_cast<unsigned>(k));
    renderer.render(sc, pose, RenderOptions(), noise, px.data(), static_cast<size_t>(cam.width));
    const FrameView view{ PixelFormat::Mono8, px.data(), cam.width, cam.height, static_cast<size_t>(cam.width) };
    const std::vector<LampDetection>& d = pipeline.process(view, cam, k, kCameraZ);
    const LampTruth t = projectLamp(cam, pose, sc.lamps.front());
    if (t.fully_visible)
      fn(t, nearestDetection(d, t.u, t.v, 10.0));
  }
}

//! 0..180 deg in 3 deg steps: the errors of the whole-lamp detections against the truth.
AxisErrors turnUnderLamp(const CeilingScene& sc, const std::vector<std::pair<double, double>>& map_sizes)
{
  AxisErrors e;
  turnInPlace(sc, map_sizes, 60, 3.0, 500, [&e](const LampTruth& t, const LampDetection* m) {
    ++e.views;
    if (!m || m->partial)
      return;
    ++e.found;
    e.theta_max = std::max(e.theta_max, std::abs(wrapAxisAngle(m->theta - t.theta)));
    e.centre_max = std::max(e.centre_max, std::hypot(m->u - t.u, m->v - t.v));
    e.size_max = std::max({ e.size_max, std::abs(m->length - t.length_px), std::abs(m->width - t.width_px) });
  });
  return e;
}
}  // namespace

TEST(WholeLampAxis, TwoTubesWithTheGapReachingTheEndsAtEveryAngle)
{
  const AxisErrors e = turnUnderLamp(twoTubeLamp(0.83, 0.36), { { 0.83, 0.36 } });
  std::printf("[score] two tubes, gap to the ends, turned 0..180 deg: %d views, %d found; axis error max %.3f deg, "
              "centre max %.3f px, size max %.2f px\n",
              e.views, e.found, e.theta_max / kDeg, e.centre_max, e.size_max);
  ASSERT_GE(e.views, 55);
  EXPECT_EQ(e.found, e.views);
  EXPECT_LT(e.theta_max, 0.15 * kDeg);  // was 1.2 deg
  EXPECT_LT(e.centre_max, 0.3);
  EXPECT_LT(e.size_max, 2.0);  // was 7 px
}

TEST(WholeLampAxis, ALampShorterThanTheMapsHasSigmasCoveringItsCentre)
{
  // The map says 1.04 m, the lamp is 0.83 m: seen whole, its centre is right, yet nothing tells
  // the detector which end is missing, so sigma along the axis covers half the difference.
  const CeilingScene sc = twoTubeLamp(0.83, 0.36);
  int checked = 0;
  turnInPlace(sc, { { 1.04, 0.36 } }, 11, 15.0, 700, [&checked](const LampTruth& t, const LampDetection* m) {
    if (!m || m->partial)
      return;
    ++checked;
    const double map_length_px = t.length_px * 1.04 / 0.83;
    const double half_missing = 0.5 * (map_length_px - t.length_px - 4.0);  // beyond edge_slack 2 px per side
    const double c = std::cos(m->theta), s = std::sin(m->theta);
    const double along = std::sqrt(m->sigma_u * m->sigma_u * c * c + m->sigma_v * m->sigma_v * s * s);
    EXPECT_GT(std::hypot(m->sigma_u, m->sigma_v), 0.9 * half_missing) << "theta " << t.theta / kDeg;
    EXPECT_GT(along, 0.6 * half_missing) << "theta " << t.theta / kDeg;
  });
  EXPECT_GE(checked, 10);
}

TEST(WholeLampAxis, SoftEdgesShrinkingEverySideAddNoSigma)
{
  // A diffuser's soft edge (random_world seed 45: 32 mm) shrinks every side alike: the centre is
  // unaffected, and so are the sigmas (inflating them took the lamps' weight: RMSE 6.3 -> 10.1 mm).
  CeilingScene sc = twoTubeLamp(1.2, 0.25);
  sc.lamps.front().tubes = 1;
  sc.lamps.front().louvre_bars = 0;
  sc.lamps.front().soft_edge = 0.032;
  int checked = 0;
  double shrink_max = 0.0, sigma_max = 0.0;
  turnInPlace(sc, { { 1.2, 0.25 } }, 11, 15.0, 800, [&](const LampTruth& t, const LampDetection* m) {
    if (!m || m->partial)
      return;
    ++checked;
    shrink_max = std::max(shrink_max, t.length_px - m->length);
    sigma_max = std::max({ sigma_max, m->sigma_u, m->sigma_v });
  });
  std::printf("[score] soft-edged lamp: %d checked, length short by up to %.1f px, sigma max %.3f px\n", checked,
              shrink_max, sigma_max);
  EXPECT_GE(checked, 10);
  EXPECT_GT(shrink_max, 4.0);  // the soft edge does shrink it beyond edge_slack
  EXPECT_LT(sigma_max, 0.5);
}
