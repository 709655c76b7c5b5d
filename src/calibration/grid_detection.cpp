// Grid nodes to sub-pixel accuracy by following the lines (doc/calibration.md, "Finding the nodes"):
//  1. coarse crossings: maxima of the smaller Hessian eigenvalue (a dark crossing is a valley in
//     both directions; a single line is a valley in one only), at the scale that responds best;
//  2. lattice: grown from the crossing nearest the image centre by predicting each neighbour
//     from the local lattice vectors (which follow the lines' curvature), so hidden nodes leave
//     holes instead of shifting the indices;
//  3. line following: along every line, cross-section profiles every pixel between the crossings;
//     the sub-pixel centre of the dark line is the centroid of its darkness above a linear
//     baseline fitted to the profile ends (unbiased for the symmetric blurred line, insensitive to
//     vignetting and uneven light), re-centred twice (GridDetectionParams::line_backend "profile",
//     the default; "visp_me" follows the line's two edges with ViSP's moving edges instead,
//     grid_detection_me.cpp, measured side by side in doc/calibration.md);
//  4. nodes: per node a cubic fitted to each of its two lines' centres within 2.5 spacings, and
//     the two curves intersected (Newton). A node is found only when both lines have centres on
//     both sides close to it (a stain over the crossing is not bridged).
#include "ceiling_lamp_nav/calibration/grid_calibration.h"
#include "grid_detection_internal.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <sstream>

namespace ceiling_lamp_nav
{
using namespace grid_detail;

namespace
{

struct Candidate
{
  Vec p;
  double strength = 0.0;
};

// Smaller Hessian eigenvalue (scale-normalized) of the smoothed image: positive at dark crossings.
cv::Mat crossingResponse(const cv::Mat& f, double sigma)
{
  cv::Mat s, dxx, dyy, dxy;
  cv::GaussianBlur(f, s, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  cv::Sobel(s, dxx, CV_32F, 2, 0, 3);
  cv::Sobel(s, dyy, CV_32F, 0, 2, 3);
  cv::Sobel(s, dxy, CV_32F, 1, 1, 3);
  cv::Mat out(f.size(), CV_32F);
  const float scale = static_cast<float>(sigma * sigma);
  for (int v = 0; v < f.rows; ++v)
    for (int u = 0; u < f.cols; ++u)
    {
      const float a = dxx.at<float>(v, u), b = dyy.at<float>(v, u), c = dxy.at<float>(v, u);
      const float lmin = 0.5f * (a + b) - std::sqrt(0.25f * (a - b) * (a - b) + c * c);
      out.at<float>(v, u) = std::max(0.0f, lmin) * scale;
    }
  return out;
}

std::vector<Candidate> localMaxima(const cv::Mat& r, int radius)
{
  cv::Mat dil;
  cv::dilate(r, dil, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius + 1, 2 * radius + 1)));
  std::vector<Candidate> out;
  for (int v = 1; v + 1 < r.rows; ++v)
    for (int u = 1; u + 1 < r.cols; ++u)
    {
      const float x = r.at<float>(v, u);
      if (x > 0.0f && x >= dil.at<float>(v, u))
      {
        // sub-pixel peak by a parabola per axis (a better seed for the line following)
        const double l = r.at<float>(v, u - 1), rr = r.at<float>(v, u + 1);
        const double t = r.at<float>(v - 1, u), b = r.at<float>(v + 1, u);
        const double du = (l - rr) / (2.0 * (l - 2.0 * x + rr) - 1e-9);
        const double dv = (t - b) / (2.0 * (t - 2.0 * x + b) - 1e-9);
        out.push_back({ { u + std::clamp(du, -0.5, 0.5), v + std::clamp(dv, -0.5, 0.5) }, x });
      }
    }
  return out;
}

// Crossings at the scale whose strongest `expected` responses are highest, weak ones dropped.
std::vector<Candidate> findCrossings(const cv::Mat& grey, int expected)
{
  cv::Mat f;
  grey.convertTo(f, CV_32F);
  std::vector<Candidate> best;
  double best_score = -1.0;
  for (double sigma : { 1.0, 1.6, 2.5, 4.0 })
  {
    std::vector<Candidate> c = localMaxima(crossingResponse(f, sigma), std::max(2, static_cast<int>(2 * sigma)));
    std::sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) { return a.strength > b.strength; });
    if (c.empty())
      continue;
    const size_t k = std::min(c.size(), static_cast<size_t>(std::max(1, expected / 2)));
    const double score = c[k - 1].strength;  // median of the expected crossings' strength
    if (score > best_score)
    {
      best_score = score;
      best = c;
    }
  }
  const double keep = 0.25 * best_score;
  best.erase(std::remove_if(best.begin(), best.end(), [keep](const Candidate& c) { return c.strength < keep; }),
             best.end());
  return best;
}

// Lattice of crossings indexed (row, col) relative to the seed.
struct Lattice
{
  std::map<std::pair<int, int>, Vec> pos;
  std::map<std::pair<int, int>, std::pair<Vec, Vec>> axes;  // local (col step, row step) vectors
};

bool initialAxes(const std::vector<Candidate>& c, size_t seed, Vec& ex, Vec& ey)
{
  std::vector<std::pair<double, size_t>> near;
  for (size_t i = 0; i < c.size(); ++i)
    if (i != seed)
      near.push_back({ norm(c[i].p - c[seed].p), i });
  if (near.size() < 2)
    return false;
  std::sort(near.begin(), near.end());
  const Vec a = c[near[0].second].p - c[seed].p;
  const double la = norm(a);
  for (size_t k = 1; k < std::min<size_t>(near.size(), 12); ++k)
  {
    const Vec b = c[near[k].second].p - c[seed].p;
    const double lb = norm(b);
    if (std::abs(dot(a, b)) / (la * lb) < 0.35 && lb < 1.6 * la)
    {
      ex = std::abs(a.x) >= std::abs(b.x) ? a : b;
      ey = std::abs(a.x) >= std::abs(b.x) ? b : a;
      if (ex.x < 0.0)
        ex = -1.0 * ex;
      if (ey.y < 0.0)
        ey = -1.0 * ey;
      return true;
    }
  }
  return false;
}

int nearestCandidate(const std::vector<Candidate>& c, const std::vector<bool>& used, Vec p, double radius)
{
  int best = -1;
  double bd = radius;
  for (size_t i = 0; i < c.size(); ++i)
  {
    const double d = norm(c[i].p - p);
    if (!used[i] && d < bd)
    {
      bd = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

Lattice growLattice(const std::vector<Candidate>& c, Vec centre)
{
  Lattice lat;
  size_t seed = 0;
  for (size_t i = 1; i < c.size(); ++i)
    if (norm(c[i].p - centre) < norm(c[seed].p - centre))
      seed = i;
  Vec ex, ey;
  if (c.empty() || !initialAxes(c, seed, ex, ey))
    return lat;
  std::vector<bool> used(c.size(), false);
  used[seed] = true;
  lat.pos[{ 0, 0 }] = c[seed].p;
  lat.axes[{ 0, 0 }] = { ex, ey };
  std::deque<std::pair<int, int>> queue{ { 0, 0 } };
  const int steps[4][2] = { { 0, 1 }, { 0, -1 }, { 1, 0 }, { -1, 0 } };
  while (!queue.empty())
  {
    const auto id = queue.front();
    queue.pop_front();
    const Vec p = lat.pos[id];
    const auto [ax, ay] = lat.axes[id];
    for (const auto& s : steps)
    {
      const std::pair<int, int> nid{ id.first + s[0], id.second + s[1] };
      if (lat.pos.count(nid))
        continue;
      const Vec step = s[0] != 0 ? static_cast<double>(s[0]) * ay : static_cast<double>(s[1]) * ax;
      const int k = nearestCandidate(c, used, p + step, 0.3 * norm(step));
      if (k < 0)
        continue;
      used[k] = true;
      const Vec actual = c[k].p - p;
      lat.pos[nid] = c[k].p;
      lat.axes[nid] = s[0] != 0 ? std::make_pair(ax, static_cast<double>(s[0]) * actual)
                                : std::make_pair(static_cast<double>(s[1]) * actual, ay);
      queue.push_back(nid);
    }
  }
  return lat;
}

// Bilinear sample; false outside the image.
bool sample(const cv::Mat& f, Vec p, double& out)
{
  if (!(p.x >= 0.0 && p.y >= 0.0 && p.x <= f.cols - 1.001 && p.y <= f.rows - 1.001))
    return false;
  const int u = static_cast<int>(p.x), v = static_cast<int>(p.y);
  const double a = p.x - u, b = p.y - v;
  const float* r0 = f.ptr<float>(v);
  const float* r1 = f.ptr<float>(v + 1);
  out = (1 - b) * ((1 - a) * r0[u] + a * r0[u + 1]) + b * ((1 - a) * r1[u] + a * r1[u + 1]);
  return true;
}

struct Profile
{
  bool ok = false;
  double offset = 0.0;  // line centre along the normal from the sample point (px)
  double depth = 0.0;   // darkness at the centre below the baseline (grey levels)
  double contrast = 0.0;  // baseline level (grey levels)
};

// Centre of the dark line crossing the normal through p, window half-length h.
Profile measureProfile(const cv::Mat& f, Vec p, Vec n, double h)
{
  Profile out;
  const double step = 0.5;
  double centre = 0.0;
  for (int iter = 0; iter < 3; ++iter)
  {
    const int m = static_cast<int>(std::ceil(h / step));
    std::vector<double> t, g;
    for (int k = -m; k <= m; ++k)
    {
      double val;
      if (!sample(f, p + (centre + k * step) * n, val))
        return Profile{};
      t.push_back(k * step);
      g.push_back(val);
    }
    const int ends = std::max(2, m / 4);
    const int count = static_cast<int>(g.size());
    double l = 0.0, r = 0.0;
    for (int k = 0; k < ends; ++k)
    {
      l += g[k];
      r += g[count - 1 - k];
    }
    l /= ends;
    r /= ends;
    const double tl = t[(ends - 1) / 2], tr = t[count - 1 - (ends - 1) / 2];
    double depth = 0.0;
    std::vector<double> d(count);
    for (int k = 0; k < count; ++k)
    {
      const double base = l + (r - l) * (t[k] - tl) / (tr - tl);
      d[k] = base - g[k];
      depth = std::max(depth, d[k]);
    }
    if (depth <= 0.0)
      return Profile{};
    double sw = 0.0, st = 0.0;
    for (int k = ends; k < count - ends; ++k)
    {
      const double w = std::max(0.0, d[k] - 0.15 * depth);
      sw += w;
      st += w * t[k];
    }
    if (sw <= 0.0)
      return Profile{};
    const double shift = st / sw;
    centre += shift;
    out = { std::abs(centre) < h, centre, depth, 0.5 * (l + r) };
    if (std::abs(l - r) > 0.5 * depth)
      out.ok = false;  // one end on something else (a stain, the board edge)
    if (std::abs(shift) < 0.01)
      break;
  }
  return out;
}

// Centres along one line, through its coarse crossings `pts` (in order), away from the crossings.
std::vector<LineSample> followLine(const cv::Mat& f, const std::vector<Vec>& pts, double h, double exclusion,
                                   double overhang)
{
  std::vector<LineSample> out;
  for (const PathPoint& s : linePath(pts, exclusion, overhang))
  {
    const Profile pr = measureProfile(f, s.q, s.n, h);
    if (pr.ok)
      out.push_back({ s.q + pr.offset * s.n, pr.depth });
  }
  dropFaintSamples(out);
  return out;
}

// Local curve of one line near a node: offset along n as a polynomial of the position along e.
struct LocalCurve
{
  Vec origin, e, n;
  Eigen::VectorXd coef;
  bool ok = false;
  double nearest_before = 1e9, nearest_after = 1e9;  // closest centres either side of the origin (px)

  Vec at(double t) const { return origin + t * e + value(t) * n; }
  double value(double t) const
  {
    double v = 0.0;
    for (int k = static_cast<int>(coef.size()) - 1; k >= 0; --k)
      v = v * t + coef[k];
    return v;
  }
  double slope(double t) const
  {
    double v = 0.0;
    for (int k = static_cast<int>(coef.size()) - 1; k >= 1; --k)
      v = v * t + k * coef[k];
    return v;
  }
};

LocalCurve fitLocalCurve(const std::vector<LineSample>& line, Vec origin, Vec e, double reach)
{
  LocalCurve c;
  c.origin = origin;
  c.e = unit(e);
  c.n = perp(c.e);
  std::vector<double> ts, ys;
  for (const LineSample& s : line)
  {
    const double t = dot(s.p - origin, c.e);
    if (std::abs(t) > reach)
      continue;
    ts.push_back(t);
    ys.push_back(dot(s.p - origin, c.n));
    if (t < 0.0)
      c.nearest_before = std::min(c.nearest_before, -t);
    else
      c.nearest_after = std::min(c.nearest_after, t);
  }
  if (ts.size() < 6)
    return c;
  const int degree = 3;
  std::vector<bool> keep(ts.size(), true);
  for (int pass = 0; pass < 2; ++pass)
  {
    Eigen::MatrixXd a(ts.size(), degree + 1);
    Eigen::VectorXd b(ts.size());
    for (size_t i = 0; i < ts.size(); ++i)
    {
      const double w = keep[i] ? 1.0 : 0.0;
      double tk = 1.0;
      const double tn = ts[i] / reach;  // scaled for conditioning
      for (int k = 0; k <= degree; ++k, tk *= tn)
        a(i, k) = w * tk;
      b[i] = w * ys[i];
    }
    Eigen::VectorXd sc = a.colPivHouseholderQr().solve(b);
    c.coef.resize(degree + 1);
    for (int k = 0; k <= degree; ++k)
      c.coef[k] = sc[k] / std::pow(reach, k);
    for (size_t i = 0; i < ts.size(); ++i)
      keep[i] = std::abs(c.value(ts[i]) - ys[i]) < 0.4;
  }
  c.ok = true;
  return c;
}

// Intersection of two local curves (Newton on the two curve parameters).
bool intersect(const LocalCurve& h, const LocalCurve& v, Vec& out)
{
  double s = 0.0, t = 0.0;
  for (int it = 0; it < 20; ++it)
  {
    const Vec r = h.at(s) - v.at(t);
    const Vec js = h.e + h.slope(s) * h.n;
    const Vec jt = -1.0 * (v.e + v.slope(t) * v.n);
    const double det = js.x * jt.y - js.y * jt.x;
    if (std::abs(det) < 1e-9)
      return false;
    const double ds = (r.x * jt.y - r.y * jt.x) / det;
    const double dt = (js.x * r.y - js.y * r.x) / det;
    s -= ds;
    t -= dt;
    if (std::abs(ds) + std::abs(dt) < 1e-6)
      break;
  }
  out = h.at(s);
  return std::isfinite(out.x) && std::isfinite(out.y);
}

// Darkness width of a line (px): area under the darkness over its depth, median of mid-segments.
double lineWidth(const cv::Mat& f, const Lattice& lat, double spacing)
{
  std::vector<double> widths;
  for (const auto& [id, p] : lat.pos)
  {
    auto it = lat.pos.find({ id.first, id.second + 1 });
    if (it == lat.pos.end())
      continue;
    const Vec mid = 0.5 * (p + it->second);
    const Vec n = perp(unit(it->second - p));
    const Profile pr = measureProfile(f, mid, n, 0.3 * spacing);
    if (!pr.ok)
      continue;
    double area = 0.0, depth = 0.0, val;
    for (double t = -0.3 * spacing; t <= 0.3 * spacing; t += 0.25)
      if (sample(f, mid + (pr.offset + t) * n, val))
      {
        area += std::max(0.0, pr.contrast - val) * 0.25;
        depth = std::max(depth, pr.contrast - val);
      }
    if (depth > 0.0)
      widths.push_back(area / depth);
  }
  if (widths.empty())
    return 2.0;
  std::nth_element(widths.begin(), widths.begin() + widths.size() / 2, widths.end());
  return widths[widths.size() / 2];
}

double medianSpacing(const Lattice& lat)
{
  std::vector<double> d;
  for (const auto& [id, p] : lat.pos)
  {
    auto r = lat.pos.find({ id.first, id.second + 1 });
    if (r != lat.pos.end())
      d.push_back(norm(r->second - p));
    auto b = lat.pos.find({ id.first + 1, id.second });
    if (b != lat.pos.end())
      d.push_back(norm(b->second - p));
  }
  if (d.empty())
    return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

std::string latticeProblem(const Lattice& lat, const GridSpec& spec, int& r0, int& c0)
{
  int rmin = 1 << 20, rmax = -(1 << 20), cmin = 1 << 20, cmax = -(1 << 20);
  for (const auto& [id, p] : lat.pos)
  {
    rmin = std::min(rmin, id.first);
    rmax = std::max(rmax, id.first);
    cmin = std::min(cmin, id.second);
    cmax = std::max(cmax, id.second);
  }
  r0 = rmin;
  c0 = cmin;
  const int rows = rmax - rmin + 1, cols = cmax - cmin + 1;
  if (lat.pos.size() < 4)
    return "grid not found: no lattice of line crossings (" + std::to_string(lat.pos.size()) + " crossings linked)";
  if (rows != spec.rows || cols != spec.cols)
  {
    std::ostringstream s;
    s << "grid not found: the crossings found span " << rows << " horizontal x " << cols
      << " vertical lines, expected " << spec.rows << " x " << spec.cols
      << " (--rows/--cols; the whole grid must be in view, rows = lines along the image's u axis)";
    return s.str();
  }
  return "";
}

// Coarse crossings of one line, in order: row line r (horizontal) or column line (vertical).
std::vector<Vec> coarseLine(const Lattice& lat, int index, bool horizontal, int count, int r0, int c0)
{
  std::vector<Vec> pts;
  for (int k = 0; k < count; ++k)
  {
    const std::pair<int, int> id = horizontal ? std::make_pair(index + r0, k + c0) : std::make_pair(k + r0, index + c0);
    auto it = lat.pos.find(id);
    if (it != lat.pos.end())
      pts.push_back(it->second);
  }
  return pts;
}

}  // namespace

namespace grid_detail
{

std::vector<PathPoint> linePath(const std::vector<Vec>& pts, double exclusion, double overhang)
{
  std::vector<PathPoint> out;
  if (pts.size() < 2)
    return out;
  std::vector<Vec> path = pts;
  path.insert(path.begin(), pts[0] + overhang * (pts[0] - pts[1]));
  path.push_back(pts.back() + overhang * (pts.back() - pts[pts.size() - 2]));
  for (size_t s = 0; s + 1 < path.size(); ++s)
  {
    const Vec a = path[s], b = path[s + 1];
    const double len = norm(b - a);
    const Vec dir = unit(b - a), n = perp(dir);
    for (double t = 0.5; t < len; t += 1.0)
    {
      const bool near_a = s > 0 && t < exclusion;
      const bool near_b = s + 2 < path.size() && len - t < exclusion;
      if (!near_a && !near_b)
        out.push_back({ a + t * dir, n });
    }
  }
  return out;
}

void dropFaintSamples(std::vector<LineSample>& samples)
{
  std::vector<double> depths;
  for (const LineSample& s : samples)
    depths.push_back(s.depth);
  if (depths.empty())
    return;
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  const double keep = 0.5 * depths[depths.size() / 2];
  samples.erase(std::remove_if(samples.begin(), samples.end(), [keep](const LineSample& s) { return s.depth < keep; }),
                samples.end());
}

}  // namespace grid_detail

std::string GridDetectionParams::validate() const
{
  if (line_backend != "profile" && line_backend != "visp_me")
    return "line_backend \"" + line_backend + "\": expected \"profile\" or \"visp_me\"";
  return "";
}

namespace
{

// Centres along every line (rows: horizontal lines, cols: vertical), by the back end of `params`;
// returns the exclusion around the crossings (px) the followers kept to.
double followLines(const cv::Mat& grey, const cv::Mat& f, const Lattice& lat, const GridSpec& spec, int r0, int c0,
                 const GridDetectionParams& params, double spacing, std::vector<std::vector<LineSample>>& rows,
                 std::vector<std::vector<LineSample>>& cols)
{
  const double width = lineWidth(f, lat, spacing);
  const double h = std::min(0.35 * spacing, 1.2 * width + 3.0);
  const double exclusion = 0.6 * width + 2.5;
  if (params.line_backend == "visp_me")
  {
    // ViSP reads the pixels in place (never writes them)
    const cv::Mat g = grey.isContinuous() ? grey : grey.clone();
    const vpImage<unsigned char> image(const_cast<unsigned char*>(g.ptr<unsigned char>(0)),
                                       static_cast<unsigned int>(g.rows), static_cast<unsigned int>(g.cols), false);
    for (int r = 0; r < spec.rows; ++r)
      rows[r] = followLineMovingEdges(image, coarseLine(lat, r, true, spec.cols, r0, c0), width, exclusion, 0.4,
                                      params.me_interpolate);
    for (int c = 0; c < spec.cols; ++c)
      cols[c] = followLineMovingEdges(image, coarseLine(lat, c, false, spec.rows, r0, c0), width, exclusion, 0.4,
                                      params.me_interpolate);
  }
  else
  {
    for (int r = 0; r < spec.rows; ++r)
      rows[r] = followLine(f, coarseLine(lat, r, true, spec.cols, r0, c0), h, exclusion, 0.4);
    for (int c = 0; c < spec.cols; ++c)
      cols[c] = followLine(f, coarseLine(lat, c, false, spec.rows, r0, c0), h, exclusion, 0.4);
  }
  return exclusion;
}

}  // namespace

GridDetection detectGrid(const cv::Mat& grey_in, const GridSpec& spec, const GridDetectionParams& params)
{
  GridDetection det;
  det.width = grey_in.cols;
  det.height = grey_in.rows;
  if (grey_in.empty())
  {
    det.problem = "image is empty";
    return det;
  }
  const std::string why = spec.validate();
  if (!why.empty())
  {
    det.problem = "grid: " + why;
    return det;
  }
  const std::string bad_params = params.validate();
  if (!bad_params.empty())
  {
    det.problem = "detection: " + bad_params;
    return det;
  }
  cv::Mat grey = grey_in;
  if (grey.channels() != 1)
    cv::cvtColor(grey_in, grey, cv::COLOR_BGR2GRAY);
  const std::vector<Candidate> crossings = findCrossings(grey, spec.rows * spec.cols);
  const Lattice lat = growLattice(crossings, { 0.5 * (grey.cols - 1), 0.5 * (grey.rows - 1) });
  int r0 = 0, c0 = 0;
  det.problem = latticeProblem(lat, spec, r0, c0);
  for (int r = 0; r < spec.rows; ++r)
    for (int c = 0; c < spec.cols; ++c)
      det.nodes.push_back({ r, c, false, {}, {} });
  if (!det.problem.empty())
    return det;

  cv::Mat f;
  grey.convertTo(f, CV_32F);
  const double spacing = medianSpacing(lat);
  std::vector<std::vector<LineSample>> rows(spec.rows), cols(spec.cols);
  const double exclusion = followLines(grey, f, lat, spec, r0, c0, params, spacing, rows, cols);
  const double evidence = std::max(0.25 * spacing, exclusion + 3.0);
  for (GridNode& node : det.nodes)
  {
    auto it = lat.pos.find({ node.row + r0, node.col + c0 });
    auto ax = lat.axes.find({ node.row + r0, node.col + c0 });
    if (it == lat.pos.end())
      continue;
    // 2.5 spacings: the centres of several segments average the profile noise out, and a cubic still
    // follows a distorted line over them (measured: 0.009 / 0.021 / 0.046 px RMS at 640 / 352 / 176 px
    // width against 0.015 / 0.032 / 0.10 within 1.2 spacings)
    const double reach = 2.5 * spacing;
    const LocalCurve hc = fitLocalCurve(rows[node.row], it->second, ax->second.first, reach);
    const LocalCurve vc = fitLocalCurve(cols[node.col], it->second, ax->second.second, reach);
    if (!hc.ok || !vc.ok)
      continue;
    const bool supported = hc.nearest_before < evidence && hc.nearest_after < evidence &&
                           vc.nearest_before < evidence && vc.nearest_after < evidence;
    Vec q;
    if (supported && intersect(hc, vc, q) && norm(q - it->second) < 0.25 * spacing)
    {
      node.found = true;
      node.measured = { q.x, q.y };
    }
  }
  return det;
}

}  // namespace ceiling_lamp_nav
