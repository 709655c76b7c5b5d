// detector_bias: the lamp detector's centre error on simulated frames, split into its radial
// part (along the direction from the principal point to the lamp) and its tangential part, as
// a function of the lamp's distance from the principal point; without ROS.
//
//   detector_bias [options] SCENARIO.yaml [SCENARIO.yaml ...]
//
// Simulates each scenario (scripted path, every frame captured so that automatic exposure runs
// as in a recording), runs the vision nodelet's per-frame path (LampPipeline with
// config/vision.yaml and the map's lamp sizes) on every N-th frame and compares each whole
// (not partial) detection with the true centre of the fully visible map lamp nearest it.
// Renderer effects can be changed for the run (--set), to find the one a bias comes from.
// Exit status: 0 done, 1 a scenario unusable, 2 usage.
//
// Example (a randomized world; build random_world and detector_bias first):
//   random_world --seed 11 --out /tmp/w11
//   detector_bias --package-dir . /tmp/w11/scenario.yaml
//   detector_bias --package-dir . --set vignetting=0 /tmp/w11/scenario.yaml

#include "ceiling_lamp_nav/config/yaml_reader.h"
#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/sim/scenario.h"
#include "ceiling_lamp_nav/sim/simulator.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/vision_params.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <utility>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

const char* const kUsage =
    "usage: detector_bias [options] SCENARIO.yaml [SCENARIO.yaml ...]\n"
    "  Runs the lamp detector (LampPipeline, config/vision.yaml) on the simulated frames of each\n"
    "  scenario and prints, per scenario and over all, the centre error of whole detections of\n"
    "  fully visible lamps split into radial (+ = away from the principal point) and tangential\n"
    "  parts, binned by the lamp's distance from the principal point (fraction of the largest\n"
    "  distance in the image), and the axis and size errors.\n"
    "  --package-dir D     roots for relative paths, D/config/vision.yaml (default .)\n"
    "  --every N           use every N-th captured frame (default 3)\n"
    "  --duration T        simulate at most T s of each scenario (default: all of it)\n"
    "  --set KEY=VALUE     change a render option of every scenario (repeatable): vignetting,\n"
    "                      halo_strength, halo_radius, noise_sigma, shot_noise, brightness,\n"
    "                      contrast, supersample, soft_edge (m, every lamp), fixed_exposure\n"
    "                      (relative exposure; turns automatic exposure off), texture_variation,\n"
    "                      tile_size (0 = no seams), louvre_bars and tubes (every lamp), blur_scale\n"
    "                      (motion blur times this: every exposure time scaled, the render kept)\n"
    "  --bins N            radius bins (default 5)\n"
    "  Exit status: 0 done, 1 a scenario unusable, 2 usage.\n";

int usageError(const std::string& why)
{
  std::fprintf(stderr, "detector_bias: %s\n%s", why.c_str(), kUsage);
  return 2;
}

struct Arguments
{
  std::string package_dir = ".";
  int every = 3;
  int bins = 5;
  double duration = 0.0;
  std::vector<std::pair<std::string, double>> sets;
  std::vector<std::string> scenarios;
};

bool parseNumber(const std::string& s, double& out)
{
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && std::isfinite(out);
}

//! The render effects --set changes, each with how it changes a scenario.
struct RenderSet
{
  const char* key;
  void (*apply)(Scenario& sc, double v);
};

void setEveryLamp(Scenario& sc, int CeilingLamp::*field, double v)
{
  for (CeilingLamp& l : sc.camera.scene.lamps)
    l.*field = static_cast<int>(v);
}

const RenderSet kRenderSets[] = {
  { "vignetting", [](Scenario& sc, double v) { sc.camera.render.vignetting = v; } },
  { "halo_strength", [](Scenario& sc, double v) { sc.camera.render.halo_strength = v; } },
  { "halo_radius", [](Scenario& sc, double v) { sc.camera.render.halo_radius = v; } },
  { "noise_sigma", [](Scenario& sc, double v) { sc.camera.render.noise_sigma = v; } },
  { "shot_noise", [](Scenario& sc, double v) { sc.camera.render.shot_noise = v; } },
  { "brightness", [](Scenario& sc, double v) { sc.camera.render.brightness = v; } },
  { "contrast", [](Scenario& sc, double v) { sc.camera.render.contrast = v; } },
  { "supersample", [](Scenario& sc, double v) { sc.camera.render.supersample = static_cast<int>(v); } },
  { "soft_edge",
    [](Scenario& sc, double v) {
      for (CeilingLamp& l : sc.camera.scene.lamps)
        l.soft_edge = v;
    } },
  { "fixed_exposure",
    [](Scenario& sc, double v) {
      sc.camera.exposure.automatic = false;
      sc.camera.exposure.time = v * sc.camera.exposure.reference_time;
    } },
  { "texture_variation", [](Scenario& sc, double v) { sc.camera.scene.texture_variation = v; } },
  { "tile_size", [](Scenario& sc, double v) { sc.camera.scene.tile_size = v; } },
  { "louvre_bars", [](Scenario& sc, double v) { setEveryLamp(sc, &CeilingLamp::louvre_bars, v); } },
  { "tubes", [](Scenario& sc, double v) { setEveryLamp(sc, &CeilingLamp::tubes, v); } },
  { "blur_scale",
    [](Scenario& sc, double v) {
      ExposureParams& e = sc.camera.exposure;
      for (double* t : { &e.time, &e.reference_time, &e.min_time, &e.max_time })
        *t *= v;
    } },
};

const RenderSet* findRenderSet(const std::string& key)
{
  for (const RenderSet& r : kRenderSets)
    if (key == r.key)
      return &r;
  return nullptr;
}

bool parseSet(const std::string& text, Arguments& a, int& status)
{
  const std::size_t eq = text.find('=');
  double v = 0.0;
  if (eq == std::string::npos || !parseNumber(text.substr(eq + 1), v))
    return (status = usageError("--set: '" + text + "' is not KEY=NUMBER")), false;
  const std::string key = text.substr(0, eq);
  if (!findRenderSet(key))
    return (status = usageError("--set: unknown key '" + key + "'")), false;
  a.sets.emplace_back(key, v);
  return true;
}

bool parseArguments(int argc, char** argv, Arguments& a, int& status)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string o = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (o == "-h" || o == "--help")
    {
      std::fprintf(stdout, "%s", kUsage);
      status = 0;
      return false;
    }
    if (o == "--package-dir" || o == "--every" || o == "--duration" || o == "--set" || o == "--bins")
    {
      const char* v = value();
      if (!v)
        return (status = usageError(o + " needs a value")), false;
      double x = 0.0;
      if (o == "--package-dir")
        a.package_dir = v;
      else if (o == "--set")
      {
        if (!parseSet(v, a, status))
          return false;
      }
      else if (!parseNumber(v, x) || x < (o == "--duration" ? 0.0 : 1.0))
        return (status = usageError(o + ": '" + v + "' is not a valid number")), false;
      else if (o == "--every")
        a.every = static_cast<int>(x);
      else if (o == "--bins")
        a.bins = std::min(20, static_cast<int>(x));
      else
        a.duration = x;
      continue;
    }
    if (o.size() > 1 && o[0] == '-')
      return (status = usageError("unknown option '" + o + "'")), false;
    a.scenarios.push_back(o);
  }
  if (a.scenarios.empty())
    return (status = usageError("expected at least one SCENARIO.yaml")), false;
  return true;
}

//! Sums of the errors of the detections in one radius bin.
struct Bin
{
  long n = 0;
  double radial = 0, radial2 = 0, tangential = 0, tangential2 = 0, theta2 = 0, length = 0, width = 0;
  void add(double er, double et, double dtheta, double dl, double dw)
  {
    ++n;
    radial += er;
    radial2 += er * er;
    tangential += et;
    tangential2 += et * et;
    theta2 += dtheta * dtheta;
    length += dl;
    width += dw;
  }
  void add(const Bin& b)
  {
    n += b.n;
    radial += b.radial;
    radial2 += b.radial2;
    tangential += b.tangential;
    tangential2 += b.tangential2;
    theta2 += b.theta2;
    length += b.length;
    width += b.width;
  }
};

struct Table
{
  std::vector<Bin> bins;
  explicit Table(int n) : bins(static_cast<std::size_t>(n)) {}
  void add(const Table& t)
  {
    for (std::size_t i = 0; i < bins.size(); ++i)
      bins[i].add(t.bins[i]);
  }
};

void printRow(const char* label, const Bin& b)
{
  if (b.n == 0)
  {
    std::printf("  %-11s %6d\n", label, 0);
    return;
  }
  const double n = static_cast<double>(b.n);
  std::printf("  %-11s %6ld %+8.3f %7.3f %+8.3f %7.3f %7.3f %+7.3f %+7.3f\n", label, b.n, b.radial / n,
              std::sqrt(b.radial2 / n), b.tangential / n, std::sqrt(b.tangential2 / n),
              std::sqrt(b.theta2 / n) * 180.0 / M_PI, b.length / n, b.width / n);
}

void printTable(const std::string& title, const Table& t)
{
  std::printf("%s\n  %-11s %6s %8s %7s %8s %7s %7s %7s %7s\n", title.c_str(), "radius", "n", "radial", "rms",
              "tang", "rms", "theta", "length", "width");
  std::printf("  %-11s %6s %8s %7s %8s %7s %7s %7s %7s\n", "(fraction)", "", "(px)", "(px)", "(px)", "(px)", "(deg)",
              "(px)", "(px)");
  Bin all;
  const int nb = static_cast<int>(t.bins.size());
  for (int i = 0; i < nb; ++i)
  {
    char label[32];
    std::snprintf(label, sizeof(label), "%.2f-%.2f", double(i) / nb, double(i + 1) / nb);
    printRow(label, t.bins[static_cast<std::size_t>(i)]);
    all.add(t.bins[static_cast<std::size_t>(i)]);
  }
  printRow("all", all);
}

double wrapAxis(double a)
{
  while (a > 0.5 * M_PI)
    a -= M_PI;
  while (a <= -0.5 * M_PI)
    a += M_PI;
  return a;
}

//! Adds the errors of `lamps` against the frame's truth to `t`.
void score(const FrameInfo& f, const CameraModel& cam, const std::vector<LampDetection>& lamps, Table& t)
{
  const double cx = cam.pcx, cy = cam.pcy;
  const double rmax = std::hypot(std::max(cx, cam.width - 1 - cx), std::max(cy, cam.height - 1 - cy));
  for (const LampDetection& d : lamps)
  {
    if (d.partial)
      continue;
    const LampTruth* best = nullptr;
    double best_d = 1e300;
    for (const LampInFrame& l : f.lamps)
    {
      const double e = std::hypot(d.u - l.truth.u, d.v - l.truth.v);
      if (e < best_d)
      {
        best_d = e;
        best = &l.truth;
      }
    }
    if (!best || !best->fully_visible || best_d > 0.5 * best->width_px + 2.0)
      continue;
    const double rx = best->u - cx, ry = best->v - cy, r = std::hypot(rx, ry);
    if (r < 1e-6)
      continue;
    const double ux = rx / r, uy = ry / r;
    const double ex = d.u - best->u, ey = d.v - best->v;
    const int bin = std::clamp(static_cast<int>(r / rmax * t.bins.size()), 0, static_cast<int>(t.bins.size()) - 1);
    t.bins[static_cast<std::size_t>(bin)].add(ex * ux + ey * uy, -ex * uy + ey * ux,
                                              wrapAxis(d.theta - best->theta), d.length - best->length_px,
                                              d.width - best->width_px);
  }
}

Table runScenario(const Arguments& a, const std::string& path, const VisionNodeParams& vision)
{
  Scenario sc = loadScenario(path, { a.package_dir });
  for (const auto& [key, v] : a.sets)
    findRenderSet(key)->apply(sc, v);
  if (a.duration > 0.0)
    sc.duration = a.duration;
  Simulator sim(sc);
  sim.setScripted(true);
  LampPipeline pipeline;
  configurePipeline(vision, pipeline);
  const MapLampSizes sizes = mapLampSizes(sc.map);
  pipeline.setMapLampSizes(sizes.sizes, sizes.plane_height);
  Table t(a.bins);
  std::vector<uint8_t> raw;
  long k = 0;
  while (true)
  {
    const double tf = sim.camera().nextCaptureTime();
    if (tf > sim.endTime())
      break;
    sim.advanceTo(tf);
    const size_t step = sim.camera().step();
    raw.resize(step * static_cast<size_t>(sim.camera().mode().height));
    const FrameInfo f = sim.captureFrame(raw.data(), step);
    if (f.dropped || k++ % a.every != 0)
      continue;
    const CameraModel& cam = sim.camera().model(f.mode);
    const std::vector<LampDetection>& lamps =
        pipeline.process(FrameView{ f.encoding, raw.data(), f.width, f.height, f.step }, cam, f.capture_time,
                         sim.camera().baseTCamera().translation().z());
    score(f, pipeline.pixelFrame(), lamps, t);
  }
  return t;
}

int run(const Arguments& a)
{
  YamlProblems problems(a.package_dir + "/config/vision.yaml");
  const VisionNodeParams vision = loadVisionParams(a.package_dir + "/config/vision.yaml", problems);
  if (!problems.ok())
  {
    std::fprintf(stderr, "detector_bias: %s\n", problems.joinedErrors().c_str());
    return 1;
  }
  std::string sets;
  for (const auto& [key, v] : a.sets)
    sets += " " + key + "=" + std::to_string(v);
  std::printf("# detector_bias%s (1 in %d captured frames)\n", sets.c_str(), a.every);
  Table total(a.bins);
  for (const std::string& path : a.scenarios)
  {
    const Table t = runScenario(a, path, vision);
    printTable(path, t);
    total.add(t);
  }
  if (a.scenarios.size() > 1)
    printTable("all scenarios", total);
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  Arguments a;
  int status = 0;
  if (!parseArguments(argc, argv, a, status))
    return status;
  try
  {
    return run(a);
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "detector_bias: %s\n", e.what());
    return 1;
  }
}
