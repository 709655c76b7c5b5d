#include "ceiling_lamp_nav/navigation/speed_limit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace ceiling_lamp_nav
{
namespace
{
//! A point of the lamp plane relative to the lamp centre, in the pass frame (x along travel,
//! y to the left); the robot frame coincides with it up to the translation (s, -lateral).
struct PlanePoint
{
  double x = 0.0, y = 0.0;
};

std::array<PlanePoint, 4> lampCorners(const LampPass& lamp)
{
  const double c = std::cos(lamp.relative_yaw), s = std::sin(lamp.relative_yaw);
  const double hl = 0.5 * lamp.length, hw = 0.5 * lamp.width;
  const double sl[4] = {1.0, 1.0, -1.0, -1.0}, sw[4] = {1.0, -1.0, -1.0, 1.0};
  std::array<PlanePoint, 4> corners;
  for (int i = 0; i < 4; ++i)
  {
    const double a = sl[i] * hl, b = sw[i] * hw;
    corners[i] = {c * a - s * b, s * a + c * b};
  }
  return corners;
}

//! A pixel coordinate as a linear function of the robot position s along the pass: p0 + p1 * s.
struct LinearPixel
{
  double p0 = 0.0, p1 = 0.0;
};

//! u(s) and v(s) of a corner: the corner relative to the camera centre is
//! (x - s - cam_fwd, y + lateral - cam_left) in the robot frame (heading 0).
void cornerPixels(const CameraView& cam, const LampPass& lamp, const PlanePoint& corner, LinearPixel& u,
                  LinearPixel& v)
{
  const double fwd0 = corner.x - cam.cam_fwd, left = corner.y + lamp.lateral - cam.cam_left;
  const double kx = cam.fx / cam.distance, ky = cam.fy / cam.distance;
  u.p0 = cam.cx + kx * (cam.ux_fwd * fwd0 + cam.ux_left * left);
  u.p1 = -kx * cam.ux_fwd;
  v.p0 = cam.cy + ky * (cam.vy_fwd * fwd0 + cam.vy_left * left);
  v.p1 = -ky * cam.vy_fwd;
}

//! Narrows [lo, hi] to the positions s with low <= p0 + p1 * s <= high. Returns false when no s
//! satisfies it.
bool narrow(const LinearPixel& p, double low, double high, double& lo, double& hi)
{
  constexpr double kFlat = 1e-12;  // px per m: the pixel does not move with s
  if (std::abs(p.p1) < kFlat)
    return p.p0 >= low && p.p0 <= high;
  double a = (low - p.p0) / p.p1, b = (high - p.p0) / p.p1;
  if (a > b)
    std::swap(a, b);
  lo = std::max(lo, a);
  hi = std::min(hi, b);
  return lo <= hi;
}

//! The pixel bounds a corner must lie in: pixel centres run 0 .. size - 1, `margin_px` inside.
double lowBound(const CameraView& cam) { return cam.margin_px; }
double highU(const CameraView& cam) { return cam.width - 1.0 - cam.margin_px; }
double highV(const CameraView& cam) { return cam.height - 1.0 - cam.margin_px; }

//! Whether the whole lamp is in view, margin included, with the robot at s (the brute force).
bool fullyInView(const CameraView& cam, const LampPass& lamp, const std::array<PlanePoint, 4>& corners, double s)
{
  for (const PlanePoint& c : corners)
  {
    LinearPixel u, v;
    cornerPixels(cam, lamp, c, u, v);
    const double pu = u.p0 + u.p1 * s, pv = v.p0 + v.p1 * s;
    if (pu < lowBound(cam) || pu > highU(cam) || pv < lowBound(cam) || pv > highV(cam))
      return false;
  }
  return true;
}
}  // namespace

VisibilityWindow lampVisibilityWindow(const CameraView& cam, const LampPass& lamp)
{
  VisibilityWindow window;
  if (!(cam.distance > 0.0) || highU(cam) < lowBound(cam) || highV(cam) < lowBound(cam))
    return window;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (const PlanePoint& c : lampCorners(lamp))
  {
    LinearPixel u, v;
    cornerPixels(cam, lamp, c, u, v);
    if (!narrow(u, lowBound(cam), highU(cam), lo, hi) || !narrow(v, lowBound(cam), highV(cam), lo, hi))
      return window;
  }
  // A camera whose image axes do not move along the pass (cannot happen with unit axis vectors)
  // would give an unbounded window; such a pass never ends, so the limit is not ours to set.
  if (!std::isfinite(lo) || !std::isfinite(hi))
    return window;
  window.visible = true;
  window.s_begin = lo;
  window.s_end = hi;
  return window;
}

double lampSpeedLimit(const CameraView& cam, const LampPass& lamp, const ProcessingRate& rate, int frames)
{
  const VisibilityWindow window = lampVisibilityWindow(cam, lamp);
  if (!window.visible || !(rate.frame_rate > 0.0))
    return 0.0;
  const double time_needed = std::max(frames, 1) / rate.frame_rate + std::max(rate.processing_delay, 0.0);
  return window.length() / time_needed;
}

std::vector<double> imageTimesFullyInView(const CameraView& cam, const LampPass& lamp, double speed,
                                          double frame_rate, double t0, double s_start, double s_stop)
{
  std::vector<double> times;
  if (!(frame_rate > 0.0) || !(speed > 0.0) || s_stop < s_start)
    return times;
  const std::array<PlanePoint, 4> corners = lampCorners(lamp);
  const double t_stop = (s_stop - s_start) / speed;
  for (long k = 0;; ++k)
  {
    const double t = t0 + static_cast<double>(k) / frame_rate;
    if (t > t_stop)
      break;
    if (t >= 0.0 && fullyInView(cam, lamp, corners, s_start + speed * t))
      times.push_back(t);
  }
  return times;
}

int countFramesFullyInView(const CameraView& cam, const LampPass& lamp, double speed, double frame_rate,
                           double t0, double s_start, double s_stop)
{
  return static_cast<int>(imageTimesFullyInView(cam, lamp, speed, frame_rate, t0, s_start, s_stop).size());
}

}  // namespace ceiling_lamp_nav
