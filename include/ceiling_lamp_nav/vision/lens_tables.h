#pragma once
//! @file lens_tables.h
//! @brief Per-raw-pixel lookup tables of the raw -> rectified mapping, built once per camera.
//!
//! The detector never rectifies a frame: it labels the raw frame and maps only the pixels of
//! lamp components through these tables. For each raw pixel (x, y) they hold its rectified
//! position (P frame, px), the area Jacobian |det d(rect)/d(raw)| (rectified px^2 per raw px^2)
//! so that region moments can be taken in the rectified frame, and flags for the valid domain.

#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/error_map.h"

#include <visp3/core/vpCameraParameters.h>

#include <cstdint>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Flags of one raw pixel (bit set).
enum LensPixelFlag : uint8_t
{
  kLensValid = 1,          //!< the lens model maps this raw pixel to a unique rectified point
  kLensInRectified = 2,    //!< that point lies inside the rectified image [-0.5, w-0.5] x [-0.5, h-0.5]
  kLensNearEdge = 4,       //!< within the border margin of the raw image or next to an invalid pixel
};

//! @brief Sums of the area Jacobian J and its first and second moments at the rectified
//! position (u, v) over raw pixels: J, J u, J v, J u^2, J u v, J v^2 (px^2, px^3, px^4).
struct JacobianMoments
{
  double j = 0, ju = 0, jv = 0, juu = 0, juv = 0, jvv = 0;
};

//! @brief Raw -> rectified tables of one camera (row-major, width * height entries).
struct LensTables
{
  int width = 0;   //!< (px)
  int height = 0;  //!< (px)
  std::vector<float> rect_u;  //!< rectified u of each raw pixel centre (px)
  std::vector<float> rect_v;  //!< rectified v of each raw pixel centre (px)
  std::vector<float> jacobian;  //!< area Jacobian of raw -> rectified (px^2 / px^2)
  std::vector<float> jac_u_x, jac_u_y, jac_v_x, jac_v_y;  //!< the 2x2 Jacobian itself (px / px)
  std::vector<uint8_t> flags;  //!< LensPixelFlag bits
  std::vector<float> jac_rect_u, jac_rect_v;  //!< jacobian * rect_u, jacobian * rect_v (px^3)
  //! Per row, prefix sums of JacobianMoments: entry y * (width + 1) + x sums raw pixels 0 .. x-1
  //! of row y. The moments of a lamp's fully covered interior then cost two look-ups per row
  //! instead of a pass over its pixels (48 bytes per pixel: 15 MB at 640x480).
  std::vector<JacobianMoments> row_prefix;

  //! @brief Builds the tables for `camera`; `border_margin` (px) sets kLensNearEdge.
  void build(const CameraModel& camera, double border_margin);
  //! @brief Builds the tables from the grid error map E (paper eq. 1-2): rect = raw - E(raw)
  //! in the pixel frame of the map's ideal intrinsics; Jacobians by central differences of E
  //! (one-sided at the border); valid where raw -> ideal keeps its orientation (det > 0).
  //! The detector then costs per frame exactly what it costs with a plumb_bob camera.
  void build(const ErrorMap& map, double border_margin);

  //! @brief JacobianMoments of raw pixels a .. b (inclusive, a <= b) of row y.
  JacobianMoments spanMoments(int y, int a, int b) const
  {
    const JacobianMoments& lo = row_prefix[static_cast<size_t>(y) * (width + 1) + a];
    const JacobianMoments& hi = row_prefix[static_cast<size_t>(y) * (width + 1) + b + 1];
    return { hi.j - lo.j, hi.ju - lo.ju, hi.jv - lo.jv, hi.juu - lo.juu, hi.juv - lo.juv, hi.jvv - lo.jvv };
  }

  size_t index(int x, int y) const { return static_cast<size_t>(y) * static_cast<size_t>(width) + x; }

  //! @brief Rectified position of a sub-pixel raw point (bilinear in the tables, px). Points
  //! outside the table are clamped to its border cell and extrapolated with the Jacobian.
  Point2d rawToRectified(double x, double y) const;
};

//! @brief The rectified frame (camera_info's P) as a distortion-free ViSP camera, for
//! pixel <-> metre conversions of lamp measurements (vpPixelMeterConversion / vpMeterPixelConversion).
//! ViSP's own distortion model has one radial coefficient, so the raw frame stays with LensTables.
vpCameraParameters rectifiedCameraParameters(const CameraModel& camera);

//! @brief Rectified pixel (px) -> normalized image plane point x = X/Z, y = Y/Z through ViSP.
Point2d rectifiedPixelToMeter(const vpCameraParameters& rectified, const Point2d& pixel);

}  // namespace ceiling_lamp_nav
