// The fast renderer (CeilingRenderer::render) against the reference renderer it replaced
// (CeilingRenderer::renderReference: every sub-sample of every pixel), on scenes that exercise
// every decision of the fast path: lenses and resolutions, supersampling 1..4, louvre bars, two
// tubes, soft edges, overlapping lamps, halos, seams and texture, motion blur, vignetting, noise
// (seeded identically), flicker, a tilted camera, lamps far from the origin. Bound: every pixel
// within 1 grey level of the reference, as the renderer's contract (ceiling_renderer.h) promises.
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

constexpr double kCeiling = 2.9;

CameraModel pinholeLens(int width, int height)
{
  CameraModel m = referenceWideLens(width, height);
  m.k1 = m.k2 = 0.0;
  m.pfx = m.fx;
  m.pfy = m.fy;
  m.pcx = m.cx;
  m.pcy = m.cy;
  return m;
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

//! A corridor of louvred lamps across x (every 2.4 m) from `x0`, a tiled textured ceiling, an exit
//! sign and a skylight.
CeilingScene corridor(double x0)
{
  CeilingScene s;
  s.ceiling_z = kCeiling;
  for (int i = 0; i < 8; ++i)
    s.lamps.push_back(lampAt(x0 + 2.4 * i, 0.0, 1.5708 + 0.01 * i));
  s.extras.push_back(exitSign(x0 + 1.2, 0.8, kCeiling, 0.3));
  s.extras.push_back(skylight(x0 + 4.0, -1.0, kCeiling, 0.0, 1.0, 0.6));
  return s;
}

//! Every lamp style: two tubes, soft edges, dim bars, no bars, overlapping lamps, a lamp below the
//! ceiling plane, a lamp switched off, a flickering one.
CeilingScene styledLamps()
{
  CeilingScene s = corridor(0.0);
  s.lamps[0].tubes = 2;
  s.lamps[1].soft_edge = 0.04;
  s.lamps[2].louvre_bars = 12;
  s.lamps[2].louvre_level = 0.3;
  s.lamps[2].louvre_bar_fraction = 0.5;
  s.lamps[3].louvre_bars = 0;
  s.lamps[3].tubes = 2;
  s.lamps[3].soft_edge = 0.02;
  s.lamps[4].radiance = 0.0;
  s.lamps[5].flicker = 0.8;
  CeilingLamp over = lampAt(0.3, 0.2, 0.4);  // overlaps lamp 0 and its halo
  over.radiance = 1.3;
  s.lamps.push_back(over);
  CeilingLamp low = lampAt(2.6, 0.5, 0.0);  // hangs 0.3 m below the ceiling, next to lamp 1
  low.z = kCeiling - 0.3;
  low.halo = false;
  s.lamps.push_back(low);
  s.tile_size = 0.5;
  s.seam_width = 0.03;
  s.texture_variation = 0.1;
  return s;
}

struct Case
{
  std::string name;
  CameraModel camera;
  CeilingScene scene;
  RenderOptions options;
  std::vector<Eigen::Isometry3d> poses;
};

//! Poses along the first lamps of a corridor starting at `x0`, yaws of every quadrant.
std::vector<Eigen::Isometry3d> posesAlong(double x0, int count)
{
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < count; ++i)
    poses.push_back(upwardCameraPose(x0 + 0.37 * i, 0.05 * (i % 5) - 0.1, 0.7 * i - 2.0, 0.4));
  return poses;
}

//! Largest grey difference between the two renderers over the poses of `c`, and how many pixels
//! differ at all.
void compare(const Case& c, int& max_diff, size_t& differing, size_t& pixels)
{
  CeilingRenderer renderer(c.camera, c.options.supersample);
  const size_t step = static_cast<size_t>(c.camera.width) + 3;  // padded rows
  std::vector<uint8_t> fast(step * c.camera.height), ref(step * c.camera.height);
  max_diff = 0;
  differing = pixels = 0;
  std::mt19937 rng_fast(7), rng_ref(7);
  for (const Eigen::Isometry3d& pose : c.poses)
  {
    renderer.render(c.scene, pose, c.options, rng_fast, fast.data(), step);
    renderer.renderReference(c.scene, pose, c.options, rng_ref, ref.data(), step);
    for (int v = 0; v < c.camera.height; ++v)
      for (int u = 0; u < c.camera.width; ++u)
      {
        const size_t i = static_cast<size_t>(v) * step + u;
        const int d = std::abs(static_cast<int>(fast[i]) - static_cast<int>(ref[i]));
        max_diff = std::max(max_diff, d);
        differing += d != 0 ? 1 : 0;
        ++pixels;
      }
  }
}

void expectSameFrames(const Case& c)
{
  int max_diff = 0;
  size_t differing = 0, pixels = 0;
  compare(c, max_diff, differing, pixels);
  EXPECT_LE(max_diff, 1) << c.name << ": " << differing << " of " << pixels << " pixels differ";
  // the fast path is exact by construction (same float operations): a difference of 1 grey level
  // would only come from a rounding the decision margins failed to cover, so few pixels may show it
  EXPECT_LE(differing, pixels / 10000) << c.name;
  ::testing::Test::RecordProperty(c.name + "_differing_pixels", std::to_string(differing));
}

}  // namespace

TEST(SimRendererReference, WideLensCorridorWithNoiseAndVignetting)
{
  Case c{ "wide_352x288_ss3", referenceWideLens(), corridor(0.0), RenderOptions(), posesAlong(0.0, 24) };
  expectSameFrames(c);
}

TEST(SimRendererReference, FarFromTheOriginWithShotNoise)
{
  // 95 m from the origin, where a float's step is ~8 um: the decisions' margins must cover it
  Case c{ "wide_far_ss3", referenceWideLens(), corridor(95.0), RenderOptions(), posesAlong(95.0, 12) };
  c.options.shot_noise = 0.05;
  c.options.time = 1.25;
  expectSameFrames(c);
}

TEST(SimRendererReference, LampStylesPinholeLowResolution)
{
  Case c{ "pinhole_176x144_ss2", pinholeLens(176, 144), styledLamps(), RenderOptions(), posesAlong(0.0, 20) };
  c.options.supersample = 2;
  c.options.time = 0.3;
  expectSameFrames(c);
}

TEST(SimRendererReference, LampStylesWideLensHighResolutionWithMotionBlur)
{
  Case c{ "wide_640x480_ss3_blur", referenceWideLens(640, 480), styledLamps(), RenderOptions(),
          posesAlong(0.0, 8) };
  c.options.motion_blur_px = Eigen::Vector2d(5.5, -2.0);
  c.options.vignetting = 0.6;
  c.options.exposure = 0.7;
  expectSameFrames(c);
}

TEST(SimRendererReference, DecenteredLensSupersamplingOneAndFour)
{
  for (int ss : { 1, 4 })
  {
    Case c{ "decentred_ss" + std::to_string(ss), decenteredWideLens(), styledLamps(), RenderOptions(),
            posesAlong(0.0, 8) };
    c.options.supersample = ss;
    c.options.noise_sigma = 0.0;
    c.options.halo_radius = 0.3;
    expectSameFrames(c);
  }
}

TEST(SimRendererReference, FlatCeilingNoHaloScenarioLens)
{
  CeilingScene scene = corridor(0.0);
  scene.tile_size = 0.0;
  Case c{ "scenario_flat_ss3", scenarioDefaultLens(), scene, RenderOptions(), posesAlong(0.0, 8) };
  c.options.halo_strength = 0.0;
  c.options.contrast = 1.4;
  c.options.brightness = -10.0;
  expectSameFrames(c);
}

TEST(SimRendererReference, SeamsWithoutTextureVariation)
{
  CeilingScene scene = corridor(0.0);
  scene.texture_variation = 0.0;
  scene.seam_width = 0.0;
  Case c{ "seams_plain_ss3", referenceWideLens(), scene, RenderOptions(), posesAlong(0.0, 6) };
  expectSameFrames(c);
  c.scene.seam_width = 0.05;
  c.name = "seams_wide_ss3";
  expectSameFrames(c);
}

TEST(SimRendererReference, TiltedCameraAndCameraAboveTheCeiling)
{
  // a tilted camera (a robot on a ramp) takes the reference path; the ceiling below the camera
  // leaves every pixel black on either path
  Case c{ "tilted_and_above", referenceWideLens(), styledLamps(), RenderOptions(), {} };
  const Eigen::Isometry3d level = upwardCameraPose(1.0, 0.1, 0.3, 0.4);
  Eigen::Isometry3d tilted = level;
  tilted.linear() = Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitY()).toRotationMatrix() * level.linear();
  c.poses = { tilted, upwardCameraPose(1.0, 0.1, 0.3, 3.5) };
  expectSameFrames(c);
}
