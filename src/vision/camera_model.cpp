#include "ceiling_lamp_nav/vision/camera_model.h"

#include "ceiling_lamp_nav/config/yaml_reader.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{

std::string CameraModel::validate() const
{
  std::ostringstream why;
  if (width <= 0 || height <= 0)
    why << "image size " << width << "x" << height << " is not positive; ";
  const double all[] = { fx, fy, cx, cy, k1, k2, p1, p2, k3, pfx, pfy, pcx, pcy };
  for (double a : all)
    if (!std::isfinite(a))
    {
      why << "a coefficient is not finite; ";
      break;
    }
  if (!(fx > 0.0) || !(fy > 0.0))
    why << "K focal lengths fx=" << fx << " fy=" << fy << " must be positive; ";
  if (!(pfx > 0.0) || !(pfy > 0.0))
    why << "P focal lengths fx'=" << pfx << " fy'=" << pfy << " must be positive; ";
  std::string s = why.str();
  if (s.size() >= 2)
    s.resize(s.size() - 2);
  return s;
}

bool CameraModel::isDistortionFree() const
{
  return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && k3 == 0.0;
}

Point2d CameraModel::normalizedToRaw(const Point2d& n) const
{
  const double x = n.x, y = n.y;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  return { fx * xd + cx, fy * yd + cy };
}

Point2d CameraModel::rawToNormalized(const Point2d& raw) const
{
  const double xd = (raw.x - cx) / fx;
  const double yd = (raw.y - cy) / fy;
  if (isDistortionFree())
    return { xd, yd };
  // Newton iterations on the forward model (converges where the model is monotonic, i.e. inside
  // the lens' field of view; fixed-point iteration as OpenCV does stalls for strong barrel k1).
  double x = xd, y = yd;
  for (int it = 0; it < 30; ++it)
  {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);  // d radial / d r2
    const double fxv = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) - xd;
    const double fyv = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y - yd;
    const double j11 = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
    const double j12 = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    const double j21 = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    const double j22 = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
    const double det = j11 * j22 - j12 * j21;
    if (std::abs(det) < 1e-12)
      break;
    const double dx = (j22 * fxv - j12 * fyv) / det;
    const double dy = (-j21 * fxv + j11 * fyv) / det;
    x -= dx;
    y -= dy;
    if (dx * dx + dy * dy < 1e-24)
      break;
  }
  return { x, y };
}

Point2d CameraModel::rectifiedToNormalized(const Point2d& r) const
{
  return { (r.x - pcx) / pfx, (r.y - pcy) / pfy };
}

Point2d CameraModel::normalizedToRectified(const Point2d& n) const
{
  return { pfx * n.x + pcx, pfy * n.y + pcy };
}

CameraModel CameraModel::scaled(double s) const
{
  CameraModel m = *this;
  m.width = static_cast<int>(std::lround(width * s));
  m.height = static_cast<int>(std::lround(height * s));
  // pixel centres at integer coordinates: u' + 0.5 = s (u + 0.5)
  m.fx = fx * s;
  m.fy = fy * s;
  m.cx = (cx + 0.5) * s - 0.5;
  m.cy = (cy + 0.5) * s - 0.5;
  m.pfx = pfx * s;
  m.pfy = pfy * s;
  m.pcx = (pcx + 0.5) * s - 0.5;
  m.pcy = (pcy + 0.5) * s - 0.5;
  return m;
}

bool CameraModel::operator==(const CameraModel& o) const
{
  return width == o.width && height == o.height && fx == o.fx && fy == o.fy && cx == o.cx && cy == o.cy &&
         k1 == o.k1 && k2 == o.k2 && p1 == o.p1 && p2 == o.p2 && k3 == o.k3 && pfx == o.pfx && pfy == o.pfy &&
         pcx == o.pcx && pcy == o.pcy;
}

namespace
{
//! The `data` of a camera_calibration matrix {rows, cols, data}, at least min_size numbers.
std::vector<double> readMatrix(const YamlMap& root, const std::string& key, size_t min_size)
{
  std::vector<double> v;
  if (!root.has(key))
  {
    root.error(key, "missing required key", root.node().Mark());
    return v;
  }
  const YamlMap m = root.mapping(key);
  const YAML::Node data = m.child("data");
  if (!data.IsDefined() || !data.IsSequence())
  {
    m.error("data", data.IsDefined() ? "expected a list of numbers, got " + describeYaml(data) : "missing required key",
            data.IsDefined() ? m.keyMark("data") : m.node().Mark());
    return v;
  }
  for (std::size_t i = 0; i < data.size(); ++i)
  {
    double x = 0.0;
    const std::optional<bool> ok = parseYamlNumber(data[i], &x);
    if (!ok || !*ok)
    {
      m.error("data", "element " + std::to_string(i) + ": expected a finite number, got " + describeYaml(data[i]));
      return {};
    }
    v.push_back(x);
  }
  if (v.size() < min_size)
  {
    m.error("data", "has " + std::to_string(v.size()) + " values, expected " + std::to_string(min_size));
    return {};
  }
  return v;
}

void readIntrinsics(const YamlMap& root, CameraModel& m)
{
  long long w = 0, h = 0;
  root.integer("image_width", w, true, NumberRule::positive());
  root.integer("image_height", h, true, NumberRule::positive());
  m.width = static_cast<int>(w);
  m.height = static_cast<int>(h);
  const auto k = readMatrix(root, "camera_matrix", 9);
  if (!k.empty())
  {
    m.fx = k[0];
    m.cx = k[2];
    m.fy = k[4];
    m.cy = k[5];
  }
  const std::string model = root.stringOr("distortion_model", "plumb_bob");
  if (model != "plumb_bob" && model != "rational_polynomial")
    root.error("distortion_model", "'" + model + "' is not supported (plumb_bob)");
  if (root.has("distortion_coefficients"))
  {
    const auto d = readMatrix(root, "distortion_coefficients", 0);
    double* const dst[] = { &m.k1, &m.k2, &m.p1, &m.p2, &m.k3 };
    for (size_t i = 0; i < d.size() && i < 5; ++i)
      *dst[i] = d[i];
  }
  if (!root.has("projection_matrix"))
  {
    m.pfx = m.fx;
    m.pfy = m.fy;
    m.pcx = m.cx;
    m.pcy = m.cy;
    return;
  }
  const auto pm = readMatrix(root, "projection_matrix", 12);
  if (pm.empty())
    return;
  m.pfx = pm[0];
  m.pcx = pm[2];
  m.pfy = pm[5];
  m.pcy = pm[6];
}
}  // namespace

CameraModel loadCameraYaml(const std::string& path)
{
  YamlProblems problems(path);
  const YAML::Node root = loadYamlFile(path, problems);
  CameraModel m;
  if (root.IsDefined() && !root.IsMap())
    problems.fileError("expected a camera_calibration mapping, got " + describeYaml(root));
  if (problems.ok())
    readIntrinsics(YamlMap(root, "", problems), m);
  if (problems.ok())
  {
    const std::string err = m.validate();
    if (!err.empty())
      problems.fileError(err);
  }
  if (!problems.ok())
    throw std::runtime_error(problems.joinedErrors());
  return m;
}

}  // namespace ceiling_lamp_nav
