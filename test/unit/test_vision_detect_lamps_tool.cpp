// Tests of the detect_lamps tool (contract in ../shared/interface.md): runs the built binary on
// PNG files and camera YAML files this test writes, and checks its JSON output and exit codes.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace
{

constexpr int kW = 352, kH = 288;
constexpr double kF = 300.0;  // focal length (px) of the distortion-free test camera

std::string toolPath()
{
  // The tool is built next to this test (devel/lib/ceiling_lamp_nav/).
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  std::string self = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string();
  return self.substr(0, self.rfind('/') + 1) + "detect_lamps";
}

struct ToolRun
{
  int status = -1;
  std::string out, err;
  std::vector<std::string> lines;
};

std::string shellQuote(const std::string& s)
{
  std::string q = "'";
  for (char c : s)
    q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class DetectLampsTool : public ::testing::Test
{
protected:
  void SetUp() override
  {
    char tmpl[] = "/tmp/test_detect_lamps_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    ASSERT_EQ(access(toolPath().c_str(), X_OK), 0) << "detect_lamps not built at " << toolPath();
    camera_ = dir_ + "/camera.yaml";
    writeCamera(camera_, kW, kH);
  }
  void TearDown() override
  {
    if (!dir_.empty())
      std::system(("rm -rf " + shellQuote(dir_)).c_str());
  }

  static void writeCamera(const std::string& path, int w, int h)
  {
    std::ofstream f(path);
    const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1);
    f << "image_width: " << w << "\nimage_height: " << h << "\ncamera_name: test\n"
      << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << kF << ", 0, " << cx << ", 0, " << kF << ", " << cy
      << ", 0, 0, 1]\n"
      << "distortion_model: plumb_bob\n"
      << "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n"
      << "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
      << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [" << kF << ", 0, " << cx << ", 0, 0, " << kF << ", " << cy
      << ", 0, 0, 0, 1, 0]\n";
  }

  //! A dark ceiling with a bright lamp (length x width px) centred at (u, v), long axis at theta.
  static cv::Mat frame(double u, double v, double theta, double length = 160.0, double width = 40.0, int w = kW,
                       int h = kH)
  {
    cv::Mat img(h, w, CV_8UC1, cv::Scalar(50));
    const double c = std::cos(theta), s = std::sin(theta);
    const double du[4] = { -0.5 * length, 0.5 * length, 0.5 * length, -0.5 * length };
    const double dv[4] = { -0.5 * width, -0.5 * width, 0.5 * width, 0.5 * width };
    cv::Point pts[4];
    // 8 fractional bits; pixel centres at integer coordinates.
    for (int k = 0; k < 4; ++k)
      pts[k] = cv::Point(static_cast<int>(std::lround((u + c * du[k] - s * dv[k]) * 256.0)),
                         static_cast<int>(std::lround((v + s * du[k] + c * dv[k]) * 256.0)));
    cv::fillConvexPoly(img, pts, 4, cv::Scalar(240), cv::LINE_AA, 8);
    return img;
  }

  std::string write(const std::string& name, const cv::Mat& img)
  {
    const std::string path = dir_ + "/" + name;
    EXPECT_TRUE(cv::imwrite(path, img));
    return path;
  }

  static ToolRun run(const std::string& args)
  {
    ToolRun r;
    const std::string err_file = "/tmp/test_detect_lamps_stderr_" + std::to_string(getpid());
    FILE* p = popen((shellQuote(toolPath()) + " " + args + " 2>" + err_file).c_str(), "r");
    if (!p)
      return r;
    char buf[4096];
    while (fgets(buf, sizeof(buf), p))
      r.out += buf;
    const int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    std::ifstream e(err_file);
    std::stringstream ss;
    ss << e.rdbuf();
    r.err = ss.str();
    std::remove(err_file.c_str());
    std::istringstream lines(r.out);
    for (std::string l; std::getline(lines, l);)
      r.lines.push_back(l);
    return r;
  }

  std::string dir_, camera_;
};

//! The raw text of a JSON field of one line (numbers, booleans and strings; flat objects only).
std::string field(const std::string& line, const std::string& key)
{
  const std::regex re("\"" + key + "\": (\"([^\"\\\\]|\\\\.)*\"|[^,}]+)");
  std::smatch m;
  return std::regex_search(line, m, re) ? m[1].str() : std::string();
}

double number(const std::string& line, const std::string& key)
{
  const std::string f = field(line, key);
  EXPECT_FALSE(f.empty()) << "no \"" << key << "\" in " << line;
  return f.empty() ? NAN : std::stod(f);
}

int significantDigits(const std::string& text)
{
  int n = 0;
  bool leading = true;
  for (char c : text)
  {
    if (c == 'e' || c == 'E')
      break;
    if (c < '0' || c > '9')
      continue;
    if (leading && c == '0')
      continue;
    leading = false;
    ++n;
  }
  return n;
}

}  // namespace

TEST_F(DetectLampsTool, OneJsonLinePerLampWithTheContractFields)
{
  const std::string a = write("one lamp.png", frame(160.25, 130.5, 0.3));
  const ToolRun r = run("--camera-info " + shellQuote(camera_) + " " + shellQuote(a));
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(r.lines.size(), 1u) << r.out << r.err;
  const std::string& l = r.lines[0];
  EXPECT_EQ(l.front(), '{');
  EXPECT_EQ(l.back(), '}');
  EXPECT_EQ(field(l, "image"), "\"" + a + "\"");
  EXPECT_NEAR(number(l, "u"), 160.25, 0.5);
  EXPECT_NEAR(number(l, "v"), 130.5, 0.5);
  EXPECT_NEAR(number(l, "theta"), 0.3, 0.02);
  EXPECT_NEAR(number(l, "area"), 160.0 * 40.0, 600.0);
  EXPECT_EQ(field(l, "partial"), "false");
  EXPECT_EQ(field(l, "recovered"), "false");
  for (const char* key : { "u", "v", "theta" })
    EXPECT_GE(significantDigits(field(l, key)), 6) << key << " printed as " << field(l, key);
  EXPECT_NE(r.err.find("1 lamp"), std::string::npos) << "logs go to stderr: " << r.err;
}

TEST_F(DetectLampsTool, VispCameraXmlIsALensSource)
{
  // The same distortion-free camera as camera.yaml, written by ViSP: the same lamp, and
  // standard output stays JSON lines only (ViSP's parser prints to std::cout).
  const std::string xml = dir_ + "/camera.xml";
  {
    std::ofstream f(xml);
    f << "<?xml version=\"1.0\"?>\n<root>\n  <camera>\n    <name>test</name>\n    <image_width>" << kW
      << "</image_width>\n    <image_height>" << kH << "</image_height>\n    <model>\n"
      << "      <type>perspectiveProjWithoutDistortion</type>\n      <px>" << kF << "</px>\n      <py>" << kF
      << "</py>\n      <u0>" << 0.5 * (kW - 1) << "</u0>\n      <v0>" << 0.5 * (kH - 1)
      << "</v0>\n    </model>\n  </camera>\n</root>\n";
  }
  const std::string a = write("xml.png", frame(160.25, 130.5, 0.3));
  const ToolRun by_xml = run("--camera-info " + xml + " " + a), by_yaml = run("--camera-info " + camera_ + " " + a);
  ASSERT_EQ(by_xml.status, 0) << by_xml.err;
  ASSERT_EQ(by_xml.lines.size(), 1u) << by_xml.out;
  ASSERT_EQ(by_yaml.lines.size(), 1u) << by_yaml.out;
  EXPECT_EQ(by_xml.lines[0], by_yaml.lines[0]);
}

TEST_F(DetectLampsTool, ColourGreyAndPgmGiveTheSameLamp)
{
  const cv::Mat grey = frame(180.0, 150.0, -0.7);
  cv::Mat colour;
  cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
  const std::string g = write("grey.png", grey), c = write("colour.png", colour), p = write("grey.pgm", grey);
  const ToolRun r = run("--camera-info " + camera_ + " " + g + " " + c + " " + p);
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(r.lines.size(), 3u) << r.out;
  for (int k : { 1, 2 })
  {
    EXPECT_DOUBLE_EQ(number(r.lines[k], "u"), number(r.lines[0], "u"));
    EXPECT_DOUBLE_EQ(number(r.lines[k], "v"), number(r.lines[0], "v"));
    EXPECT_DOUBLE_EQ(number(r.lines[k], "theta"), number(r.lines[0], "theta"));
  }
  EXPECT_EQ(field(r.lines[1], "image"), "\"" + c + "\"");
}

TEST_F(DetectLampsTool, NoLampIsExitZeroAndNoOutput)
{
  const std::string e = write("empty.png", cv::Mat(kH, kW, CV_8UC1, cv::Scalar(40)));
  const ToolRun r = run("--camera-info " + camera_ + " " + e);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(DetectLampsTool, TwoLamps)
{
  cv::Mat img = frame(100.0, 80.0, 0.1);
  cv::Mat second = frame(230.0, 200.0, 0.1);
  cv::max(img, second, img);
  const ToolRun r = run("--camera-info " + camera_ + " " + write("two.png", img));
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(r.lines.size(), 2u) << r.out;
}

TEST_F(DetectLampsTool, UnreadableOrMissingImageIsNamedAndNonZero)
{
  const std::string good = write("good.png", frame(170.0, 140.0, 0.0));
  const std::string missing = dir_ + "/missing.png";
  const std::string garbage = dir_ + "/garbage.png";
  std::ofstream(garbage) << "not a png";
  const ToolRun r = run("--camera-info " + camera_ + " " + missing + " " + good + " " + garbage);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.status, 2) << "not a usage error";
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(garbage), std::string::npos) << r.err;
  ASSERT_EQ(r.lines.size(), 1u) << "the readable image is still processed: " << r.out;
  EXPECT_EQ(field(r.lines[0], "image"), "\"" + good + "\"");
}

TEST_F(DetectLampsTool, SizeDifferingFromCameraInfoIsNamedAndNonZero)
{
  const std::string small = write("small.png", frame(80.0, 70.0, 0.0, 80.0, 20.0, 176, 144));
  const ToolRun r = run("--camera-info " + camera_ + " " + small);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.status, 2);
  EXPECT_NE(r.err.find(small), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("176x144"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(DetectLampsTool, BadCameraFileIsNamedAndNonZero)
{
  const std::string bad = dir_ + "/bad_camera.yaml";
  std::ofstream(bad) << "image_width: 352\n";
  const ToolRun r = run("--camera-info " + bad + " " + write("x.png", frame(170.0, 140.0, 0.0)));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
}

TEST_F(DetectLampsTool, UsageErrorsExitTwo)
{
  const std::string img = write("u.png", frame(170.0, 140.0, 0.0));
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run(img).status, 2) << "neither --camera-info nor --error-map";
  EXPECT_EQ(run("--camera-info " + camera_).status, 2) << "no image";
  EXPECT_EQ(run("--camera-info").status, 2);
  // --lamp-size and --distance each narrow the size bounds on their own (recovery needs both)
  EXPECT_EQ(run("--camera-info " + camera_ + " --lamp-size 1.2 0.3 " + img).status, 0) << "no --distance";
  EXPECT_EQ(run("--camera-info " + camera_ + " --lamp-size 1.2x0.3 " + img).status, 0) << "LENGTHxWIDTH";
  EXPECT_EQ(run("--camera-info " + camera_ + " --distance 2.5 " + img).status, 0) << "no --lamp-size";
  EXPECT_EQ(run("--camera-info " + camera_ + " --lamp-size 1.2x " + img).status, 2);
  EXPECT_EQ(run("--camera-info " + camera_ + " --lamp-size 1.2 " + img).status, 2);
  EXPECT_EQ(run("--camera-info " + camera_ + " --lamp-size -1 0.3 --distance 2 " + img).status, 2);
  EXPECT_EQ(run("--camera-info " + camera_ + " --lamp-size 1.2 0.3 --distance abc " + img).status, 2);
  EXPECT_EQ(run("--camera-info " + camera_ + " --frobnicate " + img).status, 2);
  const ToolRun help = run("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("usage: detect_lamps"), std::string::npos);
}

TEST_F(DetectLampsTool, PartialLampRecoveredOnlyWithTheKnownShape)
{
  // 160 x 40 px = 1.2 x 0.3 m at 2.25 m with f = 300 px; cut by the left border with ~75% seen.
  const double length_px = 1.2 / 2.25 * kF;
  const std::string cut = write("cut.png", frame(40.0, 144.0, 0.0, length_px, 0.3 / 2.25 * kF));
  const ToolRun plain = run("--camera-info " + camera_ + " " + cut);
  ASSERT_EQ(plain.status, 0) << plain.err;
  ASSERT_EQ(plain.lines.size(), 1u) << plain.out << plain.err;
  EXPECT_EQ(field(plain.lines[0], "partial"), "true");
  EXPECT_EQ(field(plain.lines[0], "recovered"), "false");

  const ToolRun shaped = run("--camera-info " + camera_ + " --lamp-size 1.2 0.3 --distance 2.25 " + cut);
  ASSERT_EQ(shaped.status, 0) << shaped.err;
  ASSERT_EQ(shaped.lines.size(), 1u) << shaped.out;
  EXPECT_EQ(field(shaped.lines[0], "partial"), "true");
  EXPECT_EQ(field(shaped.lines[0], "recovered"), "true");
  EXPECT_NEAR(number(shaped.lines[0], "u"), 40.0, 2.0);
  EXPECT_NEAR(number(shaped.lines[0], "v"), 144.0, 2.0);
  EXPECT_NEAR(number(shaped.lines[0], "theta"), 0.0, 0.03);
}

// --- --error-map (the grid calibration's E instead of camera_info's distortion) -------------

namespace
{
//! An error-map file as calibrate_grid writes it: E(u, v) = shift + scale * (raw - centre), the
//! ideal intrinsics f = kF and principal point (cx, cy). `tamper` edits the text before writing.
void writeErrorMap(const std::string& path, int w, int h, double shift_u, double shift_v, double scale, double cx,
                   double cy, const std::function<void(std::string&)>& tamper = nullptr)
{
  std::ostringstream f;
  f << "image_width: " << w << "\nimage_height: " << h << "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << kF
    << ", 0, " << cx << ", 0, " << kF << ", " << cy << ", 0, 0, 1]\n"
    << "grid: {rows: 8, cols: 12, spacing: 0.05, distance: 0.5, nodes_used: 96}\n";
  for (int axis = 0; axis < 2; ++axis)
  {
    f << (axis == 0 ? "error_u" : "error_v") << ":\n  rows: " << h << "\n  cols: " << w << "\n  data: [\n";
    char buf[32];
    for (int y = 0; y < h; ++y)
    {
      f << "    ";
      for (int x = 0; x < w; ++x)
      {
        const double e = axis == 0 ? shift_u + scale * (x - 0.5 * (w - 1)) : shift_v + scale * (y - 0.5 * (h - 1));
        std::snprintf(buf, sizeof buf, "%.4f", e);
        f << buf << (y + 1 < h || x + 1 < w ? ", " : "");
      }
      f << "\n";
    }
    f << "  ]\n";
  }
  std::string text = f.str();
  if (tamper)
    tamper(text);
  std::ofstream(path) << text;
}
}  // namespace

TEST_F(DetectLampsTool, ErrorMapAloneReplacesCameraInfo)
{
  // E = (5, -3) px + 5 % of the offset from the centre: the lamp's ideal centre is raw - E and
  // it is 5 % shorter in the ideal frame.
  const std::string map = dir_ + "/error_map.yaml";
  writeErrorMap(map, kW, kH, 5.0, -3.0, 0.05, 170.0, 140.0);
  const double u = 200.0, v = 120.0;
  const std::string img = write("lamp.png", frame(u, v, 0.3));
  const ToolRun r = run("--error-map " + shellQuote(map) + " " + shellQuote(img));
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(r.lines.size(), 1u) << r.out << r.err;
  const double cu = 0.5 * (kW - 1), cv = 0.5 * (kH - 1);
  EXPECT_NEAR(number(r.lines[0], "u"), u - (5.0 + 0.05 * (u - cu)), 0.5);
  EXPECT_NEAR(number(r.lines[0], "v"), v - (-3.0 + 0.05 * (v - cv)), 0.5);
  EXPECT_NEAR(number(r.lines[0], "theta"), 0.3, 0.02);
  EXPECT_NEAR(number(r.lines[0], "length"), 0.95 * 160.0, 3.0);
  EXPECT_NE(r.err.find("through " + map), std::string::npos) << r.err;
}

TEST_F(DetectLampsTool, ErrorMapTakesPrecedenceForItsSizeCameraInfoForTheOthers)
{
  const std::string map = dir_ + "/error_map.yaml";
  writeErrorMap(map, kW, kH, 4.0, 2.0, 0.0, 175.5, 143.5);
  const std::string small_camera = dir_ + "/small.yaml";
  writeCamera(small_camera, 176, 144);
  const std::string big = write("big.png", frame(170.0, 140.0, 0.0));
  const std::string small = write("small.png", frame(80.0, 70.0, 0.0, 80.0, 20.0, 176, 144));
  // camera.yaml is 352x288 as well: E still wins for that size
  const ToolRun both = run("--camera-info " + camera_ + " --error-map " + map + " " + big);
  ASSERT_EQ(both.status, 0) << both.err;
  ASSERT_EQ(both.lines.size(), 1u) << both.out;
  EXPECT_NEAR(number(both.lines[0], "u"), 166.0, 0.3);
  EXPECT_NEAR(number(both.lines[0], "v"), 138.0, 0.3);
  const ToolRun mixed = run("--error-map " + map + " --camera-info " + small_camera + " " + big + " " + small);
  ASSERT_EQ(mixed.status, 0) << mixed.err;
  ASSERT_EQ(mixed.lines.size(), 2u) << mixed.out;
  EXPECT_NEAR(number(mixed.lines[0], "u"), 166.0, 0.3);
  EXPECT_NEAR(number(mixed.lines[1], "u"), 80.0, 0.3) << "176x144 goes through small.yaml";
  EXPECT_NE(mixed.err.find("through " + small_camera), std::string::npos) << mixed.err;
  // A size neither describes is named with both files.
  const std::string odd = write("odd.png", cv::Mat(100, 120, CV_8UC1, cv::Scalar(40)));
  const ToolRun r = run("--error-map " + map + " --camera-info " + small_camera + " " + odd);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(odd + ": image is 120x100 but " + small_camera + " describes 176x144 and " + map +
                       " describes 352x288"),
            std::string::npos)
      << r.err;
}

TEST_F(DetectLampsTool, BadErrorMapIsNamedWithItsProblemAndNonZero)
{
  const std::string img = write("x.png", frame(170.0, 140.0, 0.0));
  struct Case
  {
    const char* name;
    std::function<void(std::string&)> tamper;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
    { "missing_key", [](std::string& t) { t.replace(t.find("error_v:"), 8, "error_q:"); },
      { "error_v: missing required key" } },
    { "wrong_size", [](std::string& t) { t.replace(t.find("  rows: 288"), 11, "  rows: 287"); },
      { "error_u: rows: 287 but image_height is 288" } },
    { "nan", [](std::string& t) { t.replace(t.find("0.0000", t.find("error_v:")), 6, ".nan"); },
      { "error_v: data: element", "expected a finite number" } },
    { "no_matrix", [](std::string& t) { t.replace(t.find("camera_matrix:"), 14, "camera_matrx:"); },
      { "camera_matrix: missing required key" } },
  };
  for (const Case& c : cases)
  {
    SCOPED_TRACE(c.name);
    const std::string map = dir_ + "/" + c.name + ".yaml";
    writeErrorMap(map, kW, kH, 0.0, 0.0, 0.0, 175.5, 143.5, c.tamper);
    const ToolRun r = run("--error-map " + map + " " + img);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find(map), std::string::npos) << r.err;
    for (const std::string& e : c.expect)
      EXPECT_NE(r.err.find(e), std::string::npos) << "'" << e << "' not in " << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  const ToolRun missing = run("--error-map " + dir_ + "/absent.yaml " + img);
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find(dir_ + "/absent.yaml: cannot open"), std::string::npos) << missing.err;
  EXPECT_EQ(run("--error-map").status, 2);
  const ToolRun help = run("--help");
  EXPECT_NE(help.out.find("--error-map ERROR_MAP.yaml"), std::string::npos);
}
