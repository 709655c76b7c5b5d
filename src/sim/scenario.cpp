// Scenario file loading. Every problem found is collected (file, key path, what is wrong, the
// offending value) and reported together in one ScenarioError, so a user editing a scenario sees
// all mistakes at once, as check_map does for maps.

#include "ceiling_lamp_nav/sim/scenario.h"

#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <yaml-cpp/yaml.h>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace ceiling_lamp_nav
{

namespace
{

bool fileExists(const std::string& p)
{
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string dirName(const std::string& p)
{
  const size_t s = p.find_last_of('/');
  if (s == std::string::npos)
    return ".";
  return s == 0 ? "/" : p.substr(0, s);
}

std::string stem(const std::string& p)
{
  const size_t s = p.find_last_of('/');
  std::string b = s == std::string::npos ? p : p.substr(s + 1);
  const size_t d = b.find_last_of('.');
  return d == std::string::npos ? b : b.substr(0, d);
}

//! map[key] when map is a mapping holding key, else an undefined node (never a zombie whose
//! type queries throw).
YAML::Node child(const YAML::Node& map, const std::string& key)
{
  if (!map.IsDefined() || !map.IsMap())
    return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node c = map[key];
  return c.IsDefined() ? c : YAML::Node(YAML::NodeType::Undefined);
}

std::string quote(const YAML::Node& n)
{
  if (!n.IsDefined() || n.IsNull())
    return "null";
  if (n.IsScalar())
    return "'" + n.Scalar() + "'";
  return n.IsSequence() ? "a list" : "a mapping";
}

//! Collects problems as "FILE: key: what (line N)".
class Reader
{
public:
  Reader(std::string file, std::string base_dir, std::vector<std::string> roots)
    : file_(std::move(file)), base_dir_(std::move(base_dir)), roots_(std::move(roots))
  {
  }

  void error(const std::string& key, const std::string& what, const YAML::Node& at = YAML::Node())
  {
    std::ostringstream s;
    s << file_ << ": " << key << ": " << what;
    if (at.IsDefined() && at.Mark().line >= 0)
      s << " (line " << at.Mark().line + 1 << ")";
    errors_.push_back(s.str());
  }

  //! Reports keys of a mapping that the schema does not know (usually typos).
  void allowKeys(const YAML::Node& map, const std::string& where, const std::set<std::string>& allowed)
  {
    if (!map.IsDefined() || !map.IsMap())
      return;
    for (const auto& kv : map)
    {
      const std::string k = kv.first.as<std::string>("");
      if (!allowed.count(k))
      {
        std::string list;
        for (const auto& a : allowed)
          list += (list.empty() ? "" : ", ") + a;
        error(where.empty() ? k : where + "." + k, "unknown key (expected one of: " + list + ")", kv.first);
      }
    }
  }

  bool isMap(const YAML::Node& n, const std::string& key)
  {
    if (!n.IsDefined() || n.IsNull())
      return false;
    if (!n.IsMap())
    {
      error(key, "expected a mapping, got " + quote(n), n);
      return false;
    }
    return true;
  }

  //! A number at map[key]; `def` when absent. `check` returns empty or what is wrong.
  double number(const YAML::Node& map, const std::string& key, const std::string& path, double def,
                const char* need = nullptr, bool (*ok)(double) = nullptr)
  {
    const YAML::Node n = child(map, key);
    if (!n.IsDefined() || n.IsNull())
      return def;
    double v = 0.0;
    try
    {
      if (!n.IsScalar())
        throw YAML::Exception(YAML::Mark(), "");
      v = n.as<double>();
    }
    catch (const YAML::Exception&)
    {
      error(path, "expected a number, got " + quote(n), n);
      return def;
    }
    if (!std::isfinite(v))
    {
      error(path, "must be finite, got " + quote(n), n);
      return def;
    }
    if (ok && !ok(v))
    {
      error(path, std::string("must be ") + need + ", got " + quote(n), n);
      return def;
    }
    return v;
  }

  std::string string(const YAML::Node& map, const std::string& key, const std::string& path, const std::string& def)
  {
    const YAML::Node n = child(map, key);
    if (!n.IsDefined() || n.IsNull())
      return def;
    if (!n.IsScalar())
    {
      error(path, "expected a string, got " + quote(n), n);
      return def;
    }
    return n.Scalar();
  }

  bool boolean(const YAML::Node& map, const std::string& key, const std::string& path, bool def)
  {
    const YAML::Node n = child(map, key);
    if (!n.IsDefined() || n.IsNull())
      return def;
    try
    {
      return n.as<bool>();
    }
    catch (const YAML::Exception&)
    {
      error(path, "expected true or false, got " + quote(n), n);
      return def;
    }
  }

  //! An angle from `key` (rad) or `key_deg` (deg); nullopt when neither is there.
  std::optional<double> angle(const YAML::Node& map, const std::string& key, const std::string& path)
  {
    if (!map.IsDefined() || !map.IsMap())
      return std::nullopt;
    const bool rad = map[key].IsDefined(), deg = map[key + "_deg"].IsDefined();
    if (rad && deg)
      error(path, "give either " + key + " (rad) or " + key + "_deg, not both", map[key]);
    if (rad)
      return number(map, key, path, 0.0);
    if (deg)
      return number(map, key + "_deg", path + "_deg", 0.0) * M_PI / 180.0;
    return std::nullopt;
  }

  //! A relative path resolved against the roots, then the scenario's folder and its parents.
  std::string resolve(const std::string& rel, const std::string& key, const YAML::Node& at)
  {
    if (!rel.empty() && rel[0] == '/')
    {
      if (!fileExists(rel))
        error(key, "file '" + rel + "' does not exist", at);
      return rel;
    }
    std::vector<std::string> bases = roots_;
    std::string d = base_dir_;
    for (int i = 0; i < 6; ++i)
    {
      bases.push_back(d);
      if (d == "/" || d == ".")
        break;
      d = dirName(d);
    }
    for (const std::string& b : bases)
      if (fileExists(b + "/" + rel))
        return b + "/" + rel;
    std::string searched;
    for (const std::string& b : bases)
      searched += (searched.empty() ? "" : ", ") + b;
    error(key, "file '" + rel + "' not found (searched " + searched + ")", at);
    return "";
  }

  const std::vector<std::string>& errors() const { return errors_; }
  const std::string& file() const { return file_; }

private:
  std::string file_, base_dir_;
  std::vector<std::string> roots_;
  std::vector<std::string> errors_;
};

bool positive(double v) { return v > 0.0; }
bool nonNegative(double v) { return v >= 0.0; }
bool fraction(double v) { return v >= 0.0 && v <= 1.0; }
bool relativeError(double v) { return v > -0.5 && v < 0.5; }

PixelFormat readEncoding(Reader& r, const YAML::Node& cam)
{
  const std::string e = r.string(cam, "encoding", "camera.encoding", "mono8");
  const std::optional<PixelFormat> f = parseEncoding(e);
  if (!f)
  {
    r.error("camera.encoding", "'" + e + "' is not one of mono8, yuv422, yuv422_yuy2, rgb8, bgr8", cam["encoding"]);
    return PixelFormat::Mono8;
  }
  return *f;
}

CameraModel readIntrinsics(Reader& r, const YAML::Node& n)
{
  CameraModel m = scenarioDefaultLens();
  r.allowKeys(n, "camera.intrinsics", { "width", "height", "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3" });
  m.width = static_cast<int>(r.number(n, "width", "camera.intrinsics.width", m.width, "positive", positive));
  m.height = static_cast<int>(r.number(n, "height", "camera.intrinsics.height", m.height, "positive", positive));
  m.fx = r.number(n, "fx", "camera.intrinsics.fx", m.fx, "positive", positive);
  m.fy = r.number(n, "fy", "camera.intrinsics.fy", m.fx, "positive", positive);
  m.cx = r.number(n, "cx", "camera.intrinsics.cx", (m.width - 1) / 2.0);
  m.cy = r.number(n, "cy", "camera.intrinsics.cy", (m.height - 1) / 2.0);
  m.k1 = r.number(n, "k1", "camera.intrinsics.k1", m.k1);
  m.k2 = r.number(n, "k2", "camera.intrinsics.k2", m.k2);
  m.p1 = r.number(n, "p1", "camera.intrinsics.p1", m.p1);
  m.p2 = r.number(n, "p2", "camera.intrinsics.p2", m.p2);
  m.k3 = r.number(n, "k3", "camera.intrinsics.k3", m.k3);
  m.pfx = m.fx;
  m.pfy = m.fy;
  m.pcx = m.cx;
  m.pcy = m.cy;
  return m;
}

void readCamera(Reader& r, const YAML::Node& cam, Scenario& sc)
{
  CameraSimConfig& c = sc.camera;
  r.allowKeys(cam, "camera",
              { "modes", "mode", "encoding", "delay", "lens", "intrinsics", "exposure", "brightness", "contrast",
                "noise_sigma", "vignetting", "halo_strength", "halo_radius", "supersample", "mount", "switch" });
  // Modes
  const YAML::Node modes = child(cam, "modes");
  if (modes.IsDefined() && !modes.IsNull())
  {
    if (!modes.IsMap() || modes.size() == 0)
      r.error("camera.modes", "expected a mapping of mode name to {width, height, fps}, got " + quote(modes), modes);
    else
      for (const auto& kv : modes)
      {
        CameraMode m;
        m.name = kv.first.as<std::string>("");
        const std::string key = "camera.modes." + m.name;
        if (!r.isMap(kv.second, key))
          continue;
        r.allowKeys(kv.second, key, { "width", "height", "fps" });
        m.width = static_cast<int>(r.number(kv.second, "width", key + ".width", 0, "positive", positive));
        m.height = static_cast<int>(r.number(kv.second, "height", key + ".height", 0, "positive", positive));
        m.fps = r.number(kv.second, "fps", key + ".fps", 0, "positive", positive);
        if (m.width <= 0 || m.height <= 0 || m.fps <= 0)
          r.error(key, "needs width, height and fps (all positive)", kv.second);
        c.modes.push_back(m);
      }
  }
  if (c.modes.empty())
    c.modes = { { "low", 176, 144, 6.0 }, { "high", 352, 288, 3.0 } };
  c.initial_mode = r.string(cam, "mode", "camera.mode", c.modes.front().name);
  bool known = false;
  for (const CameraMode& m : c.modes)
    known = known || m.name == c.initial_mode;
  if (!known)
    r.error("camera.mode", "'" + c.initial_mode + "' is not one of camera.modes", cam["mode"]);
  c.encoding = readEncoding(r, cam);

  // Delay: a number or {min, max}
  const YAML::Node d = child(cam, "delay");
  if (d.IsDefined() && d.IsMap())
  {
    r.allowKeys(d, "camera.delay", { "min", "max" });
    c.delay_min = r.number(d, "min", "camera.delay.min", 0.0, ">= 0", nonNegative);
    c.delay_max = r.number(d, "max", "camera.delay.max", c.delay_min, ">= 0", nonNegative);
    if (c.delay_max < c.delay_min)
      r.error("camera.delay", "max must not be below min", d);
  }
  else
    c.delay_min = c.delay_max = r.number(cam, "delay", "camera.delay", 0.0, ">= 0", nonNegative);

  // Lens
  const bool has_lens = cam.IsMap() && cam["lens"].IsDefined();
  const bool has_intr = cam.IsMap() && cam["intrinsics"].IsDefined();
  if (has_lens && has_intr)
    r.error("camera", "give either lens (a camera yaml) or intrinsics, not both", cam["lens"]);
  c.model = scenarioDefaultLens();
  if (has_lens)
  {
    const std::string p = r.resolve(r.string(cam, "lens", "camera.lens", ""), "camera.lens", cam["lens"]);
    if (!p.empty())
    {
      try
      {
        c.model = loadCameraYaml(p);
      }
      catch (const std::exception& e)
      {
        r.error("camera.lens", e.what(), cam["lens"]);
      }
    }
  }
  else if (has_intr && r.isMap(cam["intrinsics"], "camera.intrinsics"))
    c.model = readIntrinsics(r, cam["intrinsics"]);

  // Exposure and response
  const YAML::Node ex = child(cam, "exposure");
  if (r.isMap(ex, "camera.exposure"))
    r.allowKeys(ex, "camera.exposure",
                { "time", "reference_time", "auto", "target_background", "min_time", "max_time", "gain" });
  ExposureParams& e = c.exposure;
  e.time = r.number(ex, "time", "camera.exposure.time", e.time, "positive", positive);
  e.reference_time = r.number(ex, "reference_time", "camera.exposure.reference_time", e.reference_time, "positive", positive);
  e.automatic = r.boolean(ex, "auto", "camera.exposure.auto", e.automatic);
  e.target_background = r.number(ex, "target_background", "camera.exposure.target_background", e.target_background,
                                 "positive", positive);
  e.min_time = r.number(ex, "min_time", "camera.exposure.min_time", e.min_time, "positive", positive);
  e.max_time = r.number(ex, "max_time", "camera.exposure.max_time", e.max_time, "positive", positive);
  e.gain = r.number(ex, "gain", "camera.exposure.gain", e.gain, "in [0, 1]", fraction);
  if (e.max_time < e.min_time)
    r.error("camera.exposure", "max_time must not be below min_time", ex);
  RenderOptions& o = c.render;
  o.brightness = r.number(cam, "brightness", "camera.brightness", o.brightness);
  o.contrast = r.number(cam, "contrast", "camera.contrast", o.contrast, "positive", positive);
  o.noise_sigma = r.number(cam, "noise_sigma", "camera.noise_sigma", o.noise_sigma, ">= 0", nonNegative);
  o.vignetting = r.number(cam, "vignetting", "camera.vignetting", o.vignetting, "in [0, 1]", fraction);
  o.halo_strength = r.number(cam, "halo_strength", "camera.halo_strength", o.halo_strength, ">= 0", nonNegative);
  o.halo_radius = r.number(cam, "halo_radius", "camera.halo_radius", o.halo_radius, ">= 0", nonNegative);
  o.supersample = static_cast<int>(r.number(cam, "supersample", "camera.supersample", o.supersample, "positive", positive));

  // Mount: base_link -> camera optical frame. With zero angles the camera looks straight up and
  // the top of the image points forward (optical x = base +y, y = base -x, z = base +z).
  const YAML::Node mt = child(cam, "mount");
  if (r.isMap(mt, "camera.mount"))
    r.allowKeys(mt, "camera.mount", { "x", "y", "z", "roll", "pitch", "yaw", "roll_deg", "pitch_deg", "yaw_deg" });
  const double x = r.number(mt, "x", "camera.mount.x", 0.10);
  const double y = r.number(mt, "y", "camera.mount.y", 0.0);
  const double z = r.number(mt, "z", "camera.mount.z", 0.40);
  const double roll = r.angle(mt, "roll", "camera.mount.roll").value_or(0.0);
  const double pitch = r.angle(mt, "pitch", "camera.mount.pitch").value_or(0.0);
  const double yaw = r.angle(mt, "yaw", "camera.mount.yaw").value_or(0.0);
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translation() = Eigen::Vector3d(x, y, z);
  m.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  c.base_T_camera = m;

  // Time-triggered switches
  const YAML::Node sw = child(cam, "switch");
  if (sw.IsDefined() && !sw.IsNull())
  {
    if (!sw.IsSequence())
      r.error("camera.switch", "expected a list of {time, mode}, got " + quote(sw), sw);
    else
      for (size_t i = 0; i < sw.size(); ++i)
      {
        const std::string key = "camera.switch[" + std::to_string(i) + "]";
        if (!r.isMap(sw[i], key))
          continue;
        r.allowKeys(sw[i], key, { "time", "mode" });
        ModeSwitch s;
        s.at_time = r.number(sw[i], "time", key + ".time", -1.0, ">= 0", nonNegative);
        s.mode = r.string(sw[i], "mode", key + ".mode", "");
        if (s.at_time < 0 || s.mode.empty())
          r.error(key, "needs time and mode", sw[i]);
        else
          sc.switches.push_back(s);
      }
  }
}

void readPath(Reader& r, const YAML::Node& path, Scenario& sc, double default_speed, double default_rate)
{
  if (!path.IsDefined() || path.IsNull())
    return;
  if (!path.IsSequence())
  {
    r.error("path", "expected a list of waypoints / turns / pauses, got " + quote(path), path);
    return;
  }
  for (size_t i = 0; i < path.size(); ++i)
  {
    const YAML::Node e = path[i];
    const std::string key = "path[" + std::to_string(i) + "]";
    if (!r.isMap(e, key))
    {
      if (!e.IsMap())
        r.error(key, "expected a mapping", e);
      continue;
    }
    r.allowKeys(e, key,
                { "x", "y", "node", "lamp", "speed", "turn", "turn_deg", "turn_to", "turn_to_deg", "rate",
                  "rate_deg", "pause", "mode", "label" });
    PathSegment s;
    s.label = r.string(e, "label", key + ".label", key);
    const bool point = e["x"].IsDefined() || e["y"].IsDefined();
    const bool node = e["node"].IsDefined(), lamp = e["lamp"].IsDefined();
    const auto turn = r.angle(e, "turn", key + ".turn");
    const auto turn_to = r.angle(e, "turn_to", key + ".turn_to");
    const bool pause = e["pause"].IsDefined();
    const int kinds = int(point) + int(node) + int(lamp) + int(turn.has_value()) + int(turn_to.has_value()) + int(pause);
    if (kinds != 1)
    {
      r.error(key, "needs exactly one of x/y, node, lamp (waypoints), turn[_deg], turn_to[_deg], pause", e);
      continue;
    }
    if (point)
    {
      if (!e["x"].IsDefined() || !e["y"].IsDefined())
        r.error(key, "a waypoint needs both x and y", e);
      s.x = r.number(e, "x", key + ".x", 0.0);
      s.y = r.number(e, "y", key + ".y", 0.0);
    }
    else if (node)
    {
      const std::string id = r.string(e, "node", key + ".node", "");
      const MapNode* n = sc.map.node(id);
      if (!n)
        r.error(key + ".node", "'" + id + "' is not a node of " + sc.map_file, e["node"]);
      else
      {
        s.x = n->x;
        s.y = n->y;
      }
    }
    else if (lamp)
    {
      const std::string id = r.string(e, "lamp", key + ".lamp", "");
      const MapLamp* l = sc.map.lamp(id);
      if (!l)
        r.error(key + ".lamp", "'" + id + "' is not a lamp of " + sc.map_file, e["lamp"]);
      else
      {
        s.x = l->x;
        s.y = l->y;
      }
    }
    if (point || node || lamp)
    {
      s.kind = PathSegment::Kind::Waypoint;
      s.speed = r.number(e, "speed", key + ".speed", default_speed, "positive", positive);
    }
    else if (turn || turn_to)
    {
      s.kind = PathSegment::Kind::Turn;
      s.relative = turn.has_value();
      s.yaw = turn ? *turn : *turn_to;
      s.rate = r.angle(e, "rate", key + ".rate").value_or(default_rate);
      if (!(s.rate > 0.0))
        r.error(key + ".rate", "must be positive", e);
    }
    else
    {
      s.kind = PathSegment::Kind::Pause;
      s.duration = r.number(e, "pause", key + ".pause", 0.0, ">= 0", nonNegative);
    }
    if (e["mode"].IsDefined())
    {
      ModeSwitch m;
      m.at_segment = static_cast<int>(sc.path.size());
      m.mode = r.string(e, "mode", key + ".mode", "");
      sc.switches.push_back(m);
    }
    sc.path.push_back(s);
  }
}

}  // namespace

Scenario loadScenarioFromString(const std::string& yaml_text, const std::string& name, const std::string& base_dir,
                                const std::vector<std::string>& roots, int64_t seed_override)
{
  Reader r(name, base_dir, roots);
  YAML::Node root;
  try
  {
    root = YAML::Load(yaml_text);
  }
  catch (const YAML::ParserException& e)
  {
    throw ScenarioError(name + ": not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) +
                        ", column " + std::to_string(e.mark.column + 1) + ")");
  }
  if (!root.IsDefined() || root.IsNull())
    throw ScenarioError(name + ": file is empty");
  if (!root.IsMap())
    throw ScenarioError(name + ": expected a mapping at the top level");
  r.allowKeys(root, "",
              { "name", "description", "map", "seed", "duration", "tail", "max_duration", "start_time", "start",
                "robot", "odometry_errors", "follower", "path", "camera", "ceiling", "lamps_out_of_order", "flicker",
                "extras", "speed", "turn_rate", "turn_rate_deg" });

  Scenario sc;
  sc.file = name;
  sc.name = r.string(root, "name", "name", stem(name));
  sc.seed = static_cast<uint32_t>(r.number(root, "seed", "seed", 1.0, ">= 0", nonNegative));
  if (seed_override >= 0)
    sc.seed = static_cast<uint32_t>(seed_override);
  const YAML::Node dur = child(root, "duration");
  if (dur.IsDefined() && dur.IsScalar() && dur.Scalar() == "until_path_done")
    sc.duration = 0.0;
  else if (dur.IsDefined())
  {
    sc.duration = r.number(root, "duration", "duration", 0.0, "positive or until_path_done", positive);
  }
  sc.tail = r.number(root, "tail", "tail", sc.tail, ">= 0", nonNegative);
  sc.max_duration = r.number(root, "max_duration", "max_duration", sc.max_duration, "positive", positive);
  sc.start_time = r.number(root, "start_time", "start_time", sc.start_time, "positive", positive);

  // Map
  if (!root["map"].IsDefined())
    r.error("map", "missing (a map file, e.g. maps/l_corridor.yaml)");
  else
  {
    sc.map_file = r.resolve(r.string(root, "map", "map", ""), "map", root["map"]);
    if (!sc.map_file.empty())
    {
      MapLoadResult m = loadMap(sc.map_file);
      for (const std::string& e : m.errors)
        r.error("map", "invalid map: " + e, root["map"]);
      if (m.ok())
        sc.map = *m.map;
    }
  }

  // Robot and odometry errors
  const YAML::Node rb = child(root, "robot");
  if (r.isMap(rb, "robot"))
    r.allowKeys(rb, "robot",
                { "wheel_radius", "wheel_base", "max_speed", "max_angular_speed", "max_accel", "max_angular_accel",
                  "time_constant", "encoder_rate", "physics_dt" });
  BaseModelParams& b = sc.base;
  b.wheel_radius = r.number(rb, "wheel_radius", "robot.wheel_radius", b.wheel_radius, "positive", positive);
  b.wheel_base = r.number(rb, "wheel_base", "robot.wheel_base", b.wheel_base, "positive", positive);
  b.max_linear_speed = r.number(rb, "max_speed", "robot.max_speed", b.max_linear_speed, "positive", positive);
  b.max_angular_speed = r.number(rb, "max_angular_speed", "robot.max_angular_speed", b.max_angular_speed, "positive", positive);
  b.max_linear_accel = r.number(rb, "max_accel", "robot.max_accel", b.max_linear_accel, "positive", positive);
  b.max_angular_accel = r.number(rb, "max_angular_accel", "robot.max_angular_accel", b.max_angular_accel, "positive", positive);
  b.time_constant = r.number(rb, "time_constant", "robot.time_constant", b.time_constant, ">= 0", nonNegative);
  sc.encoder_rate = r.number(rb, "encoder_rate", "robot.encoder_rate", sc.encoder_rate, "positive", positive);
  sc.physics_dt = r.number(rb, "physics_dt", "robot.physics_dt", sc.physics_dt, "positive", positive);

  const YAML::Node oe = child(root, "odometry_errors");
  if (r.isMap(oe, "odometry_errors"))
    r.allowKeys(oe, "odometry_errors",
                { "radius_error_left", "radius_error_right", "wheel_base_error", "yaw_drift_deg_per_m", "slip_sigma",
                  "ticks_per_rev" });
  b.radius_error_left = r.number(oe, "radius_error_left", "odometry_errors.radius_error_left", 0.0, "in (-0.5, 0.5)", relativeError);
  b.radius_error_right = r.number(oe, "radius_error_right", "odometry_errors.radius_error_right", 0.0, "in (-0.5, 0.5)", relativeError);
  b.wheel_base_error = r.number(oe, "wheel_base_error", "odometry_errors.wheel_base_error", 0.0, "in (-0.5, 0.5)", relativeError);
  b.addYawDrift(r.number(oe, "yaw_drift_deg_per_m", "odometry_errors.yaw_drift_deg_per_m", 0.0) * M_PI / 180.0);
  b.slip_sigma = r.number(oe, "slip_sigma", "odometry_errors.slip_sigma", 0.0, ">= 0", nonNegative);
  b.ticks_per_rev = static_cast<int>(r.number(oe, "ticks_per_rev", "odometry_errors.ticks_per_rev", 0.0, ">= 0", nonNegative));

  // Follower gains
  const YAML::Node fo = child(root, "follower");
  if (r.isMap(fo, "follower"))
    r.allowKeys(fo, "follower", { "lookahead", "heading_gain", "max_angular_speed", "position_tolerance", "linear_decel" });
  FollowerParams& f = sc.follower;
  f.lookahead = r.number(fo, "lookahead", "follower.lookahead", f.lookahead, "positive", positive);
  f.heading_gain = r.number(fo, "heading_gain", "follower.heading_gain", f.heading_gain, "positive", positive);
  f.max_angular_speed = r.number(fo, "max_angular_speed", "follower.max_angular_speed", f.max_angular_speed, "positive", positive);
  f.position_tolerance = r.number(fo, "position_tolerance", "follower.position_tolerance", f.position_tolerance, "positive", positive);
  f.linear_decel = r.number(fo, "linear_decel", "follower.linear_decel", f.linear_decel, "positive", positive);

  // Start
  const YAML::Node st = child(root, "start");
  if (!st.IsDefined())
    r.error("start", "missing ({node: ID} or {x, y, yaw})");
  else if (r.isMap(st, "start"))
  {
    r.allowKeys(st, "start", { "node", "x", "y", "yaw", "yaw_deg" });
    const auto yaw = r.angle(st, "yaw", "start.yaw");
    if (st["node"].IsDefined())
    {
      sc.start_node = r.string(st, "node", "start.node", "");
      const MapNode* n = sc.map.node(sc.start_node);
      if (!sc.map_file.empty() && !n && !sc.map.nodes.empty())
        r.error("start.node", "'" + sc.start_node + "' is not a node of " + sc.map_file, st["node"]);
      else if (n)
      {
        sc.start = { n->x, n->y, n->yaw.value_or(0.0) };
        if (yaw)
          sc.start.yaw = *yaw;
        else if (!n->yaw)
          r.error("start.node", "node '" + sc.start_node + "' has no yaw; give start.yaw", st["node"]);
      }
    }
    else
    {
      if (!st["x"].IsDefined() || !st["y"].IsDefined() || !yaw)
        r.error("start", "a start pose needs x, y and yaw (or yaw_deg)", st);
      sc.start = { r.number(st, "x", "start.x", 0.0), r.number(st, "y", "start.y", 0.0), yaw.value_or(0.0) };
    }
  }

  // Path
  const double default_speed = r.number(root, "speed", "speed", 0.5, "positive", positive);
  const double default_rate = r.angle(root, "turn_rate", "turn_rate").value_or(0.5);
  readPath(r, child(root, "path"), sc, default_speed, default_rate);
  if (sc.path.empty() && sc.duration <= 0.0)
    r.error("duration", "a scenario without a path needs a duration (s)", root);

  // Camera
  const YAML::Node cam = child(root, "camera");
  if (cam.IsDefined() && !cam.IsNull() && !cam.IsMap())
    r.error("camera", "expected a mapping, got " + quote(cam), cam);
  readCamera(r, cam.IsDefined() && cam.IsMap() ? cam : YAML::Node(YAML::NodeType::Map), sc);

  // Ceiling and lamps
  CeilingScene& scene = sc.camera.scene;
  const YAML::Node ce = child(root, "ceiling");
  if (r.isMap(ce, "ceiling"))
    r.allowKeys(ce, "ceiling", { "tile_size", "albedo", "seam_darkening", "louvre_bars", "halo", "radiance" });
  scene.ceiling_z = sc.map.ceiling_height > 0 ? sc.map.ceiling_height : 2.9;
  scene.tile_size = r.number(ce, "tile_size", "ceiling.tile_size", scene.tile_size, ">= 0", nonNegative);
  scene.ceiling_albedo = r.number(ce, "albedo", "ceiling.albedo", scene.ceiling_albedo, ">= 0", nonNegative);
  scene.seam_darkening = r.number(ce, "seam_darkening", "ceiling.seam_darkening", scene.seam_darkening, "in [0, 1]", fraction);
  const int bars = static_cast<int>(r.number(ce, "louvre_bars", "ceiling.louvre_bars", 6, ">= 0", nonNegative));
  const bool halo = r.boolean(ce, "halo", "ceiling.halo", true);
  const double radiance = r.number(ce, "radiance", "ceiling.radiance", 1.0, "positive", positive);
  for (const MapLamp& l : sc.map.lamps)
  {
    CeilingLamp c;
    c.x = l.x;
    c.y = l.y;
    c.z = l.z;
    c.yaw = l.yaw;
    c.length = l.length;
    c.width = l.width;
    c.radiance = radiance;
    c.louvre_bars = bars;
    c.halo = halo;
    scene.lamps.push_back(c);
    sc.camera.lamp_ids.push_back(l.id);
  }
  sc.camera.schedules.assign(scene.lamps.size(), LampSchedule());
  auto lampIndex = [&](const YAML::Node& n, const std::string& key) -> int {
    const std::string id = n.IsScalar() ? n.Scalar() : "";
    const int i = sc.map.lampIndex(id);
    if (i < 0 && !sc.map.lamps.empty())
      r.error(key, "'" + id + "' is not a lamp of " + sc.map_file, n);
    return i;
  };
  const YAML::Node ooo = child(root, "lamps_out_of_order");
  if (ooo.IsDefined() && !ooo.IsNull())
  {
    if (!ooo.IsSequence())
      r.error("lamps_out_of_order", "expected a list of lamp ids, got " + quote(ooo), ooo);
    else
      for (size_t i = 0; i < ooo.size(); ++i)
      {
        const int li = lampIndex(ooo[i], "lamps_out_of_order[" + std::to_string(i) + "]");
        if (li >= 0)
          sc.camera.schedules[li].out_of_order = true;
      }
  }
  const YAML::Node fl = child(root, "flicker");
  if (fl.IsDefined() && !fl.IsNull())
  {
    if (!fl.IsSequence())
      r.error("flicker", "expected a list of {lamp, period, duty, low, phase, random_off}, got " + quote(fl), fl);
    else
      for (size_t i = 0; i < fl.size(); ++i)
      {
        const std::string key = "flicker[" + std::to_string(i) + "]";
        if (!r.isMap(fl[i], key))
          continue;
        r.allowKeys(fl[i], key, { "lamp", "period", "duty", "low", "phase", "random_off" });
        const int li = lampIndex(child(fl[i], "lamp"), key + ".lamp");
        LampSchedule s;
        s.period = r.number(fl[i], "period", key + ".period", 0.0, ">= 0", nonNegative);
        s.duty = r.number(fl[i], "duty", key + ".duty", 0.5, "in [0, 1]", fraction);
        s.low = r.number(fl[i], "low", key + ".low", 0.0, ">= 0", nonNegative);
        s.phase = r.number(fl[i], "phase", key + ".phase", 0.0);
        s.random_off = r.number(fl[i], "random_off", key + ".random_off", 0.0, "in [0, 1]", fraction);
        if (li >= 0)
        {
          s.out_of_order = sc.camera.schedules[li].out_of_order;
          sc.camera.schedules[li] = s;
        }
      }
  }
  const YAML::Node xs = child(root, "extras");
  if (xs.IsDefined() && !xs.IsNull())
  {
    if (!xs.IsSequence())
      r.error("extras", "expected a list of {x, y, yaw, length, width, radiance}, got " + quote(xs), xs);
    else
      for (size_t i = 0; i < xs.size(); ++i)
      {
        const std::string key = "extras[" + std::to_string(i) + "]";
        if (!r.isMap(xs[i], key))
          continue;
        r.allowKeys(xs[i], key,
                    { "label", "x", "y", "z", "yaw", "yaw_deg", "length", "width", "radiance", "louvre_bars", "halo" });
        if (!xs[i]["x"].IsDefined() || !xs[i]["y"].IsDefined())
          r.error(key, "needs x and y", xs[i]);
        CeilingLamp c;
        c.x = r.number(xs[i], "x", key + ".x", 0.0);
        c.y = r.number(xs[i], "y", key + ".y", 0.0);
        c.z = r.number(xs[i], "z", key + ".z", scene.ceiling_z);
        c.yaw = r.angle(xs[i], "yaw", key + ".yaw").value_or(0.0);
        c.length = r.number(xs[i], "length", key + ".length", 0.6, "positive", positive);
        c.width = r.number(xs[i], "width", key + ".width", 0.6, "positive", positive);
        c.radiance = r.number(xs[i], "radiance", key + ".radiance", 1.0, ">= 0", nonNegative);
        c.louvre_bars = static_cast<int>(r.number(xs[i], "louvre_bars", key + ".louvre_bars", 0, ">= 0", nonNegative));
        c.halo = r.boolean(xs[i], "halo", key + ".halo", true);
        scene.extras.push_back(c);
      }
  }

  // Switch targets must be modes
  for (const ModeSwitch& s : sc.switches)
  {
    bool ok = false;
    for (const CameraMode& m : sc.camera.modes)
      ok = ok || m.name == s.mode;
    if (!ok)
      r.error(s.at_segment >= 0 ? "path[" + std::to_string(s.at_segment) + "].mode" : "camera.switch",
              "'" + s.mode + "' is not one of camera.modes");
  }
  if (r.errors().empty())
  {
    const std::string bp = sc.base.validate();
    if (!bp.empty())
      r.error("robot", bp);
    const std::string cp = sc.camera.validate();
    if (!cp.empty())
      r.error("camera", cp);
  }
  if (!r.errors().empty())
  {
    std::string all;
    for (const std::string& e : r.errors())
      all += (all.empty() ? "" : "\n") + e;
    throw ScenarioError(all);
  }
  return sc;
}

WheelOdometryParams scenarioOdometryParams(const Scenario& sc, const WheelOdometryParams& base)
{
  WheelOdometryParams op = base;
  op.wheel_radius_left = op.wheel_radius_right = sc.base.wheel_radius;
  op.wheel_base = sc.base.wheel_base;
  const double fastest = (sc.base.max_linear_speed + 0.5 * sc.base.max_angular_speed * sc.base.wheel_base) /
                         (sc.base.wheel_radius * 0.5);
  op.max_wheel_speed = std::max(op.max_wheel_speed, fastest);
  return op;
}

Scenario loadScenario(const std::string& path, const std::vector<std::string>& roots, int64_t seed_override)
{
  std::ifstream in(path);
  if (!in)
    throw ScenarioError(path + ": cannot open the scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return loadScenarioFromString(ss.str(), path, dirName(path), roots, seed_override);
}

}  // namespace ceiling_lamp_nav
