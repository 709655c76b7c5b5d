#pragma once
// Private to src/calibration: what the two line-following back ends of detectGrid share
// (grid_detection.cpp: the profile back end and the rest; grid_detection_me.cpp: ViSP's moving edges).
#include <visp3/core/vpImage.h>

#include <cmath>
#include <vector>

namespace ceiling_lamp_nav
{
namespace grid_detail
{

struct Vec
{
  double x = 0.0, y = 0.0;
};
inline Vec operator+(Vec a, Vec b) { return { a.x + b.x, a.y + b.y }; }
inline Vec operator-(Vec a, Vec b) { return { a.x - b.x, a.y - b.y }; }
inline Vec operator*(double s, Vec a) { return { s * a.x, s * a.y }; }
inline double dot(Vec a, Vec b) { return a.x * b.x + a.y * b.y; }
inline double norm(Vec a) { return std::hypot(a.x, a.y); }
inline Vec unit(Vec a)
{
  const double n = norm(a);
  return n > 0.0 ? Vec{ a.x / n, a.y / n } : Vec{ 1.0, 0.0 };
}
inline Vec perp(Vec a) { return { -a.y, a.x }; }

// One measured centre of a line and how strongly the line showed there (back end's own unit).
struct LineSample
{
  Vec p;
  double depth = 0.0;
};

// The path a line follower walks: the coarse crossings `pts` (in order) extended by `overhang`
// segments at both ends; sample points every pixel, skipping `exclusion` px around inner crossings.
struct PathPoint
{
  Vec q;  // on the path
  Vec n;  // unit normal of the path there
};
std::vector<PathPoint> linePath(const std::vector<Vec>& pts, double exclusion, double overhang);

// Drops centres fainter than half the line's median depth (a stain, the board edge).
void dropFaintSamples(std::vector<LineSample>& samples);

// The visp_me back end: centres along one line from ViSP moving edges (vpMeSite) on both edges of
// the dark band of width `width` (px), seeded on the path; `interpolate` refines each site by a
// parabola through the mask responses either side.
std::vector<LineSample> followLineMovingEdges(const vpImage<unsigned char>& image, const std::vector<Vec>& pts,
                                              double width, double exclusion, double overhang, bool interpolate);

}  // namespace grid_detail
}  // namespace ceiling_lamp_nav
