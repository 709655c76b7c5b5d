#pragma once
//! @file error_map.h
//! @brief The paper's per-pixel positional error matrix E (section III-A, eq. 1-4), ROS-free.
//!
//! For a raw (distorted) pixel (u, v), E holds (delta_u, delta_v) = (u, v) - (u_ideal, v_ideal):
//! the raw position minus the position the same point has in the ideal pinhole image of
//! intrinsics (fx, fy, cx, cy) (paper eq. 1-2). Undistorting a raw point is therefore
//! ideal = raw - E(raw), E read bilinearly between pixel centres. The ideal intrinsics are the
//! pixel frame that lamps measured through E are published in (instead of camera_info's P).
//! One error map describes one image resolution; a camera with two resolutions has two.

#include "ceiling_lamp_nav/geometry/point2d.h"
#include "ceiling_lamp_nav/vision/camera_model.h"

#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief The grid the map was calibrated with (provenance, written to the file).
struct ErrorMapGrid
{
  int rows = 0;           //!< number of horizontal lines
  int cols = 0;           //!< number of vertical lines
  double spacing = 0.0;   //!< line spacing S (m)
  double distance = 0.0;  //!< camera to board Z (m)
  int nodes_used = 0;     //!< grid nodes that entered E
};

struct ErrorMap
{
  int width = 0;   //!< image width (px)
  int height = 0;  //!< image height (px)
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  //!< ideal pinhole intrinsics (px)
  std::vector<float> error_u;  //!< delta_u at each raw pixel centre, row-major, width*height (px)
  std::vector<float> error_v;  //!< delta_v likewise (px)
  ErrorMapGrid grid;

  //! @brief Empty when usable; otherwise every problem, "; "-separated.
  std::string validate() const;
  //! @brief E at a sub-pixel raw point (bilinear; clamped to the border pixels outside).
  Point2d errorAt(double u, double v) const;
  //! @brief raw - E(raw): the point in the ideal pixel frame (px).
  Point2d rawToIdeal(double u, double v) const;
  //! @brief The inverse of rawToIdeal: the raw point whose ideal position is (u, v) (px; Newton
  //! iterations on the bilinear E, finite-difference Jacobian). NaN when it does not converge.
  Point2d idealToRaw(double u, double v) const;
  //! @brief The distortion-free camera of the ideal intrinsics (K = P = ideal, no coefficients):
  //! the camera_info that lamps measured through this map are to be interpreted with.
  CameraModel idealCamera() const;
};

//! @brief Reads an error-map YAML file (written by saveErrorMap / calibrate_grid).
//! @throws std::runtime_error naming the file and every problem (missing key, size mismatch,
//! non-finite value).
ErrorMap loadErrorMap(const std::string& path);
//! @brief Writes `map` as YAML (doc/vision.md, "Grid error map", gives the format): E with 4
//! decimals, one image row per line. @throws std::runtime_error naming the file.
void saveErrorMap(const ErrorMap& map, const std::string& path);

//! @brief The exact E of a plumb_bob lens at every raw pixel centre, with the lens's K as the
//! ideal intrinsics: ideal = K * normalized(raw) (camera_info's P is ignored). For tests and for
//! comparing the grid calibration with a lens model. @throws std::invalid_argument when
//! `lens.validate()` fails or a raw pixel has no undistorted point (beyond a barrel lens's fold).
ErrorMap errorMapFromCamera(const CameraModel& lens);

}  // namespace ceiling_lamp_nav
