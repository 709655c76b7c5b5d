// Rectifier: ViSP remap with maps built from our lens models (plumb_bob and the error map E).
#include "ceiling_lamp_nav/vision/error_map.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/rectifier.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

//! A raw image whose grey level is a linear function of the raw position (a*x + b*y), so the
//! rectified grey level tells where each rectified pixel was read from.
std::vector<uint8_t> rampImage(int w, int h, double a, double b, size_t step)
{
  std::vector<uint8_t> img(step * h, 77);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img[y * step + x] = static_cast<uint8_t>(a * x + b * y);
  return img;
}

//! Worst |rectified - a*src.x - b*src.y| over pixels read from inside the raw image (grey levels),
//! and the count of black pixels whose source is inside (should be none).
void checkRamp(const CameraModel& cam, double a, double b, double* worst, int* wrong_black)
{
  Rectifier r;
  r.build(cam);
  const std::vector<uint8_t> raw = rampImage(cam.width, cam.height, a, b, cam.width);
  std::vector<uint8_t> out(static_cast<size_t>(cam.width) * cam.height, 1);
  r.rectify(GrayView{ raw.data(), cam.width, cam.height, static_cast<size_t>(cam.width) }, out.data());
  *worst = 0.0;
  *wrong_black = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u)
    {
      const Point2d s = cam.rectifiedToRaw({ double(u), double(v) });
      if (!(s.x >= 0.0 && s.y >= 0.0 && s.x < cam.width - 1.0 && s.y < cam.height - 1.0))
        continue;
      const double expected = a * s.x + b * s.y;
      const double got = out[static_cast<size_t>(v) * cam.width + u];
      *worst = std::max(*worst, std::abs(got - expected));
      if (got == 0.0 && expected > 2.0)
        ++*wrong_black;
    }
}

}  // namespace

TEST(Rectifier, ReadsEachRectifiedPixelFromItsRawSourceAlongU)
{
  double worst = 0.0;
  int black = 0;
  checkRamp(referenceWideLens(), 0.7, 0.0, &worst, &black);
  // Bilinear interpolation of a linear ramp is exact; ViSP truncates to the grey level below
  // and the ramp itself was truncated: within 2 grey levels (about 3 px of position).
  EXPECT_LE(worst, 2.0);
  EXPECT_EQ(black, 0);
}

TEST(Rectifier, ReadsEachRectifiedPixelFromItsRawSourceAlongV)
{
  double worst = 0.0;
  int black = 0;
  checkRamp(decenteredWideLens(), 0.0, 0.85, &worst, &black);
  EXPECT_LE(worst, 2.0);
  EXPECT_EQ(black, 0);
}

TEST(Rectifier, OutsideTheRawImageIsBlack)
{
  // A rectified frame wider than the lens sees (P's focal length halved): its border comes
  // from outside the raw image.
  CameraModel cam = referenceWideLens();
  cam.pfx *= 0.5;
  cam.pfy *= 0.5;
  Rectifier r;
  r.build(cam);
  std::vector<uint8_t> raw(static_cast<size_t>(cam.width) * cam.height, 200), out(raw.size(), 1);
  r.rectify(GrayView{ raw.data(), cam.width, cam.height, static_cast<size_t>(cam.width) }, out.data());
  int outside = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u)
    {
      const Point2d s = cam.rectifiedToRaw({ double(u), double(v) });
      if (s.x >= 0.0 && s.y >= 0.0 && s.x <= cam.width - 1.0 && s.y <= cam.height - 1.0)
        continue;
      ++outside;
      EXPECT_EQ(out[static_cast<size_t>(v) * cam.width + u], 0) << u << ", " << v;
    }
  EXPECT_GT(outside, 1000);
  EXPECT_EQ(out[static_cast<size_t>(cam.height / 2) * cam.width + cam.width / 2], 200);
}

TEST(Rectifier, PaddedRowsGiveTheSameImageAsPackedOnes)
{
  const CameraModel cam = decenteredWideLens();
  Rectifier r;
  r.build(cam);
  const size_t padded = cam.width + 24;
  const std::vector<uint8_t> a = rampImage(cam.width, cam.height, 0.4, 0.3, cam.width);
  const std::vector<uint8_t> b = rampImage(cam.width, cam.height, 0.4, 0.3, padded);
  std::vector<uint8_t> out_a(a.size()), out_b(a.size());
  r.rectify(GrayView{ a.data(), cam.width, cam.height, static_cast<size_t>(cam.width) }, out_a.data());
  EXPECT_TRUE(r.lastInPlace());
  r.rectify(GrayView{ b.data(), cam.width, cam.height, padded }, out_b.data());
  EXPECT_FALSE(r.lastInPlace());
  EXPECT_EQ(out_a, out_b);
}

TEST(Rectifier, InputIsNotWritten)
{
  const CameraModel cam = referenceWideLens();
  Rectifier r;
  r.build(cam);
  const std::vector<uint8_t> raw = rampImage(cam.width, cam.height, 0.5, 0.2, cam.width);
  const std::vector<uint8_t> copy = raw;
  std::vector<uint8_t> out(raw.size());
  r.rectify(GrayView{ raw.data(), cam.width, cam.height, static_cast<size_t>(cam.width) }, out.data());
  EXPECT_EQ(raw, copy);
}

TEST(Rectifier, ErrorMapMapsMatchTheLensTheyCameFrom)
{
  // errorMapFromCamera uses K as the ideal frame: compare with the same lens with P = K.
  CameraModel cam = decenteredWideLens();
  cam.pfx = cam.fx;
  cam.pfy = cam.fy;
  cam.pcx = cam.cx;
  cam.pcy = cam.cy;
  const ErrorMap map = errorMapFromCamera(cam);
  Rectifier from_map, from_cam;
  EXPECT_TRUE(from_map.build(map));
  EXPECT_FALSE(from_map.build(map));  // built once
  from_cam.build(cam);
  double worst = 0.0;
  for (int v = 0; v < cam.height; v += 3)
    for (int u = 0; u < cam.width; u += 3)
    {
      const Point2d a = from_map.source(u, v), b = from_cam.source(u, v);
      if (a.x < 0.0 || b.x < 0.0)
        continue;
      worst = std::max(worst, std::hypot(a.x - b.x, a.y - b.y));
    }
  EXPECT_LT(worst, 0.05);
}

TEST(Rectifier, RejectsWrongSizeAndMissingMaps)
{
  Rectifier r;
  std::vector<uint8_t> buf(100 * 100);
  EXPECT_THROW(r.rectify(GrayView{ buf.data(), 10, 10, 10 }, buf.data()), std::logic_error);
  r.build(referenceWideLens());
  EXPECT_FALSE(r.build(referenceWideLens()));
  EXPECT_THROW(r.rectify(GrayView{ buf.data(), 10, 10, 10 }, buf.data()), std::invalid_argument);
  CameraModel bad = referenceWideLens();
  bad.fx = 0.0;
  EXPECT_THROW(r.build(bad), std::invalid_argument);
}

TEST(Rectifier, AgreesWithOpenCvRemapAndReportsTheTime)
{
  const CameraModel cam = referenceWideLens();  // 352x288
  Rectifier r;
  r.build(cam);
  LampDetector d;
  d.setCamera(cam);
  const std::vector<uint8_t> raw = rampImage(cam.width, cam.height, 0.45, 0.35, cam.width);
  const GrayView view{ raw.data(), cam.width, cam.height, static_cast<size_t>(cam.width) };
  std::vector<uint8_t> visp(raw.size()), cv(raw.size());
  const int n = 100;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i)
    r.rectify(view, visp.data());
  auto t1 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i)
    d.rectify(view, cv.data(), static_cast<size_t>(cam.width));
  auto t2 = std::chrono::steady_clock::now();
  const double us_visp = std::chrono::duration<double, std::micro>(t1 - t0).count() / n;
  const double us_cv = std::chrono::duration<double, std::micro>(t2 - t1).count() / n;
  r.setThreads(2);
  auto t3 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i)
    r.rectify(view, visp.data());
  const double us_visp2 =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t3).count() / n;
  std::printf("352x288 rectification: vpImageTools::remap %.0f us/frame (1 thread), %.0f us/frame (2 threads), "
              "cv::remap %.0f us/frame\n", us_visp, us_visp2, us_cv);
  // Same geometry: both from rectifiedToRaw. They differ in rounding (ViSP truncates, OpenCV
  // rounds with 5-bit fractions) and at the last raw row/column (ViSP gives 0 there).
  int differ = 0, interior = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u)
    {
      const size_t i = static_cast<size_t>(v) * cam.width + u;
      if (visp[i] == 0 || cv[i] == 0)
        continue;
      ++interior;
      differ += std::abs(int(visp[i]) - int(cv[i])) > 1;
    }
  EXPECT_GT(interior, cam.width * cam.height / 2);
  EXPECT_LT(differ, interior / 100);
}
