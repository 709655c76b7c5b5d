#include "ceiling_lamp_nav/ros/conversions.h"

#include <sensor_msgs/image_encodings.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ceiling_lamp_nav
{

std::optional<CameraModel> cameraModelFromMsg(const sensor_msgs::CameraInfo& info, std::string* error)
{
  auto fail = [&](const std::string& why) -> std::optional<CameraModel> {
    if (error)
      *error = why;
    return std::nullopt;
  };
  if (info.binning_x > 1 || info.binning_y > 1)
  {
    std::ostringstream s;
    s << "binning " << info.binning_x << "x" << info.binning_y
      << " is not supported (send K and P for the delivered resolution with binning 0 or 1)";
    return fail(s.str());
  }
  const auto& roi = info.roi;
  const bool full_roi = (roi.width == 0 && roi.height == 0) ||
                        (roi.x_offset == 0 && roi.y_offset == 0 && roi.width == info.width && roi.height == info.height);
  if (!full_roi)
  {
    std::ostringstream s;
    s << "region of interest " << roi.width << "x" << roi.height << "+" << roi.x_offset << "+" << roi.y_offset
      << " is not supported (only full frames)";
    return fail(s.str());
  }
  CameraModel c;
  c.width = static_cast<int>(info.width);
  c.height = static_cast<int>(info.height);
  if (info.width > 1000000u || info.height > 1000000u)
    return fail("image size " + std::to_string(info.width) + "x" + std::to_string(info.height) + " is not plausible");
  c.fx = info.K[0];
  c.cx = info.K[2];
  c.fy = info.K[4];
  c.cy = info.K[5];
  c.pfx = info.P[0];
  c.pcx = info.P[2];
  c.pfy = info.P[5];
  c.pcy = info.P[6];
  if (c.pfx == 0.0 && c.pfy == 0.0 && info.P[10] == 0.0)
  {
    // An uncalibrated driver leaves P all zero; the rectified frame is then K's.
    c.pfx = c.fx;
    c.pfy = c.fy;
    c.pcx = c.cx;
    c.pcy = c.cy;
  }
  const std::vector<double>& d = info.D;
  const std::string& model = info.distortion_model;
  if (model == "plumb_bob" || (model.empty() && d.empty()))
  {
    if (!d.empty() && d.size() != 5)
      return fail("distortion_model plumb_bob needs 5 coefficients D, got " + std::to_string(d.size()));
  }
  else if (model == "rational_polynomial")
  {
    if (d.size() != 8)
      return fail("distortion_model rational_polynomial needs 8 coefficients D, got " + std::to_string(d.size()));
    if (d[5] != 0.0 || d[6] != 0.0 || d[7] != 0.0)
      return fail("distortion_model rational_polynomial with non-zero k4..k6 is not supported (use plumb_bob)");
  }
  else
  {
    return fail("distortion_model '" + model + "' is not supported (expected plumb_bob)");
  }
  if (d.size() >= 5)
  {
    c.k1 = d[0];
    c.k2 = d[1];
    c.p1 = d[2];
    c.p2 = d[3];
    c.k3 = d[4];
  }
  const std::string why = c.validate();
  if (!why.empty())
    return fail("camera_info is degenerate: " + why);
  return c;
}

void cameraModelToMsg(const CameraModel& c, sensor_msgs::CameraInfo& info)
{
  info.width = static_cast<uint32_t>(c.width);
  info.height = static_cast<uint32_t>(c.height);
  info.distortion_model = "plumb_bob";
  info.D = { c.k1, c.k2, c.p1, c.p2, c.k3 };
  info.K = { c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0 };
  info.R = { 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 };
  info.P = { c.pfx, 0.0, c.pcx, 0.0, 0.0, c.pfy, c.pcy, 0.0, 0.0, 0.0, 1.0, 0.0 };
  info.binning_x = 0;
  info.binning_y = 0;
  info.roi = sensor_msgs::RegionOfInterest();
}

vpCameraParameters toVispRectified(const CameraModel& c)
{
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(c.pfx, c.pfy, c.pcx, c.pcy);
  return cam;
}

void lampToMsg(const LampDetection& d, ceiling_lamp_nav::Lamp& m)
{
  m.id.clear();
  m.track_id = d.track_id;
  m.u = d.u;
  m.v = d.v;
  m.theta = d.theta;
  m.area = d.area;
  m.partial = d.partial;
  m.recovered = d.recovered;
  m.cog_u = d.cog_u;
  m.cog_v = d.cog_v;
  m.length = d.length;
  m.width = d.width;
  m.reliability = d.reliability;
  m.sigma_u = d.sigma_u;
  m.sigma_v = d.sigma_v;
  m.sigma_theta = d.sigma_theta;
}

LampDetection lampFromMsg(const ceiling_lamp_nav::Lamp& m)
{
  LampDetection d;
  d.track_id = m.track_id;
  d.u = m.u;
  d.v = m.v;
  d.theta = m.theta;
  d.area = m.area;
  d.partial = m.partial;
  d.recovered = m.recovered;
  d.cog_u = m.cog_u;
  d.cog_v = m.cog_v;
  d.length = m.length;
  d.width = m.width;
  d.reliability = m.reliability;
  d.sigma_u = m.sigma_u;
  d.sigma_v = m.sigma_v;
  d.sigma_theta = m.sigma_theta;
  return d;
}

void lampsToMsg(const std::vector<LampDetection>& lamps, ceiling_lamp_nav::LampArray& msg)
{
  msg.lamps.resize(lamps.size());
  for (size_t i = 0; i < lamps.size(); ++i)
    lampToMsg(lamps[i], msg.lamps[i]);
}

bool applyLampIntrinsics(const ceiling_lamp_nav::LampArray& msg, CameraModel& camera, std::string* error)
{
  const std::vector<double>& k = msg.intrinsics;
  if (k.empty())
    return true;
  const bool finite = std::all_of(k.begin(), k.end(), [](double x) { return std::isfinite(x); });
  if (k.size() != 4 || !finite || !(k[0] > 0.0) || !(k[1] > 0.0))
  {
    if (error)
    {
      std::ostringstream s;
      s << "intrinsics has " << k.size() << " values";
      for (double x : k)
        s << " " << x;
      s << "; expected [fx, fy, cx, cy] with fx, fy > 0 (or none)";
      *error = s.str();
    }
    return false;
  }
  camera.pfx = k[0];
  camera.pfy = k[1];
  camera.pcx = k[2];
  camera.pcy = k[3];
  return true;
}

std::string checkImageMsg(const sensor_msgs::Image& image, PixelFormat format)
{
  if (image.data.empty() && image.width > 0 && image.height > 0)
    return "data is empty for a " + std::to_string(image.width) + "x" + std::to_string(image.height) + " image";
  return checkFrameGeometry(format, image.width, image.height, image.step, image.data.size());
}

GrayView grayViewOf(const sensor_msgs::Image& image)
{
  GrayView g;
  g.data = image.data.data();
  g.width = static_cast<int>(image.width);
  g.height = static_cast<int>(image.height);
  g.step = image.step;
  return g;
}

bool wrapVisp(const sensor_msgs::Image& image, vpImage<unsigned char>& out)
{
  const auto f = parseEncoding(image.encoding);
  if (!f || *f != PixelFormat::Mono8 || image.step != image.width || !checkImageMsg(image, *f).empty())
    return false;
  // vpImage's non-owning constructor takes a non-const pointer; it is only read through.
  out.init(const_cast<unsigned char*>(image.data.data()), image.height, image.width, false);
  return true;
}

}  // namespace ceiling_lamp_nav
