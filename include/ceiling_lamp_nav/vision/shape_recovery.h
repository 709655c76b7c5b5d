#pragma once
//! @file shape_recovery.h
//! @brief Least-squares fit of a rectangle to sub-pixel edge points (rectified px): the paper's
//! recovery of partial lamps from their known shape (section III-B), also used on full lamps to
//! estimate the measurement's uncertainty.

#include "ceiling_lamp_nav/geometry/angles.h"

#include <cstddef>
#include <cstdint>

namespace ceiling_lamp_nav
{

//! @brief One sub-pixel point on a lamp's outline, rectified frame (px).
struct EdgePoint
{
  double u = 0.0, v = 0.0;
  //! How the point was found: 0 = crossing along a raw row (reliable on steep sides),
  //! 1 = along a raw column (reliable on flat sides).
  uint8_t kind = 0;
};

//! @brief A rectangle in the rectified frame.
struct RectangleEstimate
{
  double u = 0.0, v = 0.0;  //!< centre (px)
  double theta = 0.0;       //!< long axis from +u toward +v (rad)
  double length = 0.0, width = 0.0;  //!< sides (px)
  double rms = 0.0;         //!< RMS point-to-side distance of the inliers (px)
  int inliers = 0;          //!< points used in the last iteration
  double cov[3][3] = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } };  //!< covariance of (u, v, theta) (px^2, px rad, rad^2)
  bool ok = false;          //!< converged with enough points on at least two sides
};

//! @brief Gauss-Newton fit of a rectangle to `points`, starting from `init` (its size is kept
//! fixed when `fix_size`). Each point is assigned to the nearest side at every iteration;
//! points whose kind is ill-conditioned for that side's direction are skipped, and outliers
//! beyond `outlier_px` from their side are dropped after the first iterations.
RectangleEstimate fitRectangle(const EdgePoint* points, size_t count, const RectangleEstimate& init, bool fix_size,
                               double outlier_px = 1.5, int iterations = 12);

//! @brief Fit of a rectangle of `init`'s proportions up to an inset: its centre, axis and one
//! distance (px) by which every side lies inside `init`'s sides (a diffuser's soft edge or blur
//! moves the outline in by the same distance all round; negative: out). The inset is free within
//! +-max_inset (beyond it: not ok); when the visible sides leave it undetermined (they fix fewer
//! than three sides' positions), the centre's covariance says so (very large). The result's
//! length and width are the inset sides (the inset is (init.width - width) / 2).
RectangleEstimate fitInsetRectangle(const EdgePoint* points, size_t count, const RectangleEstimate& init,
                                    double max_inset, double outlier_px = 1.5, int iterations = 12);

}  // namespace ceiling_lamp_nav
