// ExposureController and background measurement on synthetic ceiling frames: a simulated camera
// whose background brightness is proportional to exposure (saturating at 255), lamps as bright
// rectangles, sensor noise, and the one-frame delay of a real webcam's exposure control.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "ceiling_lamp_nav/capture/exposure_controller.h"

using namespace ceiling_lamp_nav;

namespace
{

struct SimCamera
{
  int width = 176;
  int height = 144;
  double gain = 0.2;  // background levels per exposure unit
  double noise_sigma = 0.0;
  double flicker = 0.0;  // frame-to-frame relative brightness change (mains flicker, AGC), uniform +-
  bool lamp = true;
  std::mt19937 rng{42};
  std::vector<uint8_t> pixels;

  // Renders a Mono8 frame for the exposure `e` (device units).
  LumaView render(double e)
  {
    pixels.assign(static_cast<size_t>(width) * height, 0);
    std::normal_distribution<double> n(0.0, noise_sigma);
    std::uniform_real_distribution<double> f(-flicker, flicker);
    const double bg = gain * e * (1.0 + (flicker > 0.0 ? f(rng) : 0.0));
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u)
      {
        double y = bg + (noise_sigma > 0.0 ? n(rng) : 0.0);
        // a lamp: 8x the background (saturates), about 10 % of the view
        if (lamp && u > width / 3 && u < width / 3 + width / 8 && v > 10 && v < height - 10)
          y = 8.0 * bg + 40.0;
        pixels[static_cast<size_t>(v) * width + u] = static_cast<uint8_t>(std::clamp(std::lround(y), 0L, 255L));
      }
    return makeLumaView(PixelFormat::Mono8, pixels.data(), width, height, width);
  }
};

ExposureConfig config()
{
  ExposureConfig c;
  c.target_background = 60.0;
  c.min_exposure = 3.0;
  c.max_exposure = 2047.0;
  c.exposure_step = 1.0;
  return c;
}

// Runs the closed loop for n frames with the webcam's one-frame delay; returns the exposures.
std::vector<double> runLoop(ExposureController& ctl, SimCamera& cam, double e0, int n, std::vector<double>* bgs = nullptr)
{
  std::vector<double> applied{e0};
  double effective = e0;  // exposure of the frame being captured
  double current = e0;    // last value written to the control
  for (int i = 0; i < n; ++i)
  {
    const ExposureUpdate up = ctl.update(cam.render(effective), current);
    if (bgs)
      bgs->push_back(up.measurement.background);
    effective = current;  // the control written last frame takes effect now
    EXPECT_GE(up.exposure, ctl.config().min_exposure);
    EXPECT_LE(up.exposure, ctl.config().max_exposure);
    EXPECT_DOUBLE_EQ(up.exposure, std::round(up.exposure)) << "exposure not a multiple of the step";
    if (up.changed)
      current = up.exposure;
    applied.push_back(current);
  }
  return applied;
}

}  // namespace

TEST(MeasureBackground, IgnoresLampsAndFindsTheCeilingLevel)
{
  SimCamera cam;
  const ExposureConfig c = config();
  const BackgroundMeasurement m = measureBackground(cam.render(300.0), c);  // background 60, lamp saturated
  EXPECT_NEAR(m.background, 60.0, 0.5);
  EXPECT_GT(m.lamp_samples, 0u);
  EXPECT_LT(m.lamp_samples, m.samples / 4);
  EXPECT_FALSE(m.overexposed);
  // with and without the lamp the background is the same
  cam.lamp = false;
  EXPECT_NEAR(measureBackground(cam.render(300.0), c).background, m.background, 0.5);
}

TEST(MeasureBackground, SaturatedViewIsOverexposed)
{
  SimCamera cam;
  const BackgroundMeasurement m = measureBackground(cam.render(2000.0), config());  // background 400 -> 255
  EXPECT_TRUE(m.overexposed);
  EXPECT_EQ(m.background, 255.0);
}

TEST(MeasureBackground, ReadsLuminanceOfYuyvAndUyvy)
{
  // 4x2 frames with Y = 10, 20, 30, 40 and chroma 200 (which must be ignored)
  const std::vector<uint8_t> yuyv = {10, 200, 20, 200, 30, 200, 40, 200, 10, 200, 20, 200, 30, 200, 40, 200};
  const std::vector<uint8_t> uyvy = {200, 10, 200, 20, 200, 30, 200, 40, 200, 10, 200, 20, 200, 30, 200, 40};
  ExposureConfig c = config();
  c.sample_stride = 1;
  c.background_quantile = 1.0;  // the largest non-lamp sample
  EXPECT_EQ(measureBackground(makeLumaView(PixelFormat::Yuyv, yuyv.data(), 4, 2, 8), c).background, 40.0);
  EXPECT_EQ(measureBackground(makeLumaView(PixelFormat::Uyvy, uyvy.data(), 4, 2, 8), c).background, 40.0);
  c.background_quantile = 0.0;
  EXPECT_EQ(measureBackground(makeLumaView(PixelFormat::Yuyv, yuyv.data(), 4, 2, 8), c).background, 10.0);
  EXPECT_THROW(makeLumaView(PixelFormat::Rgb8, yuyv.data(), 4, 2, 12), std::invalid_argument);
}

TEST(ExposureController, ConvergesFromTooDark)
{
  SimCamera cam;
  ExposureController ctl(config());
  std::vector<double> bgs;
  const auto e = runLoop(ctl, cam, 20.0, 40, &bgs);  // starts at background 4
  EXPECT_NEAR(cam.gain * e.back(), 60.0, config().resume_band);
  EXPECT_NEAR(bgs.back(), 60.0, config().resume_band);
  // monotone approach: a damped law does not overshoot far past the target
  double max_e = 0.0;
  for (double x : e)
    max_e = std::max(max_e, x);
  EXPECT_LT(cam.gain * max_e, 60.0 + 2.0 * config().resume_band);
}

TEST(ExposureController, ConvergesFromTooBrightAndSaturated)
{
  SimCamera cam;
  ExposureController ctl(config());
  const auto e = runLoop(ctl, cam, 2000.0, 40);  // the ceiling saturates at first
  EXPECT_NEAR(cam.gain * e.back(), 60.0, config().resume_band);
  EXPECT_LT(e[1], e[0]) << "an overexposed frame must reduce the exposure";
}

TEST(ExposureController, StaysWithinTheRange)
{
  SimCamera cam;
  cam.gain = 0.01;  // a very dark corridor: even the maximum exposure gives background 20
  ExposureController ctl(config());
  auto e = runLoop(ctl, cam, 100.0, 60);
  EXPECT_EQ(e.back(), config().max_exposure);
  cam.gain = 200.0;  // sunlight: even the minimum saturates
  ExposureController ctl2(config());
  e = runLoop(ctl2, cam, 100.0, 60);
  EXPECT_EQ(e.back(), config().min_exposure);
  // and recovers at once from the pinned state (no integral wind-up)
  cam.gain = 0.2;
  const auto back = runLoop(ctl2, cam, config().min_exposure, 40);
  EXPECT_NEAR(cam.gain * back.back(), 60.0, config().resume_band);
}

TEST(ExposureController, NoHuntingUnderNoise)
{
  SimCamera cam;
  cam.noise_sigma = 6.0;  // strong sensor noise
  cam.flicker = 0.15;     // and +-15 % brightness flicker from frame to frame
  ExposureController ctl(config());
  std::vector<double> bgs;
  const auto e = runLoop(ctl, cam, 100.0, 200, &bgs);
  // after convergence (first 40 frames), the exposure must hold still
  int changes = 0;
  for (size_t i = 41; i < e.size(); ++i)
    changes += e[i] != e[i - 1];
  EXPECT_LE(changes, 1) << "the controller hunts under noise";
  EXPECT_NEAR(cam.gain * e.back(), 60.0, config().resume_band);
}

TEST(ExposureController, HysteresisHoldsUntilResumeBand)
{
  ExposureConfig c = config();
  ExposureController ctl(c);
  BackgroundMeasurement m;
  m.samples = 100;
  m.background = 60.0;
  EXPECT_TRUE(ctl.updateFromBackground(m, 300.0).settled);
  m.background = 60.0 + 0.5 * (c.deadband + c.resume_band);  // outside the deadband, inside the resume band
  ExposureUpdate up = ctl.updateFromBackground(m, 300.0);
  EXPECT_FALSE(up.changed);
  EXPECT_TRUE(up.settled);
  m.background = 60.0 + c.resume_band + 5.0;
  up = ctl.updateFromBackground(m, 300.0);
  EXPECT_TRUE(up.changed);
  EXPECT_LT(up.exposure, 300.0);
  // step limit: one update changes the exposure by at most max_step_ratio
  m.background = 255.0;
  m.overexposed = true;
  ExposureController fresh(c);
  up = fresh.updateFromBackground(m, 300.0);
  EXPECT_GE(up.exposure, 300.0 / (1.0 + c.max_step_ratio) - 1.0);
}

TEST(ExposureController, CoarseControlStillMoves)
{
  ExposureConfig c = config();
  c.min_exposure = 1;
  c.max_exposure = 10;  // some webcams' V4L2_CID_EXPOSURE has ten steps
  ExposureController ctl(c);
  BackgroundMeasurement m;
  m.samples = 100;
  m.background = 53.0;  // outside the deadband, but the proportional step rounds to nothing
  const ExposureUpdate up = ctl.updateFromBackground(m, 5.0);
  EXPECT_TRUE(up.changed);
  EXPECT_EQ(up.exposure, 6.0);
}

TEST(ExposureController, RejectsBadConfigNamingTheFields)
{
  ExposureConfig c = config();
  c.kp = -1.0;
  c.min_exposure = 10.0;
  c.max_exposure = 5.0;
  try
  {
    ExposureController ctl(c);
    FAIL() << "no exception";
  }
  catch (const std::invalid_argument& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("kp"), std::string::npos) << what;
    EXPECT_NE(what.find("exposure range"), std::string::npos) << what;
  }
  ExposureController ok(config());
  EXPECT_THROW(ok.setRange(5.0, 1.0, 1.0), std::invalid_argument);
}
