#pragma once
//! @file lamp_geometry.h
//! @brief From a lamp seen in the rectified image to the lamp centre and axis in base_link, and
//! back (ROS-free). Units: metres, radians; pixels of the rectified (P) frame.
//!
//! The camera is any pose `base_T_camera` of the REP-103 optical frame (z along the viewing
//! direction) in base_link, as tf gives it: it may be tilted and offset. base_link is taken to lie
//! in the floor plane of the map (z = 0), so a lamp at map height `z` is the plane z in base_link.

#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/lamp_detection.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace ceiling_lamp_nav
{

//! @brief Intrinsics (only P's pfx, pfy, pcx, pcy and the image size are used: measurements are
//! rectified) and extrinsics of the camera for one image.
struct CameraGeometry
{
  CameraModel intrinsics;
  Eigen::Isometry3d base_T_camera = Eigen::Isometry3d::Identity();  //!< optical frame in base_link
};

//! @brief Noise terms added to the pixel noise when turning a lamp into a base_link measurement.
struct LampNoiseParams
{
  double default_pixel_sigma = 0.5;   //!< (px) used when the detector gives no sigma_u/sigma_v
  double default_theta_sigma = 0.01;  //!< (rad) used when the detector gives no sigma_theta
  double min_pixel_sigma = 0.2;       //!< (px) floor on the detector's sigma (quantisation, blur)
  double min_theta_sigma = 0.003;     //!< (rad) floor on the detector's sigma_theta
  double height_sigma = 0.01;         //!< (m) uncertainty of the lamp plane height above the camera
  double tilt_sigma = 0.001;          //!< (rad) uncertainty of the camera's mounting angles
  double lamp_position_sigma = 0.002; //!< (m) uncertainty of a map lamp's centre
  double lamp_yaw_sigma = 0.002;      //!< (rad) uncertainty of a map lamp's yaw
  double recovered_sigma_scale = 2.0; //!< sigma multiplier for a partial lamp completed by shape
  double partial_sigma_scale = 4.0;   //!< sigma multiplier for a partial lamp not recovered
  double min_reliability = 0.1;       //!< reliability floor for the 1/reliability variance scaling
  //! The part of the detector's error that persists while a lamp is tracked (LampBiasStates):
  //! (px) its centre's 1-sigma and (rad) its axis's.
  double bias_pixel_sigma = 0.0;
  double bias_theta_sigma = 0.0;
};

//! @brief A lamp measured in base_link: the measurement z of the filter.
struct LampInBase
{
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  //!< lamp centre (m)
  double axis = 0.0;                 //!< long axis angle (rad), in (-pi/2, pi/2]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  //!< of (x, y, axis)
  //! Of the error that persists while the lamp is tracked (bias_pixel_sigma, bias_theta_sigma
  //! through the same Jacobian; not part of `covariance`)
  Eigen::Matrix3d bias_covariance = Eigen::Matrix3d::Zero();
  double range = 0.0;                //!< distance camera -> lamp centre (m)
  double metres_per_pixel = 0.0;     //!< size of one pixel at the lamp (m)
};

//! @brief Largest position 1-sigma (m) of a pose covariance (x, y, yaw): the square root of the
//! largest eigenvalue of its position block.
double maxPositionSigma(const Eigen::Matrix3d& P);

//! @brief Intersects the ray of rectified pixel (u, v) with the horizontal plane at height
//! `plane_z` in base_link. nullopt when the ray is parallel to the plane or points away from it.
std::optional<Eigen::Vector3d> backProjectToPlane(const CameraGeometry& camera, double u, double v,
                                                  double plane_z);

//! @brief Projects a point of base_link to rectified pixels; nullopt behind the camera.
std::optional<Point2d> projectToImage(const CameraGeometry& camera, const Eigen::Vector3d& p_base);

//! @brief Lamp centre, axis and covariance in base_link from one detection; the covariance maps
//! the pixel noise through the back-projection Jacobian (so it follows the ray's slant and range)
//! and adds height, tilt and map terms; partial, recovered and unreliable lamps weigh less.
//! @return nullopt with the reason in `error` when the rays miss the plane or the input is not
//! finite.
std::optional<LampInBase> measureLamp(const LampDetection& lamp, const CameraGeometry& camera, double plane_z,
                                      const LampNoiseParams& noise, std::string* error = nullptr);

//! @brief Size (px) a lamp of the given side would have at the range of a base_link point
//! (first-order: side * focal / depth along the optical axis).
double expectedSidePixels(const CameraGeometry& camera, const Eigen::Vector3d& p_base, double side_m);

}  // namespace ceiling_lamp_nav
