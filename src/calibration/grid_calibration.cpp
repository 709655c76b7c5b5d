// The paper's grid calibration (section III-A); method in doc/calibration.md:
//  - ideal image: pinhole projection of the known grid at Z with fx = fy = f and principal point
//    (cx, cy). f, cx, cy, a plumb_bob lens (k1, k2, p1, p2, k3) and each image's board pose
//    (rotation about the optical axis, offset) are fitted jointly to the measured nodes by
//    Levenberg-Marquardt. The lens model is needed only to tell the principal point from the board
//    offset: a pure pinhole shifts both alike, the distortion is centred on the principal point
//    only. f is then the scale at the distortion centre (S at Z spans f S / Z px there);
//  - node errors Delta = measured - ideal (eq. 1-2);
//  - E per raw pixel: eq. 3-4 over the three nearest nodes (per-axis distances), applied to the
//    nodes' residuals to the fitted lens whose smooth error field is added back
//    (options.model_baseline), so that E between nodes follows the lens and at a node equals Delta.
#include "ceiling_lamp_nav/calibration/grid_calibration.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{

std::string GridSpec::validate() const
{
  std::ostringstream why;
  if (rows < 2)
    why << "rows=" << rows << " must be at least 2; ";
  if (cols < 2)
    why << "cols=" << cols << " must be at least 2; ";
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    why << "spacing=" << spacing << " must be a positive length (m); ";
  if (!(distance > 0.0) || !std::isfinite(distance))
    why << "distance=" << distance << " must be a positive length (m); ";
  std::string s = why.str();
  if (s.size() >= 2)
    s.resize(s.size() - 2);
  return s;
}

int GridDetection::foundCount() const
{
  int n = 0;
  for (const GridNode& node : nodes)
    n += node.found ? 1 : 0;
  return n;
}

namespace
{

constexpr int kIntrinsics = 8;  // f, cx, cy, k1, k2, p1, p2, k3

Point2d boardPoint(const GridSpec& spec, int row, int col)
{
  return { (col - 0.5 * (spec.cols - 1)) * spec.spacing, (row - 0.5 * (spec.rows - 1)) * spec.spacing };
}

// Normalized coordinates of a node for a board pose.
Point2d normalizedNode(const GridSpec& spec, double yaw, double tx, double ty, int row, int col)
{
  const Point2d b = boardPoint(spec, row, col);
  const double c = std::cos(yaw), s = std::sin(yaw);
  return { (c * b.x - s * b.y + tx) / spec.distance, (s * b.x + c * b.y + ty) / spec.distance };
}

CameraModel lensOf(const Eigen::VectorXd& p, int width, int height)
{
  CameraModel m;
  m.width = width;
  m.height = height;
  m.fx = m.fy = m.pfx = m.pfy = p[0];
  m.cx = m.pcx = p[1];
  m.cy = m.pcy = p[2];
  m.k1 = p[3];
  m.k2 = p[4];
  m.p1 = p[5];
  m.p2 = p[6];
  m.k3 = p[7];
  return m;
}

struct Observation
{
  int image = 0;
  int row = 0, col = 0;
  Point2d measured;
};

Eigen::VectorXd residuals(const Eigen::VectorXd& p, const std::vector<Observation>& obs, const GridSpec& spec,
                          int width, int height)
{
  const CameraModel lens = lensOf(p, width, height);
  Eigen::VectorXd r(2 * obs.size());
  for (size_t i = 0; i < obs.size(); ++i)
  {
    const int o = kIntrinsics + 3 * obs[i].image;
    const Point2d n = normalizedNode(spec, p[o], p[o + 1], p[o + 2], obs[i].row, obs[i].col);
    const Point2d px = lens.normalizedToRaw(n);
    r[2 * i] = px.x - obs[i].measured.x;
    r[2 * i + 1] = px.y - obs[i].measured.y;
  }
  return r;
}

// Levenberg-Marquardt with a forward-difference Jacobian (a dozen parameters, a few hundred rows).
Eigen::VectorXd levenbergMarquardt(Eigen::VectorXd p, const std::vector<Observation>& obs, const GridSpec& spec,
                                   int width, int height, const std::vector<bool>& fixed)
{
  double lambda = 1e-3;
  Eigen::VectorXd r = residuals(p, obs, spec, width, height);
  for (int it = 0; it < 200; ++it)
  {
    Eigen::MatrixXd j(r.size(), p.size());
    for (int k = 0; k < p.size(); ++k)
    {
      if (fixed[k])
      {
        j.col(k).setZero();
        continue;
      }
      const double h = 1e-6 * std::max(1.0, std::abs(p[k]));
      Eigen::VectorXd q = p;
      q[k] += h;
      j.col(k) = (residuals(q, obs, spec, width, height) - r) / h;
    }
    const Eigen::MatrixXd jtj = j.transpose() * j;
    const Eigen::VectorXd g = j.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries)
    {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
      for (int k = 0; k < p.size(); ++k)
        if (fixed[k])
          a(k, k) = 1.0;
      const Eigen::VectorXd step = a.ldlt().solve(-g);
      const Eigen::VectorXd q = p + step;
      const Eigen::VectorXd rq = residuals(q, obs, spec, width, height);
      if (rq.allFinite() && rq.squaredNorm() < r.squaredNorm())
      {
        const double gain = r.squaredNorm() - rq.squaredNorm();
        p = q;
        r = rq;
        lambda = std::max(1e-9, lambda * 0.3);
        improved = true;
        if (gain < 1e-12 * std::max(1.0, r.squaredNorm()))
          return p;
      }
      else
        lambda *= 10.0;
    }
    if (!improved)
      break;
  }
  return p;
}

double median(std::vector<double> v)
{
  if (v.empty())
    return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Starting values: f from the node spacing near the image centre (where the distortion is
// smallest), principal point at the image centre, pose from the node nearest the centre.
Eigen::VectorXd initialGuess(const std::vector<GridDetection>& dets, const GridSpec& spec)
{
  const int w = dets[0].width, h = dets[0].height;
  const double ccx = 0.5 * (w - 1), ccy = 0.5 * (h - 1);
  std::vector<double> spacing, angle;
  for (const GridDetection& d : dets)
    for (const GridNode& n : d.nodes)
    {
      if (!n.found || n.col + 1 >= spec.cols)
        continue;
      const GridNode& m = d.nodes[n.row * spec.cols + n.col + 1];
      const double mu = 0.5 * (n.measured.x + m.measured.x) - ccx, mv = 0.5 * (n.measured.y + m.measured.y) - ccy;
      if (m.found && std::hypot(mu, mv) < 0.25 * std::min(w, h))
      {
        spacing.push_back(std::hypot(m.measured.x - n.measured.x, m.measured.y - n.measured.y));
        angle.push_back(std::atan2(m.measured.y - n.measured.y, m.measured.x - n.measured.x));
      }
    }
  Eigen::VectorXd p = Eigen::VectorXd::Zero(kIntrinsics + 3 * dets.size());
  p[0] = spacing.empty() ? w : median(spacing) * spec.distance / spec.spacing;
  p[1] = ccx;
  p[2] = ccy;
  for (size_t i = 0; i < dets.size(); ++i)
  {
    const double yaw = median(angle);
    const GridNode* best = nullptr;
    for (const GridNode& n : dets[i].nodes)
      if (n.found && (!best || std::hypot(n.measured.x - ccx, n.measured.y - ccy) <
                                   std::hypot(best->measured.x - ccx, best->measured.y - ccy)))
        best = &n;
    const Point2d b = boardPoint(spec, best->row, best->col);
    const double X = (best->measured.x - ccx) / p[0] * spec.distance;
    const double Y = (best->measured.y - ccy) / p[0] * spec.distance;
    p[kIntrinsics + 3 * i] = yaw;
    p[kIntrinsics + 3 * i + 1] = X - (std::cos(yaw) * b.x - std::sin(yaw) * b.y);
    p[kIntrinsics + 3 * i + 2] = Y - (std::sin(yaw) * b.x + std::cos(yaw) * b.y);
  }
  return p;
}

// Error field of the fitted lens at raw pixel (u, v): raw - ideal; false where the lens model is
// not invertible (beyond the field where its polynomial stays monotonic).
bool modelError(const CameraModel& lens, double u, double v, Point2d& out)
{
  const Point2d n = lens.rawToNormalized({ u, v });
  const double r2 = n.x * n.x + n.y * n.y;
  const double slope = 1.0 + r2 * (3.0 * lens.k1 + r2 * (5.0 * lens.k2 + 7.0 * r2 * lens.k3));
  const Point2d back = lens.normalizedToRaw(n);
  if (!std::isfinite(n.x) || !std::isfinite(n.y) || slope < 0.1 || std::hypot(back.x - u, back.y - v) > 1e-3)
    return false;
  out = { u - (lens.cx + lens.fx * n.x), v - (lens.cy + lens.fy * n.y) };
  return true;
}

struct NodeValue
{
  Point2d at;     // raw position (px)
  Point2d value;  // residual (or Delta) carried by eq. 3-4
};

// Eq. 3-4 on one axis: weights d_j d_k for node i; a node at distance 0 takes its own value.
double weightThree(const std::array<double, 3>& d, const std::array<double, 3>& x, int count)
{
  if (count == 1)
    return x[0];
  if (count == 2)
    return (d[0] + d[1] > 0.0) ? (d[1] * x[0] + d[0] * x[1]) / (d[0] + d[1]) : 0.5 * (x[0] + x[1]);
  const double w0 = d[1] * d[2], w1 = d[0] * d[2], w2 = d[0] * d[1];
  const double den = w0 + w1 + w2;
  if (den > 1e-12)
    return (w0 * x[0] + w1 * x[1] + w2 * x[2]) / den;
  double sum = 0.0;
  int zeros = 0;
  for (int i = 0; i < 3; ++i)
    if (d[i] <= 1e-9)
    {
      sum += x[i];
      ++zeros;
    }
  return zeros ? sum / zeros : (x[0] + x[1] + x[2]) / 3.0;
}

// Eq. 3-4 at (u, v) from the three nearest nodes (Euclidean), skipping node `skip`.
Point2d paperWeighting(const std::vector<NodeValue>& nodes, double u, double v, int skip)
{
  std::array<int, 3> idx{ -1, -1, -1 };
  std::array<double, 3> dist{ 1e300, 1e300, 1e300 };
  for (size_t i = 0; i < nodes.size(); ++i)
  {
    if (static_cast<int>(i) == skip)
      continue;
    const double du = nodes[i].at.x - u, dv = nodes[i].at.y - v;
    double d = du * du + dv * dv;
    int k = static_cast<int>(i);
    for (int s = 0; s < 3; ++s)
      if (d < dist[s])
      {
        std::swap(d, dist[s]);
        std::swap(k, idx[s]);
      }
  }
  const int count = idx[2] >= 0 ? 3 : (idx[1] >= 0 ? 2 : 1);
  std::array<double, 3> du{}, dv{}, xu{}, xv{};
  for (int s = 0; s < count; ++s)
  {
    du[s] = std::abs(u - nodes[idx[s]].at.x);
    dv[s] = std::abs(v - nodes[idx[s]].at.y);
    xu[s] = nodes[idx[s]].value.x;
    xv[s] = nodes[idx[s]].value.y;
  }
  return { weightThree(du, xu, count), weightThree(dv, xv, count) };
}

// The lens' error field on every pixel; where the model cannot be inverted, the nearest valid pixel's.
void modelField(const CameraModel& lens, bool use, cv::Mat& eu, cv::Mat& ev)
{
  eu = cv::Mat::zeros(lens.height, lens.width, CV_64F);
  ev = cv::Mat::zeros(lens.height, lens.width, CV_64F);
  if (!use)
    return;
  cv::Mat invalid = cv::Mat::zeros(lens.height, lens.width, CV_8U);
  for (int v = 0; v < lens.height; ++v)
    for (int u = 0; u < lens.width; ++u)
    {
      Point2d e;
      if (modelError(lens, u, v, e))
      {
        eu.at<double>(v, u) = e.x;
        ev.at<double>(v, u) = e.y;
      }
      else
        invalid.at<uint8_t>(v, u) = 255;
    }
  if (cv::countNonZero(invalid) == 0)
    return;
  cv::Mat dist, labels;
  cv::distanceTransform(invalid, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<cv::Point> where(lens.width * lens.height + 1);
  for (int v = 0; v < lens.height; ++v)
    for (int u = 0; u < lens.width; ++u)
      if (!invalid.at<uint8_t>(v, u))
        where[labels.at<int>(v, u)] = { u, v };
  for (int v = 0; v < lens.height; ++v)
    for (int u = 0; u < lens.width; ++u)
      if (invalid.at<uint8_t>(v, u))
      {
        const cv::Point q = where[labels.at<int>(v, u)];
        eu.at<double>(v, u) = eu.at<double>(q.y, q.x);
        ev.at<double>(v, u) = ev.at<double>(q.y, q.x);
      }
}

ModelResiduals summarize(const std::vector<double>& errors)
{
  ModelResiduals r;
  r.nodes = static_cast<int>(errors.size());
  double s = 0.0;
  for (double e : errors)
  {
    s += e * e;
    r.max = std::max(r.max, e);
  }
  r.rms = errors.empty() ? 0.0 : std::sqrt(s / errors.size());
  return r;
}

std::string checkImages(const std::vector<cv::Mat>& greys, const GridSpec& spec)
{
  const std::string why = spec.validate();
  if (!why.empty())
    return "grid: " + why;
  if (greys.empty())
    return "no image given";
  for (size_t i = 0; i < greys.size(); ++i)
  {
    if (greys[i].empty())
      return "image " + std::to_string(i + 1) + ": is empty";
    if (greys[i].size() != greys[0].size())
      return "image " + std::to_string(i + 1) + ": size " + std::to_string(greys[i].cols) + "x" +
             std::to_string(greys[i].rows) + " differs from the first image's " + std::to_string(greys[0].cols) +
             "x" + std::to_string(greys[0].rows) + " (images of different sizes: one error map per resolution)";
  }
  return "";
}

// E on every pixel and the leave-one-out residuals of E at the nodes.
void buildErrorMap(GridCalibration& out, const GridSpec& spec, const GridCalibrationOptions& options)
{
  const CameraModel& lens = out.plumb_bob;
  cv::Mat eu, ev;
  modelField(lens, options.model_baseline, eu, ev);
  std::vector<NodeValue> nodes;
  for (const GridDetection& d : out.detections)
    for (const GridNode& n : d.nodes)
      if (n.found)
      {
        // the lens field at the node itself (the nearest pixel's where the model is not invertible)
        Point2d base{ 0.0, 0.0 };
        if (options.model_baseline && !modelError(lens, n.measured.x, n.measured.y, base))
        {
          const int pu = std::clamp(static_cast<int>(std::lround(n.measured.x)), 0, lens.width - 1);
          const int pv = std::clamp(static_cast<int>(std::lround(n.measured.y)), 0, lens.height - 1);
          base = { eu.at<double>(pv, pu), ev.at<double>(pv, pu) };
        }
        const Point2d delta = n.error();
        nodes.push_back({ n.measured, { delta.x - base.x, delta.y - base.y } });
      }
  ErrorMap& map = out.error_map;
  map.width = lens.width;
  map.height = lens.height;
  map.fx = map.fy = lens.fx;
  map.cx = lens.cx;
  map.cy = lens.cy;
  map.error_u.resize(static_cast<size_t>(map.width) * map.height);
  map.error_v.resize(map.error_u.size());
  for (int v = 0; v < map.height; ++v)
    for (int u = 0; u < map.width; ++u)
    {
      const Point2d r = paperWeighting(nodes, u, v, -1);
      map.error_u[static_cast<size_t>(v) * map.width + u] = static_cast<float>(eu.at<double>(v, u) + r.x);
      map.error_v[static_cast<size_t>(v) * map.width + u] = static_cast<float>(ev.at<double>(v, u) + r.y);
    }
  map.grid = { spec.rows, spec.cols, spec.spacing, spec.distance, static_cast<int>(nodes.size()) };
  std::vector<double> loo;
  for (size_t i = 0; i < nodes.size(); ++i)
  {
    const Point2d r = paperWeighting(nodes, nodes[i].at.x, nodes[i].at.y, static_cast<int>(i));
    loo.push_back(std::hypot(r.x - nodes[i].value.x, r.y - nodes[i].value.y));
  }
  out.error_map_residuals = summarize(loo);
}

// f, principal point, plumb_bob lens and board poses by Levenberg-Marquardt, with one robust refit.
Eigen::VectorXd fitJointly(const std::vector<GridDetection>& detections, const std::vector<Observation>& obs,
                           const GridSpec& spec, const GridCalibrationOptions& options)
{
  const int w = detections[0].width, h = detections[0].height;
  const Eigen::VectorXd start = initialGuess(detections, spec);
  std::vector<bool> fixed(start.size(), false);
  fixed[7] = options.radial_coefficients < 3;  // k3
  // The principal point rests on the distortion's higher orders (decentring and tangential terms
  // agree to first order), so a few bad nodes move it far: fit, drop the nodes beyond 3 robust
  // sigmas (and 0.1 px), fit again from there.
  Eigen::VectorXd p = levenbergMarquardt(start, obs, spec, w, h, fixed);
  {
    const Eigen::VectorXd r0 = residuals(p, obs, spec, w, h);
    std::vector<double> norms;
    for (size_t i = 0; i < obs.size(); ++i)
      norms.push_back(std::hypot(r0[2 * i], r0[2 * i + 1]));
    const double gate = std::max(0.1, 3.0 * 1.4826 * median(norms));
    std::vector<Observation> inliers;
    for (size_t i = 0; i < obs.size(); ++i)
      if (norms[i] <= gate)
        inliers.push_back(obs[i]);
    if (inliers.size() < obs.size() && inliers.size() >= static_cast<size_t>(options.min_nodes))
      p = levenbergMarquardt(p, inliers, spec, w, h, fixed);
  }
  return p;
}

}  // namespace

Point2d idealNode(const GridSpec& spec, const BoardPose& pose, double f, double cx, double cy, int row, int col)
{
  const Point2d n = normalizedNode(spec, pose.yaw, pose.x, pose.y, row, col);
  return { cx + f * n.x, cy + f * n.y };
}

BoardPose fitBoardPose(const std::vector<GridNode>& nodes, const std::vector<Point2d>& points,
                       const GridSpec& spec, double f, double cx, double cy)
{
  // camera-plane metres a_i = R b_i + t: rotation from the centred cross-covariance, then t
  std::vector<Point2d> a, b;
  size_t k = 0;
  for (const GridNode& n : nodes)
  {
    if (!n.found)
      continue;
    if (k >= points.size())
      break;
    a.push_back({ (points[k].x - cx) / f * spec.distance, (points[k].y - cy) / f * spec.distance });
    b.push_back(boardPoint(spec, n.row, n.col));
    ++k;
  }
  BoardPose pose;
  if (a.empty())
    return pose;
  Point2d ma, mb;
  for (size_t i = 0; i < a.size(); ++i)
  {
    ma = { ma.x + a[i].x / a.size(), ma.y + a[i].y / a.size() };
    mb = { mb.x + b[i].x / a.size(), mb.y + b[i].y / a.size() };
  }
  double sdot = 0.0, scross = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
  {
    const double bx = b[i].x - mb.x, by = b[i].y - mb.y, ax = a[i].x - ma.x, ay = a[i].y - ma.y;
    sdot += bx * ax + by * ay;
    scross += bx * ay - by * ax;
  }
  pose.yaw = std::atan2(scross, sdot);
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  pose.x = ma.x - (c * mb.x - s * mb.y);
  pose.y = ma.y - (s * mb.x + c * mb.y);
  return pose;
}

GridCalibration calibrateGrid(const std::vector<cv::Mat>& greys, const GridSpec& spec,
                              const GridCalibrationOptions& options)
{
  GridCalibration out;
  out.problem = checkImages(greys, spec);
  if (!out.problem.empty())
    return out;
  std::vector<GridDetection> detections;
  for (const cv::Mat& grey : greys)
    detections.push_back(detectGrid(grey, spec, options.detection));
  return calibrateDetections(detections, spec, options);
}

GridCalibration calibrateDetections(const std::vector<GridDetection>& detections, const GridSpec& spec,
                                    const GridCalibrationOptions& options)
{
  GridCalibration out;
  out.problem = spec.validate();
  if (detections.empty())
    out.problem = "no image given";
  if (!out.problem.empty())
    return out;
  std::vector<Observation> obs;
  for (size_t i = 0; i < detections.size(); ++i)
  {
    const GridDetection& d = detections[i];
    const std::string which = "image " + std::to_string(i + 1) + ": ";
    if (!d.problem.empty())
      out.problem = which + d.problem;
    else if (d.width != detections[0].width || d.height != detections[0].height)
      out.problem = which + "size " + std::to_string(d.width) + "x" + std::to_string(d.height) +
                    " differs from the first image's " + std::to_string(detections[0].width) + "x" +
                    std::to_string(detections[0].height) + " (images of different sizes: one error map per resolution)";
    else if (d.foundCount() < options.min_nodes)
      out.problem = which + "too few nodes: " + std::to_string(d.foundCount()) + " found, at least " +
                    std::to_string(options.min_nodes) + " needed";
    out.detections.push_back(d);
    if (!out.problem.empty())
      return out;
    for (const GridNode& n : d.nodes)
      if (n.found)
        obs.push_back({ static_cast<int>(i), n.row, n.col, n.measured });
  }
  const int w = detections[0].width, h = detections[0].height;
  const Eigen::VectorXd p = fitJointly(out.detections, obs, spec, options);
  out.plumb_bob = lensOf(p, w, h);
  std::vector<double> model_errors;
  const Eigen::VectorXd r = residuals(p, obs, spec, w, h);
  for (size_t i = 0; i < obs.size(); ++i)
    model_errors.push_back(std::hypot(r[2 * i], r[2 * i + 1]));
  out.plumb_bob_residuals = summarize(model_errors);
  for (size_t i = 0; i < out.detections.size(); ++i)
  {
    const BoardPose pose{ p[kIntrinsics + 3 * i], p[kIntrinsics + 3 * i + 1], p[kIntrinsics + 3 * i + 2] };
    out.poses.push_back(pose);
    for (GridNode& n : out.detections[i].nodes)
      n.ideal = idealNode(spec, pose, p[0], p[1], p[2], n.row, n.col);
  }
  buildErrorMap(out, spec, options);
  if (options.visp)
    out.visp = fitVispCamera(out, spec);
  return out;
}

void savePlumbBobYaml(const CameraModel& m, const std::string& camera_name, const std::string& path)
{
  std::ofstream f(path);
  if (!f)
    throw std::runtime_error(path + ": cannot open for writing");
  f << std::setprecision(10);
  f << "# plumb_bob fit of the calibration grid's nodes (calibrate_grid); P = the ideal intrinsics of\n"
       "# the error map written beside it, so both models rectify to the same pixel frame.\n";
  f << "image_width: " << m.width << "\nimage_height: " << m.height << "\ncamera_name: " << camera_name << "\n";
  f << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << m.fx << ", 0.0, " << m.cx << ", 0.0, " << m.fy << ", "
    << m.cy << ", 0.0, 0.0, 1.0]\n";
  f << "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [" << m.k1 << ", "
    << m.k2 << ", " << m.p1 << ", " << m.p2 << ", " << m.k3 << "]\n";
  f << "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]\n";
  f << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [" << m.pfx << ", 0.0, " << m.pcx << ", 0.0, 0.0, "
    << m.pfy << ", " << m.pcy << ", 0.0, 0.0, 0.0, 1.0, 0.0]\n";
  if (!f)
    throw std::runtime_error(path + ": write failed");
}

cv::Mat drawCalibration(const cv::Mat& grey, const GridDetection& detection, double arrow_scale)
{
  cv::Mat colour;
  if (grey.channels() == 1)
    cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
  else
    colour = grey.clone();
  for (const GridNode& n : detection.nodes)
  {
    if (!n.found)
      continue;
    const cv::Point2d m(n.measured.x, n.measured.y);
    const Point2d e = n.error();
    cv::arrowedLine(colour, m, m - arrow_scale * cv::Point2d(e.x, e.y), cv::Scalar(0, 0, 255), 1, cv::LINE_AA, 0, 0.2);
    cv::circle(colour, m, 2, cv::Scalar(0, 200, 0), 1, cv::LINE_AA);
  }
  return colour;
}

}  // namespace ceiling_lamp_nav
