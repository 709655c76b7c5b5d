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

//! @brief How detectGrid follows the lines between the crossings (doc/calibration.md, "Finding the
//! nodes"); the crossings, the lattice and the node step (cubic per line, Newton intersection) are
//! the same for both back ends.
struct GridDetectionParams
{
  //! @brief "profile": centroid of the line's darkness across cross-section profiles (default);
  //! "visp_me": ViSP moving edges (vpMeSite) on the two edges of each line, the centre their mean.
  std::string line_backend = "profile";
  //! @brief visp_me only: refine each moving-edge site by a parabola through ViSP's mask responses
  //! at the site and one sample either side along the normal (vpMeSite alone is whole-sample).
  bool me_interpolate = true;
  std::string validate() const;  //!< empty when usable
};

struct GridCalibrationOptions
{
  int min_nodes = 12;  //!< fewer found nodes in an image: that image is refused
  //! @brief true: E = the plumb_bob fit's error field plus the paper's eq. 3-4 weighting of the
  //! nodes' residuals to it (smooth between nodes); false: eq. 3-4 of the node errors alone (the
  //! paper as written). Either way E at a node is that node's Delta (doc/calibration.md).
  bool model_baseline = true;
  //! @brief plumb_bob radial terms fitted: 2 (k1, k2; k3 = 0, camera_calibration's default) or 3.
  //! k3 is nearly degenerate with k2 over a webcam's field and loosens the principal point.
  int radial_coefficients = 2;
  bool visp = true;  //!< also fit ViSP's one-coefficient model (vpCalibration)
  GridDetectionParams detection;  //!< how calibrateGrid finds the nodes
};

//! @brief Where the board sits: rotation about the optical axis and offset of its centre (m).
struct BoardPose
{
  double yaw = 0.0;
  double x = 0.0;
  double y = 0.0;
};

//! @brief ViSP's perspective model with one radial coefficient each way (vpCameraParameters).
struct VispCameraFit
{
  double px = 0.0, py = 0.0, u0 = 0.0, v0 = 0.0;  //!< px
  double kud = 0.0;  //!< undistorted -> distorted coefficient
  double kdu = 0.0;  //!< distorted -> undistorted coefficient
  double rms = 0.0;  //!< reprojection RMS of the fit with distortion (px)
  std::string problem;  //!< empty when the fit ran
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
  std::vector<BoardPose> poses;  //!< board pose per image (same order as `detections`)
  VispCameraFit visp;            //!< ViSP's model of the same nodes (options.visp)
  std::string problem;           //!< empty on success
};

//! @brief Finds the grid's nodes in one grey image (CV_8UC1). Invalid `params`: `problem` says which.
GridDetection detectGrid(const cv::Mat& grey, const GridSpec& spec, const GridDetectionParams& params = {});

//! @brief Calibrates from one or more images of one resolution (detectGrid on each, then
//! calibrateDetections). `problem` names the image ("image N: ...") and what was wrong.
GridCalibration calibrateGrid(const std::vector<cv::Mat>& greys, const GridSpec& spec,
                              const GridCalibrationOptions& options = {});
//! @brief The same from nodes already found (e.g. accumulated frame by frame by the calibration
//! nodelet); every detection must be of one image size.
GridCalibration calibrateDetections(const std::vector<GridDetection>& detections, const GridSpec& spec,
                                    const GridCalibrationOptions& options = {});

//! @brief The board pose whose ideal pinhole image (intrinsics f, f, cx, cy; grid at spec.distance)
//! is nearest, in least squares, to `points` (px, one per entry of `nodes` that is found; the
//! nodes' `measured` is ignored): the 2-D Procrustes fit with the scale fixed by S, Z and f.
BoardPose fitBoardPose(const std::vector<GridNode>& nodes, const std::vector<Point2d>& points,
                       const GridSpec& spec, double f, double cx, double cy);
//! @brief The ideal pinhole pixel of grid node (row, col) for `pose`.
Point2d idealNode(const GridSpec& spec, const BoardPose& pose, double f, double cx, double cy, int row, int col);

//! @brief ViSP's one-coefficient model fitted to the nodes of `calibration` (vpCalibration's
//! virtual visual servoing with distortion, started from the joint fit's f, principal point and
//! board poses). Fronto-parallel views fix only f/Z, so f stays the grid's.
VispCameraFit fitVispCamera(const GridCalibration& calibration, const GridSpec& spec);

//! @brief Writes `camera` as camera_calibration YAML (readable by loadCameraYaml). @throws std::runtime_error.
void savePlumbBobYaml(const CameraModel& camera, const std::string& camera_name, const std::string& path);
//! @brief Writes ViSP's camera XML (vpXmlParserCamera), models with and without distortion; the
//! file is written anew.
//! @throws std::runtime_error.
void saveVispCameraXml(const VispCameraFit& fit, int width, int height, const std::string& camera_name,
                       const std::string& path);

//! @brief A colour picture of `grey` with the detected nodes and their error vectors (scaled by
//! `arrow_scale`), for a person to check the calibration by looking at it.
cv::Mat drawCalibration(const cv::Mat& grey, const GridDetection& detection, double arrow_scale = 10.0);

}  // namespace ceiling_lamp_nav
