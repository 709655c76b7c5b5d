// detect_lamps: the vision nodelet's per-frame path (LampPipeline: luminance, detector, tracker,
// lamp shape) on image files, without a ROS master.
//
//   detect_lamps {--camera-info CAMERA.yaml | --error-map ERROR_MAP.yaml | both} [--lamp-size LENGTH WIDTH]
//                [--distance Z] [--pixel-areas] IMAGE...
//
// Standard output: one JSON object per lamp per line (contract: ../shared/interface.md);
// standard error: logs. Exit 0 when every image was read (even with no lamp), 1 when an image,
// the camera file or the error map cannot be read or an image's size differs from both, 2 on
// usage errors.
#include "ceiling_lamp_nav/config/json.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/error_map.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/visp_camera_xml.h"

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
    "usage: detect_lamps {--camera-info CAMERA.yaml | --error-map ERROR_MAP.yaml | both}\n"
    "                    [--lamp-size LENGTH WIDTH] [--distance Z] [--pixel-areas] IMAGE...\n"
    "  Detects ceiling lamps in grey or colour image files (PNG/JPEG/PGM) with the vision nodelet's\n"
    "  detector and prints one JSON object per lamp per line on standard output:\n"
    "  {\"image\": PATH, \"u\": .., \"v\": .., \"theta\": .., \"area\": .., \"partial\": .., \"recovered\": .., ...}\n"
    "  u, v: centre of the lamp rectangle in undistorted pixels (the frame of the projection matrix,\n"
    "  or of the error map's ideal intrinsics for images measured through it);\n"
    "  theta: long axis from +u toward +v (rad); area: visible pixels in the raw image.\n"
    "  --camera-info CAMERA.yaml   calibration in camera_calibration's format (plumb_bob), or ViSP's\n"
    "                              camera XML (vpXmlParserCamera; FILE.xml, its first camera: kud is\n"
    "                              plumb_bob's k1 exactly)\n"
    "  --error-map ERROR_MAP.yaml  the grid calibration's per-pixel error matrix E (calibrate_grid):\n"
    "                              images of its size are measured through E instead of CAMERA.yaml's\n"
    "                              distortion, and u, v are in the pixel frame of its ideal intrinsics\n"
    "                              (its camera_matrix). Without --camera-info the ideal camera is the\n"
    "                              camera; at least one of the two is required\n"
    "  --lamp-size LENGTH WIDTH    lamp rectangle (m; also LENGTHxWIDTH): narrows the detector's size\n"
    "                              bounds and aspect test to lamps of this shape\n"
    "  --distance Z                camera to lamp plane (m): narrows the bounds to that distance;\n"
    "                              with --lamp-size it enables recovery of partial lamps\n"
    "  --pixel-areas               the paper's area bounds in pixels (min_area 3500, max_area 40000,\n"
    "                              recovery_min_area 4000 at 352 px width) instead of bounds from geometry\n"
    "  Area bounds: the expected lamp area is length x width x fx x fy / Z^2 with fx, fy the\n"
    "  rectified focal lengths of CAMERA.yaml (or the error map's ideal ones); what is not given takes its plausible range (lamps\n"
    "  0.3-1.5 m long, 0.1-0.6 m wide, length/width >= 1.5, 1.5-4 m above the camera). Components\n"
    "  from 0.55x the smallest to 2.5x the largest expected area are measured; whole lamps must then\n"
    "  pass the shape tests (aspect ratio within 1.3x of the expected range, area >= 0.88 of the box\n"
    "  of their outline), which keep exit signs, skylights and reflections out.\n"
    "  Exit status: 0 every image read, 1 an image, the camera file or the error map could not be\n"
    "  used (the message names the file and every problem), 2 usage.\n";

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

struct Arguments
{
  std::string camera_file;
  std::string error_map_file;
  std::optional<double> length, width, distance;
  bool pixel_areas = false;
  std::vector<std::string> images;
};

//! --lamp-size LENGTH WIDTH or --lamp-size LENGTHxWIDTH at argv[i]; advances i past it.
bool parseLampSize(int argc, char** argv, int& i, Arguments& a, int& status)
{
  double l = 0.0, w = 0.0;
  const std::string first = i + 1 < argc ? argv[i + 1] : "";
  const std::size_t x = first.find_first_of("xX");
  if (x != std::string::npos)
  {
    const std::string ls = first.substr(0, x), ws = first.substr(x + 1);
    if (!parsePositive(ls.c_str(), l) || !parsePositive(ws.c_str(), w))
      return (status = usageError("--lamp-size " + first + ": LENGTHxWIDTH must be positive numbers (m)")), false;
    i += 1;
  }
  else
  {
    if (i + 2 >= argc)
      return (status = usageError("--lamp-size needs LENGTH and WIDTH (m)")), false;
    if (!parsePositive(argv[i + 1], l) || !parsePositive(argv[i + 2], w))
      return (status = usageError(std::string("--lamp-size ") + argv[i + 1] + " " + argv[i + 2] +
                                  ": LENGTH and WIDTH must be positive numbers (m)")),
             false;
    i += 2;
  }
  a.length = l;
  a.width = w;
  return true;
}

//! Parses the command line; a usage error returns its exit status (2) in `status`.
bool parseArguments(int argc, char** argv, Arguments& a, int& status)
{
  bool options_done = false;
  for (int i = 1; i < argc; ++i)
  {
    const std::string o = argv[i];
    if (!options_done && (o == "-h" || o == "--help"))
    {
      std::fprintf(stdout, "%s", kUsage);
      status = 0;
      return false;
    }
    if (!options_done && o == "--")
      options_done = true;
    else if (!options_done && o == "--camera-info")
    {
      if (i + 1 >= argc)
        return (status = usageError("--camera-info needs a file")), false;
      a.camera_file = argv[++i];
    }
    else if (!options_done && o == "--error-map")
    {
      if (i + 1 >= argc)
        return (status = usageError("--error-map needs a file")), false;
      a.error_map_file = argv[++i];
    }
    else if (!options_done && o == "--lamp-size")
    {
      if (!parseLampSize(argc, argv, i, a, status))
        return false;
    }
    else if (!options_done && o == "--pixel-areas")
      a.pixel_areas = true;
    else if (!options_done && o == "--distance")
    {
      if (i + 1 >= argc)
        return (status = usageError("--distance needs Z (m)")), false;
      double z = 0.0;
      if (!parsePositive(argv[i + 1], z))
        return (status = usageError(std::string("--distance ") + argv[i + 1] + ": Z must be a positive number (m)")),
               false;
      a.distance = z;
      ++i;
    }
    else if (!options_done && o.size() > 1 && o[0] == '-')
      return (status = usageError("unknown option " + o)), false;
    else
      a.images.push_back(o);
  }
  if (a.camera_file.empty() && a.error_map_file.empty())
    return (status = usageError("--camera-info CAMERA.yaml or --error-map ERROR_MAP.yaml is required")), false;
  if (a.images.empty())
    return (status = usageError("no IMAGE given")), false;
  return true;
}

//! One image file through the pipeline; false (reported) when it cannot be used.
//! The lens sources: the camera file's model and/or the error map (E wins for its size).
struct Lenses
{
  std::optional<CameraModel> camera;
  std::optional<ErrorMap> error_map;
  const Arguments* args = nullptr;

  //! Why an image of this size cannot be measured (empty when it can).
  std::string sizeProblem(int width, int height) const
  {
    if ((error_map && error_map->width == width && error_map->height == height) ||
        (camera && camera->width == width && camera->height == height))
      return {};
    std::string s = "image is " + std::to_string(width) + "x" + std::to_string(height) + " but ";
    if (camera)
      s += args->camera_file + " describes " + std::to_string(camera->width) + "x" + std::to_string(camera->height);
    if (camera && error_map)
      s += " and ";
    if (error_map)
      s += args->error_map_file + " describes " + std::to_string(error_map->width) + "x" +
           std::to_string(error_map->height);
    return s;
  }
  //! The camera model passed with a frame (the pipeline prefers the error map for its size).
  CameraModel frameCamera() const { return camera ? *camera : error_map->idealCamera(); }
};

bool detectIn(const std::string& path, std::size_t index, const Lenses& lenses, LampPipeline& pipeline)
{
  // ANYCOLOR keeps grey files grey and gives BGR for colour ones, 8 bits deep.
  const cv::Mat img = cv::imread(path, cv::IMREAD_ANYCOLOR);
  if (img.empty())
  {
    std::fprintf(stderr, "detect_lamps: %s: cannot read the image (missing, unreadable or not PNG/JPEG/PGM)\n",
                 path.c_str());
    return false;
  }
  if (const std::string why = lenses.sizeProblem(img.cols, img.rows); !why.empty())
  {
    std::fprintf(stderr, "detect_lamps: %s: %s\n", path.c_str(), why.c_str());
    return false;
  }
  if (img.depth() != CV_8U || (img.channels() != 1 && img.channels() != 3))
  {
    std::fprintf(stderr, "detect_lamps: %s: unsupported pixel type (%d channels, depth %d); expected 8-bit grey "
                         "or colour\n",
                 path.c_str(), img.channels(), img.depth());
    return false;
  }
  const FrameView frame{ img.channels() == 1 ? PixelFormat::Mono8 : PixelFormat::Bgr8, img.ptr<uint8_t>(0), img.cols,
                         img.rows, img.step[0] };
  try
  {
    // The files are frames in the order given, one second apart (the tracker sees a sequence).
    for (const LampDetection& l :
         pipeline.process(frame, lenses.frameCamera(), static_cast<double>(index), std::nullopt))
      std::fprintf(stdout, "%s\n", lampJson(path, l).c_str());
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "detect_lamps: %s: detector failed: %s\n", path.c_str(), e.what());
    return false;
  }
  std::fflush(stdout);
  const DetectorStats& st = pipeline.detector().lastStats();
  std::fprintf(stderr,
               "detect_lamps: %s: %zu lamp(s) (threshold %d, background %.1f, %d partial, %d recovered; through %s)\n",
               path.c_str(), pipeline.lamps().size(), st.threshold_used, st.background, st.partial, st.recovered,
               pipeline.lastFrame().error_map ? lenses.args->error_map_file.c_str() : lenses.args->camera_file.c_str());
  return true;
}

//! Reads the camera file and/or the error map; false (reported, naming the file) on a problem.
bool loadLenses(const Arguments& a, Lenses& lenses, LampPipeline& pipeline)
{
  const std::string* file = &a.camera_file;
  try
  {
    if (!a.camera_file.empty())
    {
      lenses.camera = loadCameraFile(a.camera_file);  // .xml: ViSP's camera file
      pipeline.setCamera(*lenses.camera);
    }
    file = &a.error_map_file;
    if (!a.error_map_file.empty())
    {
      lenses.error_map = loadErrorMap(a.error_map_file);
      pipeline.setErrorMaps({ *lenses.error_map });
    }
  }
  catch (const std::exception& e)
  {
    // The loaders' messages name the file already; others get it prefixed.
    const std::string what = e.what();
    if (what.find(*file) != std::string::npos)
      std::fprintf(stderr, "detect_lamps: %s\n", what.c_str());
    else
      std::fprintf(stderr, "detect_lamps: %s: %s\n", file->c_str(), what.c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv)
{
  Arguments a;
  int status = 0;
  if (!parseArguments(argc, argv, a, status))
    return status;
  Lenses lenses;
  lenses.args = &a;
  LampPipeline pipeline;
  if (!loadLenses(a, lenses, pipeline))
    return 1;
  // What is given narrows the detector's expected lamp size; recovery needs both.
  pipeline.setFallbackShape(a.length.value_or(0.0), a.width.value_or(0.0), a.distance.value_or(0.0),
                            a.length.has_value());
  if (a.pixel_areas)
  {
    LampDetectorParams p = pipeline.detector().params();
    p.area_from_geometry = false;
    pipeline.setDetectorParams(p);
  }
  int failures = 0;
  for (std::size_t i = 0; i < a.images.size(); ++i)
    failures += detectIn(a.images[i], i, lenses, pipeline) ? 0 : 1;
  if (failures > 0)
  {
    std::fprintf(stderr, "detect_lamps: %d of %zu image(s) could not be processed\n", failures, a.images.size());
    return 1;
  }
  return 0;
}
