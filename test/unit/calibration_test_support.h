#pragma once
// Shared by the calibration tests: the known lens the grid images are rendered through, the
// paper's grid, and the calibration views (board about 1 deg off, a few cm off-centre).
#include "ceiling_lamp_nav/calibration/grid_calibration.h"
#include "ceiling_lamp_nav/calibration/grid_synth.h"

#include <cmath>

namespace ceiling_lamp_nav
{
namespace
{

// The webcam of the paper at 352x288 with a barrel lens plus tangential terms; K = P = the ideal camera.
CameraModel trueLens(double scale)
{
  if (scale < 0.0)  // 640x480: the same lens on a 4:3 sensor
  {
    CameraModel c = trueLens(640.0 / 352.0);
    c.width = 640;
    c.height = 480;
    c.cy = c.pcy = 241.9;
    return c;
  }
  CameraModel c;
  c.width = 352;
  c.height = 288;
  c.fx = c.fy = c.pfx = c.pfy = 330.0;
  c.cx = c.pcx = 174.3;
  c.cy = c.pcy = 145.1;
  c.k1 = -0.28;
  c.k2 = 0.07;
  c.p1 = 1.0e-3;
  c.p2 = -8.0e-4;
  if (scale == 1.0)
    return c;
  CameraModel s = c.scaled(scale);
  s.width = static_cast<int>(std::lround(352 * scale));
  s.height = static_cast<int>(std::lround(288 * scale));
  return s;
}

GridSpec paperGrid()
{
  GridSpec g;
  g.rows = 8;
  g.cols = 12;
  g.spacing = 0.04;
  g.distance = 0.45;
  return g;
}

// Board about 1 deg off and a few cm off-centre, blur, noise, vignetting, uneven light, stains.
GridImageOptions calibrationView(int k)
{
  GridImageOptions o;
  o.board_yaw = 0.017 * std::cos(1.3 * k);
  o.board_x = 0.03 * std::cos(2.1 * k);
  o.board_y = -0.02 * std::sin(2.1 * k + 0.5);
  o.hidden_nodes = 3;
  o.seed = 11 + k;
  return o;
}

}  // namespace
}  // namespace ceiling_lamp_nav
