// ViSP's camera XML as a lens source: files written by vpXmlParserCamera read back exactly.
#include "ceiling_lamp_nav/vision/visp_camera_xml.h"

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpXmlParserCamera.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

using namespace ceiling_lamp_nav;

namespace
{

std::string tempFile(const std::string& name)
{
  return "/tmp/cln_visp_xml_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace

TEST(VispCameraXml, OneCoefficientModelReadsBackAsExactPlumbBob)
{
  const std::string path = tempFile("dist.xml");
  vpCameraParameters cam;
  cam.initPersProjWithDistortion(330.0, 328.0, 176.2, 143.1, -0.21, 0.24);
  vpXmlParserCamera writer;
  ASSERT_EQ(writer.save(cam, path, "webcam", 352, 288), vpXmlParserCamera::SEQUENCE_OK);
  const CameraModel m = loadVispCameraXml(path, "webcam", 352, 288);
  EXPECT_EQ(m.width, 352);
  EXPECT_EQ(m.height, 288);
  EXPECT_DOUBLE_EQ(m.fx, 330.0);
  EXPECT_DOUBLE_EQ(m.fy, 328.0);
  EXPECT_DOUBLE_EQ(m.k1, -0.21);
  EXPECT_EQ(m.k2, 0.0);
  EXPECT_DOUBLE_EQ(m.pfx, m.fx);
  // Same projection as ViSP's own: undistorted metres -> distorted pixel.
  double worst = 0.0;
  for (double x = -0.5; x <= 0.5; x += 0.1)
    for (double y = -0.4; y <= 0.4; y += 0.1)
    {
      double u = 0.0, v = 0.0;
      vpMeterPixelConversion::convertPointWithDistortion(cam, x, y, u, v);
      const Point2d p = m.normalizedToRaw({ x, y });
      worst = std::max(worst, std::hypot(p.x - u, p.y - v));
    }
  EXPECT_LT(worst, 1e-9);
  // The first camera and its size when none is asked for; the extension picks the reader.
  EXPECT_EQ(loadCameraFile(path), m);
  std::remove(path.c_str());
}

TEST(VispCameraXml, RoundTripThroughSave)
{
  const std::string path = tempFile("save.xml");
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = c.pfx = 600.0;
  c.fy = c.pfy = 601.0;
  c.cx = c.pcx = 320.5;
  c.cy = c.pcy = 240.5;
  c.k1 = -0.15;
  saveVispCameraXml(c, path, "cam");
  EXPECT_EQ(loadVispCameraXml(path, "cam"), c);
  vpXmlParserCamera reader;
  vpCameraParameters back;
  ASSERT_EQ(reader.parse(back, path, "cam", vpCameraParameters::perspectiveProjWithDistortion, 640, 480),
            vpXmlParserCamera::SEQUENCE_OK);
  EXPECT_DOUBLE_EQ(back.get_kud(), -0.15);
  // kdu is the approximate inverse of kud: of the opposite sign and similar size.
  EXPECT_GT(back.get_kdu(), 0.1);
  EXPECT_LT(back.get_kdu(), 0.25);
  c.k2 = 0.01;
  EXPECT_THROW(saveVispCameraXml(c, path, "cam2"), std::invalid_argument);
  std::remove(path.c_str());
}

TEST(VispCameraXml, DistortionFreeModelGivesNoCoefficients)
{
  const std::string path = tempFile("plain.xml");
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(300.0, 300.0, 160.0, 120.0);
  vpXmlParserCamera writer;
  ASSERT_EQ(writer.save(cam, path, "plain", 320, 240), vpXmlParserCamera::SEQUENCE_OK);
  const CameraModel m = loadVispCameraXml(path, "plain");
  EXPECT_TRUE(m.isDistortionFree());
  EXPECT_EQ(m.width, 320);
  std::remove(path.c_str());
}

TEST(VispCameraXml, ErrorsNameTheFileAndCamera)
{
  const std::string path = tempFile("other.xml");
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(300.0, 300.0, 160.0, 120.0);
  vpXmlParserCamera writer;
  ASSERT_EQ(writer.save(cam, path, "plain", 320, 240), vpXmlParserCamera::SEQUENCE_OK);
  try
  {
    loadVispCameraXml(path, "missing");
    FAIL() << "no exception";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadVispCameraXml(tempFile("absent.xml")), std::runtime_error);
  std::ofstream(tempFile("junk.xml")) << "not xml at all <";
  EXPECT_THROW(loadVispCameraXml(tempFile("junk.xml")), std::runtime_error);
  std::remove(tempFile("junk.xml").c_str());
  std::remove(path.c_str());
}
