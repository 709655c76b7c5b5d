#include "ceiling_lamp_nav/vision/image_motion.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ceiling_lamp_nav
{

Eigen::Isometry3d cameraMotion(const Eigen::Isometry3d& odom_base_prev, const Eigen::Isometry3d& odom_base_cur,
                               const Eigen::Isometry3d& base_camera)
{
  const Eigen::Isometry3d prev = odom_base_prev * base_camera;
  const Eigen::Isometry3d cur = odom_base_cur * base_camera;
  return cur.inverse() * prev;
}

Eigen::Isometry2d imageMotion(const Eigen::Isometry3d& current_from_previous, double distance, double fx, double fy,
                              double cx, double cy)
{
  const auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(distance) || !positive(fx) || !positive(fy))
    throw std::invalid_argument("imageMotion: distance (" + std::to_string(distance) + " m) and focal lengths (" +
                                std::to_string(fx) + ", " + std::to_string(fy) +
                                " px) must be positive and finite");
  const Eigen::Matrix3d& r = current_from_previous.linear();
  // The rotation about the optical axis closest to the 2x2 block (exact for a vertical axis).
  const double phi = std::atan2(r(1, 0) - r(0, 1), r(0, 0) + r(1, 1));
  const Eigen::Rotation2Dd rot(phi);
  const Eigen::Vector2d c(cx, cy);
  const Eigen::Vector3d& t = current_from_previous.translation();
  const Eigen::Vector2d shift(fx * t.x() / distance, fy * t.y() / distance);
  Eigen::Isometry2d out = Eigen::Isometry2d::Identity();
  out.linear() = rot.toRotationMatrix();
  out.translation() = c - rot * c + shift;
  return out;
}

}  // namespace ceiling_lamp_nav
