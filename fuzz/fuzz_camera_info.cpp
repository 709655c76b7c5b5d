//! @file fuzz_camera_info.cpp
//! @brief libFuzzer target: sensor_msgs/CameraInfo -> CameraModel (cameraModelFromMsg). The
//! input is either a camera_calibration YAML file (image_width, camera_matrix, ...; seeds from
//! config/camera_*.yaml) or, when it starts with a 0 byte, a binary record of every field
//! (FuzzInput: sizes, distortion model, D of any length, K, R, P, binning, ROI; NaN, inf and
//! huge values included). An accepted model must validate, map its corners through the lens
//! both ways, and (when not huge) build the detector's tables.

#include "ceiling_lamp_nav/ros/conversions.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "fuzz_input.h"

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <cstdlib>
#include <string>

using namespace ceiling_lamp_nav;
using ceiling_lamp_nav::fuzz::FuzzInput;

namespace
{

template <typename Array>
void readArray(const YAML::Node& node, Array& out)
{
  const YAML::Node d = node["data"];
  if (!d || !d.IsSequence())
    return;
  for (std::size_t i = 0; i < d.size() && i < out.size(); ++i)
    out[i] = d[i].as<double>();
}

bool fromYaml(const std::string& text, sensor_msgs::CameraInfo& info)
{
  try
  {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap())
      return false;
    if (root["image_width"])
      info.width = root["image_width"].as<uint32_t>();
    if (root["image_height"])
      info.height = root["image_height"].as<uint32_t>();
    if (root["distortion_model"])
      info.distortion_model = root["distortion_model"].as<std::string>();
    if (const YAML::Node d = root["distortion_coefficients"]; d && d["data"] && d["data"].IsSequence())
      for (const auto& x : d["data"])
        info.D.push_back(x.as<double>());
    if (root["camera_matrix"])
      readArray(root["camera_matrix"], info.K);
    if (root["rectification_matrix"])
      readArray(root["rectification_matrix"], info.R);
    if (root["projection_matrix"])
      readArray(root["projection_matrix"], info.P);
    if (root["binning_x"])
      info.binning_x = root["binning_x"].as<uint32_t>();
    if (root["binning_y"])
      info.binning_y = root["binning_y"].as<uint32_t>();
    return true;
  }
  catch (const YAML::Exception&)
  {
    return false;
  }
}

void fromBinary(FuzzInput& in, sensor_msgs::CameraInfo& info)
{
  static const char* const kModels[] = { "plumb_bob", "", "rational_polynomial", "equidistant", "fisheye" };
  info.width = (in.byte() & 1) ? in.u32() : in.u16() % 800;
  info.height = (in.byte() & 1) ? in.u32() : in.u16() % 600;
  info.distortion_model = kModels[in.byte() % 5];
  info.D.resize(in.byte() % 10);
  for (double& d : info.D)
    d = in.number(0.5);
  for (double& k : info.K)
    k = in.number(400.0);
  for (double& r : info.R)
    r = in.number(1.0);
  for (double& p : info.P)
    p = in.number(400.0);
  info.binning_x = in.byte() % 3;
  info.binning_y = in.byte() % 3;
  info.roi.x_offset = in.byte() % 4;
  info.roi.y_offset = in.byte() % 4;
  info.roi.width = in.byte() % 2 ? info.width : in.u16();
  info.roi.height = in.byte() % 2 ? info.height : in.u16();
  info.roi.do_rectify = in.byte() & 1;
}

void exercise(const CameraModel& m)
{
  if (!m.validate().empty())
    std::abort();  // cameraModelFromMsg accepted a model that does not validate
  const double w = m.width, h = m.height;
  for (double u : { 0.0, w - 1.0 })
    for (double v : { 0.0, h - 1.0 })
      m.rectifiedToRaw(m.rawToRectified({ u, v }));
  sensor_msgs::CameraInfo back;
  cameraModelToMsg(m, back);
  if (w * h <= 640.0 * 480.0)
  {
    LampDetector detector;
    detector.setCamera(m);  // throws only when validate() fails, which it did not
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  sensor_msgs::CameraInfo info;
  if (size > 0 && data[0] == 0)
  {
    FuzzInput in(data + 1, size - 1);
    fromBinary(in, info);
  }
  else if (!fromYaml(std::string(reinterpret_cast<const char*>(data), size), info))
    return 0;
  std::string error;
  const std::optional<CameraModel> model = cameraModelFromMsg(info, &error);
  if (model)
    exercise(*model);
  else if (error.empty())
    std::abort();  // refused without a reason
  return 0;
}
