// detect_lamps: the vision nodelet's detector on image files, without a ROS master.
//
//   detect_lamps --camera-info CAMERA.yaml [--lamp-size LENGTH WIDTH --distance Z] IMAGE...
//
// Standard output: one JSON object per lamp per line (contract: ../shared/interface.md);
// standard error: logs. Exit 0 when every image was read (even with no lamp), 1 when an image
// or the camera file cannot be read or an image's size differs from CAMERA.yaml, 2 on usage
// errors.
#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/eval/json.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

const char* const kUsage =
    "usage: detect_lamps --camera-info CAMERA.yaml [--lamp-size LENGTH WIDTH --distance Z] IMAGE...\n"
    "  Detects ceiling lamps in grey or colour image files (PNG/JPEG/PGM) with the vision nodelet's\n"
    "  detector and prints one JSON object per lamp per line on standard output:\n"
    "  {\"image\": PATH, \"u\": .., \"v\": .., \"theta\": .., \"area\": .., \"partial\": .., \"recovered\": .., ...}\n"
    "  u, v: centre of the lamp rectangle in undistorted pixels (the frame of the projection matrix);\n"
    "  theta: long axis from +u toward +v (rad); area: visible pixels in the raw image.\n"
    "  --camera-info CAMERA.yaml   calibration in camera_calibration's format (required)\n"
    "  --lamp-size LENGTH WIDTH    lamp rectangle (m) and\n"
    "  --distance Z                camera to lamp plane (m): enable recovery of partial lamps\n"
    "  Exit status: 0 every image read, 1 an image or the camera file could not be used, 2 usage.\n";

int usageError(const std::string& why)
{
  std::fprintf(stderr, "detect_lamps: %s\n%s", why.c_str(), kUsage);
  return 2;
}

bool parsePositive(const char* text, double& out)
{
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0' && std::isfinite(out) && out > 0.0;
}

// At least 6 significant digits in the text itself (9 are written, trailing zeros kept), plain
// decimal notation where readable; JSON has no NaN, so non-finite is null.
std::string jsonNumber(double x)
{
  if (!std::isfinite(x))
    return "null";
  char buf[48];
  const double ax = std::fabs(x);
  if (ax == 0.0)
    std::snprintf(buf, sizeof(buf), "0.00000000");
  else if (ax >= 1e-4 && ax < 1e9)
  {
    const int exponent = static_cast<int>(std::floor(std::log10(ax)));
    std::snprintf(buf, sizeof(buf), "%.*f", std::max(0, 9 - (exponent + 1)), x);
  }
  else
    std::snprintf(buf, sizeof(buf), "%.8e", x);
  return buf;
}

std::string lampJson(const std::string& path, const LampDetection& l)
{
  std::string s = "{\"image\": " + jsonString(path);
  s += ", \"u\": " + jsonNumber(l.u);
  s += ", \"v\": " + jsonNumber(l.v);
  s += ", \"theta\": " + jsonNumber(l.theta);
  s += ", \"area\": " + std::to_string(l.area);
  s += std::string(", \"partial\": ") + (l.partial ? "true" : "false");
  s += std::string(", \"recovered\": ") + (l.recovered ? "true" : "false");
  s += ", \"cog_u\": " + jsonNumber(l.cog_u);
  s += ", \"cog_v\": " + jsonNumber(l.cog_v);
  s += ", \"length\": " + jsonNumber(l.length);
  s += ", \"width\": " + jsonNumber(l.width);
  s += ", \"reliability\": " + jsonNumber(l.reliability);
  s += ", \"sigma_u\": " + jsonNumber(l.sigma_u);
  s += ", \"sigma_v\": " + jsonNumber(l.sigma_v);
  s += ", \"sigma_theta\": " + jsonNumber(l.sigma_theta);
  s += "}";
  return s;
}

}  // namespace

int main(int argc, char** argv)
{
  std::string camera_file;
  std::optional<double> length, width, distance;
  std::vector<std::string> images;
  bool options_done = false;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (!options_done && (a == "-h" || a == "--help"))
    {
      std::fprintf(stdout, "%s", kUsage);
      return 0;
    }
    if (!options_done && a == "--")
    {
      options_done = true;
    }
    else if (!options_done && a == "--camera-info")
    {
      if (i + 1 >= argc)
        return usageError("--camera-info needs a file");
      camera_file = argv[++i];
    }
    else if (!options_done && a == "--lamp-size")
    {
      if (i + 2 >= argc)
        return usageError("--lamp-size needs LENGTH and WIDTH (m)");
      double l = 0.0, w = 0.0;
      if (!parsePositive(argv[i + 1], l) || !parsePositive(argv[i + 2], w))
        return usageError(std::string("--lamp-size ") + argv[i + 1] + " " + argv[i + 2] +
                          ": LENGTH and WIDTH must be positive numbers (m)");
      length = l;
      width = w;
      i += 2;
    }
    else if (!options_done && a == "--distance")
    {
      if (i + 1 >= argc)
        return usageError("--distance needs Z (m)");
      double z = 0.0;
      if (!parsePositive(argv[i + 1], z))
        return usageError(std::string("--distance ") + argv[i + 1] + ": Z must be a positive number (m)");
      distance = z;
      ++i;
    }
    else if (!options_done && a.size() > 1 && a[0] == '-')
    {
      return usageError("unknown option " + a);
    }
    else
    {
      images.push_back(a);
    }
  }
  if (camera_file.empty())
    return usageError("--camera-info CAMERA.yaml is required");
  if (length.has_value() != distance.has_value())
    return usageError("--lamp-size and --distance go together (both give the lamp shape in pixels)");
  if (images.empty())
    return usageError("no IMAGE given");

  LampDetector detector;
  CameraModel camera;
  try
  {
    camera = loadCameraYaml(camera_file);
    detector.setCamera(camera);
  }
  catch (const std::exception& e)
  {
    // loadCameraYaml's messages name the file already; others get it prefixed.
    const std::string what = e.what();
    if (what.find(camera_file) != std::string::npos)
      std::fprintf(stderr, "detect_lamps: %s\n", what.c_str());
    else
      std::fprintf(stderr, "detect_lamps: %s: %s\n", camera_file.c_str(), what.c_str());
    return 1;
  }
  if (length)
  {
    // Pinhole: a length L at distance Z spans L / Z * f pixels of the rectified frame.
    const double f = 0.5 * (camera.pfx + camera.pfy);
    detector.setLampShape(LampShape{ *length / *distance * f, *width / *distance * f });
  }

  int failures = 0;
  std::vector<LampDetection> lamps;
  std::vector<uint8_t> luma;
  for (const std::string& path : images)
  {
    // ANYCOLOR keeps grey files grey and gives BGR for colour ones, 8 bits deep.
    const cv::Mat img = cv::imread(path, cv::IMREAD_ANYCOLOR);
    if (img.empty())
    {
      std::fprintf(stderr, "detect_lamps: %s: cannot read the image (missing, unreadable or not PNG/JPEG/PGM)\n",
                   path.c_str());
      ++failures;
      continue;
    }
    if (img.cols != camera.width || img.rows != camera.height)
    {
      std::fprintf(stderr, "detect_lamps: %s: image is %dx%d but %s describes %dx%d\n", path.c_str(), img.cols,
                   img.rows, camera_file.c_str(), camera.width, camera.height);
      ++failures;
      continue;
    }
    if (img.depth() != CV_8U || (img.channels() != 1 && img.channels() != 3))
    {
      std::fprintf(stderr, "detect_lamps: %s: unsupported pixel type (%d channels, depth %d); expected 8-bit grey "
                   "or colour\n",
                   path.c_str(), img.channels(), img.depth());
      ++failures;
      continue;
    }
    GrayView view;
    view.width = img.cols;
    view.height = img.rows;
    if (img.channels() == 1)
    {
      view.data = img.ptr<uint8_t>(0);
      view.step = img.step[0];
    }
    else
    {
      luma.resize(static_cast<size_t>(img.cols) * img.rows);
      extractLuminance(PixelFormat::Bgr8, img.ptr<uint8_t>(0), img.cols, img.rows, img.step[0], luma.data(),
                       static_cast<size_t>(img.cols));
      view.data = luma.data();
      view.step = static_cast<size_t>(img.cols);
    }
    try
    {
      detector.detect(view, lamps);
    }
    catch (const std::exception& e)
    {
      std::fprintf(stderr, "detect_lamps: %s: detector failed: %s\n", path.c_str(), e.what());
      ++failures;
      continue;
    }
    for (const LampDetection& l : lamps)
      std::fprintf(stdout, "%s\n", lampJson(path, l).c_str());
    std::fflush(stdout);
    const DetectorStats& st = detector.lastStats();
    std::fprintf(stderr, "detect_lamps: %s: %zu lamp(s) (threshold %d, background %.1f, %d partial, %d recovered)\n",
                 path.c_str(), lamps.size(), st.threshold_used, st.background, st.partial, st.recovered);
  }
  if (failures > 0)
  {
    std::fprintf(stderr, "detect_lamps: %d of %zu image(s) could not be processed\n", failures, images.size());
    return 1;
  }
  return 0;
}
