// The visp_me line follower of detectGrid (doc/calibration.md, "Finding the nodes", step 3 with
// GridDetectionParams::line_backend = "visp_me"): ViSP's moving edges on the two edges of each dark
// line. At every path point two vpMeSite are seeded half a line width either side of the path,
// their search direction the path's normal; vpMeSite::track picks, within +-range samples along
// the normal, the sample whose oriented edge mask (vpMe) responds most. The two edges must have
// opposite contrast (one light-to-dark, one dark-to-light) and a plausible separation; the line's
// centre is their mean, which is unbiased for the symmetric blurred line as the profile centroid
// is. vpMeSite's choice is a whole sample (one pixel along the normal): with `interpolate` a
// parabola through the mask responses at the chosen sample and either side refines it.
// Two passes per site, the second reseeded on the first's centre and width; each site starts where
// the previous one found the line (the path between two coarse crossings is a chord of the curve).
#include "grid_detection_internal.h"

#include <visp3/me/vpMe.h>
#include <visp3/me/vpMeSite.h>

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{
namespace grid_detail
{

namespace
{

struct EdgeHit
{
  bool ok = false;
  double offset = 0.0;    // along the normal from the path point (px)
  double response = 0.0;  // ViSP's signed mask response at the edge
};

// ViSP's moving-edge parameters for lines of `width` px: a 3 px mask for lines narrower than 2.5 px
// (a 5 px mask would straddle both edges), 5 px (ViSP's default) otherwise; a range (samples either
// side of the seed) that cannot reach the opposite edge of the line, which vpMeSite::track would
// take when stronger, whatever its sign; every tangent angle (180 masks).
vpMe movingEdgeParams(double width)
{
  vpMe me;
  me.setMaskNumber(180);
  me.setMaskSize(width < 2.5 ? 3 : 5);
  me.setRange(static_cast<unsigned int>(std::max(1.0, std::floor(0.5 * width))));
  me.setThreshold(0.0);  // faint sites are dropped per line (dropFaintSamples), relative to the line
  me.setMu1(0.5);
  me.setMu2(0.5);
  me.setSampleStep(1.0);
  me.setStrip(0);  // no margin beyond the mask's own at the image border (ViSP's default 2 loses outer nodes)
  me.initMask();
  return me;
}

// ViSP's mask response at the whole pixel (u, v) (vpMeSite::init truncates its coordinates to the
// pixel it convolves at, so whole pixels are passed).
double maskResponse(const vpImage<unsigned char>& image, vpMe& me, int u, int v, double alpha)
{
  vpMeSite s;
  s.init(v, u, alpha, 0.0, 1);
  return s.convolution(image, &me);
}

// +1 or -1: vpMeSite::convolution picks its mask by the tangent angle alpha + pi/2 folded into
// [0, pi) degrees, and each fold (and the 180 -> 0 degree wrap) turns the mask relative to the search
// direction, so the sign of the raw response flips where a line's tangent crosses the fold. This
// factor makes the response's sign that of the contrast along the search direction.
double maskOrientation(double alpha)
{
  double theta = alpha + 0.5 * M_PI;
  int folds = 0;
  for (; theta < 0.0; ++folds)
    theta += M_PI;
  for (; theta > M_PI; ++folds)
    theta -= M_PI;
  if (std::lround(theta * 180.0 / M_PI) == 180)
    ++folds;
  return folds % 2 ? -1.0 : 1.0;
}

// One edge searched by a vpMeSite seeded at q + seed * n.
EdgeHit trackEdge(const vpImage<unsigned char>& image, vpMe& me, Vec q, Vec n, double seed, bool interpolate)
{
  const double alpha = std::atan2(n.y, n.x);  // ViSP searches along (cos alpha, sin alpha) in (u, v)
  const Vec start = q + seed * n;
  vpMeSite site;
  site.init(start.y, start.x, alpha, 0.0, 1);
  site.track(image, &me, false);  // no previous contrast: the strongest response in range
  EdgeHit hit;
  if (site.getState() != vpMeSite::NO_SUPPRESSION)
    return hit;
  // the mask was applied at the whole pixel (i, j) that holds the sample (ifloat, jfloat), truncated:
  // that pixel's centre is where the edge was measured
  const int u = site.get_j(), v = site.get_i();
  const Vec p{ static_cast<double>(u), static_cast<double>(v) };
  hit.ok = true;
  hit.offset = dot(p - q, n);
  hit.response = maskOrientation(alpha) * site.convlt;
  if (interpolate)
  {
    const double sign = site.convlt < 0.0 ? -1.0 : 1.0;
    const double c0 = sign * site.convlt;
    // the neighbours along the pixel axis nearest the normal (the grid's lines are within a few
    // degrees of the image axes)
    const int du = std::abs(n.x) >= std::abs(n.y) ? (n.x > 0.0 ? 1 : -1) : 0;
    const int dv = du == 0 ? (n.y > 0.0 ? 1 : -1) : 0;
    const double cm = sign * maskResponse(image, me, u - du, v - dv, alpha);
    const double cp = sign * maskResponse(image, me, u + du, v + dv, alpha);
    const double curvature = cm - 2.0 * c0 + cp;
    if (curvature < 0.0)
      hit.offset += std::clamp(0.5 * (cm - cp) / curvature, -0.5, 0.5) * dot(Vec{ double(du), double(dv) }, n);
  }
  return hit;
}

struct BandHit
{
  bool ok = false;
  double centre = 0.0, width = 0.0, strength = 0.0;
  int sign = 0;  // sign of the mask response at the edge on the -n side
};

BandHit trackBand(const vpImage<unsigned char>& image, vpMe& me, Vec q, Vec n, double centre, double width,
                  bool interpolate)
{
  // seeds half a width either side, but at least range + 0.5 samples from the centre: the two sites
  // then search disjoint pixels (vpMeSite takes the strongest response in range whatever its sign)
  const double half = std::max(0.5 * width, me.getRange() + 0.5);
  const EdgeHit a = trackEdge(image, me, q, n, centre - half, interpolate);
  const EdgeHit b = trackEdge(image, me, q, n, centre + half, interpolate);
  BandHit out;
  if (!a.ok || !b.ok || a.response * b.response >= 0.0)
    return out;  // both edges, of opposite contrast
  out.width = b.offset - a.offset;
  out.centre = 0.5 * (a.offset + b.offset);
  out.strength = std::min(std::abs(a.response), std::abs(b.response));
  out.sign = a.response < 0.0 ? -1 : 1;
  out.ok = out.width > 0.3 * width && out.width < 2.0 * width + 2.0;
  return out;
}

}  // namespace

std::vector<LineSample> followLineMovingEdges(const vpImage<unsigned char>& image, const std::vector<Vec>& pts,
                                              double width, double exclusion, double overhang, bool interpolate)
{
  vpMe me = movingEdgeParams(width);
  std::vector<LineSample> out;
  std::vector<int> signs;
  const std::vector<PathPoint> path = linePath(pts, exclusion, overhang);
  // each site is seeded where the previous one on the same chord found the line (the chord between
  // two crossings departs from the curved line by up to a few pixels), as a moving-edge tracker
  // carries its sites from frame to frame
  BandHit previous;
  Vec last{ -1e9, -1e9 };
  for (const PathPoint& s : path)
  {
    if (norm(s.q - last) > 1.5)
      previous = BandHit{};
    last = s.q;
    const double seed = previous.ok ? previous.centre : 0.0;
    const double seed_width = previous.ok ? previous.width : width;
    BandHit hit = trackBand(image, me, s.q, s.n, seed, seed_width, interpolate);
    if (hit.ok)
      hit = trackBand(image, me, s.q, s.n, hit.centre, hit.width, interpolate);
    previous = hit;
    if (!hit.ok)
      continue;
    out.push_back({ s.q + hit.centre * s.n, hit.strength });
    signs.push_back(hit.sign);
  }
  // a dark line: its -n edge has one contrast sign along the whole line; the other sign is a
  // light gap between two dark things (a stain beside the line)
  int votes = 0;
  for (int v : signs)
    votes += v;
  const int keep = votes < 0 ? -1 : 1;
  std::vector<LineSample> kept;
  for (size_t i = 0; i < out.size(); ++i)
    if (signs[i] == keep)
      kept.push_back(out[i]);
  dropFaintSamples(kept);
  return kept;
}

}  // namespace grid_detail
}  // namespace ceiling_lamp_nav
