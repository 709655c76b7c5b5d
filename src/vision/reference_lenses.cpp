#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <stdexcept>
#include <string>

namespace ceiling_lamp_nav
{

CameraModel referenceWideLens()
{
  CameraModel m;
  m.width = 352;
  m.height = 288;
  m.fx = m.fy = 330.0;
  m.cx = 175.5;
  m.cy = 143.5;
  m.k1 = -0.28;
  m.k2 = 0.07;
  m.pfx = m.pfy = 285.0;
  m.pcx = 175.5;
  m.pcy = 143.5;
  return m;
}

CameraModel referenceWideLens(int width, int height)
{
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("referenceWideLens: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is not positive");
  CameraModel m = referenceWideLens();
  const double s = static_cast<double>(width) / m.width;
  m.width = width;
  m.height = height;
  m.fx = m.fy = 330.0 * s;
  m.pfx = m.pfy = 285.0 * s;
  m.cx = m.pcx = 0.5 * (width - 1);
  m.cy = m.pcy = 0.5 * (height - 1);
  return m;
}

CameraModel decenteredWideLens()
{
  CameraModel m = referenceWideLens();
  m.p1 = 0.001;
  m.p2 = -0.0005;
  return m;
}

CameraModel scenarioDefaultLens()
{
  CameraModel m;
  m.width = 352;
  m.height = 288;
  m.fx = m.fy = 312.0;
  m.cx = 175.5;
  m.cy = 143.5;
  m.k1 = -0.20;
  m.k2 = 0.05;
  m.p1 = 0.0005;
  m.p2 = -0.0003;
  m.k3 = 0.0;
  m.pfx = m.fx;
  m.pfy = m.fy;
  m.pcx = m.cx;
  m.pcy = m.cy;
  return m;
}

}  // namespace ceiling_lamp_nav
