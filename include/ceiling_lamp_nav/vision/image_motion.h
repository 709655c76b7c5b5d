#pragma once
//! @file image_motion.h
//! @brief The rigid motion of the rectified image that a planar robot motion causes under a
//! horizontal lamp plane (the odometric prediction of LampTracker::setPrediction), ROS-free.
//!
//! Frames: odom (fixed), base (the robot, on the floor), the camera optical frame (z along the
//! optical axis, up toward the ceiling; x, y along the image's u, v). A_k = odom_T_base(t_k) *
//! base_T_camera is the camera pose at frame k. A ceiling point with coordinates X_p in the
//! previous camera frame has X_c = M * X_p in the current one, M = A_cur^-1 * A_prev
//! (cameraMotion()).
//!
//! Derivation. With the optical axis vertical and the motion planar, M = [Rz(phi) | (tx, ty, 0)]
//! and every lamp point keeps its depth Z (the camera-to-lamp-plane distance):
//!   X_c = cos(phi) X - sin(phi) Y + tx,  Y_c = sin(phi) X + cos(phi) Y + ty,  Z_c = Z.
//! A rectified pixel is u = fx X / Z + cx, v = fy Y / Z + cy, so with p = (u, v), c = (cx, cy):
//!   p_c - c = Rz(phi) (p_p - c) + (fx tx / Z, fy ty / Z)        (exact when fx == fy)
//! i.e. the image moves by the rotation phi about the principal point followed by the
//! translation f t / Z px:  p_c = R p_p + (c - R c + f t / Z). For a slightly tilted mount, phi
//! is taken as the rotation about the optical axis closest to M's rotation (the 2x2 block's
//! angle) and t as M's translation across the axis; a change of distance (M's z translation,
//! zero for a planar robot) would scale the image and is ignored. With fx != fy the rotation is
//! not exactly rigid in pixels; the tracker's gate absorbs the difference (under 1 % here).

#include <Eigen/Geometry>

namespace ceiling_lamp_nav
{

//! @brief M = A_cur^-1 * A_prev: maps a point's coordinates in the previous camera frame to
//! the current one. `odom_base_prev`, `odom_base_cur`: the robot's pose at the two image
//! stamps; `base_camera`: the camera optical frame in the robot frame (the mount).
Eigen::Isometry3d cameraMotion(const Eigen::Isometry3d& odom_base_prev, const Eigen::Isometry3d& odom_base_cur,
                               const Eigen::Isometry3d& base_camera);

//! @brief The motion of the rectified image (prev -> current, px) for camera motion
//! `current_from_previous` (cameraMotion()) under a lamp plane at `distance` (m, along the
//! optical axis) in the pixel frame fx, fy, cx, cy (px). See the file comment.
//! @throws std::invalid_argument when distance or a focal length is not positive and finite.
Eigen::Isometry2d imageMotion(const Eigen::Isometry3d& current_from_previous, double distance, double fx, double fy,
                              double cx, double cy);

}  // namespace ceiling_lamp_nav
