// Wheel odometry kinematics, encoder faults and covariance growth on synthetic encoder readings.
#include "ceiling_lamp_nav/control/wheel_odometry.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace ceiling_lamp_nav;

namespace
{
WheelOdometryParams testParams()
{
  WheelOdometryParams p;
  p.wheel_radius_left = 0.05;
  p.wheel_radius_right = 0.05;
  p.wheel_base = 0.40;
  p.max_wheel_speed = 50.0;
  return p;
}

// Drives with constant wheel speeds (rad/s) for `duration` s at `rate` Hz, from t0 and the
// given starting angles; returns the final angles through the references.
void drive(WheelOdometry& odo, double& t, double& left, double& right, double wl, double wr, double duration,
           double rate = 50.0)
{
  const int steps = static_cast<int>(std::lround(duration * rate));
  for (int i = 0; i < steps; ++i)
  {
    t += 1.0 / rate;
    left += wl / rate;
    right += wr / rate;
    const OdometryUpdate r = odo.update(t, left, right);
    ASSERT_EQ(r, OdometryUpdate::Integrated) << "step " << i << " gave " << toString(r);
  }
}
}  // namespace

TEST(WheelOdometry, FirstReadingInitializesWithoutMotion)
{
  WheelOdometry odo(testParams());
  EXPECT_FALSE(odo.initialized());
  EXPECT_TRUE(odo.isStale(0.0));
  EXPECT_EQ(odo.update(1.0, 123.0, -45.0), OdometryUpdate::Initialized);
  EXPECT_TRUE(odo.initialized());
  EXPECT_DOUBLE_EQ(odo.pose().x, 0.0);
  EXPECT_DOUBLE_EQ(odo.pose().y, 0.0);
  EXPECT_DOUBLE_EQ(odo.pose().yaw, 0.0);
}

TEST(WheelOdometry, StraightLine)
{
  WheelOdometry odo(testParams());
  double t = 0.0, l = 0.0, r = 0.0;
  odo.update(t, l, r);
  drive(odo, t, l, r, 10.0, 10.0, 2.0);  // 10 rad/s * 0.05 m = 0.5 m/s for 2 s = 1 m
  EXPECT_NEAR(odo.pose().x, 1.0, 1e-9);
  EXPECT_NEAR(odo.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(odo.pose().yaw, 0.0, 1e-12);
  EXPECT_NEAR(odo.linearVelocity(), 0.5, 1e-9);
  EXPECT_NEAR(odo.angularVelocity(), 0.0, 1e-12);
  EXPECT_NEAR(odo.distance(), 1.0, 1e-9);
}

TEST(WheelOdometry, TurnInPlace)
{
  WheelOdometry odo(testParams());
  double t = 0.0, l = 0.0, r = 0.0;
  odo.update(t, l, r);
  // Quarter turn: wheel arc = wheel_base/2 * pi/2 = 0.1*pi m, i.e. 2*pi rad of wheel angle.
  drive(odo, t, l, r, -2.0 * M_PI, 2.0 * M_PI, 1.0);
  EXPECT_NEAR(odo.pose().x, 0.0, 1e-12);
  EXPECT_NEAR(odo.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(odo.pose().yaw, M_PI / 2.0, 1e-9);
  EXPECT_NEAR(odo.angularVelocity(), M_PI / 2.0, 1e-9);
  EXPECT_NEAR(odo.linearVelocity(), 0.0, 1e-12);
}

TEST(WheelOdometry, ArcMatchesClosedForm)
{
  // Constant wheel speeds drive a circle: radius R = b/2 * (vr + vl) / (vr - vl).
  WheelOdometryParams p = testParams();
  WheelOdometry odo(p);
  const double wl = 6.0, wr = 10.0, duration = 3.0;
  double t = 0.0, l = 0.0, r = 0.0;
  odo.update(t, l, r);
  drive(odo, t, l, r, wl, wr, duration, 7.0);  // coarse rate: the exact arc must not care
  const double v = 0.5 * p.wheel_radius_left * (wl + wr);
  const double w = p.wheel_radius_left * (wr - wl) / p.wheel_base;
  const double yaw = w * duration;
  EXPECT_NEAR(odo.pose().x, v / w * std::sin(yaw), 1e-9);
  EXPECT_NEAR(odo.pose().y, v / w * (1.0 - std::cos(yaw)), 1e-9);
  EXPECT_NEAR(odo.pose().yaw, yaw, 1e-9);
}

TEST(WheelOdometry, FullCircleWrapsYaw)
{
  WheelOdometry odo(testParams());
  double t = 0.0, l = 0.0, r = 0.0;
  odo.update(t, l, r);
  drive(odo, t, l, r, -2.0 * M_PI, 2.0 * M_PI, 4.5);  // 4.5 quarter turns
  EXPECT_NEAR(odo.pose().yaw, M_PI / 4.0, 1e-9);      // 2.25 pi normalized into (-pi, pi]
  EXPECT_NEAR(odo.rotation(), 4.5 * M_PI / 2.0, 1e-9);
}

TEST(WheelOdometry, EncoderWrapAround)
{
  WheelOdometryParams p = testParams();
  p.encoder_wrap = 2.0 * M_PI;  // an absolute encoder reading in [0, 2pi)
  WheelOdometry odo(p);
  WheelOdometry reference(testParams());  // same motion, unwrapped readings
  double t = 0.0, l = 0.0, r = 0.0;
  odo.update(t, 0.0, 0.0);
  reference.update(t, 0.0, 0.0);
  for (int i = 0; i < 200; ++i)
  {
    t += 0.02;
    l += 8.0 * 0.02;
    r -= 3.0 * 0.02;  // backwards wheel wraps the other way
    ASSERT_EQ(odo.update(t, std::fmod(l, 2.0 * M_PI), std::fmod(r + 100.0 * M_PI, 2.0 * M_PI)),
              OdometryUpdate::Integrated)
        << "step " << i;
    reference.update(t, l, r);
  }
  EXPECT_GT(l, 4.0 * M_PI);  // the readings really wrapped several times
  EXPECT_NEAR(odo.pose().x, reference.pose().x, 1e-9);
  EXPECT_NEAR(odo.pose().y, reference.pose().y, 1e-9);
  EXPECT_NEAR(odo.pose().yaw, reference.pose().yaw, 1e-9);
}

TEST(WheelOdometry, JumpIsRejectedCountedAndBecomesReference)
{
  WheelOdometry odo(testParams());  // max 50 rad/s
  double t = 0.0, l = 0.0, r = 0.0;
  odo.update(t, l, r);
  drive(odo, t, l, r, 10.0, 10.0, 1.0);
  const Pose2d before = odo.pose();
  // The encoder counter resets to zero: a step of -10 rad in 20 ms (500 rad/s).
  t += 0.02;
  EXPECT_EQ(odo.update(t, 0.0, 0.0), OdometryUpdate::Jump);
  EXPECT_EQ(odo.jumps(), 1);
  EXPECT_FALSE(odo.lastJump().empty());
  EXPECT_NE(odo.lastJump().find("max_wheel_speed"), std::string::npos) << odo.lastJump();
  EXPECT_DOUBLE_EQ(odo.pose().x, before.x);
  // Motion continues from the new reference.
  l = r = 0.0;
  drive(odo, t, l, r, 10.0, 10.0, 1.0);
  EXPECT_NEAR(odo.pose().x, 1.0, 1e-9);  // 0.5 m before + 0.5 m after, the jump step lost
  EXPECT_EQ(odo.jumps(), 1);
}

TEST(WheelOdometry, OutOfOrderDuplicateAndInvalidIgnored)
{
  WheelOdometry odo(testParams());
  EXPECT_EQ(odo.update(1.0, 0.0, 0.0), OdometryUpdate::Initialized);
  EXPECT_EQ(odo.update(1.1, 1.0, 1.0), OdometryUpdate::Integrated);
  const double x = odo.pose().x;
  EXPECT_EQ(odo.update(1.1, 2.0, 2.0), OdometryUpdate::OutOfOrder);   // duplicate stamp
  EXPECT_EQ(odo.update(1.05, 0.5, 0.5), OdometryUpdate::OutOfOrder);  // older stamp
  EXPECT_EQ(odo.update(1.2, NAN, 1.0), OdometryUpdate::Invalid);
  EXPECT_EQ(odo.update(INFINITY, 1.0, 1.0), OdometryUpdate::Invalid);
  EXPECT_DOUBLE_EQ(odo.pose().x, x);
  EXPECT_EQ(odo.outOfOrder(), 2);
  EXPECT_EQ(odo.invalid(), 2);
  EXPECT_DOUBLE_EQ(odo.lastStamp(), 1.1);
  EXPECT_EQ(odo.update(1.2, 2.0, 2.0), OdometryUpdate::Integrated);
  EXPECT_NEAR(odo.pose().x, 0.1, 1e-12);  // 2 rad * 0.05 m, nothing from the ignored readings
}

TEST(WheelOdometry, StaleDetection)
{
  WheelOdometryParams p = testParams();
  p.stale_timeout = 0.5;
  WheelOdometry odo(p);
  odo.update(10.0, 0.0, 0.0);
  EXPECT_FALSE(odo.isStale(10.4));
  EXPECT_TRUE(odo.isStale(10.6));
  odo.update(10.5, 0.1, 0.1);
  EXPECT_FALSE(odo.isStale(10.6));
}

TEST(WheelOdometry, CovarianceGrowsMonotonicallyWithDistanceAndRotation)
{
  WheelOdometry odo(testParams());
  double t = 0.0, l = 0.0, r = 0.0;
  odo.update(t, l, r);
  EXPECT_TRUE(odo.covariance().isZero());
  Eigen::Matrix3d prev = odo.covariance();
  for (int seg = 0; seg < 3; ++seg)
  {
    for (int i = 0; i < 50; ++i)
    {
      t += 0.02;
      l += (seg == 1 ? -4.0 : 10.0) * 0.02;  // straight, turn in place, straight
      r += (seg == 1 ? 4.0 : 10.0) * 0.02;
      ASSERT_EQ(odo.update(t, l, r), OdometryUpdate::Integrated);
      const Eigen::Matrix3d cov = odo.covariance();
      // No variance ever shrinks (the shear of the Jacobian moves correlation around, so the
      // full matrix need not grow in Loewner order, but each axis does), and the total grows.
      for (int k = 0; k < 3; ++k)
        ASSERT_GE(cov(k, k), prev(k, k)) << "segment " << seg << " step " << i << " axis " << k;
      ASSERT_GT(cov.trace(), prev.trace());
      ASSERT_GE(cov.determinant(), prev.determinant());
      prev = cov;
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(odo.covariance());
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  EXPECT_TRUE(odo.covariance().isApprox(odo.covariance().transpose()));
}

TEST(WheelOdometry, CovarianceIndependentOfEncoderRate)
{
  double t = 0.0, l = 0.0, r = 0.0;
  WheelOdometry slow(testParams()), fast(testParams());
  slow.update(0.0, 0.0, 0.0);
  fast.update(0.0, 0.0, 0.0);
  drive(slow, t, l, r, 10.0, 10.0, 2.0, 10.0);
  t = l = r = 0.0;
  drive(fast, t, l, r, 10.0, 10.0, 2.0, 200.0);
  EXPECT_NEAR(slow.covariance()(0, 0), fast.covariance()(0, 0), 1e-12);
  EXPECT_NEAR(slow.covariance()(2, 2), fast.covariance()(2, 2), 1e-12);
  // The yaw uncertainty makes the cross-track variance grow faster than the along-track one.
  EXPECT_GT(fast.covariance()(1, 1), fast.covariance()(0, 0));
  // x,y: k_d^2 * 1 m; yaw: k_rpm^2 * 1 m
  const WheelOdometryParams p = testParams();
  EXPECT_NEAR(fast.covariance()(0, 0), p.k_distance * p.k_distance * 1.0, 1e-12);
  EXPECT_NEAR(fast.covariance()(2, 2), p.k_rot_per_m * p.k_rot_per_m * 1.0, 1e-12);
}

TEST(WheelOdometry, RadiusMismatchGivesExpectedHeadingDrift)
{
  // The odometry believes both radii are 0.05 m, the real right wheel is 0.5% larger: driving
  // straight in reality, the encoders turn the right wheel slower, so the odometry sees a
  // turn to the right of dyaw = (r_true_r/r_model - 1) ... computed from the wheel arcs below.
  const WheelOdometryParams model = testParams();
  const double r_true_right = model.wheel_radius_right * 1.005;
  const double distance = 10.0;
  WheelOdometry odo(model);
  odo.update(0.0, 0.0, 0.0);
  const int steps = 1000;
  for (int i = 1; i <= steps; ++i)
  {
    const double s = distance * i / steps;  // true straight path
    ASSERT_EQ(odo.update(0.01 * i, s / model.wheel_radius_left, s / r_true_right), OdometryUpdate::Integrated);
  }
  const double sr_believed = distance / r_true_right * model.wheel_radius_right;
  const double expected_yaw = (sr_believed - distance) / model.wheel_base;
  EXPECT_NEAR(odo.pose().yaw, expected_yaw, 1e-9);
  EXPECT_NEAR(expected_yaw * 180.0 / M_PI / distance, -0.71, 0.01);  // about -0.7 deg per metre
  EXPECT_LT(odo.pose().y, 0.0);  // drifts to the right
}

TEST(WheelOdometry, ResetKeepsEncoderReference)
{
  WheelOdometry odo(testParams());
  double t = 0.0, l = 0.0, r = 0.0;
  odo.update(t, l, r);
  drive(odo, t, l, r, 10.0, 10.0, 1.0);
  odo.reset({1.0, 2.0, 3.0 * M_PI});
  EXPECT_TRUE(odo.covariance().isZero());
  EXPECT_NEAR(odo.pose().yaw, M_PI, 1e-12);
  drive(odo, t, l, r, 10.0, 10.0, 0.2);  // 0.1 m along yaw = pi
  EXPECT_NEAR(odo.pose().x, 0.9, 1e-9);
  EXPECT_NEAR(odo.pose().y, 2.0, 1e-9);
}

TEST(WheelOdometry, InvalidParametersAreNamed)
{
  WheelOdometryParams p = testParams();
  p.wheel_base = -0.4;
  p.wheel_radius_left = NAN;
  EXPECT_NE(validateWheelOdometryParams(p).find("wheel_base"), std::string::npos);
  EXPECT_NE(validateWheelOdometryParams(p).find("wheel_radius_left"), std::string::npos);
  EXPECT_TRUE(validateWheelOdometryParams(testParams()).empty());
  EXPECT_THROW(WheelOdometry{p}, std::invalid_argument);
}
