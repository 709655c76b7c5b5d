#pragma once
//! @file camera_model.h
//! @brief Pinhole camera with the ROS `plumb_bob` lens model (k1, k2, p1, p2, k3), ROS-free.
//!
//! Three pixel frames appear in this package:
//!  - raw: the pixels of the image as the camera delivers it (distorted), intrinsics K;
//!  - normalized: undistorted metric image plane, x = X/Z, y = Y/Z in the camera optical frame;
//!  - rectified: the pixel frame of camera_info's projection matrix P (what lamps are published in).
//! Pixel centres are at integer coordinates, origin at the top-left pixel (as image_proc).

#include "ceiling_lamp_nav/geometry/point2d.h"

#include <array>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Intrinsics of one image resolution, as carried by sensor_msgs/CameraInfo.
struct CameraModel
{
  int width = 0;   //!< image width (px)
  int height = 0;  //!< image height (px)
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;      //!< K (px)
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;  //!< plumb_bob coefficients
  double pfx = 0.0, pfy = 0.0, pcx = 0.0, pcy = 0.0;  //!< P's left 3x3 (px); rectified frame

  //! @brief Empty when usable; otherwise what is wrong (degenerate focal length, size, NaN).
  std::string validate() const;

  //! @brief True when every coefficient is zero (no undistortion needed).
  bool isDistortionFree() const;

  //! @brief Normalized undistorted point -> raw (distorted) pixel.
  Point2d normalizedToRaw(const Point2d& n) const;
  //! @brief Raw pixel -> normalized undistorted point (iterative inverse of normalizedToRaw).
  Point2d rawToNormalized(const Point2d& raw) const;
  //! @brief Rectified pixel (P frame) <-> normalized point.
  Point2d rectifiedToNormalized(const Point2d& r) const;
  Point2d normalizedToRectified(const Point2d& n) const;
  //! @brief Raw pixel <-> rectified pixel.
  Point2d rawToRectified(const Point2d& raw) const { return normalizedToRectified(rawToNormalized(raw)); }
  Point2d rectifiedToRaw(const Point2d& r) const { return normalizedToRaw(rectifiedToNormalized(r)); }

  //! @brief Same model for an image scaled by `s` (e.g. 0.5 for 352x288 -> 176x144).
  CameraModel scaled(double s) const;

  bool operator==(const CameraModel& o) const;
  bool operator!=(const CameraModel& o) const { return !(*this == o); }
};

//! @brief Reads a camera_calibration YAML file (image_width, image_height, camera_matrix,
//! distortion_model, distortion_coefficients, projection_matrix). Throws std::runtime_error
//! naming the file and the key on any problem.
CameraModel loadCameraYaml(const std::string& path);

}  // namespace ceiling_lamp_nav
