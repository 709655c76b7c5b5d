#pragma once
//! @file visp_camera_xml.h
//! @brief ViSP's camera file (vpXmlParserCamera) as a lens source, ROS-free.
//!
//! ViSP's model with distortion (vpCameraParameters::perspectiveProjWithDistortion) maps an
//! undistorted normalized point (x, y) to the pixel u = u0 + px x (1 + kud r^2),
//! v = v0 + py y (1 + kud r^2), r^2 = x^2 + y^2: exactly plumb_bob with fx = px, fy = py,
//! cx = u0, cy = v0, k1 = kud and k2 = p1 = p2 = k3 = 0, which is what the loader returns (used
//! exactly, no approximation). kdu (ViSP's approximate inverse, pixel -> undistorted) is
//! redundant with kud and not used. The rectified frame (P) is K. A camera saved without
//! distortion gives a distortion-free model.

#include "ceiling_lamp_nav/vision/camera_model.h"

#include <string>

namespace ceiling_lamp_nav
{

//! @brief Reads camera `camera_name` of the ViSP XML file `path` ("" = the first camera) for
//! the image size `width` x `height` (0 x 0 = the size the file gives; the file must give one
//! then). Prefers the model with distortion when the file has both.
//! @throws std::runtime_error naming the file, the camera and what is wrong.
CameraModel loadVispCameraXml(const std::string& path, const std::string& camera_name = "", unsigned int width = 0,
                              unsigned int height = 0);

//! @brief Writes `camera` as ViSP XML (both projection models) under `camera_name`. Only a
//! camera of ViSP's model can be written (k2 = p1 = p2 = k3 = 0, P = K); kdu is ViSP's
//! least-squares inverse of kud over the image. @throws std::invalid_argument otherwise,
//! std::runtime_error when the file cannot be written.
void saveVispCameraXml(const CameraModel& camera, const std::string& path, const std::string& camera_name);

//! @brief A camera file by its extension: ".xml" ViSP's (first camera, its size), anything
//! else camera_calibration's YAML (loadCameraYaml). @throws std::runtime_error naming the file.
CameraModel loadCameraFile(const std::string& path);

}  // namespace ceiling_lamp_nav
