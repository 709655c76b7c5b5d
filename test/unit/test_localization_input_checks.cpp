// localization/input_checks.h: what the localization nodelet refuses at its inputs (lamps with a
// non-finite field or too many entries, non-finite odometry), time going backwards, and odometry
// jumps removed before the filter. No ROS.
#include "ceiling_lamp_nav/localization/input_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace ceiling_lamp_nav;

namespace
{
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

LampDetection goodLamp()
{
  LampDetection d;
  d.u = 80.0;
  d.v = 60.0;
  d.theta = 0.3;
  d.length = 40.0;
  d.width = 10.0;
  d.reliability = 0.9;
  d.sigma_u = d.sigma_v = 0.5;
  d.sigma_theta = 0.01;
  return d;
}
}  // namespace

TEST(LampChecks, GoodLampsPass)
{
  EXPECT_EQ(checkLampDetections({}, 4), "");
  EXPECT_EQ(checkLampDetections({ goodLamp(), goodLamp() }, 4), "");
}

TEST(LampChecks, EveryNonFiniteFieldIsNamedWithTheLampIndex)
{
  const std::pair<const char*, double LampDetection::*> fields[] = {
    { "u", &LampDetection::u },         { "v", &LampDetection::v },
    { "theta", &LampDetection::theta }, { "cog_u", &LampDetection::cog_u },
    { "length", &LampDetection::length }, { "width", &LampDetection::width },
    { "reliability", &LampDetection::reliability }, { "sigma_theta", &LampDetection::sigma_theta },
  };
  for (const auto& f : fields)
    for (double bad : { kNan, kInf, -kInf })
    {
      std::vector<LampDetection> lamps{ goodLamp(), goodLamp(), goodLamp() };
      lamps[2].*(f.second) = bad;
      const std::string why = checkLampDetections(lamps, 10);
      EXPECT_NE(why.find("lamp 2"), std::string::npos) << why;
      EXPECT_NE(why.find(std::string("non-finite ") + f.first), std::string::npos) << why;
    }
}

TEST(LampChecks, MoreThanMaxLampsIsRefusedWithTheCount)
{
  const std::vector<LampDetection> lamps(5, goodLamp());
  EXPECT_EQ(checkLampDetections(lamps, 5), "");
  const std::string why = checkLampDetections(lamps, 4);
  EXPECT_NE(why.find("5 lamps"), std::string::npos) << why;
  EXPECT_NE(why.find("max_lamps 4"), std::string::npos) << why;
  EXPECT_EQ(checkLampCount(64, 64), "");
  EXPECT_EQ(checkLampCount(1000000, 64), "1000000 lamps, more than max_lamps 64");
}

TEST(OdometryChecks, NonFiniteOrZeroQuaternionIsRefused)
{
  EXPECT_EQ(checkOdometrySample(1.0, 0.5, -0.2, 0.0, 0.0, 0.0, 1.0), "");
  EXPECT_NE(checkOdometrySample(kNan, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0).find("stamp"), std::string::npos);
  EXPECT_NE(checkOdometrySample(1.0, kNan, 0.0, 0.0, 0.0, 0.0, 1.0).find("position"), std::string::npos);
  EXPECT_NE(checkOdometrySample(1.0, 0.0, kInf, 0.0, 0.0, 0.0, 1.0).find("position"), std::string::npos);
  EXPECT_NE(checkOdometrySample(1.0, 0.0, 0.0, 0.0, 0.0, kNan, 1.0).find("orientation"), std::string::npos);
  EXPECT_NE(checkOdometrySample(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0).find("zero norm"), std::string::npos);
}

TEST(TimeJump, SmallReorderingIsNotAJumpALoopedBagIs)
{
  TimeJumpDetector d(1.0);
  EXPECT_FALSE(d.observe(100.0));
  EXPECT_FALSE(d.observe(105.0));
  EXPECT_FALSE(d.observe(104.5));  // 0.5 s back: reordering
  EXPECT_EQ(*d.newest(), 105.0);
  EXPECT_TRUE(d.observe(100.0));  // the bag again
  EXPECT_EQ(d.jumps(), 1u);
  EXPECT_EQ(*d.newest(), 100.0);  // the new epoch starts there
  EXPECT_FALSE(d.observe(100.1));
  EXPECT_FALSE(d.observe(kNan));  // not a time: ignored
  d.reset();
  EXPECT_FALSE(d.observe(0.0));
  EXPECT_EQ(d.jumps(), 1u);
}

TEST(OdometryJump, MotionPassesUnchanged)
{
  OdometryJumpFilter f(5.0, 10.0, 0.2);
  bool jumped = true;
  for (int i = 0; i <= 50; ++i)
  {
    const Pose2d raw{ 0.02 * i, 0.0, 0.01 * i };
    const Pose2d out = f.apply(0.02 * i, raw, &jumped);
    EXPECT_FALSE(jumped);
    EXPECT_NEAR(out.x, raw.x, 1e-12);
    EXPECT_NEAR(out.yaw, raw.yaw, 1e-12);
  }
  // A stall of 3 s then the robot 1 m further: slow enough to be motion.
  f.apply(4.0, Pose2d{ 2.0, 0.0, 0.5 }, &jumped);
  EXPECT_FALSE(jumped);
  EXPECT_EQ(f.jumps(), 0u);
}

TEST(OdometryJump, AJumpIsRemovedAndTheOffsetKept)
{
  OdometryJumpFilter f(5.0, 10.0, 0.2);
  bool jumped = false;
  f.apply(0.00, Pose2d{ 1.0, 0.0, 0.0 }, &jumped);
  f.apply(0.02, Pose2d{ 1.02, 0.0, 0.0 }, &jumped);
  // The driver re-initialised its odometry: raw back at the origin, turned.
  Pose2d out = f.apply(0.04, Pose2d{ 0.0, 0.0, 1.0 }, &jumped);
  EXPECT_TRUE(jumped);
  EXPECT_EQ(f.jumps(), 1u);
  EXPECT_NE(f.lastJump().find(" m, "), std::string::npos) << f.lastJump();
  EXPECT_NEAR(out.x, 1.02, 1e-9);
  EXPECT_NEAR(out.y, 0.0, 1e-9);
  EXPECT_NEAR(out.yaw, 0.0, 1e-9);
  // Then 0.02 m forward in the raw frame (heading 1 rad) is 0.02 m forward in the output (heading 0).
  out = f.apply(0.06, Pose2d{ 0.02 * std::cos(1.0), 0.02 * std::sin(1.0), 1.0 }, &jumped);
  EXPECT_FALSE(jumped);
  EXPECT_NEAR(out.x, 1.04, 1e-9);
  EXPECT_NEAR(out.y, 0.0, 1e-9);
  // An older sample leaves the state alone.
  f.apply(0.05, Pose2d{ 50.0, 0.0, 0.0 }, &jumped);
  EXPECT_FALSE(jumped);
  out = f.apply(0.08, Pose2d{ 0.04 * std::cos(1.0), 0.04 * std::sin(1.0), 1.0 }, &jumped);
  EXPECT_FALSE(jumped);
  EXPECT_NEAR(out.x, 1.06, 1e-9);
  f.reset();
  out = f.apply(0.0, Pose2d{ 3.0, 0.0, 0.0 }, &jumped);
  EXPECT_FALSE(jumped);
  EXPECT_NEAR(out.x, 3.0, 1e-12);
}
