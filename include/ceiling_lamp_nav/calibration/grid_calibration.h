#pragma once
//! @file grid_calibration.h
//! @brief The paper's grid calibration (section III-A), ROS-free: sub-pixel nodes of a grid of
//! straight dark lines, the ideal pinhole image they should form, the per-pixel error matrix E
//! (eq. 3-4) and a plumb_bob fit of the same nodes for comparison.
//! Used by the calibrate_grid tool and the calibration nodelet (calibrate.launch).

#include "ceiling_lamp_nav/geometry/point2d.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/error_map.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief The physical grid: `rows` horizontal and `cols` vertical lines, `spacing` apart,
//! fronto-parallel at `distance` from the camera (paper: 8 x 12 lines).
struct GridSpec
{
  int rows = 8;
  int cols = 12;
  double spacing = 0.0;   //!< S (m)
  double distance = 0.0;  //!< Z (m)
  std::string validate() const;  //!< empty when usable
};

//! @brief One intersection of horizontal line `row` and vertical line `col`.
struct GridNode
{
  int row = 0;
  int col = 0;
  bool found = false;   //!< measured in the image (missing or hidden nodes are not)
  Point2d measured;     //!< sub-pixel position in the raw image (px)
  Point2d ideal;        //!< where the ideal pinhole image puts it (px)
  Point2d error() const { return {measured.x - ideal.x, measured.y - ideal.y}; }  //!< Delta_ij
};

//! @brief The nodes of one image.
struct GridDetection
{
  int width = 0;
  int height = 0;
  std::vector<GridNode> nodes;  //!< rows * cols entries, row-major; `found` tells which were seen
  std::string problem;          //!< empty on success; else why the grid was not found
  int foundCount() const;
};

struct GridCalibrationOptions
{
  int min_nodes = 12;  //!< fewer found nodes in an image: that image is refused
};

//! @brief Residuals of one model over a set of nodes (px).
struct ModelResiduals
{
  int nodes = 0;
  double rms = 0.0;
  double max = 0.0;
};

struct GridCalibration
{
  ErrorMap error_map;            //!< E with the ideal intrinsics, for the images' resolution
  CameraModel plumb_bob;         //!< plumb_bob fit of the same nodes (K, D; P = ideal intrinsics)
  std::vector<GridDetection> detections;  //!< per input image
  ModelResiduals error_map_residuals;  //!< nodes corrected through E vs ideal (leave-one-out where stated)
  ModelResiduals plumb_bob_residuals;  //!< nodes undistorted by plumb_bob vs ideal
  std::string problem;           //!< empty on success
};

//! @brief Finds the grid's nodes in one grey image (CV_8UC1).
GridDetection detectGrid(const cv::Mat& grey, const GridSpec& spec);

//! @brief Calibrates from one or more images of one resolution.
GridCalibration calibrateGrid(const std::vector<cv::Mat>& greys, const GridSpec& spec,
                              const GridCalibrationOptions& options = {});

//! @brief A colour picture of `grey` with the detected nodes and their error vectors (scaled by
//! `arrow_scale`), for a person to check the calibration by looking at it.
cv::Mat drawCalibration(const cv::Mat& grey, const GridDetection& detection, double arrow_scale = 10.0);

}  // namespace ceiling_lamp_nav
