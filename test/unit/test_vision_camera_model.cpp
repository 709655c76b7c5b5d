#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

using ceiling_lamp_nav::CameraModel;
using ceiling_lamp_nav::Point2d;
using ceiling_lamp_nav::decenteredWideLens;

TEST(CameraModel, RawToNormalizedInvertsForwardModelOverTheWholeImage)
{
  const CameraModel m = decenteredWideLens();
  double worst = 0.0;
  for (int v = 0; v < m.height; v += 7)
    for (int u = 0; u < m.width; u += 7)
    {
      const Point2d n = m.rawToNormalized({ double(u), double(v) });
      const Point2d back = m.normalizedToRaw(n);
      worst = std::max(worst, std::hypot(back.x - u, back.y - v));
    }
  EXPECT_LT(worst, 1e-6);
}

TEST(CameraModel, BarrelDistortionPullsCornersInward)
{
  const CameraModel m = decenteredWideLens();
  const Point2d corner = m.rectifiedToRaw({ 0.0, 0.0 });
  // with k1 < 0 the rectified corner maps closer to the centre in the raw image
  EXPECT_GT(corner.x, 0.0);
  EXPECT_GT(corner.y, 0.0);
}

TEST(CameraModel, ScaledKeepsPixelCentreConvention)
{
  const CameraModel m = decenteredWideLens();
  const CameraModel h = m.scaled(0.5);
  EXPECT_EQ(h.width, 176);
  EXPECT_EQ(h.height, 144);
  // the same ray lands on the same physical spot: u_half + 0.5 = (u_full + 0.5) / 2
  const Point2d n{ 0.2, -0.1 };
  const Point2d full = m.normalizedToRaw(n);
  const Point2d half = h.normalizedToRaw(n);
  EXPECT_NEAR(half.x + 0.5, (full.x + 0.5) / 2.0, 1e-9);
  EXPECT_NEAR(half.y + 0.5, (full.y + 0.5) / 2.0, 1e-9);
}

TEST(CameraModel, ValidateNamesDegenerateIntrinsics)
{
  CameraModel m = decenteredWideLens();
  EXPECT_EQ(m.validate(), "");
  m.fx = 0.0;
  EXPECT_NE(m.validate().find("fx=0"), std::string::npos);
  m = decenteredWideLens();
  m.width = 0;
  EXPECT_NE(m.validate().find("image size"), std::string::npos);
  m = decenteredWideLens();
  m.k1 = std::nan("");
  EXPECT_NE(m.validate().find("not finite"), std::string::npos);
}

TEST(CameraModel, LoadsCameraCalibrationYamlAndNamesMissingKeys)
{
  const std::string path = ::testing::TempDir() + "/cam_model_test.yaml";
  {
    std::ofstream f(path);
    f << "image_width: 352\nimage_height: 288\ncamera_name: webcam\n"
         "camera_matrix: {rows: 3, cols: 3, data: [300, 0, 175.5, 0, 301, 143.5, 0, 0, 1]}\n"
         "distortion_model: plumb_bob\n"
         "distortion_coefficients: {rows: 1, cols: 5, data: [-0.28, 0.07, 0.001, -0.0005, 0]}\n"
         "rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n"
         "projection_matrix: {rows: 3, cols: 4, data: [260, 0, 175.5, 0, 0, 261, 143.5, 0, 0, 0, 1, 0]}\n";
  }
  const CameraModel m = ceiling_lamp_nav::loadCameraYaml(path);
  EXPECT_EQ(m.width, 352);
  EXPECT_DOUBLE_EQ(m.fy, 301.0);
  EXPECT_DOUBLE_EQ(m.k1, -0.28);
  EXPECT_DOUBLE_EQ(m.pfy, 261.0);
  {
    std::ofstream f(path);
    f << "image_width: 352\nimage_height: 288\n";
  }
  try
  {
    ceiling_lamp_nav::loadCameraYaml(path);
    FAIL() << "expected an error";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("camera_matrix"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}
