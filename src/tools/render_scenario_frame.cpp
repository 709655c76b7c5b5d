// render_scenario_frame: one simulated camera frame of a scenario and what the vision front end
// makes of it, without ROS.
//
//   render_scenario_frame [--scale N] SCENARIO.yaml TIME_S OUT_PREFIX
//
// Runs the simulator core through SCENARIO.yaml (every frame up to the one wanted is captured, so
// automatic exposure has settled as in a recording) and takes the first frame captured at or after
// TIME_S seconds from the scenario's start. Writes
//   OUT_PREFIX_raw.png         the raw (distorted) frame's luminance, as the webcam delivers it
//   OUT_PREFIX_detections.png  the rectified frame (LampDetector::rectify) in colour with the
//                              detections of the vision nodelet's per-frame path (LampPipeline,
//                              lamp shapes from the map and the camera height):
//                              rectangle outline (green = fully visible, orange =
//                              partial, cyan = partial recovered from the known rectangle) from
//                              centre/theta/length/width, a cross on the centre, "P"/"R" flags,
//                              and the true centres of the map lamps (projectLamp) as red circles
// both enlarged N times (nearest neighbour, default 1). Standard output: one JSON object per
// detection per line, as detect_lamps prints them, plus "t" (capture stamp, s) and the nearest
// truth ("truth_id", "error_px"). Exit 0 on success, 1 when the scenario cannot be used, the time
// is past its end or an image cannot be written, 2 on usage errors.

#include "ceiling_lamp_nav/config/json.h"
#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/sim/scenario.h"
#include "ceiling_lamp_nav/sim/simulator.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

const char* const kUsage =
    "usage: render_scenario_frame [--scale N] SCENARIO.yaml TIME_S OUT_PREFIX\n"
    "  Simulates SCENARIO.yaml up to the first frame captured at or after TIME_S seconds from its\n"
    "  start, runs the lamp detector on it and writes OUT_PREFIX_raw.png (the raw frame) and\n"
    "  OUT_PREFIX_detections.png (the rectified frame with the detections: green = fully visible,\n"
    "  orange = partial, cyan = recovered, red circles = true lamp centres). Prints one JSON object\n"
    "  per detection per line.\n"
    "  --scale N   enlarge both images N times, nearest neighbour (1..8, default 1)\n"
    "  Exit status: 0 done, 1 scenario/time/output unusable, 2 usage.\n";

int usageError(const std::string& why)
{
  std::fprintf(stderr, "render_scenario_frame: %s\n%s", why.c_str(), kUsage);
  return 2;
}

std::string num(double x)
{
  if (!std::isfinite(x))
    return "null";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.6f", x);
  return buf;
}

//! Image point of rectified pixel (u, v) in the image enlarged `s` times (pixel centres at
//! integer coordinates in both), in cv::Point's 4-bit fixed point.
cv::Point at(double u, double v, int s)
{
  constexpr double kShift = 16.0;
  return cv::Point(static_cast<int>(std::lround(((u + 0.5) * s - 0.5) * kShift)),
                   static_cast<int>(std::lround(((v + 0.5) * s - 0.5) * kShift)));
}

void drawLamp(cv::Mat& img, const LampDetection& d, int s)
{
  const cv::Scalar colour = d.recovered ? cv::Scalar(255, 255, 0) : d.partial ? cv::Scalar(0, 165, 255)
                                                                              : cv::Scalar(0, 220, 0);
  const double c = std::cos(d.theta), sn = std::sin(d.theta);
  const double hl = 0.5 * d.length, hw = 0.5 * d.width;
  cv::Point corners[4];
  const double sl[4] = { 1, 1, -1, -1 }, sw[4] = { 1, -1, -1, 1 };
  for (int i = 0; i < 4; ++i)
    corners[i] = at(d.u + sl[i] * hl * c - sw[i] * hw * sn, d.v + sl[i] * hl * sn + sw[i] * hw * c, s);
  for (int i = 0; i < 4; ++i)
    cv::line(img, corners[i], corners[(i + 1) % 4], colour, 1, cv::LINE_AA, 4);
  const double arm = 5.0;  // rectified px
  cv::line(img, at(d.u - arm, d.v, s), at(d.u + arm, d.v, s), colour, 1, cv::LINE_AA, 4);
  cv::line(img, at(d.u, d.v - arm, s), at(d.u, d.v + arm, s), colour, 1, cv::LINE_AA, 4);
  if (d.partial)
  {
    const cv::Point p = at(d.u + 4.0, d.v - 4.0, s);
    cv::putText(img, d.recovered ? "R" : "P", cv::Point(p.x / 16, p.y / 16), cv::FONT_HERSHEY_SIMPLEX,
                0.35 * s, colour, 1, cv::LINE_AA);
  }
}

struct Arguments
{
  int scale = 1;
  std::string scenario, prefix;
  double t_rel = 0.0;
};

bool parseArguments(int argc, char** argv, Arguments& a, int& status)
{
  std::vector<std::string> pos;
  for (int i = 1; i < argc; ++i)
  {
    const std::string o = argv[i];
    if (o == "-h" || o == "--help")
    {
      std::fprintf(stdout, "%s", kUsage);
      status = 0;
      return false;
    }
    if (o == "--scale")
    {
      if (i + 1 >= argc)
        return (status = usageError("--scale needs a value")), false;
      char* end = nullptr;
      const long v = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || v < 1 || v > 8)
        return (status = usageError(std::string("--scale: '") + argv[i] + "' is not an integer in 1..8")), false;
      a.scale = static_cast<int>(v);
      continue;
    }
    if (o.size() > 1 && o[0] == '-' && !(o[1] >= '0' && o[1] <= '9') && o[1] != '.')
      return (status = usageError("unknown option '" + o + "'")), false;
    pos.push_back(o);
  }
  if (pos.size() != 3)
    return (status = usageError("expected SCENARIO.yaml TIME_S OUT_PREFIX")), false;
  char* end = nullptr;
  a.t_rel = std::strtod(pos[1].c_str(), &end);
  if (end == pos[1].c_str() || *end != '\0' || !std::isfinite(a.t_rel) || a.t_rel < 0.0)
    return (status = usageError("TIME_S: '" + pos[1] + "' is not a non-negative number of seconds")), false;
  a.scenario = pos[0];
  a.prefix = pos[2];
  return true;
}

//! Simulates up to the first frame captured at or after `wanted`; false when past the end.
bool captureAt(Simulator& sim, double wanted, std::vector<uint8_t>& raw, FrameInfo& f)
{
  while (true)
  {
    const double tf = sim.camera().nextCaptureTime();
    if (tf > sim.endTime())
      return false;
    sim.advanceTo(tf);
    const size_t step = sim.camera().step();
    raw.resize(step * static_cast<size_t>(sim.camera().mode().height));
    f = sim.captureFrame(raw.data(), step);
    if (f.capture_time >= wanted - 1e-9)
      return true;
  }
}

//! The raw luminance and the annotated rectified frame, enlarged; false (reported) when unwritable.
bool writeImages(const Arguments& a, const FrameInfo& f, const LampPipeline& pipeline)
{
  const GrayView& view = pipeline.lastView();
  const cv::Mat gray(f.height, f.width, CV_8UC1, const_cast<uint8_t*>(view.data), view.step);
  cv::Mat rect(f.height, f.width, CV_8UC1);
  pipeline.detector().rectify(view, rect.data, rect.step);
  cv::Mat raw_big, rect_big, colour;
  cv::resize(gray, raw_big, cv::Size(), a.scale, a.scale, cv::INTER_NEAREST);
  cv::resize(rect, rect_big, cv::Size(), a.scale, a.scale, cv::INTER_NEAREST);
  cv::cvtColor(rect_big, colour, cv::COLOR_GRAY2BGR);
  for (const LampInFrame& l : f.lamps)
    cv::circle(colour, at(l.truth.u, l.truth.v, a.scale), static_cast<int>(3.5 * a.scale * 16), cv::Scalar(0, 0, 255), 1,
               cv::LINE_AA, 4);
  for (const LampDetection& d : pipeline.lamps())
    drawLamp(colour, d, a.scale);
  for (const std::string& path : { a.prefix + "_raw.png", a.prefix + "_detections.png" })
    if (!cv::imwrite(path, path == a.prefix + "_raw.png" ? raw_big : colour))
    {
      std::fprintf(stderr, "render_scenario_frame: cannot write '%s'\n", path.c_str());
      return false;
    }
  return true;
}

void printDetections(const std::string& raw_path, const FrameInfo& f, const std::vector<LampDetection>& lamps)
{
  for (const LampDetection& d : lamps)
  {
    std::string id;
    double best = 1e300;
    for (const LampInFrame& l : f.lamps)
    {
      const double e = std::hypot(d.u - l.truth.u, d.v - l.truth.v);
      if (e < best)
      {
        best = e;
        id = l.id;
      }
    }
    std::string s = "{\"image\": " + jsonString(raw_path) + ", \"t\": " + num(f.capture_time);
    s += ", \"u\": " + num(d.u) + ", \"v\": " + num(d.v) + ", \"theta\": " + num(d.theta);
    s += ", \"area\": " + std::to_string(d.area);
    s += std::string(", \"partial\": ") + (d.partial ? "true" : "false");
    s += std::string(", \"recovered\": ") + (d.recovered ? "true" : "false");
    s += ", \"cog_u\": " + num(d.cog_u) + ", \"cog_v\": " + num(d.cog_v);
    s += ", \"length\": " + num(d.length) + ", \"width\": " + num(d.width);
    s += ", \"reliability\": " + num(d.reliability);
    s += ", \"sigma_u\": " + num(d.sigma_u) + ", \"sigma_v\": " + num(d.sigma_v) + ", \"sigma_theta\": " + num(d.sigma_theta);
    s += ", \"truth_id\": " + (id.empty() ? std::string("null") : jsonString(id));
    s += ", \"error_px\": " + (id.empty() ? std::string("null") : num(best)) + "}";
    std::printf("%s\n", s.c_str());
  }
}

int run(const Arguments& a)
{
  const Scenario sc = loadScenario(a.scenario);
  Simulator sim(sc);
  sim.setScripted(true);
  std::vector<uint8_t> raw;
  FrameInfo f;
  if (!captureAt(sim, sc.start_time + a.t_rel, raw, f))
  {
    std::fprintf(stderr, "render_scenario_frame: %s: TIME_S %.3f s is past the scenario's end (%.3f s)\n",
                 a.scenario.c_str(), a.t_rel, sim.endTime() - sc.start_time);
    return 1;
  }
  // The vision nodelet's path: the map's lamp sizes at the camera's height above the floor.
  LampPipeline pipeline;
  const MapLampSizes sizes = mapLampSizes(sc.map);
  pipeline.setMapLampSizes(sizes.sizes, sizes.plane_height);
  const std::vector<LampDetection>& lamps =
      pipeline.process(FrameView{ f.encoding, raw.data(), f.width, f.height, f.step }, sim.camera().model(f.mode),
                       f.capture_time, sim.camera().baseTCamera().translation().z());
  if (!writeImages(a, f, pipeline))
    return 1;
  std::fprintf(stderr,
               "render_scenario_frame: %s frame %llu at t = %.3f s (%dx%d, exposure %.1f ms, blur %.2f px): %zu "
               "detection(s), %zu lit map lamp(s) in view\n",
               sc.name.c_str(), static_cast<unsigned long long>(f.seq), f.capture_time - sc.start_time, f.width,
               f.height, f.exposure_time * 1e3, f.blur_px.norm(), lamps.size(), f.lamps.size());
  printDetections(a.prefix + "_raw.png", f, lamps);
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
    std::fprintf(stderr, "render_scenario_frame: %s: %s\n", a.scenario.c_str(), e.what());
    return 1;
  }
}
