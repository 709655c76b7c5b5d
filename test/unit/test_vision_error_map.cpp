// The grid error map E at run time: its file (round trip, every problem named), its reads
// (nodes, bilinear, inverse), the exact E of a plumb_bob lens, lens tables built from E, and
// lamps rendered through a known lens and measured through E (the truth is in the lens's K).

#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/error_map.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/lens_tables.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "vision_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

using namespace ceiling_lamp_nav;

namespace
{

//! A wide lens with barrel k1 = -0.28 plus tangential terms, decentred principal point, P = K
//! (the true camera's pixel frame is its K, the frame errorMapFromCamera corrects to).
CameraModel testLens(int width, int height)
{
  CameraModel m = referenceWideLens(width, height);
  m.p1 = 0.0012;
  m.p2 = -0.0007;
  m.cx += 0.021 * width;
  m.cy -= 0.015 * height;
  m.pfx = m.fx;
  m.pfy = m.fy;
  m.pcx = m.cx;
  m.pcy = m.cy;
  return m;
}

class TempDir
{
public:
  TempDir()
  {
    char tmpl[] = "/tmp/test_error_map_XXXXXX";
    path_ = mkdtemp(tmpl);
  }
  ~TempDir() { std::system(("rm -rf " + path_).c_str()); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

private:
  std::string path_;
};

std::string readAll(const std::string& path)
{
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void writeAll(const std::string& path, const std::string& text)
{
  std::ofstream(path) << text;
}

//! The message loadErrorMap throws for `path` (empty when it loads).
std::string loadError(const std::string& path)
{
  try
  {
    loadErrorMap(path);
  }
  catch (const std::runtime_error& e)
  {
    return e.what();
  }
  return "";
}

//! A small map written by hand: 4x3, E = (x + 10 y) / 100 in u and -(x + y) / 10 in v.
ErrorMap smallMap()
{
  ErrorMap m;
  m.width = 4;
  m.height = 3;
  m.fx = 100.0;
  m.fy = 101.0;
  m.cx = 1.5;
  m.cy = 1.0;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
    {
      m.error_u.push_back(static_cast<float>((x + 10 * y) / 100.0));
      m.error_v.push_back(static_cast<float>(-(x * x + y) / 10.0));
    }
  m.grid = ErrorMapGrid{ 8, 12, 0.05, 0.6, 90 };
  return m;
}

}  // namespace

TEST(ErrorMapFile, RoundTripOfA640x480MapIsExactTo4Decimals)
{
  TempDir dir;
  ErrorMap m = errorMapFromCamera(testLens(640, 480));
  m.grid = ErrorMapGrid{ 8, 12, 0.05, 0.5, 93 };
  const std::string path = dir.file("e.yaml");
  const auto t0 = std::chrono::steady_clock::now();
  saveErrorMap(m, path);
  const auto t1 = std::chrono::steady_clock::now();
  const ErrorMap r = loadErrorMap(path);
  const auto t2 = std::chrono::steady_clock::now();
  const double save_s = std::chrono::duration<double>(t1 - t0).count();
  const double load_s = std::chrono::duration<double>(t2 - t1).count();
  // Times are printed, not asserted (shared machines); bench figures belong in bench/.
  std::printf("[error_map] 640x480: save %.3f s, load %.3f s, file %.1f MB\n", save_s, load_s,
              readAll(path).size() / 1e6);
  EXPECT_EQ(r.width, 640);
  EXPECT_EQ(r.height, 480);
  EXPECT_DOUBLE_EQ(r.fx, m.fx);
  EXPECT_DOUBLE_EQ(r.fy, m.fy);
  EXPECT_DOUBLE_EQ(r.cx, m.cx);
  EXPECT_DOUBLE_EQ(r.cy, m.cy);
  EXPECT_EQ(r.grid.rows, 8);
  EXPECT_EQ(r.grid.cols, 12);
  EXPECT_DOUBLE_EQ(r.grid.spacing, 0.05);
  EXPECT_DOUBLE_EQ(r.grid.distance, 0.5);
  EXPECT_EQ(r.grid.nodes_used, 93);
  ASSERT_EQ(r.error_u.size(), m.error_u.size());
  ASSERT_EQ(r.error_v.size(), m.error_v.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < m.error_u.size(); ++i)
    worst = std::max({ worst, std::abs(double(r.error_u[i]) - m.error_u[i]), std::abs(double(r.error_v[i]) - m.error_v[i]) });
  EXPECT_LE(worst, 0.5e-4 + 1e-5);  // 4 decimals
  // A 640x480 map loads in well under a second (the nodelet reads two at start-up).
}

TEST(ErrorMapFile, BlockStyleListsAndCommentsAreReadToo)
{
  // Not the layout saveErrorMap writes: yaml-cpp reads it (slow path), same result.
  TempDir dir;
  const std::string path = dir.file("block.yaml");
  writeAll(path, "image_width: 2\nimage_height: 2\ncamera_matrix: {rows: 3, cols: 3, data: [50, 0, 0.5, 0, 50, 0.5, 0, 0, 1]}\n"
                 "error_u:\n  rows: 2\n  cols: 2\n  data:\n    - 0.5\n    - -0.25\n    - 0\n    - 1\n"
                 "error_v: {rows: 2, cols: 2, data: [1, 2,  # a comment\n 3, 4]}\n");
  const ErrorMap m = loadErrorMap(path);
  EXPECT_FLOAT_EQ(m.error_u[1], -0.25f);
  EXPECT_FLOAT_EQ(m.error_v[3], 4.0f);
  EXPECT_EQ(m.grid.rows, 0);  // grid is provenance only: optional
}

TEST(ErrorMapFile, EveryProblemNamesTheFileAndTheKey)
{
  TempDir dir;
  const std::string good = dir.file("good.yaml");
  saveErrorMap(smallMap(), good);
  const std::string text = readAll(good);
  struct Case
  {
    const char* name;
    std::string from, to;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
    { "missing_v", "error_v:", "error_w:", { "error_v", "missing required key" } },
    { "wrong_cols", "  cols: 4\n  data: [\n    0.0000", "  cols: 5\n  data: [\n    0.0000",
      { "error_u", "cols", "5 but image_width is 4" } },
    { "short_data", "0.2200, 0.2300\n  ]\nerror_v", "0.2200\n  ]\nerror_v",
      { "error_u", "data", "has 11 values, expected image_width x image_height = 12" } },
    { "nan", "0.1100, 0.1200", "0.1100, .nan", { "error_u", "data", "element 6 (row 1)", "finite number" } },
    { "word", "-0.1000, -0.4000", "-0.1000, abc", { "error_v", "data", "element 2 (row 0)", "abc" } },
    { "width", "image_width: 4", "image_width: -4", { "image_width" } },
    { "matrix", "data: [100, 0, 1.5, 0, 101, 1, 0, 0, 1]", "data: [100, 0, 1.5, 0, 101, 1]",
      { "camera_matrix", "data", "expected 9 numbers" } },
    { "focal", "data: [100, 0, 1.5, 0, 101, 1, 0, 0, 1]", "data: [0, 0, 1.5, 0, 101, 1, 0, 0, 1]",
      { "camera_matrix", "focal lengths", "positive" } },
  };
  for (const Case& c : cases)
  {
    SCOPED_TRACE(c.name);
    const std::size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    std::string bad = text;
    bad.replace(at, c.from.size(), c.to);
    const std::string path = dir.file(std::string(c.name) + ".yaml");
    writeAll(path, bad);
    const std::string msg = loadError(path);
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    for (const std::string& e : c.expect)
      EXPECT_NE(msg.find(e), std::string::npos) << "'" << e << "' not in: " << msg;
  }
  // Two problems at once: both reported in one pass.
  std::string two = text;
  two.replace(two.find("image_width: 4"), 14, "image_width: 5");
  two.replace(two.find("error_v:"), 8, "error_x:");
  writeAll(dir.file("two.yaml"), two);
  const std::string msg = loadError(dir.file("two.yaml"));
  EXPECT_NE(msg.find("cols: 4 but image_width is 5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("error_v: missing required key"), std::string::npos) << msg;
  // Whole-file problems.
  EXPECT_NE(loadError(dir.file("absent.yaml")).find("absent.yaml: cannot open"), std::string::npos);
  writeAll(dir.file("empty.yaml"), "");
  EXPECT_NE(loadError(dir.file("empty.yaml")).find("file is empty"), std::string::npos);
  writeAll(dir.file("broken.yaml"), "image_width: [1,\n");
  EXPECT_NE(loadError(dir.file("broken.yaml")).find("not valid YAML"), std::string::npos);
  EXPECT_THROW(saveErrorMap(ErrorMap(), dir.file("invalid.yaml")), std::runtime_error);
}

TEST(ErrorMapRead, NodesExactBilinearBetweenClampedOutside)
{
  const ErrorMap m = smallMap();
  EXPECT_EQ(m.validate(), "");
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
    {
      const Point2d e = m.errorAt(x, y);
      EXPECT_FLOAT_EQ(static_cast<float>(e.x), m.error_u[y * m.width + x]);
      EXPECT_FLOAT_EQ(static_cast<float>(e.y), m.error_v[y * m.width + x]);
    }
  // u error is linear: bilinear is exact; v is quadratic in x: the chord between nodes.
  EXPECT_NEAR(m.errorAt(1.25, 0.5).x, (1.25 + 5.0) / 100.0, 1e-6);
  EXPECT_NEAR(m.errorAt(1.5, 1.0).y, -0.5 * ((1 + 1) + (4 + 1)) / 10.0, 1e-6);
  EXPECT_NEAR(m.errorAt(-3.0, -2.0).x, m.error_u[0], 1e-7);  // clamped
  EXPECT_NEAR(m.errorAt(9.0, 9.0).y, m.error_v.back(), 1e-6);
  const Point2d ideal = m.rawToIdeal(2.0, 1.0);
  EXPECT_NEAR(ideal.x, 2.0 - 0.12, 1e-6);
  EXPECT_NEAR(ideal.y, 1.0 + 0.5, 1e-6);
  const Point2d back = m.idealToRaw(ideal.x, ideal.y);
  EXPECT_NEAR(back.x, 2.0, 1e-3);
  EXPECT_NEAR(back.y, 1.0, 1e-3);
  const CameraModel cam = m.idealCamera();
  EXPECT_EQ(cam.validate(), "");
  EXPECT_TRUE(cam.isDistortionFree());
  EXPECT_DOUBLE_EQ(cam.pfy, 101.0);
  ErrorMap bad = m;
  bad.error_v[5] = std::nanf("");
  EXPECT_NE(bad.validate().find("error_v is not finite at pixel (1, 1)"), std::string::npos) << bad.validate();
  bad.error_u.pop_back();
  EXPECT_NE(bad.validate().find("error_u has 11 values, expected 12"), std::string::npos) << bad.validate();
}

TEST(ErrorMapFromCamera, AgreesWithThePlumbBobModelEverywhere)
{
  const CameraModel lens = testLens(352, 288);
  const ErrorMap m = errorMapFromCamera(lens);
  double at_nodes = 0.0, between = 0.0, inverse = 0.0, e_max = 0.0;
  for (int y = 0; y < lens.height; ++y)
    for (int x = 0; x < lens.width; ++x)
    {
      const Point2d r = lens.rawToRectified({ double(x), double(y) });
      const Point2d i = m.rawToIdeal(x, y);
      at_nodes = std::max(at_nodes, std::hypot(r.x - i.x, r.y - i.y));
      e_max = std::max(e_max, std::hypot(m.errorAt(x, y).x, m.errorAt(x, y).y));
    }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.0, lens.width - 1.0), V(0.0, lens.height - 1.0);
  for (int k = 0; k < 20000; ++k)
  {
    const Point2d raw{ U(rng), V(rng) };
    const Point2d r = lens.rawToRectified(raw);
    const Point2d i = m.rawToIdeal(raw.x, raw.y);
    between = std::max(between, std::hypot(r.x - i.x, r.y - i.y));
    const Point2d back = m.idealToRaw(r.x, r.y);
    inverse = std::max(inverse, std::hypot(back.x - raw.x, back.y - raw.y));
  }
  std::printf("[error_map] plumb_bob lens 352x288: |E| up to %.2f px; E vs model at pixel centres %.2g px, "
              "between (bilinear) %.4f px, inverse %.4f px\n",
              e_max, at_nodes, between, inverse);
  EXPECT_GT(e_max, 10.0);  // a real wide lens: E is large at the corners
  EXPECT_LT(at_nodes, 1e-3);
  EXPECT_LT(between, 0.01);
  EXPECT_LT(inverse, 0.02);
  CameraModel bad = lens;
  bad.fx = 0.0;
  EXPECT_THROW(errorMapFromCamera(bad), std::invalid_argument);
}

TEST(LensTablesFromErrorMap, MatchTheTablesOfTheSameLens)
{
  const CameraModel lens = testLens(352, 288);
  LensTables from_camera, from_e;
  from_camera.build(lens, 1.0);
  from_e.build(errorMapFromCamera(lens), 1.0);
  ASSERT_EQ(from_e.width, 352);
  ASSERT_EQ(from_e.rect_u.size(), from_camera.rect_u.size());
  double pos = 0.0, jac = 0.0;
  int flag_diff = 0;
  for (int y = 1; y + 1 < lens.height; ++y)
    for (int x = 1; x + 1 < lens.width; ++x)
    {
      const std::size_t i = from_e.index(x, y);
      pos = std::max(pos, std::hypot(double(from_e.rect_u[i]) - from_camera.rect_u[i], double(from_e.rect_v[i]) - from_camera.rect_v[i]));
      jac = std::max(jac, std::abs(double(from_e.jacobian[i]) / from_camera.jacobian[i] - 1.0));
      jac = std::max(jac, std::abs(double(from_e.jac_u_y[i]) - from_camera.jac_u_y[i]));
      flag_diff += from_e.flags[i] != from_camera.flags[i];
    }
  std::printf("[error_map] tables from E vs from the model: position %.2g px, Jacobian %.2g, flags differ at %d px\n",
              pos, jac, flag_diff);
  EXPECT_LT(pos, 1e-3);
  EXPECT_LT(jac, 2e-3);
  // kLensInRectified may flip on the half-pixel boundary only
  EXPECT_LT(flag_diff, 20);
}

namespace
{
struct AccuracyFigures
{
  std::vector<double> centre;
  double theta_max = 0.0;
  int missed = 0, lamps = 0;
  double mean() const
  {
    double s = 0.0;
    for (double c : centre)
      s += c;
    return centre.empty() ? 0.0 : s / centre.size();
  }
  double max() const { return centre.empty() ? 0.0 : *std::max_element(centre.begin(), centre.end()); }
};
}  // namespace

TEST(ErrorMapAccuracy, LampCentresThroughEWithinAThirdOfAPixelOfTheTruth)
{
  // 640x480 through the known lens (barrel k1 = -0.28, k2, p1, p2, decentred), the renderer's
  // defaults (vignetting, halo, louvre bars, noise), one lamp 2.5 m above the camera placed
  // across the field of view at several angles. The map goes through its file (4 decimals).
  const CameraModel lens = testLens(640, 480);
  TempDir dir;
  saveErrorMap(errorMapFromCamera(lens), dir.file("e.yaml"));
  const auto map = std::make_shared<const ErrorMap>(loadErrorMap(dir.file("e.yaml")));
  LampDetector through_e, through_model;
  through_e.setErrorMap(map);
  through_model.setCamera(lens);
  ASSERT_NE(through_e.errorMap(), nullptr);
  EXPECT_DOUBLE_EQ(through_e.camera().pfx, lens.fx);
  const double f = lens.fx, dz = 2.5;
  for (LampDetector* d : { &through_e, &through_model })
    d->setLampShape(LampShape{ f * 1.2 / dz, f * 0.3 / dz });

  CeilingRenderer renderer(lens);
  CeilingScene scene;
  scene.lamps.push_back(CeilingLamp{});
  RenderOptions opt;
  std::mt19937 rng(7);
  std::vector<uint8_t> img(static_cast<std::size_t>(lens.width) * lens.height);
  std::vector<LampDetection> lamps;
  AccuracyFigures e_fig, model_fig;
  double e_us = 0.0, model_us = 0.0;
  for (double yaw : { 0.0, 0.8, M_PI / 2, 2.3 })
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 5; ++j)
      {
        const Eigen::Isometry3d pose = upwardCameraPose(-1.3 + 0.52 * i, -1.0 + 0.5 * j, yaw, 0.4);
        renderer.render(scene, pose, opt, rng, img.data(), lens.width);
        const LampTruth t = projectLamp(lens, pose, scene.lamps[0]);
        if (!t.in_view || !t.fully_visible)
          continue;
        const GrayView view{ img.data(), lens.width, lens.height, static_cast<std::size_t>(lens.width) };
        for (auto [det, fig, us] : { std::tuple{ &through_e, &e_fig, &e_us }, std::tuple{ &through_model, &model_fig, &model_us } })
        {
          const auto t0 = std::chrono::steady_clock::now();
          det->detect(view, lamps);
          *us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
          ++fig->lamps;
          const LampDetection* d = nearestDetection(lamps, t.u, t.v, 0.25 * t.length_px);
          if (!d)
          {
            ++fig->missed;
            continue;
          }
          fig->centre.push_back(std::hypot(d->u - t.u, d->v - t.v));
          double dt = std::fmod(std::abs(d->theta - t.theta), M_PI);
          fig->theta_max = std::max(fig->theta_max, std::min(dt, M_PI - dt));
        }
      }
  std::printf("[error_map] 640x480 through E: %d lamps (missed %d) centre mean %.3f max %.3f px, theta max %.3f deg; "
              "%.0f us/frame\n",
              e_fig.lamps, e_fig.missed, e_fig.mean(), e_fig.max(), e_fig.theta_max * 180 / M_PI, e_us / e_fig.lamps);
  std::printf("[error_map] 640x480 through the plumb_bob model: centre mean %.3f max %.3f px; %.0f us/frame\n",
              model_fig.mean(), model_fig.max(), model_us / model_fig.lamps);
  EXPECT_GE(e_fig.lamps, 30);
  EXPECT_EQ(e_fig.missed, 0);
  EXPECT_LT(e_fig.mean(), 0.3);
  EXPECT_LT(e_fig.max(), 1.0);
  EXPECT_LT(e_fig.theta_max, 0.5 * M_PI / 180.0);
}

TEST(ErrorMapPipeline, AMapOfTheFrameSizeTakesPrecedenceOverCameraInfo)
{
  const CameraModel lens = testLens(352, 288);
  CameraModel info = lens;  // a camera_info that says "no distortion", with another P
  info.k1 = info.k2 = info.p1 = info.p2 = 0.0;
  info.pfx = info.pfy = 280.0;
  LampPipeline pipeline;
  pipeline.setFallbackShape(1.2, 0.3, 2.5);
  CameraModel other = referenceWideLens(176, 144);
  pipeline.setErrorMaps({ errorMapFromCamera(lens), errorMapFromCamera(testLens(640, 480)) });
  EXPECT_NE(pipeline.errorMapFor(352, 288), nullptr);
  EXPECT_EQ(pipeline.errorMapFor(176, 144), nullptr);
  EXPECT_THROW(pipeline.setErrorMaps({ errorMapFromCamera(lens), errorMapFromCamera(lens) }), std::invalid_argument);
  ErrorMap broken = errorMapFromCamera(other);
  broken.error_u.resize(3);
  try
  {
    pipeline.setErrorMaps({ broken });
    ADD_FAILURE() << "a broken map was accepted";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("error map 0 (176x144): error_u has 3 values"), std::string::npos) << e.what();
  }
  pipeline.setErrorMaps({ errorMapFromCamera(lens) });

  CeilingRenderer renderer(lens);
  CeilingScene scene;
  scene.lamps.push_back(CeilingLamp{});
  std::mt19937 rng(2);
  std::vector<uint8_t> img(static_cast<std::size_t>(lens.width) * lens.height);
  const Eigen::Isometry3d pose = upwardCameraPose(0.4, 0.3, 0.3, 0.4);
  renderer.render(scene, pose, RenderOptions(), rng, img.data(), lens.width);
  const LampTruth t = projectLamp(lens, pose, scene.lamps[0]);
  ASSERT_TRUE(t.fully_visible);
  const FrameView frame{ PixelFormat::Mono8, img.data(), lens.width, lens.height, static_cast<std::size_t>(lens.width) };
  const auto& lamps = pipeline.process(frame, info, 0.0, std::nullopt);
  EXPECT_TRUE(pipeline.lastFrame().error_map);
  EXPECT_DOUBLE_EQ(pipeline.pixelFrame().pfx, lens.fx);  // the ideal frame, not camera_info's P
  ASSERT_EQ(lamps.size(), 1u);
  EXPECT_LT(std::hypot(lamps[0].u - t.u, lamps[0].v - t.v), 0.5);
  // Shapes follow the ideal focal length.
  ASSERT_FALSE(pipeline.currentShapes().empty());
  EXPECT_NEAR(pipeline.currentShapes()[0].length_px, 1.2 / 2.5 * lens.fx, 1e-9);

  // A frame of another size goes through its camera model.
  std::vector<uint8_t> small(176 * 144, 40);
  const FrameView frame2{ PixelFormat::Mono8, small.data(), 176, 144, 176 };
  pipeline.process(frame2, other, 1.0, std::nullopt);
  EXPECT_FALSE(pipeline.lastFrame().error_map);
  EXPECT_DOUBLE_EQ(pipeline.pixelFrame().pfx, other.pfx);
  // and back: E again (tables built once per map; the same map object is reused)
  pipeline.process(frame, info, 2.0, std::nullopt);
  EXPECT_TRUE(pipeline.lastFrame().error_map);
  // A camera of the wrong size is still refused when no map fits.
  EXPECT_THROW(pipeline.process(frame2, info, 3.0, std::nullopt), std::invalid_argument);
}
