// Building blocks of the detector: run-based 8-connected labelling (checked against OpenCV),
// the raw -> rectified lens tables, the rectangle fit used for recovery, angle wrapping.

#include "ceiling_lamp_nav/vision/lens_tables.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "ceiling_lamp_nav/vision/run_components.h"
#include "ceiling_lamp_nav/vision/shape_recovery.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace ceiling_lamp_nav;


TEST(RunLabeler, MatchesOpenCvEightConnectivityOnRandomBlobs)
{
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial)
  {
    const int w = 37 + trial * 7, h = 23 + trial * 3;  // widths not multiple of 16: the scalar tail
    cv::Mat img(h, w, CV_8UC1, cv::Scalar(0));
    std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1), pr(1, 6);
    for (int k = 0; k < 12; ++k)
      cv::circle(img, cv::Point(px(rng), py(rng)), pr(rng), cv::Scalar(200), -1);
    // sprinkle single pixels, including diagonal-only neighbours
    for (int k = 0; k < 60; ++k)
      img.at<uint8_t>(py(rng), px(rng)) = 255;
    cv::Mat bin, labels, stats, centroids;
    cv::threshold(img, bin, 100, 255, cv::THRESH_BINARY);
    const int n = cv::connectedComponentsWithStats(bin, labels, stats, centroids, 8, CV_32S);
    RunLabeler lab;
    lab.reserve(w, h);
    lab.label(GrayView{ img.data, w, h, img.step[0] }, 100);
    ASSERT_EQ(static_cast<int>(lab.components().size()), n - 1) << "trial " << trial;
    std::vector<uint32_t> a, b;
    for (int i = 1; i < n; ++i)
      a.push_back(static_cast<uint32_t>(stats.at<int>(i, cv::CC_STAT_AREA)));
    for (const RunComponent& c : lab.components())
    {
      b.push_back(c.area);
      // run list covers exactly the area, inside the bounding box
      uint32_t sum = 0;
      for (int32_t r = c.first_run; r >= 0; r = lab.runs()[r].next)
      {
        const PixelRun& run = lab.runs()[r];
        EXPECT_GE(run.x0, c.x_min);
        EXPECT_LE(run.x1 - 1, c.x_max);
        EXPECT_GE(run.y, c.y_min);
        EXPECT_LE(run.y, c.y_max);
        sum += run.x1 - run.x0;
      }
      EXPECT_EQ(sum, c.area);
    }
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b) << "trial " << trial;
  }
}

TEST(RunLabeler, DiagonalPixelsAreConnectedAndThresholdIsStrict)
{
  const int w = 40, h = 4;
  std::vector<uint8_t> px(w * h, 10);
  px[0 * w + 20] = 200;
  px[1 * w + 21] = 200;  // diagonal neighbour: same component (8-connectivity)
  px[3 * w + 35] = 150;  // equal to the threshold: not above it
  RunLabeler lab;
  lab.reserve(w, h);
  lab.label(GrayView{ px.data(), w, h, static_cast<size_t>(w) }, 150);
  ASSERT_EQ(lab.components().size(), 1u);
  EXPECT_EQ(lab.components()[0].area, 2u);
  lab.label(GrayView{ px.data(), w, h, static_cast<size_t>(w) }, 255);
  EXPECT_TRUE(lab.components().empty());
  EXPECT_THROW(lab.label(GrayView{ px.data(), w + 1, h, static_cast<size_t>(w + 1) }, 100), std::invalid_argument);
}

TEST(LensTables, PositionsAndJacobianAgreeWithTheCameraModel)
{
  const CameraModel m = decenteredWideLens();
  LensTables t;
  t.build(m, 1.0);
  double worst = 0.0, worst_j = 0.0;
  for (int y = 5; y < m.height - 5; y += 13)
    for (int x = 5; x < m.width - 5; x += 11)
    {
      const size_t i = t.index(x, y);
      ASSERT_TRUE(t.flags[i] & kLensValid);
      const Point2d r = m.rawToRectified({ double(x), double(y) });
      worst = std::max(worst, std::hypot(r.x - t.rect_u[i], r.y - t.rect_v[i]));
      // area Jacobian by finite differences of the model
      const double h = 0.25;
      const Point2d ux0 = m.rawToRectified({ x - h, double(y) }), ux1 = m.rawToRectified({ x + h, double(y) });
      const Point2d uy0 = m.rawToRectified({ double(x), y - h }), uy1 = m.rawToRectified({ double(x), y + h });
      const double a = (ux1.x - ux0.x) / (2 * h), b = (uy1.x - uy0.x) / (2 * h);
      const double c = (ux1.y - ux0.y) / (2 * h), d = (uy1.y - uy0.y) / (2 * h);
      worst_j = std::max(worst_j, std::abs(a * d - b * c - t.jacobian[i]) / t.jacobian[i]);
      // sub-pixel lookup
      const Point2d s = t.rawToRectified(x + 0.3, y + 0.6);
      const Point2d e = m.rawToRectified({ x + 0.3, y + 0.6 });
      EXPECT_LT(std::hypot(s.x - e.x, s.y - e.y), 0.01);
    }
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worst_j, 1e-3);
  // barrel lens with a narrower P: raw corners land outside the rectified image; borders are near-edge
  EXPECT_FALSE(t.flags[t.index(0, 0)] & kLensInRectified);
  EXPECT_TRUE(t.flags[t.index(m.width / 2, m.height / 2)] & kLensInRectified);
  EXPECT_TRUE(t.flags[t.index(0, 100)] & kLensNearEdge);
  EXPECT_FALSE(t.flags[t.index(2, 100)] & kLensNearEdge);
}

TEST(LensTables, ViSPRectifiedCameraAgreesWithTheModel)
{
  const CameraModel m = decenteredWideLens();
  const vpCameraParameters p = rectifiedCameraParameters(m);
  for (const Point2d px : { Point2d{ 0.0, 0.0 }, Point2d{ 175.5, 143.5 }, Point2d{ 351.0, 20.0 } })
  {
    const Point2d a = rectifiedPixelToMeter(p, px);
    const Point2d b = m.rectifiedToNormalized(px);
    EXPECT_NEAR(a.x, b.x, 1e-12);
    EXPECT_NEAR(a.y, b.y, 1e-12);
  }
}

TEST(ShapeRecovery, KnownRectangleIsFittedToOneVisibleHalf)
{
  // points on three sides of a rotated rectangle, the far end missing (cut by the border)
  const double cu = 120.3, cv = 80.7, th = 0.4, L = 136.8, W = 34.2;
  const double c = std::cos(th), s = std::sin(th);
  std::vector<EdgePoint> pts;
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.15);
  auto add = [&](double a, double b) {
    EdgePoint p;
    p.u = cu + c * a - s * b + noise(rng);
    p.v = cv + s * a + c * b + noise(rng);
    // crossing kind chosen like the detector: rows for steep sides, columns for flat ones
    p.kind = 0;
    pts.push_back(p);
    p.kind = 1;
    pts.push_back(p);
  };
  for (double a = -L / 2; a < 0.1 * L; a += 1.0)
  {
    add(a, -W / 2);
    add(a, W / 2);
  }
  for (double b = -W / 2; b <= W / 2; b += 1.0)
    add(-L / 2, b);
  RectangleEstimate init;
  init.u = cu - 8.0;
  init.v = cv + 5.0;
  init.theta = th + 0.05;
  init.length = L;
  init.width = W;
  const RectangleEstimate fit = fitRectangle(pts.data(), pts.size(), init, true);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.u, cu, 0.2);
  EXPECT_NEAR(fit.v, cv, 0.2);
  EXPECT_NEAR(fit.theta, th, 0.003);
  EXPECT_LT(fit.rms, 0.3);
  EXPECT_GT(fit.cov[0][0], 0.0);
  // free size fit recovers the sides when all four are seen
  for (double b = -W / 2; b <= W / 2; b += 1.0)
    add(L / 2, b);
  for (double a = 0.1 * L; a <= L / 2; a += 1.0)
  {
    add(a, -W / 2);
    add(a, W / 2);
  }
  init.length = L + 4;
  init.width = W - 3;
  const RectangleEstimate free_fit = fitRectangle(pts.data(), pts.size(), init, false);
  ASSERT_TRUE(free_fit.ok);
  EXPECT_NEAR(free_fit.length, L, 0.3);
  EXPECT_NEAR(free_fit.width, W, 0.3);
  EXPECT_NEAR(free_fit.u, cu, 0.1);
  // too few points: not ok
  EXPECT_FALSE(fitRectangle(pts.data(), 3, init, true).ok);
}

TEST(ShapeRecovery, AxisAnglesWrapIntoHalfOpenInterval)
{
  EXPECT_NEAR(wrapAxisAngle(M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrapAxisAngle(-M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrapAxisAngle(M_PI), 0.0, 1e-12);
  EXPECT_NEAR(wrapAxisAngle(3.0), 3.0 - M_PI, 1e-12);
  EXPECT_NEAR(wrapAxisAngle(-2.0), -2.0 + M_PI, 1e-12);
  EXPECT_EQ(wrapAxisAngle(std::nan("")), 0.0);
}
