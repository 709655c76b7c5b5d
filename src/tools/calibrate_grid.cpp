// calibrate_grid: the paper's grid calibration (section III-A) on image files, without a ROS master.
//
//   calibrate_grid --rows R --cols C --spacing S --distance Z -o ERROR_MAP.yaml
//                  [--plumb-bob-out CAMERA.yaml] [--visp-xml FILE.xml] [--debug-image FILE.png]
//                  [--line-backend profile|visp_me] IMAGE...
//
// Standard output: the residual summary; standard error: what went wrong. Exit 0 on success,
// 1 when an image cannot be read or used (grid not found, too few nodes, sizes differ) or an output
// cannot be written, 2 on usage errors (contract: ../shared/interface.md; doc/calibration.md).
#include "ceiling_lamp_nav/calibration/grid_calibration.h"
#include "ceiling_lamp_nav/vision/error_map.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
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
    "usage: calibrate_grid --rows R --cols C --spacing S --distance Z -o ERROR_MAP.yaml\n"
    "                      [--plumb-bob-out CAMERA.yaml] [--visp-xml FILE.xml] [--debug-image FILE.png]\n"
    "                      [--line-backend profile|visp_me] IMAGE...\n"
    "  The paper's grid calibration (section III-A). Each IMAGE (grey or colour PNG/JPEG/PGM, all of one\n"
    "  size) shows a grid of R horizontal x C vertical straight dark lines on a light board, S metres\n"
    "  apart, fronto-parallel at Z metres from the camera; the board may be slightly rotated and\n"
    "  off-centre, a few nodes may be hidden. The whole grid must be in view.\n"
    "  Writes ERROR_MAP.yaml: the image size, the ideal pinhole intrinsics (fx = fy = f, the scale at\n"
    "  the distortion centre for S at Z; cx, cy where the optical axis meets the image) and the\n"
    "  per-pixel positional error E (eq. 1-4): ideal = raw - E(raw).\n"
    "  --rows R, --cols C      number of horizontal and vertical lines (paper: 8 x 12)\n"
    "  --spacing S             line spacing (m)\n"
    "  --distance Z            camera to board (m)\n"
    "  -o ERROR_MAP.yaml       the error map (required)\n"
    "  --plumb-bob-out FILE    a plumb_bob fit of the same nodes, camera_calibration YAML (P = ideal)\n"
    "  --visp-xml FILE         ViSP's one-coefficient model (vpCalibration), vpXmlParserCamera XML\n"
    "  --debug-image FILE      the first image with the detected nodes (green) and arrows toward their\n"
    "                          ideal positions (red; scaled so that the longest is 15 px, 10x at most)\n"
    "  --camera-name NAME      camera_name in the output files (default ceiling_webcam)\n"
    "  --line-backend NAME     how the lines are followed between their crossings: profile (default;\n"
    "                          centroid of the line's darkness across profiles) or visp_me (ViSP moving\n"
    "                          edges on both edges of each line; measured less accurate on the principal\n"
    "                          point, doc/calibration.md)\n"
    "  Prints both models' residuals at the nodes (E: leave-one-out, each node predicted from the\n"
    "  others). Exit status: 0 done, 1 an image or output could not be used, 2 usage.\n";

struct Arguments
{
  GridSpec spec;
  GridCalibrationOptions options;
  std::string out, plumb_bob, visp_xml, debug_image, camera_name = "ceiling_webcam";
  std::vector<std::string> images;
};

int usageError(const std::string& why)
{
  std::fprintf(stderr, "calibrate_grid: %s\n%s", why.c_str(), kUsage);
  return 2;
}

bool parseNumber(const char* text, double& out)
{
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0';
}

// One option with a value at argv[i]; false (status set) on a usage error.
bool parseOption(int argc, char** argv, int& i, Arguments& a, int& status)
{
  const std::string o = argv[i];
  if (i + 1 >= argc)
    return (status = usageError(o + " needs a value")), false;
  const char* v = argv[++i];
  double x = 0.0;
  if (o == "--rows" || o == "--cols")
  {
    if (!parseNumber(v, x) || x < 2 || x != static_cast<int>(x))
      return (status = usageError(o + " " + v + ": must be a whole number of lines, at least 2")), false;
    (o == "--rows" ? a.spec.rows : a.spec.cols) = static_cast<int>(x);
  }
  else if (o == "--spacing" || o == "--distance")
  {
    if (!parseNumber(v, x) || !(x > 0.0))
      return (status = usageError(o + " " + v + ": must be a positive length (m)")), false;
    (o == "--spacing" ? a.spec.spacing : a.spec.distance) = x;
  }
  else if (o == "-o" || o == "--output")
    a.out = v;
  else if (o == "--plumb-bob-out")
    a.plumb_bob = v;
  else if (o == "--visp-xml")
    a.visp_xml = v;
  else if (o == "--debug-image")
    a.debug_image = v;
  else if (o == "--camera-name")
    a.camera_name = v;
  else if (o == "--line-backend")
  {
    a.options.detection.line_backend = v;
    const std::string why = a.options.detection.validate();
    if (!why.empty())
      return (status = usageError("--line-backend " + std::string(v) + ": " + why)), false;
  }
  else
    return (status = usageError("unknown option " + o)), false;
  return true;
}

bool parseArguments(int argc, char** argv, Arguments& a, int& status)
{
  a.spec.rows = a.spec.cols = 0;
  for (int i = 1; i < argc; ++i)
  {
    const std::string o = argv[i];
    if (o == "-h" || o == "--help")
    {
      std::fputs(kUsage, stdout);
      return (status = 0), false;
    }
    if (o.size() > 1 && o[0] == '-')
    {
      if (!parseOption(argc, argv, i, a, status))
        return false;
    }
    else
      a.images.push_back(o);
  }
  if (a.spec.rows == 0 || a.spec.cols == 0)
    return (status = usageError("--rows and --cols are required")), false;
  if (!(a.spec.spacing > 0.0) || !(a.spec.distance > 0.0))
    return (status = usageError("--spacing and --distance are required")), false;
  if (a.out.empty())
    return (status = usageError("-o ERROR_MAP.yaml is required")), false;
  if (a.images.empty())
    return (status = usageError("no IMAGE given")), false;
  return true;
}

void printSummary(const GridCalibration& c, const Arguments& a)
{
  const ErrorMap& e = c.error_map;
  std::printf("calibrate_grid: %zu image(s) %dx%d, %d nodes used (grid %d x %d, S=%g m, Z=%g m)\n",
              c.detections.size(), e.width, e.height, e.grid.nodes_used, a.spec.rows, a.spec.cols,
              a.spec.spacing, a.spec.distance);
  for (size_t i = 0; i < c.detections.size(); ++i)
    std::printf("  %s: %d of %d nodes; board yaw %.3f deg, offset (%.4f, %.4f) m\n", a.images[i].c_str(),
                c.detections[i].foundCount(), a.spec.rows * a.spec.cols, c.poses[i].yaw * 57.29577951308232,
                c.poses[i].x, c.poses[i].y);
  std::printf("ideal intrinsics: fx = fy = %.3f, cx = %.3f, cy = %.3f px\n", e.fx, e.cx, e.cy);
  const CameraModel& p = c.plumb_bob;
  std::printf("plumb_bob: k1 %.5f k2 %.5f p1 %.6f p2 %.6f k3 %.5f\n", p.k1, p.k2, p.p1, p.p2, p.k3);
  std::printf("residuals at the nodes: E (leave-one-out) RMS %.3f px, max %.3f px; plumb_bob RMS %.3f px, "
              "max %.3f px\n",
              c.error_map_residuals.rms, c.error_map_residuals.max, c.plumb_bob_residuals.rms,
              c.plumb_bob_residuals.max);
  if (c.visp.problem.empty())
    std::printf("ViSP model: px %.3f py %.3f u0 %.3f v0 %.3f kud %.5f kdu %.5f, RMS %.3f px\n", c.visp.px,
                c.visp.py, c.visp.u0, c.visp.v0, c.visp.kud, c.visp.kdu, c.visp.rms);
  else
    std::printf("ViSP model: not fitted (%s)\n", c.visp.problem.c_str());
}

int writeOutputs(const GridCalibration& c, const std::vector<cv::Mat>& greys, const Arguments& a)
{
  saveErrorMap(c.error_map, a.out);
  if (!a.plumb_bob.empty())
    savePlumbBobYaml(c.plumb_bob, a.camera_name, a.plumb_bob);
  if (!a.visp_xml.empty())
    saveVispCameraXml(c.visp, c.error_map.width, c.error_map.height, a.camera_name, a.visp_xml);
  // arrows from each node toward its ideal position, the longest about 15 px
  double longest = 0.0;
  for (const GridNode& n : c.detections[0].nodes)
    if (n.found)
      longest = std::max(longest, std::hypot(n.error().x, n.error().y));
  const double scale = longest > 1.5 ? 15.0 / longest : 10.0;
  if (!a.debug_image.empty() && !cv::imwrite(a.debug_image, drawCalibration(greys[0], c.detections[0], scale)))
  {
    std::fprintf(stderr, "calibrate_grid: %s: cannot write the debug image\n", a.debug_image.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  Arguments a;
  int status = 0;
  if (!parseArguments(argc, argv, a, status))
    return status;
  std::vector<cv::Mat> greys;
  for (const std::string& path : a.images)
  {
    cv::Mat g = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (g.empty())
    {
      std::fprintf(stderr, "calibrate_grid: %s: cannot read the image (missing, unreadable or not an image)\n",
                   path.c_str());
      return 1;
    }
    greys.push_back(g);
  }
  const GridCalibration c = calibrateGrid(greys, a.spec, a.options);
  if (!c.problem.empty())
  {
    // "image N: ..." -> the file's name
    std::string why = c.problem;
    for (size_t i = 0; i < a.images.size(); ++i)
    {
      const std::string tag = "image " + std::to_string(i + 1) + ":";
      if (why.rfind(tag, 0) == 0)
        why = a.images[i] + ":" + why.substr(tag.size());
    }
    std::fprintf(stderr, "calibrate_grid: %s\n", why.c_str());
    return 1;
  }
  try
  {
    status = writeOutputs(c, greys, a);
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "calibrate_grid: %s\n", e.what());
    return 1;
  }
  if (status == 0)
    printSummary(c, a);
  return status;
}
