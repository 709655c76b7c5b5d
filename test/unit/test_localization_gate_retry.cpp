// The gate retry (every usable lamp of an image failed the gate: associate once more with the
// predicted covariance inflated) is evidence of an odometry slip only when a whole lamp fails.
// A lamp completed from a small piece at the image border can be far off with a small sigma
// (random_world seed 21: a recovered lamp 15 px off at sigma 0.3 px, its centre beyond the
// image): it failed the gate alone, the retry's 36-fold covariance let it in, and the pose jumped
// by 24 mm and 2.7 deg.

#include "localization_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace ceiling_lamp_nav;
using namespace ceiling_lamp_nav::test;

namespace
{
struct Outcome
{
  uint64_t retries = 0;
  bool corrected = false;
  double moved = 0.0;  // (m) of the estimate from the true pose
};

//! A robot standing near the L corridor's first lamp sees it once, `offset_px` off along u (5 px:
//! about 40 mm, outside the gate of the 3 mm prior, inside the retry's).
Outcome seeOnce(bool partial, double offset_px)
{
  const MapQueries q(makeLCorridor());
  LocalizerParams p = honestParams();
  p.gate_retry_inflation = 36.0;
  LampLocalizer loc(q, p);
  const Pose2d truth{ 0.9, 0.0, 0.0 };
  const double s = 0.003;
  loc.initialize(0.0, truth, Eigen::Vector3d(s * s, s * s, 0.002 * 0.002).asDiagonal());
  loc.addOdometry(0.0, Pose2d{ 0.0, 0.0, 0.0 });
  loc.addOdometry(0.2, Pose2d{ 0.0, 0.0, 0.0 });
  const CameraGeometry cam = makeCamera();
  std::mt19937 rng(3);
  const MapLamp& l = q.map().lamps.front();
  std::optional<LampDetection> d = observe(cam, truth, CeilingThing{ l.x, l.y, l.z, l.yaw, l.length, l.width, l.id }, 0.0, rng);
  EXPECT_TRUE(d.has_value());
  Outcome o;
  if (!d)
    return o;
  d->u += offset_px;
  d->sigma_u = d->sigma_v = 0.3;
  d->partial = d->recovered = partial;
  d->reliability = 0.9;
  LampImage image;
  image.stamp = 0.1;
  image.camera = cam;
  image.lamps = { *d };
  LocalizationResult r;
  EXPECT_TRUE(loc.processImage(image, &r, true));
  o.retries = loc.stats().gate_retries;
  o.corrected = r.corrected;
  o.moved = std::hypot(r.pose.x - truth.x, r.pose.y - truth.y);
  return o;
}
}  // namespace

TEST(GateRetry, AWholeLampFailingTheGateIsRetried)
{
  const Outcome o = seeOnce(false, 5.0);
  EXPECT_EQ(o.retries, 1u);
  EXPECT_TRUE(o.corrected);
}

TEST(GateRetry, ARecoveredLampFailingTheGateAloneIsNot)
{
  const Outcome o = seeOnce(true, 5.0);
  EXPECT_EQ(o.retries, 0u);
  EXPECT_FALSE(o.corrected);
  EXPECT_LT(o.moved, 1e-6);
}

TEST(GateRetry, ARecoveredLampInsideTheGateIsUsed)
{
  const Outcome o = seeOnce(true, 0.3);
  EXPECT_EQ(o.retries, 0u);
  EXPECT_TRUE(o.corrected);
}
