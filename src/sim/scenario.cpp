// Scenario file loading through the package's YAML layer (config/yaml_reader.h). Every problem
// found is collected ("FILE: <entry>: <key>: <what is wrong> (line N)", quoting the offending
// value) and reported together in one ScenarioError, so a user editing a scenario sees all
// mistakes at once, as check_map does for maps.

#include "ceiling_lamp_nav/sim/scenario.h"

#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include "ceiling_lamp_nav/config/yaml_reader.h"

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

const NumberRule kPositive = NumberRule::positive();
const NumberRule kNonNegative = NumberRule::nonNegative();
const NumberRule kFraction = NumberRule::fraction();
const NumberRule kRelativeError = NumberRule::interval(-0.5, 0.5, true, true);

//! Reads one scenario document section by section into `sc`, collecting every problem.
class ScenarioReader
{
public:
  ScenarioReader(const YAML::Node& root, YamlProblems& problems, std::string base_dir, std::vector<std::string> roots)
    : root_(root, "", problems), p_(problems), base_dir_(std::move(base_dir)), roots_(std::move(roots))
  {
  }

  void read(Scenario& sc, int64_t seed_override)
  {
    root_.checkKeys({ "name", "description", "map", "seed", "duration", "tail", "max_duration", "start_time", "start",
                      "robot", "odometry_errors", "follower", "path", "camera", "ceiling", "lamps_out_of_order",
                      "flicker", "extras", "lamp_styles", "speed", "turn_rate", "turn_rate_deg" },
                    UnknownKeyPolicy::Error);
    readRun(sc, seed_override);
    readMap(sc);
    readRobot(root_.mapping("robot"), sc);
    readOdometryErrors(root_.mapping("odometry_errors"), sc.base);
    readFollower(root_.mapping("follower"), sc.follower);
    readStart(sc);
    const double default_speed = root_.numberOr("speed", 0.5, kPositive);
    const double default_rate = root_.angle("turn_rate").value_or(0.5);
    readPath(sc, default_speed, default_rate);
    if (sc.path.empty() && sc.duration <= 0.0)
      root_.error("duration", "a scenario without a path needs a duration (s)", root_.node().Mark());
    readCamera(root_.mapping("camera"), sc);
    readCeiling(root_.mapping("ceiling"), sc);
    readLampStyles(sc);
    readLampEvents(sc);
    readExtras(sc);
    checkSwitches(sc);
  }

private:
  void readRun(Scenario& sc, int64_t seed_override)
  {
    sc.name = root_.stringOr("name", stem(sc.file));
    sc.seed = static_cast<uint32_t>(root_.numberOr("seed", 1.0, kNonNegative));
    if (seed_override >= 0)
      sc.seed = static_cast<uint32_t>(seed_override);
    const YAML::Node dur = root_.child("duration");
    if (dur.IsDefined() && dur.IsScalar() && dur.Scalar() == "until_path_done")
      sc.duration = 0.0;
    else if (dur.IsDefined())
      sc.duration = root_.numberOr("duration", 0.0, NumberRule{ "positive or until_path_done", kPositive.ok });
    sc.tail = root_.numberOr("tail", sc.tail, kNonNegative);
    sc.max_duration = root_.numberOr("max_duration", sc.max_duration, kPositive);
    sc.start_time = root_.numberOr("start_time", sc.start_time, kPositive);
  }

  //! A relative path resolved against the roots, then the scenario's folder and its parents.
  std::string resolve(const YamlMap& m, const std::string& key)
  {
    std::string rel;
    if (!m.string(key, rel))
      return "";
    if (rel[0] == '/')
    {
      if (!fileExists(rel))
        m.error(key, "file '" + rel + "' does not exist");
      return fileExists(rel) ? rel : "";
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
    m.error(key, "file '" + rel + "' not found (searched " + searched + ")");
    return "";
  }

  void readMap(Scenario& sc)
  {
    if (!root_.has("map"))
    {
      root_.error("map", "missing (a map file, e.g. maps/l_corridor.yaml)", YAML::Mark::null_mark());
      return;
    }
    sc.map_file = resolve(root_, "map");
    if (sc.map_file.empty())
      return;
    MapLoadResult m = loadMap(sc.map_file);
    for (const std::string& e : m.errors)
      root_.error("map", "invalid map: " + e);
    if (m.ok())
      sc.map = *m.map;
  }

  void readRobot(const YamlMap& rb, Scenario& sc)
  {
    rb.checkKeys({ "wheel_radius", "wheel_base", "max_speed", "max_angular_speed", "max_accel", "max_angular_accel",
                   "time_constant", "encoder_rate", "physics_dt" },
                 UnknownKeyPolicy::Error);
    BaseModelParams& b = sc.base;
    b.wheel_radius = rb.numberOr("wheel_radius", b.wheel_radius, kPositive);
    b.wheel_base = rb.numberOr("wheel_base", b.wheel_base, kPositive);
    b.max_linear_speed = rb.numberOr("max_speed", b.max_linear_speed, kPositive);
    b.max_angular_speed = rb.numberOr("max_angular_speed", b.max_angular_speed, kPositive);
    b.max_linear_accel = rb.numberOr("max_accel", b.max_linear_accel, kPositive);
    b.max_angular_accel = rb.numberOr("max_angular_accel", b.max_angular_accel, kPositive);
    b.time_constant = rb.numberOr("time_constant", b.time_constant, kNonNegative);
    sc.encoder_rate = rb.numberOr("encoder_rate", sc.encoder_rate, kPositive);
    sc.physics_dt = rb.numberOr("physics_dt", sc.physics_dt, kPositive);
  }

  void readOdometryErrors(const YamlMap& oe, BaseModelParams& b)
  {
    oe.checkKeys({ "radius_error_left", "radius_error_right", "wheel_base_error", "yaw_drift_deg_per_m", "slip_sigma",
                   "ticks_per_rev" },
                 UnknownKeyPolicy::Error);
    b.radius_error_left = oe.numberOr("radius_error_left", 0.0, kRelativeError);
    b.radius_error_right = oe.numberOr("radius_error_right", 0.0, kRelativeError);
    b.wheel_base_error = oe.numberOr("wheel_base_error", 0.0, kRelativeError);
    b.addYawDrift(oe.numberOr("yaw_drift_deg_per_m", 0.0) * M_PI / 180.0);
    b.slip_sigma = oe.numberOr("slip_sigma", 0.0, kNonNegative);
    b.ticks_per_rev = static_cast<int>(oe.numberOr("ticks_per_rev", 0.0, kNonNegative));
  }

  void readFollower(const YamlMap& fo, FollowerParams& f)
  {
    fo.checkKeys({ "lookahead", "heading_gain", "max_angular_speed", "position_tolerance", "linear_decel" },
                 UnknownKeyPolicy::Error);
    f.lookahead = fo.numberOr("lookahead", f.lookahead, kPositive);
    f.heading_gain = fo.numberOr("heading_gain", f.heading_gain, kPositive);
    f.max_angular_speed = fo.numberOr("max_angular_speed", f.max_angular_speed, kPositive);
    f.position_tolerance = fo.numberOr("position_tolerance", f.position_tolerance, kPositive);
    f.linear_decel = fo.numberOr("linear_decel", f.linear_decel, kPositive);
  }

  void readStart(Scenario& sc)
  {
    if (!root_.has("start"))
    {
      root_.error("start", "missing ({node: ID} or {x, y, yaw})", YAML::Mark::null_mark());
      return;
    }
    const YamlMap st = root_.mapping("start");
    if (!st.isMap())
      return;
    st.checkKeys({ "node", "x", "y", "yaw", "yaw_deg" }, UnknownKeyPolicy::Error);
    const auto yaw = st.angle("yaw");
    if (!st.has("node"))
    {
      if (!st.has("x") || !st.has("y") || !yaw)
        root_.error("start", "a start pose needs x, y and yaw (or yaw_deg)");
      sc.start = { st.numberOr("x", 0.0), st.numberOr("y", 0.0), yaw.value_or(0.0) };
      return;
    }
    sc.start_node = st.stringOr("node", "");
    const MapNode* n = sc.map.node(sc.start_node);
    if (!sc.map_file.empty() && !n && !sc.map.nodes.empty())
      st.error("node", "'" + sc.start_node + "' is not a node of " + sc.map_file);
    else if (n)
    {
      sc.start = { n->x, n->y, n->yaw.value_or(0.0) };
      if (yaw)
        sc.start.yaw = *yaw;
      else if (!n->yaw)
        st.error("node", "node '" + sc.start_node + "' has no yaw; give start.yaw");
    }
  }

  //! A waypoint at x/y, a map node or a map lamp. False when the step is no waypoint.
  bool readWaypoint(const YamlMap& e, const Scenario& sc, PathSegment& s, double default_speed)
  {
    const bool point = e.has("x") || e.has("y");
    if (point)
    {
      if (!e.has("x") || !e.has("y"))
        e.error("", "a waypoint needs both x and y");
      s.x = e.numberOr("x", 0.0);
      s.y = e.numberOr("y", 0.0);
    }
    else if (e.has("node") || e.has("lamp"))
    {
      const bool node = e.has("node");
      const std::string key = node ? "node" : "lamp";
      const std::string id = e.stringOr(key, "");
      const MapNode* n = node ? sc.map.node(id) : nullptr;
      const MapLamp* l = node ? nullptr : sc.map.lamp(id);
      if (!n && !l)
        e.error(key, "'" + id + "' is not a " + key + " of " + sc.map_file);
      s.x = n ? n->x : l ? l->x : 0.0;
      s.y = n ? n->y : l ? l->y : 0.0;
    }
    else
      return false;
    s.kind = PathSegment::Kind::Waypoint;
    s.speed = e.numberOr("speed", default_speed, kPositive);
    return true;
  }

  void readStep(const YamlMap& e, Scenario& sc, double default_speed, double default_rate)
  {
    e.checkKeys({ "x", "y", "node", "lamp", "speed", "turn", "turn_deg", "turn_to", "turn_to_deg", "rate", "rate_deg",
                  "pause", "mode", "label" },
                UnknownKeyPolicy::Error);
    PathSegment s;
    s.label = e.stringOr("label", e.entry());
    const auto turn = e.angle("turn");
    const auto turn_to = e.angle("turn_to");
    const int kinds = int(e.has("x") || e.has("y")) + int(e.has("node")) + int(e.has("lamp")) +
                      int(turn.has_value()) + int(turn_to.has_value()) + int(e.has("pause"));
    if (kinds != 1)
    {
      e.error("", "needs exactly one of x/y, node, lamp (waypoints), turn[_deg], turn_to[_deg], pause");
      return;
    }
    if (!readWaypoint(e, sc, s, default_speed))
    {
      if (turn || turn_to)
      {
        s.kind = PathSegment::Kind::Turn;
        s.relative = turn.has_value();
        s.yaw = turn ? *turn : *turn_to;
        s.rate = e.angle("rate").value_or(default_rate);
        if (!(s.rate > 0.0))
          e.error("rate", "must be positive", e.node().Mark());
      }
      else
      {
        s.kind = PathSegment::Kind::Pause;
        s.duration = e.numberOr("pause", 0.0, kNonNegative);
      }
    }
    if (e.has("mode"))
    {
      ModeSwitch m;
      m.at_segment = static_cast<int>(sc.path.size());
      m.mode = e.stringOr("mode", "");
      sc.switches.push_back(m);
    }
    sc.path.push_back(s);
  }

  void readPath(Scenario& sc, double default_speed, double default_rate)
  {
    const YAML::Node path = root_.child("path");
    if (!path.IsDefined() || path.IsNull())
      return;
    if (!path.IsSequence())
    {
      root_.error("path", "expected a list of waypoints / turns / pauses, got " + describeYaml(path));
      return;
    }
    for (size_t i = 0; i < path.size(); ++i)
    {
      const YamlMap e(path[i], "path[" + std::to_string(i) + "]", p_);
      if (!e.isMap())
        e.error("", "expected a mapping, got " + describeYaml(path[i]), path[i].Mark());
      else
        readStep(e, sc, default_speed, default_rate);
    }
  }

  void readModes(const YamlMap& cam, CameraSimConfig& c)
  {
    const YAML::Node modes = cam.child("modes");
    if (modes.IsDefined() && !modes.IsNull())
    {
      if (!modes.IsMap() || modes.size() == 0)
        cam.error("modes", "expected a mapping of mode name to {width, height, fps}, got " + describeYaml(modes));
      else
        for (const auto& kv : modes)
        {
          CameraMode m;
          m.name = kv.first.IsScalar() ? kv.first.Scalar() : "";
          const YamlMap mm(kv.second, "camera.modes." + m.name, p_);
          if (!mm.isMap())
          {
            cam.mapping("modes").error(m.name, "expected a mapping {width, height, fps}, got " + describeYaml(kv.second));
            continue;
          }
          mm.checkKeys({ "width", "height", "fps" }, UnknownKeyPolicy::Error);
          m.width = static_cast<int>(mm.numberOr("width", 0, kPositive));
          m.height = static_cast<int>(mm.numberOr("height", 0, kPositive));
          m.fps = mm.numberOr("fps", 0, kPositive);
          if (m.width <= 0 || m.height <= 0 || m.fps <= 0)
            mm.error("", "needs width, height and fps (all positive)");
          c.modes.push_back(m);
        }
    }
    if (c.modes.empty())
      c.modes = { { "low", 176, 144, 6.0 }, { "high", 352, 288, 3.0 } };
    c.initial_mode = cam.stringOr("mode", c.modes.front().name);
    bool known = false;
    for (const CameraMode& m : c.modes)
      known = known || m.name == c.initial_mode;
    if (!known)
      cam.error("mode", "'" + c.initial_mode + "' is not one of camera.modes");
    const std::string e = cam.stringOr("encoding", "mono8");
    const std::optional<PixelFormat> f = parseEncoding(e);
    if (!f)
      cam.error("encoding", "'" + e + "' is not one of mono8, yuv422, yuv422_yuy2, rgb8, bgr8");
    c.encoding = f.value_or(PixelFormat::Mono8);
  }

  //! The delay: a number or {min, max}.
  void readDelay(const YamlMap& cam, CameraSimConfig& c)
  {
    const YAML::Node d = cam.child("delay");
    if (!(d.IsDefined() && d.IsMap()))
    {
      c.delay_min = c.delay_max = cam.numberOr("delay", 0.0, kNonNegative);
      return;
    }
    const YamlMap dm = cam.mapping("delay");
    dm.checkKeys({ "min", "max" }, UnknownKeyPolicy::Error);
    c.delay_min = dm.numberOr("min", 0.0, kNonNegative);
    c.delay_max = dm.numberOr("max", c.delay_min, kNonNegative);
    if (c.delay_max < c.delay_min)
      dm.error("", "max must not be below min");
  }

  CameraModel readIntrinsics(const YamlMap& n)
  {
    CameraModel m = scenarioDefaultLens();
    n.checkKeys({ "width", "height", "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3" }, UnknownKeyPolicy::Error);
    m.width = static_cast<int>(n.numberOr("width", m.width, kPositive));
    m.height = static_cast<int>(n.numberOr("height", m.height, kPositive));
    m.fx = n.numberOr("fx", m.fx, kPositive);
    m.fy = n.numberOr("fy", m.fx, kPositive);
    m.cx = n.numberOr("cx", (m.width - 1) / 2.0);
    m.cy = n.numberOr("cy", (m.height - 1) / 2.0);
    m.k1 = n.numberOr("k1", m.k1);
    m.k2 = n.numberOr("k2", m.k2);
    m.p1 = n.numberOr("p1", m.p1);
    m.p2 = n.numberOr("p2", m.p2);
    m.k3 = n.numberOr("k3", m.k3);
    m.pfx = m.fx;
    m.pfy = m.fy;
    m.pcx = m.cx;
    m.pcy = m.cy;
    return m;
  }

  void readLens(const YamlMap& cam, CameraSimConfig& c)
  {
    const bool has_lens = cam.has("lens"), has_intr = cam.has("intrinsics");
    if (has_lens && has_intr)
      cam.error("lens", "give either lens (a camera yaml) or intrinsics, not both");
    c.model = scenarioDefaultLens();
    if (has_lens)
    {
      const std::string p = resolve(cam, "lens");
      if (p.empty())
        return;
      try
      {
        c.model = loadCameraYaml(p);
      }
      catch (const std::exception& e)
      {
        cam.error("lens", e.what());
      }
    }
    else if (has_intr)
    {
      const YamlMap intr = cam.mapping("intrinsics");
      if (intr.isMap())
        c.model = readIntrinsics(intr);
    }
  }

  void readResponse(const YamlMap& cam, CameraSimConfig& c)
  {
    const YamlMap ex = cam.mapping("exposure");
    ex.checkKeys({ "time", "reference_time", "auto", "target_background", "min_time", "max_time", "gain" },
                 UnknownKeyPolicy::Error);
    ExposureParams& e = c.exposure;
    e.time = ex.numberOr("time", e.time, kPositive);
    e.reference_time = ex.numberOr("reference_time", e.reference_time, kPositive);
    e.automatic = ex.booleanOr("auto", e.automatic);
    e.target_background = ex.numberOr("target_background", e.target_background, kPositive);
    e.min_time = ex.numberOr("min_time", e.min_time, kPositive);
    e.max_time = ex.numberOr("max_time", e.max_time, kPositive);
    e.gain = ex.numberOr("gain", e.gain, kFraction);
    if (e.max_time < e.min_time)
      ex.error("", "max_time must not be below min_time");
    RenderOptions& o = c.render;
    o.brightness = cam.numberOr("brightness", o.brightness);
    o.contrast = cam.numberOr("contrast", o.contrast, kPositive);
    o.noise_sigma = cam.numberOr("noise_sigma", o.noise_sigma, kNonNegative);
    o.vignetting = cam.numberOr("vignetting", o.vignetting, kFraction);
    o.halo_strength = cam.numberOr("halo_strength", o.halo_strength, kNonNegative);
    o.halo_radius = cam.numberOr("halo_radius", o.halo_radius, kNonNegative);
    o.supersample = static_cast<int>(cam.numberOr("supersample", o.supersample, kPositive));
  }

  //! base_link -> camera optical frame. With zero angles the camera looks straight up and the top
  //! of the image points forward (optical x = base +y, y = base -x, z = base +z).
  void readMount(const YamlMap& cam, CameraSimConfig& c)
  {
    const YamlMap mt = cam.mapping("mount");
    mt.checkKeys({ "x", "y", "z", "roll", "pitch", "yaw", "roll_deg", "pitch_deg", "yaw_deg" }, UnknownKeyPolicy::Error);
    const double x = mt.numberOr("x", 0.10), y = mt.numberOr("y", 0.0), z = mt.numberOr("z", 0.40);
    const double roll = mt.angle("roll").value_or(0.0);
    const double pitch = mt.angle("pitch").value_or(0.0);
    const double yaw = mt.angle("yaw").value_or(0.0);
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.translation() = Eigen::Vector3d(x, y, z);
    m.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))
                     .toRotationMatrix();
    c.base_T_camera = m;
  }

  //! Time-triggered switches.
  void readSwitches(const YamlMap& cam, Scenario& sc)
  {
    const YAML::Node sw = cam.child("switch");
    if (!sw.IsDefined() || sw.IsNull())
      return;
    if (!sw.IsSequence())
    {
      cam.error("switch", "expected a list of {time, mode}, got " + describeYaml(sw));
      return;
    }
    for (size_t i = 0; i < sw.size(); ++i)
    {
      const YamlMap m(sw[i], "camera.switch[" + std::to_string(i) + "]", p_);
      if (!m.isMap())
      {
        m.error("", "expected a mapping {time, mode}, got " + describeYaml(sw[i]), sw[i].Mark());
        continue;
      }
      m.checkKeys({ "time", "mode" }, UnknownKeyPolicy::Error);
      ModeSwitch s;
      s.at_time = m.numberOr("time", -1.0, kNonNegative);
      s.mode = m.stringOr("mode", "");
      if (s.at_time < 0 || s.mode.empty())
        m.error("", "needs time and mode");
      else
        sc.switches.push_back(s);
    }
  }

  void readCamera(const YamlMap& cam, Scenario& sc)
  {
    cam.checkKeys({ "modes", "mode", "encoding", "delay", "lens", "intrinsics", "exposure", "brightness", "contrast",
                    "noise_sigma", "vignetting", "halo_strength", "halo_radius", "supersample", "mount", "switch",
                    "drop_probability" },
                  UnknownKeyPolicy::Error);
    readModes(cam, sc.camera);
    readDelay(cam, sc.camera);
    readLens(cam, sc.camera);
    readResponse(cam, sc.camera);
    readMount(cam, sc.camera);
    readSwitches(cam, sc);
    sc.camera.drop_probability =
        cam.numberOr("drop_probability", 0.0, NumberRule::interval(0.0, 1.0, false, true));
  }

  void readCeiling(const YamlMap& ce, Scenario& sc)
  {
    ce.checkKeys({ "tile_size", "albedo", "seam_darkening", "louvre_bars", "halo", "radiance", "tubes", "tube_gap",
                   "soft_edge" },
                 UnknownKeyPolicy::Error);
    CeilingScene& scene = sc.camera.scene;
    scene.ceiling_z = sc.map.ceiling_height > 0 ? sc.map.ceiling_height : 2.9;
    scene.tile_size = ce.numberOr("tile_size", scene.tile_size, kNonNegative);
    scene.ceiling_albedo = ce.numberOr("albedo", scene.ceiling_albedo, kNonNegative);
    scene.seam_darkening = ce.numberOr("seam_darkening", scene.seam_darkening, kFraction);
    const int bars = static_cast<int>(ce.numberOr("louvre_bars", 6, kNonNegative));
    const bool halo = ce.booleanOr("halo", true);
    const double radiance = ce.numberOr("radiance", 1.0, kPositive);
    CeilingLamp style;
    readTubes(ce, style);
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
      c.tubes = style.tubes;
      c.tube_gap = style.tube_gap;
      c.soft_edge = style.soft_edge;
      scene.lamps.push_back(c);
      sc.camera.lamp_ids.push_back(l.id);
    }
    sc.camera.schedules.assign(scene.lamps.size(), LampSchedule());
  }

  //! tubes (1 or 2), tube_gap and soft_edge of a lamp style (ceiling: or a lamp_styles entry).
  void readTubes(const YamlMap& m, CeilingLamp& c)
  {
    c.tubes = static_cast<int>(m.numberOr("tubes", c.tubes, NumberRule::interval(1.0, 2.0)));
    c.tube_gap = m.numberOr("tube_gap", c.tube_gap, NumberRule::interval(0.0, 0.9));
    c.soft_edge = m.numberOr("soft_edge", c.soft_edge, kNonNegative);
  }

  //! Per-lamp appearance: {lamp: ID, radiance, louvre_bars, halo, tubes, tube_gap, soft_edge}.
  void readLampStyle(const YamlMap& st, Scenario& sc)
  {
    st.checkKeys({ "lamp", "radiance", "louvre_bars", "halo", "tubes", "tube_gap", "soft_edge" },
                 UnknownKeyPolicy::Error);
    const int li = lampIndex(sc, st, "lamp", st.child("lamp"));
    if (li < 0)
      return;
    CeilingLamp& c = sc.camera.scene.lamps[li];
    c.radiance = st.numberOr("radiance", c.radiance, kPositive);
    c.louvre_bars = static_cast<int>(st.numberOr("louvre_bars", c.louvre_bars, kNonNegative));
    c.halo = st.booleanOr("halo", c.halo);
    readTubes(st, c);
  }

  void readLampStyles(Scenario& sc)
  {
    forEach("lamp_styles", "{lamp, radiance, louvre_bars, halo, tubes, tube_gap, soft_edge}",
            [&](size_t, const YAML::Node& n, const std::string& name) {
              const YamlMap st(n, name, p_);
              if (st.isMap())
                readLampStyle(st, sc);
              else
                st.error("", "expected a mapping, got " + describeYaml(n), n.Mark());
            });
  }

  //! The map lamp named by `n` (reported in `m` at `key` when it is none).
  int lampIndex(const Scenario& sc, const YamlMap& m, const std::string& key, const YAML::Node& n)
  {
    const std::string id = n.IsDefined() && n.IsScalar() ? n.Scalar() : "";
    const int i = sc.map.lampIndex(id);
    if (i < 0 && !sc.map.lamps.empty())
      m.error(key, "'" + id + "' is not a lamp of " + sc.map_file, n.IsDefined() ? n.Mark() : m.node().Mark());
    return i;
  }

  void readFlicker(const YamlMap& f, Scenario& sc)
  {
    f.checkKeys({ "lamp", "period", "duty", "low", "phase", "random_off" }, UnknownKeyPolicy::Error);
    const int li = lampIndex(sc, f, "lamp", f.child("lamp"));
    LampSchedule s;
    s.period = f.numberOr("period", 0.0, kNonNegative);
    s.duty = f.numberOr("duty", 0.5, kFraction);
    s.low = f.numberOr("low", 0.0, kNonNegative);
    s.phase = f.numberOr("phase", 0.0);
    s.random_off = f.numberOr("random_off", 0.0, kFraction);
    if (li < 0)
      return;
    s.out_of_order = sc.camera.schedules[li].out_of_order;
    sc.camera.schedules[li] = s;
  }

  //! A list at `key` of the top level, each item read by `one`.
  template <class Item>
  void forEach(const std::string& key, const std::string& expected, Item one)
  {
    const YAML::Node list = root_.child(key);
    if (!list.IsDefined() || list.IsNull())
      return;
    if (!list.IsSequence())
    {
      root_.error(key, "expected a list of " + expected + ", got " + describeYaml(list));
      return;
    }
    for (size_t i = 0; i < list.size(); ++i)
      one(i, list[i], key + "[" + std::to_string(i) + "]");
  }

  void readLampEvents(Scenario& sc)
  {
    forEach("lamps_out_of_order", "lamp ids", [&](size_t, const YAML::Node& n, const std::string& name) {
      const int li = lampIndex(sc, root_, name, n);
      if (li >= 0)
        sc.camera.schedules[li].out_of_order = true;
    });
    forEach("flicker", "{lamp, period, duty, low, phase, random_off}",
            [&](size_t, const YAML::Node& n, const std::string& name) {
              const YamlMap f(n, name, p_);
              if (f.isMap())
                readFlicker(f, sc);
              else
                f.error("", "expected a mapping, got " + describeYaml(n), n.Mark());
            });
  }

  void readExtra(const YamlMap& x, Scenario& sc)
  {
    x.checkKeys({ "label", "x", "y", "z", "yaw", "yaw_deg", "length", "width", "radiance", "louvre_bars", "halo" },
                UnknownKeyPolicy::Error);
    if (!x.has("x") || !x.has("y"))
      x.error("", "needs x and y");
    CeilingLamp c;
    c.x = x.numberOr("x", 0.0);
    c.y = x.numberOr("y", 0.0);
    c.z = x.numberOr("z", sc.camera.scene.ceiling_z);
    c.yaw = x.angle("yaw").value_or(0.0);
    c.length = x.numberOr("length", 0.6, kPositive);
    c.width = x.numberOr("width", 0.6, kPositive);
    c.radiance = x.numberOr("radiance", 1.0, kNonNegative);
    c.louvre_bars = static_cast<int>(x.numberOr("louvre_bars", 0, kNonNegative));
    c.halo = x.booleanOr("halo", true);
    sc.camera.scene.extras.push_back(c);
  }

  void readExtras(Scenario& sc)
  {
    forEach("extras", "{x, y, yaw, length, width, radiance}", [&](size_t, const YAML::Node& n, const std::string& name) {
      const YamlMap x(n, name, p_);
      if (x.isMap())
        readExtra(x, sc);
      else
        x.error("", "expected a mapping, got " + describeYaml(n), n.Mark());
    });
  }

  //! Switch targets must be modes.
  void checkSwitches(const Scenario& sc)
  {
    for (const ModeSwitch& s : sc.switches)
    {
      bool ok = false;
      for (const CameraMode& m : sc.camera.modes)
        ok = ok || m.name == s.mode;
      if (!ok)
        p_.error(s.at_segment >= 0 ? "path[" + std::to_string(s.at_segment) + "]" : "camera",
                 s.at_segment >= 0 ? "mode" : "switch", "'" + s.mode + "' is not one of camera.modes");
    }
  }

  YamlMap root_;
  YamlProblems& p_;
  std::string base_dir_;
  std::vector<std::string> roots_;
};

}  // namespace

Scenario loadScenarioFromString(const std::string& yaml_text, const std::string& name, const std::string& base_dir,
                                const std::vector<std::string>& roots, int64_t seed_override)
{
  YamlProblems problems(name);
  const YAML::Node root = parseYamlDocument(yaml_text, problems);
  if (root.IsDefined() && !root.IsMap())
    problems.fileError("expected a mapping at the top level");
  if (!problems.ok())
    throw ScenarioError(problems.joinedErrors());
  Scenario sc;
  sc.file = name;
  ScenarioReader(root, problems, base_dir, roots).read(sc, seed_override);
  if (problems.ok())
  {
    const std::string bp = sc.base.validate();
    if (!bp.empty())
      problems.error("", "robot", bp);
    const std::string cp = sc.camera.validate();
    if (!cp.empty())
      problems.error("", "camera", cp);
  }
  if (!problems.ok())
    throw ScenarioError(problems.joinedErrors());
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
  YamlProblems problems(path);
  const std::optional<std::string> text = readTextFile(path, problems);
  if (!text)
    throw ScenarioError(problems.joinedErrors());
  return loadScenarioFromString(*text, path, dirName(path), roots, seed_override);
}

}  // namespace ceiling_lamp_nav
