// imageMotion: the odometric prediction of the tracker, against projecting ceiling points
// before and after a known robot motion.
#include "ceiling_lamp_nav/vision/image_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace ceiling_lamp_nav;

namespace
{

const double kFx = 312.0, kFy = 312.0, kCx = 175.5, kCy = 143.5;

Eigen::Isometry3d planarPose(double x, double y, double yaw)
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, 0.0);
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

//! A camera looking up, off the robot's centre, its image rotated on the mount: optical z =
//! base z, optical x = -base y, optical y = base x (a right-handed frame), plus a small yaw.
Eigen::Isometry3d mount(double extra_yaw)
{
  Eigen::Matrix3d r;
  r << 0, 1, 0, -1, 0, 0, 0, 0, 1;  // columns: optical x, y, z in base coordinates
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(extra_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r;
  t.translation() = Eigen::Vector3d(0.12, -0.04, 0.35);
  return t;
}

Eigen::Vector2d project(const Eigen::Isometry3d& odom_camera, const Eigen::Vector3d& point_odom)
{
  const Eigen::Vector3d p = odom_camera.inverse() * point_odom;
  return { kFx * p.x() / p.z() + kCx, kFy * p.y() / p.z() + kCy };
}

//! Worst distance (px) between the predicted and the true image positions of ceiling points.
double worstError(const Eigen::Isometry3d& prev, const Eigen::Isometry3d& cur, const Eigen::Isometry3d& base_cam,
                  double ceiling)
{
  const double distance = ceiling - base_cam.translation().z();
  const Eigen::Isometry2d m = imageMotion(cameraMotion(prev, cur, base_cam), distance, kFx, kFy, kCx, kCy);
  double worst = 0.0;
  for (double x = -1.5; x <= 1.5; x += 0.25)
    for (double y = -1.5; y <= 1.5; y += 0.25)
    {
      const Eigen::Vector3d p = (prev * base_cam) * Eigen::Vector3d(x, y, distance);
      const Eigen::Vector2d before = project(prev * base_cam, p), after = project(cur * base_cam, p);
      worst = std::max(worst, (m * before - after).norm());
    }
  return worst;
}

}  // namespace

TEST(ImageMotion, PlanarMotionIsExactForAVerticalCamera)
{
  const Eigen::Isometry3d cam = mount(0.3);
  EXPECT_LT(worstError(planarPose(1.0, 2.0, 0.4), planarPose(1.07, 2.03, 0.47), cam, 2.85), 1e-9);
  EXPECT_LT(worstError(planarPose(0.0, 0.0, 0.0), planarPose(-0.2, 0.1, -0.3), cam, 3.4), 1e-9);
}

TEST(ImageMotion, PureTranslationShiftsByFocalTimesTranslationOverDistance)
{
  // Camera at the robot centre, optical x = base x (optical y = base y, z up).
  const Eigen::Isometry3d cam = Eigen::Translation3d(0.0, 0.0, 0.5) * Eigen::Isometry3d::Identity();
  const Eigen::Isometry2d m =
      imageMotion(cameraMotion(planarPose(0, 0, 0), planarPose(0.1, 0.0, 0), cam), 2.0, kFx, kFy, kCx, kCy);
  // The robot moves +x by 0.1 m: the ceiling moves -x in the camera by 0.1 m = -312 * 0.1 / 2 px.
  EXPECT_NEAR(m.translation().x(), -kFx * 0.1 / 2.0, 1e-9);
  EXPECT_NEAR(m.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(Eigen::Rotation2Dd(m.linear()).angle(), 0.0, 1e-12);
}

TEST(ImageMotion, PureRotationTurnsAboutThePrincipalPoint)
{
  const Eigen::Isometry3d cam = Eigen::Translation3d(0.0, 0.0, 0.5) * Eigen::Isometry3d::Identity();
  const Eigen::Isometry2d m =
      imageMotion(cameraMotion(planarPose(0, 0, 0), planarPose(0, 0, 0.2), cam), 2.0, kFx, kFy, kCx, kCy);
  const Eigen::Vector2d c(kCx, kCy);
  EXPECT_LT((m * c - c).norm(), 1e-9);
  // The robot turns +0.2 rad: the scene turns -0.2 rad in the image.
  EXPECT_NEAR(Eigen::Rotation2Dd(m.linear()).angle(), -0.2, 1e-12);
}

TEST(ImageMotion, SmallTiltStaysWithinAFractionOfAPixel)
{
  // A mount tilted by 1 degree: the rigid model is approximate; 7 cm and 4 degrees per frame
  // (0.55 px here, against a 30 px gate).
  Eigen::Isometry3d cam = mount(0.0);
  cam.linear() = Eigen::AngleAxisd(M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix() * cam.linear();
  EXPECT_LT(worstError(planarPose(0, 0, 0), planarPose(0.07, 0.0, 0.07), cam, 2.85), 1.0);
}

TEST(ImageMotion, RejectsBadDistanceAndFocalLength)
{
  const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
  EXPECT_THROW(imageMotion(id, 0.0, kFx, kFy, kCx, kCy), std::invalid_argument);
  EXPECT_THROW(imageMotion(id, std::nan(""), kFx, kFy, kCx, kCy), std::invalid_argument);
  EXPECT_THROW(imageMotion(id, 2.0, -1.0, kFy, kCx, kCy), std::invalid_argument);
}
