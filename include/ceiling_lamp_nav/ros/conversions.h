#pragma once
//! @file conversions.h
//! @brief The one place that converts between ROS messages, the ROS-free core types
//! (CameraModel, LampDetection, GrayView) and ViSP. Everything here is zero copy where it can be:
//! views point into the message, nothing is written to an input.

#include "ceiling_lamp_nav/Lamp.h"
#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/lamp_detection.h"

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpImage.h>

#include <optional>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief sensor_msgs/CameraInfo -> CameraModel, validated. Accepts `plumb_bob` (5 coefficients),
//! an empty model with no coefficients (no distortion) and `rational_polynomial` whose extra
//! coefficients are all zero. Refuses binning, a partial ROI, non-finite or degenerate K/P.
//! @return the model, or nullopt with the reason in `error` (naming the offending field).
std::optional<CameraModel> cameraModelFromMsg(const sensor_msgs::CameraInfo& info, std::string* error);

//! @brief CameraModel -> sensor_msgs/CameraInfo (plumb_bob, R = identity, P = [P' | 0]).
void cameraModelToMsg(const CameraModel& camera, sensor_msgs::CameraInfo& info);

//! @brief Perspective model of the rectified frame (P) for ViSP: no distortion, because the
//! lamp measurements live in the rectified frame. ViSP's own distortion holds one radial
//! coefficient only, so plumb_bob undistortion uses the detector's tables instead.
vpCameraParameters toVispRectified(const CameraModel& camera);

//! @brief Detector output -> message (id left empty: identification is localization's job).
void lampToMsg(const LampDetection& d, ceiling_lamp_nav::Lamp& msg);
//! @brief Message -> detector type (fields the message does not carry are zero).
LampDetection lampFromMsg(const ceiling_lamp_nav::Lamp& msg);
//! @brief All detections into `msg.lamps` (resized; header untouched).
void lampsToMsg(const std::vector<LampDetection>& lamps, ceiling_lamp_nav::LampArray& msg);
//! @brief The camera to interpret the lamps of `msg` with: `camera` (from the image's
//! camera_info) as it is when msg.intrinsics is empty; otherwise with its P replaced by
//! msg.intrinsics [fx, fy, cx, cy] (lamps measured through a grid error map), K and the
//! distortion kept (they still tell where the raw image's border lies).
//! @return false, `camera` untouched and the reason in `error` when intrinsics is neither empty
//! nor 4 finite numbers with positive focal lengths.
bool applyLampIntrinsics(const ceiling_lamp_nav::LampArray& msg, CameraModel& camera, std::string* error);

//! @brief Why `image` cannot be read safely as `format` (empty when it can): geometry checks of
//! checkFrameGeometry plus "data is empty".
std::string checkImageMsg(const sensor_msgs::Image& image, PixelFormat format);

//! @brief A view of a `mono8` image's own buffer (no copy). Only valid while `image` lives;
//! precondition: checkImageMsg(image, Mono8) is empty.
GrayView grayViewOf(const sensor_msgs::Image& image);

//! @brief A ViSP image over a `mono8` image's own buffer without copying (ViSP 3.5's non-owning
//! constructor has no row stride, hence step == width is required). Returns false (and leaves
//! `out` untouched) when the image is not mono8 with step == width. The view is read-only by
//! contract: never write through it, the buffer belongs to the (shared, const) message.
bool wrapVisp(const sensor_msgs::Image& image, vpImage<unsigned char>& out);

}  // namespace ceiling_lamp_nav
