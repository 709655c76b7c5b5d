#include "ceiling_lamp_nav/geometry/pose2d.h"

#include "ceiling_lamp_nav/geometry/angles.h"

#include <cmath>

namespace ceiling_lamp_nav
{

Pose2d composePose(const Pose2d& a, const Pose2d& b)
{
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return Pose2d{ a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrapAngle(a.yaw + b.yaw) };
}

Pose2d invertPose(const Pose2d& a)
{
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return Pose2d{ -c * a.x - s * a.y, s * a.x - c * a.y, wrapAngle(-a.yaw) };
}

Pose2d relativePose(const Pose2d& a, const Pose2d& b)
{
  return composePose(invertPose(a), b);
}

}  // namespace ceiling_lamp_nav
