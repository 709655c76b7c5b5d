// The vision front end on simulated frames of shipped scenarios: the
// simulator core (no ROS) drives the robot along a scenario with every camera effect on (motion
// blur from speed x exposure, automatic exposure, noise, vignetting, halo, louvre bars, lens
// distortion, webcam encodings), LampDetector measures every frame with that frame's camera model
// and the known lamp size in pixels, and the detections are matched to the truth (projectLamp of
// the map lamps with the simulator's true camera pose at the capture stamp). The same figures
// are computed, in the same printout, on
//   - static twins: each scenario frame rendered again at the same pose, exposure and mode but
//     without motion blur (isolates what the motion costs), and
//   - unit-style frames: one static lamp on a pose grid with the default RenderOptions, as in
//     test_sim_vision_accuracy (the "unit-test frames" the scenario frames are compared with).
// The bounds asserted are the vision targets: fully visible lamps 0.3 px mean / 1 px max centre
// error and 0.5 deg max orientation error, recovered partial lamps 2 px mean.

#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/sim/scenario.h"
#include "ceiling_lamp_nav/sim/simulator.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/shape_recovery.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

constexpr double kRadToDeg = 180.0 / M_PI;

//! The package directory, from this file's path (test/unit/<file>), so that the test finds the
//! scenarios whatever its working directory.
std::string packageDir()
{
  std::string f = __FILE__;
  for (int i = 0; i < 3; ++i)
  {
    const size_t p = f.find_last_of('/');
    if (p == std::string::npos)
      return ".";
    f.erase(p);
  }
  return f.empty() ? "/" : f;
}

struct Figures
{
  std::vector<double> full_err;     // px, fully visible lamps
  std::vector<double> full_theta;   // rad
  std::vector<double> rec_err;      // px, recovered partial lamps
  int frames = 0;
  int full_lamps = 0, full_missed = 0, full_flagged_partial = 0;
  int partial_lamps = 0, partial_detected = 0, partial_recovered = 0;
  int detections = 0;
  int extras_detected = 0;     // detections of bright non-lamps (skylights, exit signs)
  int unexplained = 0;         // detections matching neither a map lamp nor an extra
  double max_blur_px = 0.0;    // largest image motion during an exposure (raw px)
  // Signed centre error of fully visible lamps along the frame's blur direction (px, rectified
  // minus truth), for frames with more than 1 px of blur: a bias here would mean the truth's
  // instant and the blur's centre disagree.
  std::vector<double> along_blur;
  std::vector<double> rec_along_blur;  // the same for recovered partial lamps

  static double mean(const std::vector<double>& v)
  {
    double s = 0.0;
    for (double e : v)
      s += e;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  }
  static double max(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }
  void add(const Figures& o)
  {
    full_err.insert(full_err.end(), o.full_err.begin(), o.full_err.end());
    full_theta.insert(full_theta.end(), o.full_theta.begin(), o.full_theta.end());
    rec_err.insert(rec_err.end(), o.rec_err.begin(), o.rec_err.end());
    along_blur.insert(along_blur.end(), o.along_blur.begin(), o.along_blur.end());
    rec_along_blur.insert(rec_along_blur.end(), o.rec_along_blur.begin(), o.rec_along_blur.end());
    frames += o.frames;
    full_lamps += o.full_lamps;
    full_missed += o.full_missed;
    full_flagged_partial += o.full_flagged_partial;
    partial_lamps += o.partial_lamps;
    partial_detected += o.partial_detected;
    partial_recovered += o.partial_recovered;
    detections += o.detections;
    extras_detected += o.extras_detected;
    unexplained += o.unexplained;
    max_blur_px = std::max(max_blur_px, o.max_blur_px);
  }
};

void printFigures(const char* kind, const std::string& name, const Figures& f)
{
  std::printf("[score] %-12s %-22s frames %4d | full %4d (missed %d, flagged partial %d) centre mean %.3f max %.3f px, "
              "theta max %.3f deg | partial %3d: detected %3d, recovered %3d, mean %.3f max %.3f px | detections %4d, "
              "extras detected %d, unexplained %d | blur max %.1f px\n",
              kind, name.c_str(), f.frames, f.full_lamps, f.full_missed, f.full_flagged_partial, Figures::mean(f.full_err),
              Figures::max(f.full_err), Figures::max(f.full_theta) * kRadToDeg, f.partial_lamps, f.partial_detected,
              f.partial_recovered, Figures::mean(f.rec_err), Figures::max(f.rec_err), f.detections, f.extras_detected,
              f.unexplained, f.max_blur_px);
  if (!f.along_blur.empty())
    std::printf("[score] %-12s %-22s signed centre error along the blur (%zu lamps, blur > 1 px): mean %+.3f px\n", kind,
                name.c_str(), f.along_blur.size(), Figures::mean(f.along_blur));
  if (!f.rec_along_blur.empty())
    std::printf("[score] %-12s %-22s recovered partial lamps' error along the blur (%zu lamps): |mean| %.3f px\n", kind,
                name.c_str(), f.rec_along_blur.size(), Figures::mean(f.rec_along_blur));
}

//! Known lamp rectangle in rectified px for a lamp `dz` m above the camera (pinhole through P).
LampShape shapeFor(const CameraModel& cam, double length, double width, double dz)
{
  const double f = 0.5 * (cam.pfx + cam.pfy);
  return LampShape{ length / dz * f, width / dz * f };
}

//! Matches `lamps` to the truth of one frame and accumulates the figures. `map_lamps` are every
//! lit map lamp (their truth is projected here, including lamps whose centre is outside the raw
//! image but whose edge shows), `extras` the bright non-lamps.
void scoreFrame(const CameraModel& cam, const Eigen::Isometry3d& world_T_camera,
                const std::vector<CeilingLamp>& map_lamps, const std::vector<CeilingLamp>& extras,
                const std::vector<LampDetection>& lamps, Figures& fig, const std::string& where,
                const Eigen::Vector2d& blur_px = Eigen::Vector2d::Zero())
{
  ++fig.frames;
  fig.detections += static_cast<int>(lamps.size());
  std::vector<bool> used(lamps.size(), false);
  auto nearest = [&](const LampTruth& t, double gate) {
    int best = -1;
    double bd = gate;
    for (size_t k = 0; k < lamps.size(); ++k)
    {
      const double d = std::hypot(lamps[k].u - t.u, lamps[k].v - t.v);
      if (d < bd)
      {
        bd = d;
        best = static_cast<int>(k);
      }
    }
    return best;
  };
  for (const CeilingLamp& lamp : map_lamps)
  {
    const LampTruth t = projectLamp(cam, world_T_camera, lamp);
    // A partial lamp's detection may sit far from the true centre (only the visible part when it
    // is not recovered), hence the wider gate.
    const int k = nearest(t, (t.fully_visible ? 0.25 : 0.75) * t.length_px);
    if (k >= 0)
      used[k] = true;
    if (!t.in_view)
      continue;  // centre outside the raw image: neither scored nor a false detection
    if (t.fully_visible)
    {
      ++fig.full_lamps;
      if (k < 0)
      {
        ++fig.full_missed;
        std::printf("[detail] %s: missed fully visible lamp at (%.1f, %.1f)\n", where.c_str(), t.u, t.v);
        continue;
      }
      const LampDetection& d = lamps[k];
      const double e = std::hypot(d.u - t.u, d.v - t.v);
      const double et = std::abs(wrapAxisAngle(d.theta - t.theta));
      if (d.partial)
        ++fig.full_flagged_partial;
      fig.full_err.push_back(e);
      fig.full_theta.push_back(et);
      if (blur_px.norm() > 1.0)
        fig.along_blur.push_back(Eigen::Vector2d(d.u - t.u, d.v - t.v).dot(blur_px.normalized()));
      if (e > 0.6 || et > 0.3 / kRadToDeg)
        std::printf("[detail] %s: lamp at (%.1f, %.1f) theta %.1f deg: error (%+.3f, %+.3f) px, theta %+.3f deg%s\n",
                    where.c_str(), t.u, t.v, t.theta * kRadToDeg, d.u - t.u, d.v - t.v,
                    wrapAxisAngle(d.theta - t.theta) * kRadToDeg, d.partial ? " (flagged partial)" : "");
    }
    else
    {
      ++fig.partial_lamps;
      if (k >= 0)
      {
        ++fig.partial_detected;
        if (lamps[k].recovered)
        {
          ++fig.partial_recovered;
          fig.rec_err.push_back(std::hypot(lamps[k].u - t.u, lamps[k].v - t.v));
          if (blur_px.norm() > 1.0)  // sign-free: the cut side decides the direction
            fig.rec_along_blur.push_back(
                std::abs(Eigen::Vector2d(lamps[k].u - t.u, lamps[k].v - t.v).dot(blur_px.normalized())));
        }
      }
    }
  }
  for (size_t k = 0; k < lamps.size(); ++k)
  {
    if (used[k])
      continue;
    bool extra = false;
    for (const CeilingLamp& x : extras)
    {
      const LampTruth t = projectLamp(cam, world_T_camera, x);
      if (std::hypot(lamps[k].u - t.u, lamps[k].v - t.v) < 0.75 * std::max(t.length_px, 20.0))
        extra = true;
    }
    if (extra)
      ++fig.extras_detected;
    else
    {
      ++fig.unexplained;
      std::printf("[detail] %s: unexplained detection at (%.1f, %.1f) area %u\n", where.c_str(), lamps[k].u,
                  lamps[k].v, lamps[k].area);
    }
  }
}

struct ScenarioRun
{
  Figures moving;  // the simulator's frames
  Figures twin;    // the same poses, exposure and mode without motion blur
};

//! Runs `file` for at most `max_frames` frames (every frame is captured: automatic exposure
//! depends on the previous frames), scoring every `every`-th one (and its static twin).
ScenarioRun runScenario(const Scenario& sc, int max_frames, int every)
{
  Simulator sim(sc);
  sim.setScripted(true);
  const CameraSimConfig& cfg = sim.camera().config();
  const CeilingScene& scene = cfg.scene;

  ScenarioRun run;
  LampDetector det;
  std::vector<uint8_t> raw, gray, twin;
  std::vector<LampDetection> lamps;
  std::vector<std::unique_ptr<CeilingRenderer>> twin_renderers(sim.camera().modes().size());
  std::mt19937 twin_rng(sc.seed + 1000u);
  for (int n = 0; n < max_frames; ++n)
  {
    const double tf = sim.camera().nextCaptureTime();
    if (tf > sim.endTime())
      break;
    sim.advanceTo(tf);
    const size_t step = sim.camera().step();
    raw.resize(step * static_cast<size_t>(sim.camera().mode().height));
    const FrameInfo f = sim.captureFrame(raw.data(), step);
    if (n % every != 0)
      continue;
    const CameraModel& cam = sim.camera().model(f.mode);
    gray.resize(static_cast<size_t>(f.width) * f.height);
    extractLuminance(f.encoding, raw.data(), f.width, f.height, f.step, gray.data(), f.width);

    // Lit map lamps as rendered in this frame (FrameInfo lists those whose centre is in view;
    // lamps just outside still show an edge, so the truth is projected for all lit ones).
    std::vector<CeilingLamp> lit;
    for (size_t i = 0; i < scene.lamps.size(); ++i)
    {
      bool lit_now = true;
      if (!cfg.schedules.empty() && cfg.schedules[i].out_of_order)
        lit_now = false;
      if (scene.lamps[i].radiance < cfg.lit_threshold)
        lit_now = false;
      if (lit_now)
        lit.push_back(scene.lamps[i]);
    }
    // The in-view lamps the simulator reports lit must be among them (same truth function).
    for (const LampInFrame& l : f.lamps)
      EXPECT_GE(l.radiance, cfg.lit_threshold) << l.id;

    const double dz = scene.ceiling_z - f.world_T_camera.translation().z();
    det.setCamera(cam);
    det.setLampShape(shapeFor(cam, scene.lamps.front().length, scene.lamps.front().width, dz));
    const GrayView view{ gray.data(), f.width, f.height, static_cast<size_t>(f.width) };
    det.detect(view, lamps);
    char where[160];
    std::snprintf(where, sizeof(where), "%s t=%.2f s blur (%.1f, %.1f) px exposure %.1f ms", sc.name.c_str(),
                  f.capture_time - sc.start_time, f.blur_px.x(), f.blur_px.y(), f.exposure_time * 1e3);
    scoreFrame(cam, f.world_T_camera, lit, scene.extras, lamps, run.moving, where, f.blur_px);
    run.moving.max_blur_px = std::max(run.moving.max_blur_px, f.blur_px.norm());

    // Static twin: same camera, pose, exposure and scene, no motion.
    std::unique_ptr<CeilingRenderer>& r = twin_renderers[f.mode];
    if (!r)
      r = std::make_unique<CeilingRenderer>(cam);
    RenderOptions opt = cfg.render;
    opt.exposure = f.exposure_time / cfg.exposure.reference_time;
    opt.time = f.capture_time;
    opt.motion_blur_px = Eigen::Vector2d::Zero();
    CeilingScene s = scene;
    for (CeilingLamp& l : s.lamps)
    {
      bool on = false;
      for (const CeilingLamp& x : lit)
        on = on || (x.x == l.x && x.y == l.y);
      if (!on)
        l.radiance = 0.0;
    }
    twin.resize(static_cast<size_t>(f.width) * f.height);
    r->render(s, f.world_T_camera, opt, twin_rng, twin.data(), f.width);
    det.detect(GrayView{ twin.data(), f.width, f.height, static_cast<size_t>(f.width) }, lamps);
    scoreFrame(cam, f.world_T_camera, lit, scene.extras, lamps, run.twin, std::string(where) + " [static twin]");
  }
  return run;
}

//! Unit-style frames (test_sim_vision_accuracy): one lamp 2.5 m above the reference camera at a
//! grid of image positions and angles, default RenderOptions.
Figures unitFrames(int width)
{
  const CameraModel cam = referenceWideLens().scaled(width / 352.0);
  CeilingScene scene;
  scene.lamps.push_back(CeilingLamp{});
  const double camera_z = 0.4;
  LampDetector det;
  det.setCamera(cam);
  det.setLampShape(shapeFor(cam, 1.2, 0.3, 2.9 - camera_z));
  CeilingRenderer renderer(cam);
  std::mt19937 rng(7);
  const RenderOptions opt;
  std::vector<uint8_t> img(static_cast<size_t>(cam.width) * cam.height);
  std::vector<LampDetection> lamps;
  Figures fig;
  const int nx = 6, ny = 5;
  for (double yaw : { 0.0, 0.35, 0.8, M_PI / 2, 2.1, 2.7 })
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j)
      {
        const double x = -1.7 + 3.4 * i / (nx - 1);
        const double y = -1.4 + 2.8 * j / (ny - 1);
        const Eigen::Isometry3d pose = upwardCameraPose(x, y, yaw, camera_z);
        renderer.render(scene, pose, opt, rng, img.data(), cam.width);
        det.detect(GrayView{ img.data(), cam.width, cam.height, static_cast<size_t>(cam.width) }, lamps);
        char where[96];
        std::snprintf(where, sizeof(where), "unit %d px pose (%.2f, %.2f, %.2f)", width, x, y, yaw);
        scoreFrame(cam, pose, scene.lamps, {}, lamps, fig, where);
      }
  return fig;
}

void expectIssueBounds(const std::string& name, const Figures& f)
{
  SCOPED_TRACE(name);
  EXPECT_GT(f.full_lamps, 10);
  EXPECT_EQ(f.full_missed, 0);
  EXPECT_LT(Figures::mean(f.full_err), 0.3);
  EXPECT_LT(Figures::max(f.full_err), 1.0);
  EXPECT_LT(Figures::max(f.full_theta), 0.5 / kRadToDeg);
  if (!f.rec_err.empty())
  {
    EXPECT_LT(Figures::mean(f.rec_err), 2.0);
  }
  // Every detection is a map lamp or a bright non-lamp the scenario put there (no ghosts from
  // noise, halo or blur). Non-lamps are the localization's to reject (not labelled as map lamps).
  EXPECT_EQ(f.unexplained, 0);
}

}  // namespace

TEST(SimVisionOnScenarios, MatchesUnitFrameAccuracy)
{
  struct Item
  {
    const char* file;
    int max_frames, every;
    bool long_exposure;
  };
  // Bounded: 60..150 scored frames per scenario, with the corner turn of both L-corridor runs.
  // The shipped runs' automatic exposure stays short (a few ms), so their motion blur is under a
  // pixel; the last item is l_corridor_fast_low at 352x288 with a fixed 30 ms exposure (1.2 m/s:
  // ~5 px of blur) to measure what blur itself does to the figures.
  const std::vector<Item> items = { { "test/regression/l_corridor_high.yaml", 300, 2, false },
                                    { "test/regression/l_corridor_fast_low.yaml", 120, 1, false },
                                    { "test/regression/bright_non_lamps.yaml", 100, 1, false },
                                    { "test/regression/slow_high_door.yaml", 60, 1, false },  // README picture
                                    { "test/regression/l_corridor_fast_low.yaml", 60, 1, true } };
  const std::string pkg = packageDir();
  Figures all_moving, all_twin, all_unit;
  std::vector<std::pair<std::string, ScenarioRun>> runs;
  for (const Item& it : items)
  {
    std::string name = it.file;
    name = name.substr(name.find_last_of('/') + 1);
    name = name.substr(0, name.find('.'));
    const std::string path = pkg + "/" + it.file;
    Scenario sc;
    if (!it.long_exposure)
      sc = loadScenario(path, { pkg });
    else
    {
      std::ifstream in(path);
      ASSERT_TRUE(in.good()) << path;
      std::stringstream text;
      text << in.rdbuf();
      std::string yaml = text.str();
      const std::string from = "mode: low", exposure = "exposure: {auto: true, time: 0.006}";
      ASSERT_NE(yaml.find(from), std::string::npos) << path << " no longer says '" << from << "'";
      ASSERT_NE(yaml.find(exposure), std::string::npos) << path << " no longer says '" << exposure << "'";
      yaml.replace(yaml.find(from), from.size(), "mode: high");
      yaml.replace(yaml.find(exposure), exposure.size(), "exposure: {auto: false, time: 0.03, reference_time: 0.03}");
      sc = loadScenarioFromString(yaml, path, pkg + "/test/regression", { pkg });
      name += "+30ms@352";
    }
    runs.emplace_back(name, runScenario(sc, it.max_frames, it.every));
  }
  std::vector<std::pair<std::string, Figures>> units;
  for (int w : { 176, 352 })
    units.emplace_back("unit-" + std::to_string(w), unitFrames(w));

  std::printf("[score] --- vision front end: simulated scenario frames vs unit-test frames ---\n");
  for (const auto& r : runs)
  {
    printFigures("sim-frames", r.first, r.second.moving);
    printFigures("static-twin", r.first, r.second.twin);
    all_moving.add(r.second.moving);
    all_twin.add(r.second.twin);
  }
  for (const auto& u : units)
  {
    printFigures("unit-frames", u.first, u.second);
    all_unit.add(u.second);
  }
  printFigures("sim-frames", "ALL", all_moving);
  printFigures("static-twin", "ALL", all_twin);
  printFigures("unit-frames", "ALL", all_unit);

  for (const auto& r : runs)
  {
    expectIssueBounds("sim-frames " + r.first, r.second.moving);
    expectIssueBounds("static-twin " + r.first, r.second.twin);
  }
  for (const auto& u : units)
    expectIssueBounds(u.first, u.second);
  // Some partial lamps must have been recovered on the moving frames for the 2 px figure to mean
  // anything.
  EXPECT_GT(all_moving.rec_err.size(), 10u);
  // The bright non-lamps scenario does show its non-lamps to the detector.
  EXPECT_GT(runs[2].second.moving.extras_detected, 0);
}
