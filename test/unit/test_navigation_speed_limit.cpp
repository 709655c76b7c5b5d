// The lamp speed limit against the brute-force image count on random cameras, lamps and passes:
// safe (every lamp fully seen in >= N images, the N-th processed before the lamp leaves) and
// tight (30 % faster loses an image somewhere).
#include "ceiling_lamp_nav/navigation/speed_limit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace ceiling_lamp_nav;

namespace
{
constexpr double kPi = 3.14159265358979323846;

struct PassCase
{
  CameraView cam;
  LampPass lamp;
  ProcessingRate rate;
  int frames = 1;
  double t0 = 0.0;        //!< phase of the first image (s)
  double run_up = 0.0;    //!< distance driven before the window begins (m)
};

double pick(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

//! A yaw among 0, 90 deg and a random one (each about a third of the time).
double pickYaw(std::mt19937& rng)
{
  const int kind = std::uniform_int_distribution<int>(0, 2)(rng);
  return kind == 0 ? 0.0 : kind == 1 ? 0.5 * kPi : pick(rng, -kPi, kPi);
}

CameraView randomCamera(std::mt19937& rng)
{
  static const int kSizes[3][2] = {{176, 144}, {352, 288}, {640, 480}};
  const int* size = kSizes[std::uniform_int_distribution<int>(0, 2)(rng)];
  CameraView cam;
  cam.width = size[0];
  cam.height = size[1];
  const double hfov = pick(rng, 40.0, 80.0) * kPi / 180.0;
  cam.fx = 0.5 * cam.width / std::tan(0.5 * hfov);
  cam.fy = cam.fx * pick(rng, 0.95, 1.05);
  cam.cx = 0.5 * (cam.width - 1) + pick(rng, -0.08, 0.08) * cam.width;
  cam.cy = 0.5 * (cam.height - 1) + pick(rng, -0.08, 0.08) * cam.height;
  cam.distance = pick(rng, 1.5, 3.5);
  // The mount yaw turns both image axes from the zero mount (u left, v backward).
  const double mount = pickYaw(rng), c = std::cos(mount), s = std::sin(mount);
  cam.ux_fwd = -s;
  cam.ux_left = c;
  cam.vy_fwd = -c;
  cam.vy_left = -s;
  cam.cam_fwd = pick(rng, -0.25, 0.25);
  cam.cam_left = pick(rng, -0.15, 0.15);
  cam.margin_px = pick(rng, 0.0, 5.0);
  return cam;
}

PassCase randomCase(std::mt19937& rng)
{
  PassCase c;
  c.cam = randomCamera(rng);
  c.lamp.length = pick(rng, 0.3, 1.5);
  c.lamp.width = pick(rng, 0.08, 0.4);
  c.lamp.relative_yaw = pickYaw(rng);
  c.lamp.lateral = pick(rng, -1.0, 1.0);
  c.rate.frame_rate = pick(rng, 2.0, 30.0);
  c.rate.processing_delay = std::uniform_int_distribution<int>(0, 3)(rng) == 0 ? 0.0 : pick(rng, 0.0, 0.4);
  c.frames = std::uniform_int_distribution<int>(1, 4)(rng);
  c.t0 = pick(rng, 0.0, 1.0 / c.rate.frame_rate);
  c.run_up = pick(rng, 0.0, 2.0);
  return c;
}

//! Whether the lamp is fully in view with the robot at s: one image taken at once.
bool inViewAt(const PassCase& c, double s) { return countFramesFullyInView(c.cam, c.lamp, 1.0, 1.0, 0.0, s, s) == 1; }
}  // namespace

// The window's ends are where the lamp's first corner leaves the margin: just inside both ends
// the lamp is fully in view, just outside it is not.
TEST(SpeedLimit, WindowEndsMatchTheProjection)
{
  std::mt19937 rng(11);
  int visible = 0;
  for (int i = 0; i < 3000; ++i)
  {
    const PassCase c = randomCase(rng);
    const VisibilityWindow w = lampVisibilityWindow(c.cam, c.lamp);
    if (!w.visible)
    {
      for (double s = -5.0; s <= 5.0; s += 0.01)
        ASSERT_FALSE(inViewAt(c, s)) << "case " << i << " s " << s;
      continue;
    }
    ++visible;
    const double eps = 1e-6;
    ASSERT_GT(w.length(), 0.0) << "case " << i;
    EXPECT_TRUE(inViewAt(c, w.s_begin + eps)) << "case " << i;
    EXPECT_TRUE(inViewAt(c, w.s_end - eps)) << "case " << i;
    EXPECT_TRUE(inViewAt(c, 0.5 * (w.s_begin + w.s_end))) << "case " << i;
    EXPECT_FALSE(inViewAt(c, w.s_begin - eps)) << "case " << i;
    EXPECT_FALSE(inViewAt(c, w.s_end + eps)) << "case " << i;
  }
  EXPECT_GT(visible, 1000) << "too few random lamps fit the image to test the window";
}

// Driving at the limit: >= N images with the lamp fully in view, and the N-th is processed
// (image time + delay) while the lamp is still fully in view. 30 % faster loses an image in some
// case, so the bound is not merely safe.
TEST(SpeedLimit, LimitGivesNFramesAndIsTight)
{
  std::mt19937 rng(7);
  int tested = 0, short_at_1_3 = 0;
  for (int i = 0; i < 5000; ++i)
  {
    const PassCase c = randomCase(rng);
    const VisibilityWindow w = lampVisibilityWindow(c.cam, c.lamp);
    const double v = lampSpeedLimit(c.cam, c.lamp, c.rate, c.frames);
    if (!w.visible)
    {
      EXPECT_EQ(v, 0.0) << "case " << i;
      continue;
    }
    ++tested;
    ASSERT_GT(v, 0.0) << "case " << i;
    const double s_start = w.s_begin - c.run_up, s_stop = w.s_end + 1.0;
    const std::vector<double> times =
        imageTimesFullyInView(c.cam, c.lamp, v, c.rate.frame_rate, c.t0, s_start, s_stop);
    ASSERT_GE(static_cast<int>(times.size()), c.frames)
        << "case " << i << " v " << v << " window " << w.s_begin << " .. " << w.s_end;
    EXPECT_EQ(countFramesFullyInView(c.cam, c.lamp, v, c.rate.frame_rate, c.t0, s_start, s_stop),
              static_cast<int>(times.size()));
    const double t_leave = (w.s_end - s_start) / v;
    EXPECT_LE(times[c.frames - 1] + c.rate.processing_delay, t_leave + 1e-9) << "case " << i;
    if (countFramesFullyInView(c.cam, c.lamp, 1.3 * v, c.rate.frame_rate, c.t0, s_start, s_stop) < c.frames)
      ++short_at_1_3;
  }
  EXPECT_GT(tested, 1500);
  EXPECT_GT(short_at_1_3, 0) << "1.3 x the limit never lost an image: the bound is loose";
  std::printf("speed limit: %d passes at the limit, %d of them short of N images at 1.3 x\n", tested,
              short_at_1_3);
}

// The limit scales as 1 / (N / r + d).
TEST(SpeedLimit, FormulaScalesWithFramesRateAndDelay)
{
  CameraView cam;
  LampPass lamp;
  const double w = lampVisibilityWindow(cam, lamp).length();
  ASSERT_GT(w, 0.0);
  ProcessingRate rate;
  rate.frame_rate = 5.0;
  rate.processing_delay = 0.2;
  EXPECT_NEAR(lampSpeedLimit(cam, lamp, rate, 2), w / (2.0 / 5.0 + 0.2), 1e-12);
  EXPECT_NEAR(lampSpeedLimit(cam, lamp, rate, 0), w / (1.0 / 5.0 + 0.2), 1e-12) << "frames < 1 count as 1";
}

// The default camera: 352 px across 300 px focal at 2.5 m sees 2.9 m of ceiling left-right and
// 288 px = 2.4 m along the pass; a 1.2 m x 0.3 m lamp along the pass has 2.4 - 1.2 m of window
// (minus the margins), one across it 2.4 - 0.3 m.
TEST(SpeedLimit, DefaultCameraWindowByHand)
{
  CameraView cam;
  cam.margin_px = 0.0;
  LampPass lamp;
  const double along = (cam.height - 1.0) * cam.distance / cam.fy;
  EXPECT_NEAR(lampVisibilityWindow(cam, lamp).length(), along - lamp.length, 1e-12);
  lamp.relative_yaw = 0.5 * kPi;
  EXPECT_NEAR(lampVisibilityWindow(cam, lamp).length(), along - lamp.width, 1e-12);
  // Centred pass: the window is centred on the lamp where the principal point is (cy = 143.5).
  const VisibilityWindow w = lampVisibilityWindow(cam, lamp);
  EXPECT_NEAR(w.s_begin + w.s_end, 0.0, 1e-12);
}

// A lamp that never fits the image (wider than the view, or passed too far aside): limit 0 and
// no image ever counts it.
TEST(SpeedLimit, NeverFullyVisibleGivesZero)
{
  CameraView cam;
  LampPass too_big;
  too_big.length = 3.0;  // longer than the 2.4 m of ceiling along the pass
  ProcessingRate rate;
  EXPECT_FALSE(lampVisibilityWindow(cam, too_big).visible);
  EXPECT_EQ(lampSpeedLimit(cam, too_big, rate, 1), 0.0);
  EXPECT_EQ(countFramesFullyInView(cam, too_big, 0.05, 30.0, 0.0, -5.0, 5.0), 0);
  LampPass aside;
  aside.lateral = 1.6;  // beyond the 1.45 m half view across
  EXPECT_FALSE(lampVisibilityWindow(cam, aside).visible);
  EXPECT_EQ(lampSpeedLimit(cam, aside, rate, 3), 0.0);
  EXPECT_EQ(countFramesFullyInView(cam, aside, 0.05, 30.0, 0.0, -5.0, 5.0), 0);
  EXPECT_EQ(VisibilityWindow().length(), 0.0);
}
