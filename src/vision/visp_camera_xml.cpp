#include "ceiling_lamp_nav/vision/visp_camera_xml.h"

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpXmlParserCamera.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <iterator>
#include <stdexcept>

namespace ceiling_lamp_nav
{

namespace
{

std::string cameraLabel(const std::string& name)
{
  return name.empty() ? std::string("the first camera") : "camera '" + name + "'";
}

//! ViSP's kdu: x_u = x_d (1 + kdu r_d^2), least squares over a grid of raw pixels.
double fitKdu(const CameraModel& c)
{
  double num = 0.0, den = 0.0;
  for (int v = 0; v < c.height; v += 8)
    for (int u = 0; u < c.width; u += 8)
    {
      const double xd = (u - c.cx) / c.fx, yd = (v - c.cy) / c.fy;
      const double r2 = xd * xd + yd * yd;
      const Point2d n = c.rawToNormalized({ double(u), double(v) });
      if (!std::isfinite(n.x) || r2 < 1e-12)
        continue;
      // (n - d) = kdu r2 d, per axis.
      num += r2 * (xd * (n.x - xd) + yd * (n.y - yd));
      den += r2 * r2 * r2;
    }
  return den > 0.0 ? num / den : 0.0;
}

//! vpXmlParserCamera prints to std::cout ("Found camera with name ..."); a tool's standard output
//! is its result (detect_lamps: JSON lines), so the parser's chatter is captured while it runs.
class CaptureCout
{
public:
  CaptureCout() : old_(std::cout.rdbuf(text_.rdbuf())) {}
  ~CaptureCout() { std::cout.rdbuf(old_); }
  std::string text() const { return text_.str(); }

private:
  std::ostringstream text_;
  std::streambuf* old_;
};

//! The <name> of the file's first <camera> (vpXmlParserCamera matches names exactly, "" none).
std::string firstCameraName(const std::string& path)
{
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t camera = text.find("<camera>");
  const std::size_t open = camera == std::string::npos ? camera : text.find("<name>", camera);
  const std::size_t close = open == std::string::npos ? open : text.find("</name>", open);
  if (close == std::string::npos)
    throw std::runtime_error(path + ": no <camera> with a <name> (not a ViSP camera file?)");
  std::string name = text.substr(open + 6, close - open - 6);
  const auto blank = [](char ch) { return ch == ' ' || ch == '\n' || ch == '\t' || ch == '\r'; };
  while (!name.empty() && blank(name.back()))
    name.pop_back();
  std::size_t first = 0;
  while (first < name.size() && blank(name[first]))
    ++first;
  return name.substr(first);
}

}  // namespace

CameraModel loadVispCameraXml(const std::string& path, const std::string& camera_name, unsigned int width,
                              unsigned int height)
{
  if (!std::ifstream(path))
    throw std::runtime_error(path + ": cannot open ViSP camera file");
  const std::string name = camera_name.empty() ? firstCameraName(path) : camera_name;
  const std::string where = path + ": " + cameraLabel(camera_name) + (camera_name.empty() ? " ('" + name + "')" : "");
  vpXmlParserCamera parser;
  vpCameraParameters cam;
  bool found = false;
  CaptureCout chatter;
  try
  {
    found = parser.parse(cam, path, name, vpCameraParameters::perspectiveProjWithDistortion, width, height) ==
                vpXmlParserCamera::SEQUENCE_OK ||
            parser.parse(cam, path, name, vpCameraParameters::perspectiveProjWithoutDistortion, width, height) ==
                vpXmlParserCamera::SEQUENCE_OK;
  }
  catch (const std::exception& e)
  {
    throw std::runtime_error(where + ": not a readable ViSP camera file: " + e.what());
  }
  if (!found)
    throw std::runtime_error(where + " of size " + std::to_string(width) + "x" + std::to_string(height) +
                             " (0 = any) not found (vpXmlParserCamera: " + chatter.text() + ")");
  CameraModel m;
  m.width = static_cast<int>(width ? width : parser.getWidth());
  m.height = static_cast<int>(height ? height : parser.getHeight());
  m.fx = m.pfx = cam.get_px();
  m.fy = m.pfy = cam.get_py();
  m.cx = m.pcx = cam.get_u0();
  m.cy = m.pcy = cam.get_v0();
  // Exactly ViSP's model: plumb_bob with k1 = kud (see the header).
  m.k1 = cam.get_projModel() == vpCameraParameters::perspectiveProjWithDistortion ? cam.get_kud() : 0.0;
  const std::string why = m.validate();
  if (!why.empty())
    throw std::runtime_error(where + ": " + why + (m.width == 0 ? " (the file gives no image size)" : ""));
  return m;
}

void saveVispCameraXml(const CameraModel& camera, const std::string& path, const std::string& camera_name)
{
  const std::string why = camera.validate();
  if (!why.empty())
    throw std::invalid_argument("saveVispCameraXml: " + why);
  if (camera.k2 != 0.0 || camera.p1 != 0.0 || camera.p2 != 0.0 || camera.k3 != 0.0 || camera.pfx != camera.fx ||
      camera.pfy != camera.fy || camera.pcx != camera.cx || camera.pcy != camera.cy)
    throw std::invalid_argument("saveVispCameraXml: ViSP's model holds k1 only and P = K");
  vpCameraParameters cam;
  cam.initPersProjWithDistortion(camera.fx, camera.fy, camera.cx, camera.cy, camera.k1, fitKdu(camera));
  vpCameraParameters plain;
  plain.initPersProjWithoutDistortion(camera.fx, camera.fy, camera.cx, camera.cy);
  const unsigned int w = static_cast<unsigned int>(camera.width), h = static_cast<unsigned int>(camera.height);
  vpXmlParserCamera parser;
  CaptureCout chatter;
  if (parser.save(plain, path, camera_name, w, h) != vpXmlParserCamera::SEQUENCE_OK ||
      parser.save(cam, path, camera_name, w, h) != vpXmlParserCamera::SEQUENCE_OK)
    throw std::runtime_error(path + ": vpXmlParserCamera could not write camera '" + camera_name + "'");
}

CameraModel loadCameraFile(const std::string& path)
{
  const std::string ext = ".xml";
  if (path.size() >= ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0)
    return loadVispCameraXml(path);
  return loadCameraYaml(path);
}

}  // namespace ceiling_lamp_nav
