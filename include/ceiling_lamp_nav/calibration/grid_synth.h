#pragma once
//! @file grid_synth.h
//! @brief Synthetic images of the calibration grid seen through a known lens, for the tests and
//! the figures of doc/calibration.md (ROS-free).

#include "ceiling_lamp_nav/calibration/grid_calibration.h"
#include "ceiling_lamp_nav/vision/camera_model.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>

namespace ceiling_lamp_nav
{

//! @brief How the board sits and how the picture is spoiled.
struct GridImageOptions
{
  double board_yaw = 0.0;        //!< rotation of the board about the optical axis (rad)
  double board_x = 0.0;          //!< board centre off the optical axis, camera x (m)
  double board_y = 0.0;          //!< likewise, camera y (m)
  double line_width = 0.004;     //!< printed line width (m)
  double board_margin = 1.0;     //!< board extent beyond the outer lines, in spacings
  double blur_sigma = 0.7;       //!< Gaussian blur (px)
  double noise_sigma = 2.0;      //!< sensor noise (grey levels)
  double vignetting = 0.3;       //!< relative fall-off at the image corners
  double light_gradient = 0.15;  //!< relative brightness change across the image (uneven light)
  int hidden_nodes = 0;          //!< nodes covered by blobs (missing in the image)
  uint32_t seed = 1;
  int supersample = 4;           //!< samples per pixel side
};

//! @brief A lens as a raw-pixel -> normalized-point function, for lenses plumb_bob cannot express.
using LensFunction = std::function<Point2d(const Point2d& raw_px)>;

//! @brief The grid seen through `lens` (its plumb_bob model, K and size).
cv::Mat renderGridImage(const GridSpec& spec, const CameraModel& lens, const GridImageOptions& options);
//! @brief The same through an arbitrary lens (raw pixel -> normalized point), image of w x h.
cv::Mat renderGridImage(const GridSpec& spec, int width, int height, const LensFunction& raw_to_normalized,
                        const GridImageOptions& options);

}  // namespace ceiling_lamp_nav
