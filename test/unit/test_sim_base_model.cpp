// Base model: acceleration limits, first-order lag, arc integration, encoders (quantisation,
// radius mismatch as seen by the real wheel odometry, slip), and the scripted path follower.

#include "ceiling_lamp_nav/control/wheel_odometry.h"
#include "ceiling_lamp_nav/sim/base_model.h"
#include "ceiling_lamp_nav/sim/path_follower.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace ceiling_lamp_nav;

namespace
{
BaseModelParams ideal()
{
  BaseModelParams p;
  p.time_constant = 0.0;
  p.max_linear_accel = 100.0;
  p.max_angular_accel = 100.0;
  return p;
}
}  // namespace

TEST(SimBaseModel, AccelerationLimitBoundsTheSpeedRamp)
{
  BaseModelParams p = ideal();
  p.max_linear_accel = 0.5;
  BaseModel b(p);
  std::mt19937 rng(1);
  double prev = 0.0;
  for (int i = 0; i < 100; ++i)  // 1 s
  {
    b.step(0.01, 1.0, 0.0, rng);
    EXPECT_LE(b.linearVelocity() - prev, 0.5 * 0.01 + 1e-12);
    prev = b.linearVelocity();
  }
  EXPECT_NEAR(b.linearVelocity(), 0.5, 1e-9);
  for (int i = 0; i < 200; ++i)
    b.step(0.01, 1.0, 0.0, rng);
  EXPECT_NEAR(b.linearVelocity(), 1.0, 1e-9);
  // Distance of a trapezoidal ramp: 1 m during the 2 s ramp, then 1 m/s.
  EXPECT_NEAR(b.pose().x, 1.0 + 1.0, 1e-3);
}

TEST(SimBaseModel, FirstOrderLag)
{
  BaseModelParams p = ideal();
  p.time_constant = 0.2;
  BaseModel b(p);
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i)  // one time constant in 1 ms steps
    b.step(0.001, 1.0, 0.5, rng);
  EXPECT_NEAR(b.linearVelocity(), 1.0 - std::exp(-1.0), 1e-6);
  EXPECT_NEAR(b.angularVelocity(), 0.5 * (1.0 - std::exp(-1.0)), 1e-6);
}

TEST(SimBaseModel, CommandsAreClampedAndNonFiniteStops)
{
  BaseModelParams p = ideal();
  p.max_linear_speed = 0.8;
  BaseModel b(p);
  std::mt19937 rng(1);
  b.step(0.1, 5.0, 0.0, rng);
  EXPECT_NEAR(b.linearVelocity(), 0.8, 1e-12);
  b.step(0.1, std::nan(""), 0.0, rng);
  EXPECT_NEAR(b.linearVelocity(), 0.0, 1e-12);
}

TEST(SimBaseModel, ArcIntegrationFollowsTheCircle)
{
  BaseModel b(ideal());
  std::mt19937 rng(1);
  const double v = 0.5, w = 0.5;  // radius 1 m
  b.step(1e-9, v, w, rng);
  for (int i = 0; i < 628; ++i)  // about half a circle in coarse steps
    b.step(0.01, v, w, rng);
  const double th = b.pose().yaw;
  // On a circle of radius 1 centred at (0, 1): x = sin(th), y = 1 - cos(th)
  EXPECT_NEAR(b.pose().x, std::sin(th), 1e-3);
  EXPECT_NEAR(b.pose().y, 1.0 - std::cos(th), 1e-3);
}

TEST(SimBaseModel, EncodersAreQuantisedToTicks)
{
  BaseModelParams p = ideal();
  p.ticks_per_rev = 100;
  BaseModel b(p);
  std::mt19937 rng(1);
  const double tick = 2.0 * M_PI / 100;
  for (int i = 0; i < 137; ++i)
  {
    b.step(0.01, 0.3, 0.2, rng);
    for (double enc : { b.encoderLeft(), b.encoderRight() })
      EXPECT_NEAR(enc / tick, std::round(enc / tick), 1e-6);
    EXPECT_LE(b.encoderLeft(), b.wheelAngleLeft() + 1e-9);
    EXPECT_GT(b.encoderLeft(), b.wheelAngleLeft() - tick);
    EXPECT_LE(b.encoderRight(), b.wheelAngleRight() + 1e-9);
    EXPECT_GT(b.encoderRight(), b.wheelAngleRight() - tick);
  }
}

TEST(SimBaseModel, TurningInPlaceTurnsTheWheelsOppositely)
{
  BaseModel b(ideal());
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i)
    b.step(0.01, 0.0, 1.0, rng);
  EXPECT_NEAR(b.pose().x, 0.0, 1e-12);
  EXPECT_NEAR(b.pose().yaw, 1.0, 1e-2);
  EXPECT_NEAR(b.wheelAngleLeft(), -b.wheelAngleRight(), 1e-9);
  EXPECT_NEAR(b.wheelAngleRight(), b.pose().yaw * 0.2 / 0.05, 1e-6);  // yaw * B/2 / r
}

TEST(SimBaseModel, RadiusMismatchMakesTheNominalOdometryDrift)
{
  BaseModelParams p = ideal();
  p.addYawDrift(1.0 * M_PI / 180.0);  // 1 deg per metre, counter-clockwise
  BaseModel b(p);
  WheelOdometryParams op;
  op.wheel_radius_left = op.wheel_radius_right = p.wheel_radius;
  op.wheel_base = p.wheel_base;
  op.max_wheel_speed = 100.0;
  WheelOdometry odom(op);
  std::mt19937 rng(1);
  double t = 0.0;
  odom.update(t, b.encoderLeft(), b.encoderRight());
  for (int i = 0; i < 2000; ++i)  // 10 m straight at 0.5 m/s
  {
    b.step(0.01, 0.5, 0.0, rng);
    t += 0.01;
    odom.update(t, b.encoderLeft(), b.encoderRight());
  }
  EXPECT_NEAR(b.pose().x, 10.0, 0.01);
  EXPECT_NEAR(b.pose().yaw, 0.0, 1e-12);  // the true robot drives straight
  EXPECT_NEAR(odom.pose().yaw * 180.0 / M_PI, 10.0, 0.2);  // dead reckoning turned ~1 deg/m
}

TEST(SimBaseModel, SlipIsRandomButSeededAndDoesNotMoveTheTruth)
{
  BaseModelParams p = ideal();
  p.slip_sigma = 0.01;
  BaseModel a(p), b(p), c(ideal());
  std::mt19937 ra(7), rb(7), rc(7);
  for (int i = 0; i < 500; ++i)
  {
    a.step(0.01, 0.5, 0.1, ra);
    b.step(0.01, 0.5, 0.1, rb);
    c.step(0.01, 0.5, 0.1, rc);
  }
  EXPECT_EQ(a.wheelAngleLeft(), b.wheelAngleLeft());
  EXPECT_NE(a.wheelAngleLeft(), c.wheelAngleLeft());
  EXPECT_NEAR(a.pose().x, c.pose().x, 1e-12);
  // ~2.5 m of travel with 0.01 m/sqrt(m): slip of a few mm, far below a metre.
  EXPECT_LT(std::abs(a.wheelAngleLeft() - c.wheelAngleLeft()) * 0.05, 0.1);
}

TEST(SimBaseModel, ValidateNamesTheBadField)
{
  BaseModelParams p;
  p.wheel_base = -1.0;
  EXPECT_NE(p.validate().find("wheel_base"), std::string::npos);
  EXPECT_TRUE(BaseModelParams().validate().empty());
}

// --- path follower -----------------------------------------------------------------------------

namespace
{
PathSegment waypoint(double x, double y, double speed)
{
  PathSegment s;
  s.kind = PathSegment::Kind::Waypoint;
  s.x = x;
  s.y = y;
  s.speed = speed;
  return s;
}
}  // namespace

TEST(SimPathFollower, ReachesWaypointsTurnsAndPauses)
{
  std::vector<PathSegment> path;
  path.push_back(waypoint(4.0, 0.0, 0.6));
  path.push_back(waypoint(6.0, 0.0, 0.6));  // pass-through (straight on)
  PathSegment turn;
  turn.kind = PathSegment::Kind::Turn;
  turn.yaw = M_PI / 2;
  turn.rate = 0.5;
  path.push_back(turn);
  path.push_back(waypoint(6.0, 3.0, 0.4));
  PathSegment pause;
  pause.kind = PathSegment::Kind::Pause;
  pause.duration = 1.5;
  path.push_back(pause);
  PathSegment rel;
  rel.kind = PathSegment::Kind::Turn;
  rel.relative = true;
  rel.yaw = -M_PI;
  rel.rate = 0.8;
  path.push_back(rel);
  path.push_back(waypoint(6.0, 1.0, 0.3));

  BaseModelParams bp;  // default lag and accelerations
  BaseModel base(bp);
  PathFollower f(path);
  std::mt19937 rng(1);
  const double dt = 0.005;
  double t = 0.0;
  double min_d[3] = { 1e9, 1e9, 1e9 };
  double max_lateral = 0.0;
  double pause_start = -1.0, pause_end = -1.0;
  while (!f.done() && t < 120.0)
  {
    const BaseCommand c = f.update(t, base.pose());
    if (f.currentSegment() == 4 && pause_start < 0)
      pause_start = t;
    if (f.currentSegment() == 5 && pause_end < 0)
      pause_end = t;
    base.step(dt, c.v, c.w, rng);
    t += dt;
    const Pose2d& p = base.pose();
    min_d[0] = std::min(min_d[0], std::hypot(p.x - 4.0, p.y));
    min_d[1] = std::min(min_d[1], std::hypot(p.x - 6.0, p.y));
    min_d[2] = std::min(min_d[2], std::hypot(p.x - 6.0, p.y - 3.0));
    if (f.currentSegment() <= 1)
      max_lateral = std::max(max_lateral, std::abs(p.y));
  }
  ASSERT_TRUE(f.done()) << "path not finished after " << t << " s";
  EXPECT_LT(min_d[0], 0.05);
  EXPECT_LT(min_d[1], 0.05);
  EXPECT_LT(min_d[2], 0.05);
  EXPECT_LT(max_lateral, 0.02);
  EXPECT_NEAR(base.pose().x, 6.0, 0.05);
  EXPECT_NEAR(base.pose().y, 1.0, 0.05);
  EXPECT_NEAR(wrapAngle(base.pose().yaw + M_PI / 2), 0.0, 0.05);
  EXPECT_NEAR(pause_end - pause_start, 1.5, 0.02);
}

TEST(SimPathFollower, TurnsInPlaceWhenTheWaypointIsBehind)
{
  std::vector<PathSegment> path{ waypoint(-2.0, 0.0, 0.5) };
  PathFollower f(path);
  const BaseCommand c = f.update(0.0, Pose2d{ 0.0, 0.0, 0.0 });
  EXPECT_EQ(c.v, 0.0);
  EXPECT_NE(c.w, 0.0);
}

TEST(SimPathFollower, EmptyPathIsDoneAndStill)
{
  PathFollower f({});
  EXPECT_TRUE(f.done());
  const BaseCommand c = f.update(0.0, Pose2d{});
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.w, 0.0);
}
