// Lamp geometry (pixel -> base_link), the odometry buffer and the chi-square quantiles.
#include "ceiling_lamp_nav/localization/chi_square.h"
#include "localization_test_support.h"

#include <gtest/gtest.h>

using namespace ceiling_lamp_nav;
using namespace ceiling_lamp_nav::test;

TEST(LampGeometry, WrapsAnglesAndAxes)
{
  EXPECT_NEAR(wrapAngle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAxisAngle(M_PI * 0.75), -M_PI / 4, 1e-12);
  EXPECT_NEAR(wrapAxisAngle(-M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrapAxisAngle(M_PI + 0.1), 0.1, 1e-12);
}

TEST(LampGeometry, BackProjectionInvertsProjectionWithTiltedCamera)
{
  for (double tilt : { 0.0, 0.03, -0.05 })
  {
    const CameraGeometry cam = makeCamera(352, 288, 312.0, tilt);
    const Eigen::Vector3d p(0.7, -0.4, 2.9);
    const auto px = projectToImage(cam, p);
    ASSERT_TRUE(px);
    const auto back = backProjectToPlane(cam, px->x, px->y, 2.9);
    ASSERT_TRUE(back);
    EXPECT_NEAR((*back - p).norm(), 0.0, 1e-9) << "tilt " << tilt;
  }
}

TEST(LampGeometry, OpticalFrameConventionForwardIsImageTop)
{
  // A lamp ahead of the robot appears above the image centre, one to its left on the right.
  const CameraGeometry cam = makeCamera(352, 288, 312.0, 0.0, 0.0, 0.4);
  const auto ahead = projectToImage(cam, Eigen::Vector3d(1.0, 0.0, 2.9));
  const auto left = projectToImage(cam, Eigen::Vector3d(0.0, 1.0, 2.9));
  ASSERT_TRUE(ahead && left);
  EXPECT_LT(ahead->y, cam.intrinsics.pcy);
  EXPECT_GT(left->x, cam.intrinsics.pcx);
}

TEST(LampGeometry, RayAwayFromThePlaneIsRefused)
{
  CameraGeometry cam = makeCamera();
  // Camera looking down: the ceiling is behind it.
  cam.base_T_camera.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                               cam.base_T_camera.linear();
  EXPECT_FALSE(backProjectToPlane(cam, 100, 100, 2.9));
  LampDetection d;
  d.u = 100;
  d.v = 100;
  std::string err;
  EXPECT_FALSE(measureLamp(d, cam, 2.9, LampNoiseParams{}, &err));
  EXPECT_NE(err.find("does not reach the lamp plane"), std::string::npos) << err;
  d.u = std::nan("");
  EXPECT_FALSE(measureLamp(d, makeCamera(), 2.9, LampNoiseParams{}, &err));
  EXPECT_NE(err.find("not finite"), std::string::npos) << err;
}

TEST(LampGeometry, MeasuredLampMatchesTruthAndAxis)
{
  std::mt19937 rng(1);
  for (double tilt : { 0.0, 0.04 })
  {
    const CameraGeometry cam = makeCamera(352, 288, 312.0, tilt);
    const Pose2d robot{ 2.0, 1.0, 0.3 };
    const CeilingThing lamp{ 2.5, 1.2, 2.9, 1.2, 1.2, 0.3, "A" };
    auto d = observe(cam, robot, lamp, 0.0, rng);
    ASSERT_TRUE(d);
    const auto z = measureLamp(*d, cam, 2.9, LampNoiseParams{});
    ASSERT_TRUE(z);
    const double c = std::cos(robot.yaw), s = std::sin(robot.yaw);
    const Eigen::Vector2d truth(c * 0.5 + s * 0.2, -s * 0.5 + c * 0.2);
    EXPECT_NEAR((z->position - truth).norm(), 0.0, 1e-6);
    EXPECT_NEAR(wrapAxisAngle(z->axis - (lamp.yaw - robot.yaw)), 0.0, 1e-6);
    // pixel footprint: about range / focal
    EXPECT_NEAR(z->metres_per_pixel, z->range / 312.0, 1e-9);
    // covariance: positive definite, position sigma of the order of sigma_px * m/px
    Eigen::LLT<Eigen::Matrix3d> llt(z->covariance);
    EXPECT_EQ(llt.info(), Eigen::Success);
    const double sxy = std::sqrt(z->covariance(0, 0));
    EXPECT_GT(sxy, 0.5 * 0.5 * z->metres_per_pixel);
    EXPECT_LT(sxy, 10.0 * z->metres_per_pixel);
  }
}

TEST(LampGeometry, CovarianceWeighsPartialRecoveredAndUnreliableLampsLess)
{
  const CameraGeometry cam = makeCamera();
  LampDetection d;
  d.u = 200;
  d.v = 120;
  d.theta = 0.2;
  d.reliability = 1.0;
  const LampNoiseParams noise;
  const double full = measureLamp(d, cam, 2.9, noise)->covariance.trace();
  d.partial = true;
  d.recovered = true;
  const double rec = measureLamp(d, cam, 2.9, noise)->covariance.trace();
  d.recovered = false;
  const double part = measureLamp(d, cam, 2.9, noise)->covariance.trace();
  d.partial = false;
  d.reliability = 0.25;
  const double unrel = measureLamp(d, cam, 2.9, noise)->covariance.trace();
  EXPECT_GT(rec, 2.0 * full);
  EXPECT_GT(part, rec);
  EXPECT_GT(unrel, 3.0 * full);
  // Detector sigmas are honoured: a larger sigma_u gives a larger covariance.
  d.reliability = 1.0;
  d.sigma_u = d.sigma_v = 2.0;
  EXPECT_GT(measureLamp(d, cam, 2.9, noise)->covariance.trace(), 4.0 * full);
}

TEST(LampGeometry, FartherLampsAreLessPrecise)
{
  const CameraGeometry cam = makeCamera();
  LampDetection d;
  d.u = cam.intrinsics.pcx;
  d.v = cam.intrinsics.pcy;
  const double near = measureLamp(d, cam, 2.5, LampNoiseParams{})->covariance(0, 0);
  const double far = measureLamp(d, cam, 4.5, LampNoiseParams{})->covariance(0, 0);
  EXPECT_GT(far, 2.0 * near);
}

TEST(OdometryBuffer, InterpolatesAndRefusesOlderStamps)
{
  OdometryBuffer b(1.0);
  EXPECT_FALSE(b.at(0.0));
  EXPECT_TRUE(b.add(0.0, { 0, 0, 0 }));
  EXPECT_TRUE(b.add(0.1, { 1, 2, 3.0 }));
  EXPECT_TRUE(b.add(0.2, { 2, 2, -3.0 }));  // yaw crosses pi
  EXPECT_FALSE(b.add(0.15, { 9, 9, 9 }));
  auto p = b.at(0.05);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 0.5, 1e-12);
  EXPECT_NEAR(p->y, 1.0, 1e-12);
  auto q = b.at(0.15);
  ASSERT_TRUE(q);
  EXPECT_NEAR(std::abs(q->yaw), M_PI, 1e-9);  // shorter arc through pi, not through 0
  EXPECT_FALSE(b.at(0.25));
  EXPECT_TRUE(b.at(0.25, 0.1));
  EXPECT_FALSE(b.at(0.35, 0.1));
  const auto steps = b.stepsBetween(0.05, 0.18);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_DOUBLE_EQ(steps[0].t, 0.1);
  EXPECT_DOUBLE_EQ(steps[1].t, 0.18);
  // history trimming
  for (int i = 3; i < 30; ++i)
    b.add(0.1 * i, { 0, 0, 0 });
  EXPECT_GE(b.oldest(), 2.9 - 1.0 - 1e-9);
}

TEST(OdometryBuffer, ExtrapolatesAtConstantVelocityThenHolds)
{
  OdometryBuffer b;
  b.add(0.0, { 0.0, 0.0, 0.0 });
  b.add(0.1, { 0.1, 0.0, 0.0 });  // 1 m/s along x
  const auto p = b.at(0.12, 0.05);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 0.12, 1e-12);
  EXPECT_TRUE(b.stepsBetween(0.0, 1.0, 0.05).empty());
  const auto held = b.stepsBetween(0.0, 1.0, 0.05, true);
  ASSERT_FALSE(held.empty());
  EXPECT_NEAR(held.back().pose.x, 0.15, 1e-12);
}

TEST(PoseAlgebra, ComposeInverseBetween)
{
  const Pose2d a{ 1, 2, 0.5 }, b{ -0.3, 0.7, -1.0 };
  const Pose2d c = composePose(a, b);
  const Pose2d r = relativePose(a, c);
  EXPECT_NEAR(r.x, b.x, 1e-12);
  EXPECT_NEAR(r.y, b.y, 1e-12);
  EXPECT_NEAR(r.yaw, b.yaw, 1e-12);
  const Pose2d id = composePose(a, invertPose(a));
  EXPECT_NEAR(std::hypot(id.x, id.y) + std::abs(id.yaw), 0.0, 1e-12);
}

TEST(ChiSquare, QuantilesMatchTables)
{
  EXPECT_NEAR(chiSquareQuantile(0.99, 3), 11.345, 0.1);
  EXPECT_NEAR(chiSquareQuantile(0.99, 2), 9.210, 0.15);
  EXPECT_NEAR(chiSquareQuantile(0.95, 3), 7.815, 0.05);
  EXPECT_NEAR(chiSquareQuantile(0.025, 300), 253.9, 1.0);
  EXPECT_NEAR(chiSquareQuantile(0.975, 300), 349.9, 1.0);
}
