#include "ceiling_lamp_nav/vision/error_map.h"

#include "ceiling_lamp_nav/config/yaml_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{

namespace
{
const char* const kMatrixKeys[] = { "error_u", "error_v" };

//! First non-finite element of `e`, or -1.
long firstNonFinite(const std::vector<float>& e)
{
  for (std::size_t i = 0; i < e.size(); ++i)
    if (!std::isfinite(e[i]))
      return static_cast<long>(i);
  return -1;
}

//! Bilinear read of a width x height row-major table, clamped to the border pixels.
double bilinear(const std::vector<float>& t, int width, int height, double u, double v)
{
  u = std::clamp(u, 0.0, static_cast<double>(width - 1));
  v = std::clamp(v, 0.0, static_cast<double>(height - 1));
  const int x0 = std::min(static_cast<int>(u), std::max(0, width - 2));
  const int y0 = std::min(static_cast<int>(v), std::max(0, height - 2));
  const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
  const double fx = u - x0, fy = v - y0;
  const auto at = [&](int x, int y) { return static_cast<double>(t[static_cast<std::size_t>(y) * width + x]); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
}

// --- fast path for the two large matrices ----------------------------------------------------

//! One matrix's `data: [...]` found in the text: where its numbers lie and what they are.
struct FastData
{
  bool found = false;
  std::vector<float> values;
};

//! Parses the numbers of a flow list starting after `open` (the '['), up to its ']', and blanks
//! them in `text` (newlines kept, so yaml-cpp's line numbers stay right and it sees `[ ]`).
//! Anything but finite plain numbers: nothing is blanked and yaml-cpp reads the list.
FastData parseFlowNumbers(std::string& text, std::size_t open)
{
  FastData out;
  const std::size_t close = text.find(']', open);
  if (close == std::string::npos)
    return out;  // let yaml-cpp report the broken list
  out.found = true;
  out.values.reserve((close - open) / 7);
  const char* p = text.data() + open + 1;
  const char* const end = text.data() + close;
  while (p < end)
  {
    while (p < end && (*p == ' ' || *p == ',' || *p == '\n' || *p == '\r' || *p == '\t'))
      ++p;
    if (p >= end)
      break;
    float x = 0.0f;
    const auto r = std::from_chars(p, end, x);
    const char* tok_end = r.ptr;
    if (r.ec != std::errc() || (tok_end < end && std::string(" ,\n\r\t").find(*tok_end) == std::string::npos) ||
        !std::isfinite(x))
      return {};  // not the plain layout saveErrorMap writes: yaml-cpp reads it and names the problem
    out.values.push_back(x);
    p = tok_end;
  }
  for (std::size_t i = open + 1; i < close; ++i)
    if (text[i] != '\n')
      text[i] = ' ';
  return out;
}

//! Finds `KEY:` at the start of a line and the `data: [` of its mapping (the layout
//! saveErrorMap writes); parses and blanks its numbers. Not found: yaml-cpp reads it.
FastData extractMatrix(std::string& text, const std::string& key)
{
  std::size_t line = text.compare(0, key.size() + 1, key + ":") == 0 ? 0 : text.find("\n" + key + ":");
  if (line == std::string::npos)
    return {};
  // The mapping's own lines are indented; its `data:` must come before the next top-level key.
  for (line = text.find('\n', line + 1); line != std::string::npos; line = text.find('\n', line + 1))
  {
    const std::size_t first = text.find_first_not_of(" \t", line + 1);
    if (first == std::string::npos || first == line + 1)
      return {};
    if (text.compare(first, 5, "data:") == 0)
    {
      const std::size_t open = text.find_first_not_of(" \t", first + 5);
      if (open == std::string::npos || text[open] != '[')
        return {};
      return parseFlowNumbers(text, open);
    }
  }
  return {};
}

// --- the header, through the config area's reader ---------------------------------------------

void readCameraMatrix(const YamlMap& root, ErrorMap& m)
{
  if (!root.has("camera_matrix"))
  {
    root.error("camera_matrix", "missing required key", root.node().Mark());
    return;
  }
  const YamlMap cm = root.mapping("camera_matrix");
  const YAML::Node data = cm.child("data");
  if (!data.IsDefined() || !data.IsSequence() || data.size() != 9)
  {
    cm.error("data", data.IsDefined() ? "expected 9 numbers (3x3, row-major), got " + describeYaml(data)
                                      : "missing required key");
    return;
  }
  double k[9] = {};
  for (std::size_t i = 0; i < 9; ++i)
  {
    const std::optional<bool> ok = parseYamlNumber(data[i], &k[i]);
    if (!ok || !*ok)
    {
      cm.error("data", "element " + std::to_string(i) + ": expected a finite number, got " + describeYaml(data[i]));
      return;
    }
  }
  m.fx = k[0];
  m.cx = k[2];
  m.fy = k[4];
  m.cy = k[5];
  if (!(m.fx > 0.0) || !(m.fy > 0.0))
    cm.error("data", "focal lengths fx = " + std::to_string(m.fx) + ", fy = " + std::to_string(m.fy) +
                         " must be positive");
}

void readGrid(const YamlMap& root, ErrorMap& m)
{
  if (!root.has("grid"))
    return;  // provenance only
  const YamlMap g = root.mapping("grid");
  g.checkKeys({ "rows", "cols", "spacing", "distance", "nodes_used" }, UnknownKeyPolicy::WarnIfClose);
  long long rows = 0, cols = 0, used = 0;
  g.integer("rows", rows, false, NumberRule::nonNegative());
  g.integer("cols", cols, false, NumberRule::nonNegative());
  g.integer("nodes_used", used, false, NumberRule::nonNegative());
  m.grid.rows = static_cast<int>(rows);
  m.grid.cols = static_cast<int>(cols);
  m.grid.nodes_used = static_cast<int>(used);
  m.grid.spacing = g.numberOr("spacing", 0.0, NumberRule::nonNegative());
  m.grid.distance = g.numberOr("distance", 0.0, NumberRule::nonNegative());
}

//! One E matrix: rows/cols must be the image's; data from the fast path or from yaml-cpp.
void readErrorMatrix(const YamlMap& root, const std::string& key, FastData& fast, std::vector<float>& out,
                     const ErrorMap& m)
{
  if (!root.has(key))
  {
    root.error(key, "missing required key", root.node().Mark());
    return;
  }
  const YamlMap mm = root.mapping(key);
  long long rows = 0, cols = 0;
  const bool have_rows = mm.integer("rows", rows, true, NumberRule::positive());
  const bool have_cols = mm.integer("cols", cols, true, NumberRule::positive());
  if (have_rows && m.height > 0 && rows != m.height)
    mm.error("rows", std::to_string(rows) + " but image_height is " + std::to_string(m.height));
  if (have_cols && m.width > 0 && cols != m.width)
    mm.error("cols", std::to_string(cols) + " but image_width is " + std::to_string(m.width));
  if (!fast.found)
  {
    const YAML::Node data = mm.child("data");
    if (!data.IsDefined() || !data.IsSequence())
    {
      mm.error("data", data.IsDefined() ? "expected a list of numbers, got " + describeYaml(data)
                                        : "missing required key");
      return;
    }
    fast.values.reserve(data.size());
    for (std::size_t i = 0; i < data.size(); ++i)
    {
      double x = 0.0;
      const std::optional<bool> ok = parseYamlNumber(data[i], &x);
      if (!ok || !*ok)
      {
        mm.error("data", "element " + std::to_string(i) + " (row " + std::to_string(m.width > 0 ? i / m.width : 0) +
                             "): expected a finite number, got " + describeYaml(data[i]),
                 data[i].Mark());
        return;
      }
      fast.values.push_back(static_cast<float>(x));
    }
  }
  const std::size_t want = static_cast<std::size_t>(std::max(0, m.width)) * static_cast<std::size_t>(std::max(0, m.height));
  if (fast.values.size() != want)
  {
    mm.error("data", "has " + std::to_string(fast.values.size()) + " values, expected image_width x image_height = " +
                         std::to_string(want));
    return;
  }
  out = std::move(fast.values);
}

void writeMatrix(std::ostream& os, const char* key, const std::vector<float>& e, int width, int height)
{
  os << key << ":\n  rows: " << height << "\n  cols: " << width << "\n  data: [\n";
  char buf[32];
  std::string line;
  for (int y = 0; y < height; ++y)
  {
    line.assign("    ");
    for (int x = 0; x < width; ++x)
    {
      const float v = e[static_cast<std::size_t>(y) * width + x];
      const int n = std::snprintf(buf, sizeof buf, "%.4f", std::abs(v) < 5e-5f ? 0.0f : v);
      line.append(buf, static_cast<std::size_t>(n));
      if (y + 1 < height || x + 1 < width)
        line.append(x + 1 < width ? ", " : ",");
    }
    os << line << '\n';
  }
  os << "  ]\n";
}
}  // namespace

std::string ErrorMap::validate() const
{
  std::vector<std::string> p;
  if (width < 2 || height < 2)
    p.push_back("image size " + std::to_string(width) + "x" + std::to_string(height) + " (at least 2x2)");
  if (!(std::isfinite(fx) && fx > 0.0 && std::isfinite(fy) && fy > 0.0))
    p.push_back("ideal focal lengths fx " + std::to_string(fx) + ", fy " + std::to_string(fy) + " must be positive");
  if (!std::isfinite(cx) || !std::isfinite(cy))
    p.push_back("ideal principal point is not finite");
  const std::size_t n = static_cast<std::size_t>(std::max(0, width)) * static_cast<std::size_t>(std::max(0, height));
  const std::vector<float>* tables[] = { &error_u, &error_v };
  for (int k = 0; k < 2; ++k)
  {
    if (tables[k]->size() != n)
      p.push_back(std::string(kMatrixKeys[k]) + " has " + std::to_string(tables[k]->size()) + " values, expected " +
                  std::to_string(n));
    else if (const long i = firstNonFinite(*tables[k]); i >= 0)
      p.push_back(std::string(kMatrixKeys[k]) + " is not finite at pixel (" + std::to_string(i % width) + ", " +
                  std::to_string(i / width) + ")");
  }
  std::string out;
  for (const std::string& s : p)
    out += (out.empty() ? "" : "; ") + s;
  return out;
}

Point2d ErrorMap::errorAt(double u, double v) const
{
  return { bilinear(error_u, width, height, u, v), bilinear(error_v, width, height, u, v) };
}

Point2d ErrorMap::rawToIdeal(double u, double v) const
{
  const Point2d e = errorAt(u, v);
  return { u - e.x, v - e.y };
}

Point2d ErrorMap::idealToRaw(double u, double v) const
{
  // Solve raw - E(raw) = ideal by Newton; E is smooth, so a few steps reach 1e-4 px.
  Point2d r{ u, v };
  const double h = 0.5;
  for (int it = 0; it < 30; ++it)
  {
    const Point2d f = rawToIdeal(r.x, r.y);
    const double ru = f.x - u, rv = f.y - v;
    if (std::hypot(ru, rv) < 1e-4)
      return r;
    const Point2d fu = rawToIdeal(r.x + h, r.y), fv = rawToIdeal(r.x, r.y + h);
    const double a = (fu.x - f.x) / h, b = (fv.x - f.x) / h, c = (fu.y - f.y) / h, d = (fv.y - f.y) / h;
    const double det = a * d - b * c;
    if (!(std::abs(det) > 1e-9))
      break;
    r.x -= (d * ru - b * rv) / det;
    r.y -= (-c * ru + a * rv) / det;
  }
  const Point2d f = rawToIdeal(r.x, r.y);
  if (std::hypot(f.x - u, f.y - v) < 1e-3)
    return r;
  return { std::nan(""), std::nan("") };
}

CameraModel ErrorMap::idealCamera() const
{
  CameraModel c;
  c.width = width;
  c.height = height;
  c.fx = c.pfx = fx;
  c.fy = c.pfy = fy;
  c.cx = c.pcx = cx;
  c.cy = c.pcy = cy;
  return c;
}

ErrorMap loadErrorMap(const std::string& path)
{
  YamlProblems problems(path);
  std::optional<std::string> text = readTextFile(path, problems);
  FastData fast[2];
  if (text)
    for (int k = 0; k < 2; ++k)
      fast[k] = extractMatrix(*text, kMatrixKeys[k]);
  const YAML::Node root = text ? parseYamlDocument(*text, problems) : YAML::Node();
  ErrorMap m;
  if (root.IsDefined() && !root.IsMap())
    problems.fileError("expected an error-map mapping, got " + describeYaml(root));
  if (problems.ok())
  {
    const YamlMap top(root, "", problems);
    top.checkKeys({ "image_width", "image_height", "camera_matrix", "grid", "error_u", "error_v" },
                  UnknownKeyPolicy::WarnIfClose);
    long long w = 0, h = 0;
    top.integer("image_width", w, true, NumberRule::positive());
    top.integer("image_height", h, true, NumberRule::positive());
    m.width = static_cast<int>(w);
    m.height = static_cast<int>(h);
    readCameraMatrix(top, m);
    readGrid(top, m);
    readErrorMatrix(top, kMatrixKeys[0], fast[0], m.error_u, m);
    readErrorMatrix(top, kMatrixKeys[1], fast[1], m.error_v, m);
  }
  if (problems.ok())
    if (const std::string err = m.validate(); !err.empty())
      problems.fileError(err);
  if (!problems.ok())
    throw std::runtime_error(problems.joinedErrors());
  return m;
}

void saveErrorMap(const ErrorMap& map, const std::string& path)
{
  if (const std::string err = map.validate(); !err.empty())
    throw std::runtime_error(path + ": error map not written: " + err);
  std::ostringstream os;
  os.precision(10);
  os << "# Grid error map of ceiling_lamp_nav (paper section III-A, eq. 1-4); format: doc/vision.md.\n"
     << "# E = raw - ideal at each raw pixel centre (px): ideal = raw - E(raw).\n"
     << "image_width: " << map.width << "\nimage_height: " << map.height << "\n"
     << "camera_matrix:  # the ideal pinhole intrinsics lamps measured through E are in\n  rows: 3\n  cols: 3\n"
     << "  data: [" << map.fx << ", 0, " << map.cx << ", 0, " << map.fy << ", " << map.cy << ", 0, 0, 1]\n"
     << "grid: {rows: " << map.grid.rows << ", cols: " << map.grid.cols << ", spacing: " << map.grid.spacing
     << ", distance: " << map.grid.distance << ", nodes_used: " << map.grid.nodes_used << "}\n";
  writeMatrix(os, kMatrixKeys[0], map.error_u, map.width, map.height);
  writeMatrix(os, kMatrixKeys[1], map.error_v, map.width, map.height);
  std::ofstream f(path, std::ios::binary);
  if (!f)
    throw std::runtime_error(path + ": cannot open for writing");
  const std::string s = os.str();
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
  if (!f)
    throw std::runtime_error(path + ": write failed");
}

ErrorMap errorMapFromCamera(const CameraModel& lens)
{
  if (const std::string err = lens.validate(); !err.empty())
    throw std::invalid_argument("errorMapFromCamera: " + err);
  ErrorMap m;
  m.width = lens.width;
  m.height = lens.height;
  m.fx = lens.fx;
  m.fy = lens.fy;
  m.cx = lens.cx;
  m.cy = lens.cy;
  const std::size_t n = static_cast<std::size_t>(lens.width) * static_cast<std::size_t>(lens.height);
  m.error_u.resize(n);
  m.error_v.resize(n);
  for (int y = 0; y < lens.height; ++y)
    for (int x = 0; x < lens.width; ++x)
    {
      const Point2d nrm = lens.rawToNormalized({ double(x), double(y) });
      const Point2d back = lens.normalizedToRaw(nrm);
      if (!std::isfinite(nrm.x) || !std::isfinite(nrm.y) || std::hypot(back.x - x, back.y - y) > 1e-3)
        throw std::invalid_argument("errorMapFromCamera: raw pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                                    ") has no undistorted point (beyond the lens's fold)");
      const std::size_t i = static_cast<std::size_t>(y) * lens.width + x;
      m.error_u[i] = static_cast<float>(x - (lens.fx * nrm.x + lens.cx));
      m.error_v[i] = static_cast<float>(y - (lens.fy * nrm.y + lens.cy));
    }
  return m;
}

}  // namespace ceiling_lamp_nav
