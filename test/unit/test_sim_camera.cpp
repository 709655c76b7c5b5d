// Camera simulation: frame sizes, rates and K scaling per mode, webcam encodings (neutral chroma,
// same luminance), capture-to-publication delays in order, lamps out of order / flickering, the
// ground truth of a lamp straight above, and automatic exposure.

#include "ceiling_lamp_nav/sim/camera_sim.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "ceiling_lamp_nav/sim/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace ceiling_lamp_nav;

namespace
{
CameraSimConfig config(PixelFormat enc = PixelFormat::Mono8)
{
  CameraSimConfig c;
  c.model = scenarioDefaultLens();
  c.modes = { { "low", 176, 144, 6.0 }, { "high", 352, 288, 3.0 } };
  c.initial_mode = "low";
  c.encoding = enc;
  c.render.supersample = 1;
  c.base_T_camera.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  c.base_T_camera.translation() = Eigen::Vector3d(0.0, 0.0, 0.4);
  c.scene.ceiling_z = 2.9;
  CeilingLamp l;
  l.x = 0.0;
  l.y = 0.0;
  l.z = 2.9;
  l.yaw = M_PI / 2;
  c.scene.lamps = { l, l };
  c.scene.lamps[1].x = 2.4;
  c.lamp_ids = { "A", "B" };
  return c;
}

struct Shot
{
  FrameInfo info;
  std::vector<uint8_t> data;
};

Shot shoot(CameraSim& cam, const Pose2d& p = {}, double v = 0.0)
{
  Shot s;
  s.data.resize(cam.step() * cam.mode().height);
  s.info = cam.capture(p, v, 0.0, s.data.data(), cam.step());
  return s;
}
}  // namespace

TEST(SimCamera, ModesSetSizeRateAndScaledIntrinsics)
{
  CameraSim cam(config(), 1);
  cam.start(10.0);
  EXPECT_EQ(cam.mode().width, 176);
  EXPECT_NEAR(cam.model().fx, scenarioDefaultLens().fx / 2, 1e-12);
  const Shot a = shoot(cam);
  EXPECT_EQ(a.info.width, 176);
  EXPECT_EQ(a.info.height, 144);
  EXPECT_DOUBLE_EQ(a.info.capture_time, 10.0);
  EXPECT_NEAR(cam.nextCaptureTime(), 10.0 + 1.0 / 6.0, 1e-12);
  ASSERT_TRUE(cam.setMode("high", 10.2));
  EXPECT_NEAR(cam.nextCaptureTime(), 10.2 + 1.0 / 3.0, 1e-12);
  const Shot b = shoot(cam);
  EXPECT_EQ(b.info.width, 352);
  EXPECT_EQ(b.info.height, 288);
  EXPECT_EQ(cam.model(b.info.mode), scenarioDefaultLens());
  EXPECT_FALSE(cam.setMode("ultra", 11.0));
  EXPECT_EQ(cam.mode().name, "high");
}

TEST(SimCamera, EncodingsCarryTheSameLuminanceWithNeutralChroma)
{
  CameraSim mono(config(PixelFormat::Mono8), 3), uyvy(config(PixelFormat::Uyvy), 3), yuyv(config(PixelFormat::Yuyv), 3),
      rgb(config(PixelFormat::Rgb8), 3);
  const Shot m = shoot(mono), u = shoot(uyvy), y = shoot(yuyv), c = shoot(rgb);
  ASSERT_EQ(u.data.size(), m.data.size() * 2);
  ASSERT_EQ(c.data.size(), m.data.size() * 3);
  size_t bright = 0;
  for (size_t i = 0; i < m.data.size(); ++i)
  {
    ASSERT_EQ(u.data[2 * i + 1], m.data[i]);
    ASSERT_EQ(u.data[2 * i], 128);
    ASSERT_EQ(y.data[2 * i], m.data[i]);
    ASSERT_EQ(y.data[2 * i + 1], 128);
    ASSERT_EQ(c.data[3 * i + 1], m.data[i]);
    bright += m.data[i] > 200;
  }
  EXPECT_GT(bright, 50u) << "the lamp straight above should be bright";
  EXPECT_STREQ(toEncoding(PixelFormat::Uyvy), "yuv422");
  EXPECT_STREQ(toEncoding(PixelFormat::Yuyv), "yuv422_yuy2");
}

TEST(SimCamera, TruthOfTheLampStraightAbove)
{
  CameraSim cam(config(), 1);
  const Shot s = shoot(cam);
  ASSERT_EQ(s.info.lamps.size(), 1u);  // B at 2.4 m is outside the 176x144 view
  const LampInFrame& l = s.info.lamps[0];
  EXPECT_EQ(l.id, "A");
  EXPECT_NEAR(l.truth.u, cam.model().pcx, 1e-6);
  EXPECT_NEAR(l.truth.v, cam.model().pcy, 1e-6);
  // Lamp along world y = base y = optical x: along the image's u axis
  EXPECT_NEAR(l.truth.theta, 0.0, 1e-9);
  EXPECT_TRUE(l.truth.fully_visible);
  // Moving forward by 0.3 m puts the lamp behind the camera: lower in the image (larger v)
  const Shot t = shoot(cam, Pose2d{ 0.3, 0.0, 0.0 });
  ASSERT_FALSE(t.info.lamps.empty());
  EXPECT_GT(t.info.lamps[0].truth.v, cam.model().pcy + 5.0);
}

TEST(SimCamera, DelaysAreInRangeAndFramesStayInOrder)
{
  CameraSimConfig c = config();
  c.delay_min = 0.3;
  c.delay_max = 0.5;
  c.modes[0].fps = 20.0;  // faster than the delay spread: order must be enforced
  CameraSim cam(c, 5);
  double last = -1.0;
  for (int i = 0; i < 40; ++i)
  {
    const Shot s = shoot(cam);
    const double d = s.info.publish_time - s.info.capture_time;
    EXPECT_GE(d, 0.3 - 1e-9);
    EXPECT_LE(d, 0.5 + 1e-3);
    EXPECT_GT(s.info.publish_time, last);
    last = s.info.publish_time;
  }
}

TEST(SimCamera, OutOfOrderAndFlickeringLampsAreDarkAndAbsentFromTruth)
{
  CameraSimConfig c = config();
  c.schedules.assign(2, LampSchedule());
  c.schedules[0].period = 1.0;
  c.schedules[0].duty = 0.5;
  CameraSim cam(c, 1);
  cam.start(0.0);
  const Shot on = shoot(cam);  // t = 0: lit
  cam.start(0.6);
  const Shot off = shoot(cam);  // t = 0.6: dark half of the wave
  EXPECT_EQ(on.info.lamps.size(), 1u);
  EXPECT_TRUE(off.info.lamps.empty());
  const auto peak = [](const Shot& s) { return *std::max_element(s.data.begin(), s.data.end()); };
  EXPECT_GT(peak(on), peak(off) + 50);

  c.schedules[0] = LampSchedule();
  c.schedules[0].out_of_order = true;
  CameraSim dark(c, 1);
  EXPECT_TRUE(shoot(dark).info.lamps.empty());
}

TEST(SimCamera, MotionBlurGrowsWithSpeedAndExposure)
{
  CameraSimConfig c = config();
  c.exposure.time = 0.02;
  CameraSim cam(c, 1);
  const Shot still = shoot(cam, {}, 0.0);
  const Shot moving = shoot(cam, {}, 1.0);
  EXPECT_NEAR(still.info.blur_px.norm(), 0.0, 1e-9);
  // 1 m/s for 20 ms at 2.5 m with f = 156 px: 1.25 px, along the image v axis
  EXPECT_NEAR(moving.info.blur_px.norm(), 0.02 * 156.0 / 2.5, 0.05);
  EXPECT_GT(std::abs(moving.info.blur_px.y()), 10 * std::abs(moving.info.blur_px.x()));
}

TEST(SimCamera, AutomaticExposureSettlesOnTheBackgroundTarget)
{
  CameraSimConfig c = config();
  c.exposure.automatic = true;
  c.exposure.target_background = 80.0;
  c.exposure.time = 0.002;
  c.exposure.max_time = 0.2;
  CameraSim cam(c, 1);
  Shot s;
  for (int i = 0; i < 40; ++i)
    s = shoot(cam, Pose2d{ 1.2, 0.0, 0.0 });
  std::vector<uint8_t> sorted = s.data;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  EXPECT_NEAR(sorted[sorted.size() / 2], 80.0, 8.0);
  EXPECT_GT(cam.exposureTime(), 0.002);
}

TEST(SimCamera, BadConfigurationIsRefusedWithTheReason)
{
  CameraSimConfig c = config(PixelFormat::Uyvy);
  c.modes[0].width = 175;
  c.modes[0].height = 143;
  try
  {
    CameraSim cam(c, 1);
    FAIL() << "accepted an odd 4:2:2 width";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("even width"), std::string::npos) << e.what();
  }
}
