// Randomized worlds (random_world.h): a corridor layout with its lamps, a lens, a sensor, a
// mount, odometry errors and a path, drawn from a seed and written as map and scenario YAML.
#include "ceiling_lamp_nav/sim/random_world.h"

#include "ceiling_lamp_nav/config/text_format.h"
#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{

namespace
{

//! Draws from the world's engine with explicit scaling (the std distributions' algorithms are
//! not specified, so a seed would not give the same world with every standard library).
class Draw
{
public:
  explicit Draw(uint32_t seed)
  {
    std::seed_seq s{ seed, 0x3011du, 0x9e37u };
    g_.seed(s);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(g_()) / 4294967296.0); }
  double logUniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  //! lo..hi inclusive
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform(0.0, 1.0) * (hi - lo + 1)); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  template <class T>
  const T& pick(const std::vector<T>& v)
  {
    return v[static_cast<size_t>(integer(0, static_cast<int>(v.size()) - 1))];
  }

private:
  std::mt19937 g_;
};

struct GenLamp
{
  std::string id;
  double x = 0.0, y = 0.0, yaw = 0.0, length = 1.2, width = 0.3;
  bool branch = false;
};

struct GenNode
{
  std::string id, type;
  double x = 0.0, y = 0.0;
  bool has_yaw = false;
  double yaw = 0.0;
};

struct GenEdge
{
  std::string from, to;
  std::vector<std::string> lamps;
};

//! Lens of one world.
struct Lens
{
  double fx = 0, fy = 0, cx = 0, cy = 0, k1 = 0, k2 = 0, k3 = 0, p1 = 0, p2 = 0, hfov_deg = 0;
};

double radial(const Lens& l, double r)
{
  const double r2 = r * r;
  return r * (1.0 + l.k1 * r2 + l.k2 * r2 * r2 + l.k3 * r2 * r2 * r2);
}

//! The radial distortion rises steadily (invertible) up to the distorted radius `rd_max`.
bool monotonicUpTo(const Lens& l, double rd_max)
{
  constexpr double kStep = 0.005;
  for (double r = 0.0; r < 4.0; r += kStep)
  {
    if (radial(l, r + kStep) - radial(l, r) < 0.2 * kStep)
      return false;
    if (radial(l, r) > rd_max)
      return true;
  }
  return false;
}

//! k1 -0.1..-0.4 with k2, k3 and tangential terms, an off-centre principal point and a
//! horizontal field of view of 50-90 deg (of the raw image's width), invertible over the image.
Lens drawLens(Draw& d, int width, int height)
{
  Lens l;
  for (int attempt = 0; attempt < 200; ++attempt)
  {
    l.k1 = d.uniform(-0.4, -0.1);
    l.k2 = d.uniform(0.0, 0.6) * -l.k1;
    l.k3 = d.uniform(-0.02, 0.02);
    l.p1 = d.uniform(-0.002, 0.002);
    l.p2 = d.uniform(-0.002, 0.002);
    l.hfov_deg = d.uniform(50.0, 90.0);
    l.cx = (width - 1) / 2.0 + d.uniform(-0.04, 0.04) * width;
    l.cy = (height - 1) / 2.0 + d.uniform(-0.04, 0.04) * height;
    const double r_edge = std::tan(0.5 * l.hfov_deg * M_PI / 180.0);
    if (!monotonicUpTo(l, radial(l, r_edge) * 0.999))
      continue;
    l.fx = (width / 2.0) / radial(l, r_edge);
    l.fy = l.fx * (1.0 + d.uniform(-0.01, 0.01));
    const double corner = std::hypot(std::max(l.cx, width - l.cx) / l.fx, std::max(l.cy, height - l.cy) / l.fy);
    if (monotonicUpTo(l, 1.1 * corner))
      return l;
  }
  throw std::logic_error("random world: no invertible lens drawn");
}

//! A corridor layout with its lamps, nodes and edges; the path through it.
class LayoutBuilder
{
public:
  LayoutBuilder(Draw& d, WorldClass c) : d_(d), fast_(c == WorldClass::Res176) {}

  void build()
  {
    kind_ = d_.integer(0, 2);  // straight, L, T
    twin_ = d_.chance(0.4);
    across_ = d_.chance(0.6);
    drawSize(length_, width_);
    do
      drawSize(branch_length_, branch_width_);
    while (std::abs(branch_length_ - length_) < 0.2 && std::abs(branch_width_ - width_) < 0.08);
    const double min_spacing = across_ ? 1.8 : std::max(1.8, length_ + 0.4);
    spacing_ = d_.uniform(min_spacing, std::max(min_spacing, 3.6));
    branch_spacing_ = d_.chance(0.5) ? spacing_ : d_.uniform(std::max(1.8, branch_length_ + 0.4), 3.6);
    const double lamp_half = across_ ? 0.5 * std::max(length_, branch_length_) : 0.5 * std::max(width_, branch_width_);
    twin_half_ = std::max(d_.uniform(0.5, 0.9), lamp_half + 0.2);
    buildMainLeg();
    if (kind_ > 0)
      buildBranches();
  }

  std::string kindName() const { return kind_ == 0 ? "straight" : kind_ == 1 ? "L" : "T-junction"; }

  Draw& d_;
  bool fast_;
  int kind_ = 0;
  bool twin_ = false, across_ = true;
  double length_ = 1.2, width_ = 0.3, branch_length_ = 1.2, branch_width_ = 0.3;
  double spacing_ = 2.4, branch_spacing_ = 2.4, twin_half_ = 0.7;
  std::vector<GenLamp> lamps;
  std::vector<GenNode> nodes;
  std::vector<GenEdge> edges;
  //! Path: waypoints (x, y) and turns; `turn_under` is the station of a turn in place (-1: none).
  std::vector<std::pair<double, double>> waypoints;
  double end_heading = 0.0, branch_heading = 0.0;
  double main_length = 0.0;
  std::vector<std::string> main_station_ids;  //!< first lamp id of each main station

private:
  void drawSize(double& length, double& width)
  {
    length = d_.uniform(0.6, 1.5);
    width = std::min(d_.uniform(0.12, 0.45), length / 1.6);
  }

  //! The lamps of one station at `s` m from (`ox`, `oy`) along heading `h`: one, or two across.
  std::vector<std::string> station(double ox, double oy, double h, double s, bool branch)
  {
    std::vector<std::string> ids;
    const double px = ox + s * std::cos(h), py = oy + s * std::sin(h);
    const std::vector<double> offsets = twin_ ? std::vector<double>{ twin_half_, -twin_half_ } : std::vector<double>{ 0.0 };
    for (double o : offsets)
    {
      GenLamp l;
      l.branch = branch;
      l.id = formatString("%s%02d", branch ? "B" : "L", static_cast<int>(branch ? ++branch_count_ : ++main_count_));
      l.x = px - o * std::sin(h);
      l.y = py + o * std::cos(h);
      l.yaw = wrapAngle(across_ ? h + M_PI / 2 : h);
      l.length = branch ? branch_length_ : length_;
      l.width = branch ? branch_width_ : width_;
      lamps.push_back(l);
      ids.push_back(l.id);
    }
    return ids;
  }

  void buildMainLeg()
  {
    const double lo = fast_ ? (kind_ == 0 ? 26.0 : 14.0) : (kind_ == 0 ? 16.0 : 8.0);
    const double hi = fast_ ? (kind_ == 0 ? 34.0 : 20.0) : (kind_ == 0 ? 22.0 : 13.0);
    const double first = d_.uniform(0.6, std::min(1.6, spacing_));
    const int n = std::max(2, static_cast<int>(std::lround((d_.uniform(lo, hi) - first) / spacing_)) + 1);
    main_length = first + (n - 1) * spacing_;
    GenEdge e{ "start", kind_ == 0 ? "end" : (kind_ == 1 ? "corner" : "junction"), {} };
    for (int k = 0; k < n; ++k)
    {
      const std::vector<std::string> ids = station(0.0, 0.0, 0.0, first + k * spacing_, false);
      e.lamps.insert(e.lamps.end(), ids.begin(), ids.end());
      main_station_ids.push_back(ids.front());
      corner_ids_ = ids;
    }
    nodes.push_back({ "start", "end_corridor", 0.0, 0.0, true, 0.0 });
    if (kind_ == 0)
    {
      const double end = main_length + d_.uniform(0.4, 1.0);
      nodes.push_back({ "end", "door", end, 0.0, true, 0.0 });
      waypoints.push_back({ end, 0.0 });
    }
    else
    {
      nodes.push_back({ e.to, kind_ == 1 ? "corner" : "t_junction", main_length, 0.0, false, 0.0 });
      waypoints.push_back({ main_length, 0.0 });
    }
    edges.push_back(e);
  }

  //! One branch from the corner / junction along heading `h`; returns its end.
  std::pair<double, double> branch(const std::string& end_id, double h, double lo, double hi)
  {
    const int n = std::max(2, static_cast<int>(std::lround(d_.uniform(lo, hi) / branch_spacing_)));
    GenEdge e{ edges.front().to, end_id, corner_ids_ };
    for (int k = 1; k <= n; ++k)
    {
      const std::vector<std::string> ids = station(main_length, 0.0, h, k * branch_spacing_, true);
      e.lamps.insert(e.lamps.end(), ids.begin(), ids.end());
    }
    const double reach = n * branch_spacing_ + d_.uniform(0.4, 1.0);
    const double ex = main_length + reach * std::cos(h), ey = reach * std::sin(h);
    nodes.push_back({ end_id, "door", ex, ey, true, wrapAngle(h) });
    edges.push_back(e);
    return { ex, ey };
  }

  void buildBranches()
  {
    const double lo = fast_ ? 10.0 : 5.0, hi = fast_ ? 14.0 : 9.0;
    const double side = d_.chance(0.5) ? 1.0 : -1.0;
    branch_heading = side * M_PI / 2;
    const std::pair<double, double> end = branch("end", branch_heading, lo, hi);
    if (kind_ == 2)
      branch("end_other", -branch_heading, 0.5 * lo, 0.5 * hi);
    waypoints.push_back(end);
    end_heading = branch_heading;
  }

  int main_count_ = 0, branch_count_ = 0;
  std::vector<std::string> corner_ids_;
};

//! The whole world: layout, then the scenario's sections, each appending YAML text and facts.
class WorldWriter
{
public:
  WorldWriter(uint32_t seed, WorldClass c) : d_(seed), layout_(d_, c)
  {
    world_.seed = seed;
    world_.world_class = c == WorldClass::Any ? (d_.chance(0.5) ? WorldClass::Res352 : WorldClass::Res176) : c;
    layout_.fast_ = world_.world_class == WorldClass::Res176;
  }

  RandomWorld write()
  {
    const bool fast = layout_.fast_;
    fact("class", fast ? "176x144 at 1.2 m/s" : "352x288-class");
    layout_.build();
    writeMap();
    std::ostringstream& s = sc_;
    s << "# A randomized world (random_world --seed " << world_.seed << "; src/sim/random_world.cpp).\n";
    s << "name: random_world_" << world_.seed << "\n";
    s << "map: " << world_.map_file << "\nseed: " << world_.seed << "\nstart: {node: start}\n";
    writeCamera();
    writeCeilingAndLamps();
    writeOdometry();
    writePath();
    std::ostringstream desc;
    for (const auto& kv : world_.facts)
      desc << kv.first << ": " << kv.second << "; ";
    world_.scenario_yaml = sc_.str() + "description: \"" + desc.str() + "\"\n";
    return world_;
  }

private:
  void fact(const std::string& k, const std::string& v) { world_.facts.emplace_back(k, v); }

  void writeMap()
  {
    LayoutBuilder& L = layout_;
    ceiling_ = d_.uniform(2.4, 3.5);
    std::ostringstream m;
    m << "# A randomized world's map (random_world --seed " << world_.seed << ").\nframe_id: map\n";
    m << formatString("ceiling_height: %.3f\nlamp_size: {length: %.3f, width: %.3f}\nlamps:\n", ceiling_, L.length_, L.width_);
    for (const GenLamp& l : L.lamps)
    {
      m << formatString("  - {id: %s, x: %.4f, y: %.4f, yaw: %.7f", l.id.c_str(), l.x, l.y, l.yaw);
      if (l.branch)
        m << formatString(", length: %.3f, width: %.3f", l.length, l.width);
      m << "}\n";
    }
    m << "nodes:\n";
    for (const GenNode& n : L.nodes)
    {
      m << formatString("  - {id: %s, type: %s, x: %.4f, y: %.4f", n.id.c_str(), n.type.c_str(), n.x, n.y);
      if (n.has_yaw)
        m << formatString(", yaw: %.7f", n.yaw);
      m << "}\n";
    }
    m << "edges:\n";
    for (const GenEdge& e : L.edges)
    {
      m << "  - {from: " << e.from << ", to: " << e.to << ", lamps: [";
      for (size_t i = 0; i < e.lamps.size(); ++i)
        m << (i ? ", " : "") << e.lamps[i];
      m << "]}\n";
    }
    world_.map_yaml = m.str();
    fact("layout", L.kindName() + (L.twin_ ? ", twin rows" : ", single row") + (L.across_ ? ", lamps across" : ", lamps along"));
    fact("lamps", formatString("%zu, spacing %.2f m (branch %.2f m), size %.2fx%.2f m (branch %.2fx%.2f m)", L.lamps.size(),
                      L.spacing_, L.branch_spacing_, L.length_, L.width_, L.branch_length_, L.branch_width_));
    fact("ceiling_height", formatString("%.2f m", ceiling_));
  }

  void writeCamera()
  {
    const bool fast = layout_.fast_;
    const std::vector<std::pair<int, int>> sizes = { { 320, 240 }, { 352, 288 }, { 384, 288 }, { 400, 300 },
                                                     { 480, 360 }, { 512, 384 }, { 640, 480 } };
    const std::pair<int, int> wh = fast ? std::make_pair(176, 144) : d_.pick(sizes);
    const double fps = fast ? std::round(d_.uniform(12.0, 15.0)) : std::round(2.0 * d_.uniform(8.0, 12.0)) / 2.0;
    world_.speed = fast ? 1.2 : std::round(100.0 * d_.uniform(0.4, 0.6)) / 100.0;
    const Lens l = drawLens(d_, wh.first, wh.second);
    std::ostringstream& s = sc_;
    s << "camera:\n";
    s << formatString("  modes: {main: {width: %d, height: %d, fps: %.1f}}\n", wh.first, wh.second, fps);
    s << "  encoding: " << (d_.chance(0.5) ? "mono8" : "yuv422") << "\n";
    s << formatString("  intrinsics: {width: %d, height: %d, fx: %.3f, fy: %.3f, cx: %.3f, cy: %.3f, k1: %.5f, k2: %.5f, "
             "k3: %.5f, p1: %.5f, p2: %.5f}\n",
             wh.first, wh.second, l.fx, l.fy, l.cx, l.cy, l.k1, l.k2, l.k3, l.p1, l.p2);
    const double delay = d_.uniform(0.0, 0.18), jitter = d_.uniform(0.0, 0.02);
    const double drop = d_.chance(0.7) ? d_.uniform(0.0, 0.05) : 0.0;
    s << formatString("  delay: {min: %.4f, max: %.4f}\n  drop_probability: %.4f\n", delay, delay + jitter, drop);
    fact("resolution", formatString("%dx%d at %.1f fps, %.2f m/s", wh.first, wh.second, fps, world_.speed));
    fact("lens", formatString("hfov %.1f deg, fx %.1f px, k1 %.3f k2 %.3f k3 %.3f p1 %.4f p2 %.4f, principal point (%.1f, %.1f)",
                     l.hfov_deg, l.fx, l.k1, l.k2, l.k3, l.p1, l.p2, l.cx, l.cy));
    fact("latency", formatString("%.0f-%.0f ms, dropped frames %.1f %%", 1e3 * delay, 1e3 * (delay + jitter), 100.0 * drop));
    writeSensorAndMount(wh.first);
  }

  void writeSensorAndMount(int width)
  {
    std::ostringstream& s = sc_;
    const bool automatic = d_.chance(0.6);
    const double time = d_.uniform(0.005, 0.015), target = d_.uniform(35.0, 65.0);
    s << formatString("  exposure: {auto: %s, time: %.4f, target_background: %.1f}\n", automatic ? "true" : "false", time, target);
    const double noise = d_.uniform(1.0, 5.0), vignetting = d_.uniform(0.1, 0.6);
    const double halo_strength = d_.uniform(0.08, 0.3), halo_radius = d_.uniform(0.04, 0.25);
    s << formatString("  noise_sigma: %.2f\n  vignetting: %.3f\n  halo_strength: %.3f\n  halo_radius: %.3f\n  supersample: %d\n",
             noise, vignetting, halo_strength, halo_radius, width > 400 ? 2 : 3);
    const double mx = d_.uniform(-0.15, 0.20), my = d_.uniform(-0.10, 0.10), mz = d_.uniform(0.25, 0.60);
    const double yaw = d_.uniform(-180.0, 180.0), roll = d_.uniform(-0.3, 0.3), pitch = d_.uniform(-0.3, 0.3);
    s << formatString("  mount: {x: %.4f, y: %.4f, z: %.4f, roll_deg: %.3f, pitch_deg: %.3f, yaw_deg: %.2f}\n", mx, my, mz, roll,
             pitch, yaw);
    fact("exposure", automatic ? formatString("automatic, background %.0f", target) : formatString("fixed %.1f ms", 1e3 * time));
    fact("sensor", formatString("noise %.1f grey, vignetting %.2f, halo %.2f over %.2f m", noise, vignetting, halo_strength,
                       halo_radius));
    fact("mount", formatString("x %.3f y %.3f z %.3f m, yaw %.1f deg, roll %.2f pitch %.2f deg", mx, my, mz, yaw, roll, pitch));
  }

  //! Ceiling and default lamp style; per-lamp brightness; branch style; dark lamps; extras.
  void writeCeilingAndLamps()
  {
    const int bars = d_.pick(std::vector<int>{ 0, 0, 4, 6, 8 });
    const int tubes = d_.chance(0.35) ? 2 : 1;
    const double soft = bars == 0 && d_.chance(0.6) ? d_.uniform(0.01, 0.04) : 0.0;
    const double gap = d_.uniform(0.2, 0.4), radiance = d_.uniform(0.9, 1.4);
    sc_ << formatString("ceiling: {tile_size: %.2f, albedo: %.3f, seam_darkening: %.2f, louvre_bars: %d, radiance: %.3f, "
               "tubes: %d, tube_gap: %.3f, soft_edge: %.3f}\n",
               d_.pick(std::vector<double>{ 0.0, 0.6, 0.6, 0.625 }), d_.uniform(0.15, 0.35), d_.uniform(0.1, 0.4), bars,
               radiance, tubes, gap, soft);
    const int branch_bars = d_.chance(0.5) ? bars : d_.pick(std::vector<int>{ 0, 4, 6 });
    const int branch_tubes = d_.chance(0.5) ? tubes : 3 - tubes;
    sc_ << "lamp_styles:\n";
    for (const GenLamp& l : layout_.lamps)
    {
      sc_ << formatString("  - {lamp: %s, radiance: %.3f", l.id.c_str(), radiance * d_.uniform(0.8, 1.2));
      if (l.branch)
        sc_ << formatString(", louvre_bars: %d, tubes: %d", branch_bars, branch_tubes);
      sc_ << "}\n";
    }
    fact("lamp_style", formatString("%d tube(s)%s, %d louvre bars%s; branch: %d tube(s), %d bars; brightness x%.2f +-20 %%", tubes,
                           tubes == 2 ? formatString(" gap %.2f", gap).c_str() : "", bars,
                           soft > 0 ? formatString(", diffuser edge %.0f mm", 1e3 * soft).c_str() : "", branch_tubes,
                           branch_bars, radiance));
    writeDarkAndExtras();
  }

  void writeDarkAndExtras()
  {
    std::vector<std::string> ids;
    for (const GenLamp& l : layout_.lamps)
      ids.push_back(l.id);
    const int dark = d_.integer(0, static_cast<int>(ids.size()) / 10);
    std::string dark_list;
    for (int i = 0; i < dark; ++i)
    {
      const int k = d_.integer(i, static_cast<int>(ids.size()) - 1);
      std::swap(ids[static_cast<size_t>(i)], ids[static_cast<size_t>(k)]);
      dark_list += (i ? ", " : "") + ids[static_cast<size_t>(i)];
    }
    if (dark > 0)
      sc_ << "lamps_out_of_order: [" << dark_list << "]\n";
    fact("dark_lamps", dark > 0 ? dark_list : "none");
    const int extras = d_.integer(0, 3);
    if (extras > 0)
      sc_ << "extras:\n";
    const LayoutBuilder& L = layout_;
    const double clear = L.twin_half_ + 0.5 * std::max(L.length_, L.branch_length_) + 0.35;
    for (int i = 0; i < extras; ++i)
    {
      const double along = d_.uniform(0.5, L.main_length), side = (d_.chance(0.5) ? 1 : -1) * d_.uniform(clear, clear + 0.5);
      const bool sign = d_.chance(0.5);
      sc_ << formatString("  - {label: %s, x: %.3f, y: %.3f, z: %.3f, yaw: %.3f, length: %.2f, width: %.2f, radiance: %.2f}\n",
                 sign ? "exit_sign" : "skylight", along, side, sign ? ceiling_ - 0.05 : ceiling_, d_.uniform(-1.6, 1.6),
                 sign ? 0.36 : 0.6, sign ? 0.15 : 0.6, sign ? 0.9 : 1.5);
    }
    fact("extras", formatString("%d bright non-lamps", extras));
  }

  void writeOdometry()
  {
    const double mean = d_.uniform(-0.015, 0.015), diff = d_.uniform(-0.01, 0.01);
    const double base = d_.uniform(-0.02, 0.02);
    world_.slip_sigma = d_.logUniform(0.0005, 0.003);
    const int ticks = d_.pick(std::vector<int>{ 512, 1024, 2048, 4096 });
    sc_ << formatString("odometry_errors: {radius_error_left: %.5f, radius_error_right: %.5f, wheel_base_error: %.5f, "
               "slip_sigma: %.6f, ticks_per_rev: %d}\n",
               mean - 0.5 * diff, mean + 0.5 * diff, base, world_.slip_sigma, ticks);
    fact("odometry", formatString("wheel radius errors left %+.2f %% right %+.2f %%, wheel base %+.2f %%, %d ticks/rev",
                         100.0 * (mean - 0.5 * diff), 100.0 * (mean + 0.5 * diff), 100.0 * base, ticks));
    fact("slip", formatString("%.2f mm/sqrt(m)", 1e3 * world_.slip_sigma));
  }

  void writePath()
  {
    LayoutBuilder& L = layout_;
    const double v = world_.speed;
    const double rate = L.fast_ ? 60.0 : 30.0;
    sc_ << formatString("speed: %.2f\nturn_rate_deg: %.1f\npath:\n", v, rate);
    std::string turns = "none";
    const int stations = static_cast<int>(L.main_station_ids.size());
    if (stations >= 3 && d_.chance(0.5))
    {
      const int k = d_.integer(1, stations - 2);
      const double x = L.lamps[0].x + k * L.spacing_;  // the station's centre on the corridor axis
      const double turn = (d_.chance(0.5) ? 1 : -1) * d_.uniform(90.0, 270.0);
      sc_ << formatString("  - {x: %.4f, y: 0.0, label: \"under the lamps of station %d\"}\n", x, k + 1);
      sc_ << formatString("  - {turn_deg: %.1f, label: \"turn in place under a lamp\"}\n  - {turn_to_deg: 0.0}\n", turn);
      turns = formatString("%.0f deg in place at x %.2f m", turn, x);
    }
    const auto& w = L.waypoints;
    sc_ << formatString("  - {x: %.4f, y: %.4f, label: \"along the main corridor\"}\n", w[0].first, w[0].second);
    if (w.size() > 1)
    {
      sc_ << formatString("  - {turn_to_deg: %.1f, label: \"into the branch\"}\n", L.branch_heading * 180.0 / M_PI);
      sc_ << formatString("  - {node: end, label: \"along the branch\"}\n");
    }
    fact("turn_under_lamp", turns);
  }

  Draw d_;
  LayoutBuilder layout_;
  RandomWorld world_;
  std::ostringstream sc_;
  double ceiling_ = 2.9;
};

void writeFile(const std::string& path, const std::string& text)
{
  std::ofstream f(path);
  f << text;
  if (!f)
    throw std::runtime_error("random world: cannot write " + path);
}

}  // namespace

RandomWorld generateRandomWorld(uint32_t seed, WorldClass world_class)
{
  return WorldWriter(seed, world_class).write();
}

double longestLampFreeStretch(const Scenario& sc, double step)
{
  const CameraSimConfig& cam = sc.camera;
  double scale = 1.0;
  for (const CameraMode& m : cam.modes)
    if (m.name == cam.initial_mode)
      scale = static_cast<double>(m.width) / cam.model.width;
  const CameraModel model = cam.model.scaled(scale);
  std::vector<const CeilingLamp*> lit;
  for (size_t i = 0; i < cam.scene.lamps.size(); ++i)
    if (cam.schedules.empty() || !cam.schedules[i].out_of_order)
      lit.push_back(&cam.scene.lamps[i]);
  double x = sc.start.x, y = sc.start.y, longest = 0.0, run = 0.0;
  for (const PathSegment& s : sc.path)
  {
    if (s.kind != PathSegment::Kind::Waypoint)
      continue;
    const double len = std::hypot(s.x - x, s.y - y), yaw = std::atan2(s.y - y, s.x - x);
    for (double t = 0.0; t < len; t += step)
    {
      Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();
      world_T_base.translation() = Eigen::Vector3d(x + t * std::cos(yaw), y + t * std::sin(yaw), 0.0);
      world_T_base.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Isometry3d world_T_camera = world_T_base * cam.base_T_camera;
      bool seen = false;
      for (const CeilingLamp* l : lit)
        seen = seen || projectLamp(model, world_T_camera, *l).in_view;
      run = seen ? 0.0 : run + std::min(step, len - t);
      longest = std::max(longest, run);
    }
    x = s.x;
    y = s.y;
  }
  return longest;
}

Scenario writeRandomWorld(const RandomWorld& world, const std::string& dir, const std::vector<std::string>& roots,
                          double* lamp_free_stretch)
{
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error("random world: cannot create " + dir + ": " + ec.message());
  writeFile(dir + "/" + world.map_file, world.map_yaml);
  writeFile(dir + "/scenario.yaml", world.scenario_yaml);
  Scenario sc = loadScenario(dir + "/scenario.yaml", roots);
  const double stretch = longestLampFreeStretch(sc);
  if (lamp_free_stretch)
    *lamp_free_stretch = stretch;
  std::ostringstream d;
  d << "seed: " << world.seed << "\n";
  for (const auto& kv : world.facts)
    d << kv.first << ": " << kv.second << "\n";
  d << formatString("class_id: %d\nslip_mm_per_sqrt_m: %.3f\nlamp_free_stretch_m: %.2f\n", static_cast<int>(world.world_class),
           1e3 * world.slip_sigma, stretch);
  writeFile(dir + "/world.txt", d.str());
  return sc;
}

}  // namespace ceiling_lamp_nav
