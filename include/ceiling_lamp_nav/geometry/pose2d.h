#pragma once
//! @file pose2d.h
//! @brief Planar poses (m, m, rad) and their composition: the robot in the map, base_link in odom,
//! odometry increments.

namespace ceiling_lamp_nav
{

//! @brief Planar pose: position (m) and heading (rad, counter-clockwise from +x).
struct Pose2d
{
  double x = 0.0, y = 0.0, yaw = 0.0;
};

//! @brief Composition a ⊕ b of planar poses (b expressed in a's frame); yaw wrapped to (-pi, pi].
Pose2d composePose(const Pose2d& a, const Pose2d& b);
//! @brief Inverse of a planar pose.
Pose2d invertPose(const Pose2d& a);
//! @brief a⁻¹ ⊕ b: b expressed in a's frame.
Pose2d relativePose(const Pose2d& a, const Pose2d& b);

}  // namespace ceiling_lamp_nav
