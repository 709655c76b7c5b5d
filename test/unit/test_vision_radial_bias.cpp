// A whole lamp's centre along its axis when the lamp lies far from the image centre, under
// vignetting and a halo.
//
// After the trim to the midpoint, the opening removes the parts of the outline thinner than
// 2r + 1 px: the tips of a thin tube, and of each tube of a two-tube lamp at its short ends. The
// coverage band around the outline did not reach them, so that the lamp lost them from its
// moments; under vignetting the dim (outer) end has thinner tips than the bright one, so the
// lamp came out short at its outer end and its centre moved toward the image centre
// (random_world seed 11, two tubes 7 px wide: -0.97 px at 60-80 % of the image radius, +0.06 px
// without vignetting). The localizer's consistency was dominated by that error along the axis.
// In the views below, lamps of seed 11's style came out -0.53 px off on average, and 30 of 88
// views found no whole lamp; the other styles were within the bound already.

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
constexpr double kCameraZ = 0.4;  // (m) optical centre above the floor
constexpr double kDeg = M_PI / 180.0;

//! A lamp style of a random world and its sensor's vignetting and halo.
struct Style
{
  double ceiling_z, length, width;
  int tubes;
  double tube_gap;
  int louvre_bars;
  double vignetting, halo_strength, halo_radius;
};

//! random_world seed 11: two tubes 7 px wide at 176x144.
const Style kSeed11{ 3.47, 0.65, 0.13, 2, 0.347, 6, 0.47, 0.277, 0.085 };
//! random_world seed 21's two tubes under its stronger vignetting, on a shorter lamp (its own,
//! 1.04 m long, does not fit in the image at 60-80 % of the radius).
const Style kSeed21{ 2.64, 0.60, 0.15, 2, 0.312, 6, 0.58, 0.21, 0.10 };
//! One bare tube 5 px wide.
const Style kThinTube{ 3.2, 0.60, 0.08, 1, 0.3, 0, 0.50, 0.25, 0.10 };
//! random_world seed 13: one louvred tube.
const Style kSeed13{ 3.36, 0.90, 0.21, 1, 0.26, 8, 0.51, 0.21, 0.24 };

struct RadialError
{
  int n = 0, missed = 0;
  double sum = 0.0;
  double mean() const { return n > 0 ? sum / n : 0.0; }
};

//! The lamp of `st` above the origin, seen at 176x144 from cameras around it (every 15 deg, its
//! axis pointing at the principal point: the error along it is radial, as for a lamp ahead of a
//! robot driving along a row of lamps): the radial centre error of the whole-lamp detections
//! whose lamp centre lies at 60-80 % of the largest distance from the principal point in the
//! image.
RadialError radialError(const Style& st, double vignetting)
{
  const CameraModel cam = referenceWideLens(176, 144);
  CeilingRenderer renderer(cam);
  CeilingScene sc;
  sc.ceiling_z = st.ceiling_z;
  sc.texture_variation = 0.0;
  sc.tile_size = 0.0;
  CeilingLamp l;
  l.z = sc.ceiling_z;
  l.length = st.length;
  l.width = st.width;
  l.tubes = st.tubes;
  l.tube_gap = st.tube_gap;
  l.louvre_bars = st.louvre_bars;
  l.radiance = 1.1;
  RenderOptions o;
  o.vignetting = vignetting;
  o.halo_strength = st.halo_strength;
  o.halo_radius = st.halo_radius;
  o.noise_sigma = 2.0;
  o.exposure = 0.83;
  std::vector<uint8_t> px(static_cast<size_t>(cam.width) * cam.height);
  RadialError e;
  unsigned seed = 900;
  for (int k = 0; k < 24; ++k)
  {
    const double dir = 15.0 * k * kDeg;
    l.yaw = dir;
    sc.lamps.assign(1, l);
    LampPipeline pipeline;  // a new one per direction: no track carries over
    pipeline.setMapLampSizes({ { l.length, l.width } }, sc.ceiling_z);
    for (double r = 0.5; r <= 2.5; r += 0.02)
    {
      const Eigen::Isometry3d pose = upwardCameraPose(-r * std::cos(dir), -r * std::sin(dir), 0.0, kCameraZ);
      std::mt19937 noise(++seed);
      renderer.render(sc, pose, o, noise, px.data(), static_cast<size_t>(cam.width));
      const FrameView view{ PixelFormat::Mono8, px.data(), cam.width, cam.height, static_cast<size_t>(cam.width) };
      const std::vector<LampDetection>& d = pipeline.process(view, cam, r, kCameraZ);
      const CameraModel& pf = pipeline.pixelFrame();
      const LampTruth t = projectLamp(cam, pose, sc.lamps.front());
      const double rmax =
          std::hypot(std::max(pf.pcx, pf.width - 1 - pf.pcx), std::max(pf.pcy, pf.height - 1 - pf.pcy));
      const double rx = t.u - pf.pcx, ry = t.v - pf.pcy, rr = std::hypot(rx, ry);
      if (!t.fully_visible || rr < 0.6 * rmax || rr > 0.8 * rmax)
        continue;
      const LampDetection* m = nearestDetection(d, t.u, t.v, 0.5 * t.width_px + 2.0);
      if (!m || m->partial)
      {
        ++e.missed;
        continue;
      }
      ++e.n;
      e.sum += ((m->u - t.u) * rx + (m->v - t.v) * ry) / rr;
    }
  }
  return e;
}

void expectUnbiased(const char* name, const Style& st)
{
  const RadialError e = radialError(st, st.vignetting), flat = radialError(st, 0.0);
  std::printf("[score] %s at 60-80 %% of the image radius: radial error mean %+.3f px over %d views (%d missed), "
              "without vignetting %+.3f px over %d\n",
              name, e.mean(), e.n, e.missed, flat.mean(), flat.n);
  EXPECT_GE(e.n, 20);
  EXPECT_LE(e.missed, e.n / 10);
  EXPECT_LT(std::abs(e.mean()), 0.3);
  EXPECT_GE(flat.n, 20);
  EXPECT_LT(std::abs(flat.mean()), 0.3);
}
}  // namespace

TEST(RadialBias, TwoNarrowTubesFarOut)
{
  expectUnbiased("seed 11 style (two tubes 7 px wide)", kSeed11);
}

TEST(RadialBias, LongTwoTubeLampFarOut)
{
  expectUnbiased("seed 21 style (two tubes, vignetting 0.58)", kSeed21);
}

TEST(RadialBias, OneThinTubeFarOut)
{
  expectUnbiased("one bare tube 5 px wide", kThinTube);
}

TEST(RadialBias, OneLouvredTubeFarOut)
{
  expectUnbiased("seed 13 style (one tube, 8 bars)", kSeed13);
}
