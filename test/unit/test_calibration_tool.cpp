// calibrate_grid: outputs, exit codes and messages of the built binary on rendered grid images.
#include "ceiling_lamp_nav/calibration/grid_synth.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/error_map.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

struct ToolRun
{
  int status = -1;
  std::string out, err;
};

std::string shellQuote(const std::string& s)
{
  std::string q = "'";
  for (char c : s)
    q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurp(const std::string& path)
{
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

//! The built tool (the test target depends on it): a missing binary is a failure, never a skip.
const std::string kTool = std::string(CLN_TOOL_DIR) + "/calibrate_grid";

class CalibrateGridTool : public ::testing::Test
{
protected:
  void SetUp() override
  {
    char tmpl[] = "/tmp/test_calibration_tool_XXXXXX";
    const char* d = mkdtemp(tmpl);
    ASSERT_NE(d, nullptr);
    dir_ = d;
    lens_.width = 352;
    lens_.height = 288;
    lens_.fx = lens_.fy = lens_.pfx = lens_.pfy = 330.0;
    lens_.cx = lens_.pcx = 174.3;
    lens_.cy = lens_.pcy = 145.1;
    lens_.k1 = -0.28;
    lens_.k2 = 0.07;
    lens_.p1 = 1.0e-3;
    lens_.p2 = -8.0e-4;
    grid_.rows = 8;
    grid_.cols = 12;
    grid_.spacing = 0.04;
    grid_.distance = 0.45;
  }
  void TearDown() override
  {
    if (!dir_.empty())
      std::system(("rm -rf " + shellQuote(dir_)).c_str());
  }

  std::string writeImage(const std::string& name, const cv::Mat& img)
  {
    const std::string p = dir_ + "/" + name;
    EXPECT_TRUE(cv::imwrite(p, img)) << p;
    return p;
  }
  std::string gridImage(const std::string& name, int seed)
  {
    GridImageOptions o;
    o.board_yaw = 0.017;
    o.board_x = 0.03 * std::cos(seed);
    o.board_y = -0.02;
    o.hidden_nodes = 2;
    o.seed = seed;
    return writeImage(name, renderGridImage(grid_, lens_, o));
  }
  ToolRun run(const std::string& args)
  {
    struct stat st;
    ToolRun r;
    if (::stat(kTool.c_str(), &st) != 0)
    {
      ADD_FAILURE() << kTool << " is not built (the test depends on the calibrate_grid target)";
      return r;
    }
    const std::string out = dir_ + "/stdout", err = dir_ + "/stderr";
    const int rc = std::system((shellQuote(kTool) + " " + args + " >" + shellQuote(out) + " 2>" + shellQuote(err)).c_str());
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  std::string gridArgs(int rows = 8, int cols = 12) const
  {
    return "--rows " + std::to_string(rows) + " --cols " + std::to_string(cols) + " --spacing 0.04 --distance 0.45";
  }

  std::string dir_;
  CameraModel lens_;
  GridSpec grid_;
};

}  // namespace

TEST_F(CalibrateGridTool, WritesEveryOutputAndTheResiduals)
{
  const std::string a = gridImage("a.png", 1), b = gridImage("b.png", 2);
  const std::string em = dir_ + "/em.yaml", pb = dir_ + "/pb.yaml", xml = dir_ + "/cam.xml", dbg = dir_ + "/dbg.png";
  const ToolRun r = run(gridArgs() + " -o " + shellQuote(em) + " --plumb-bob-out " + shellQuote(pb) + " --visp-xml " +
                        shellQuote(xml) + " --debug-image " + shellQuote(dbg) + " " + shellQuote(a) + " " + shellQuote(b));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("E (leave-one-out) RMS"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("plumb_bob RMS"), std::string::npos) << r.out;
  const ErrorMap map = loadErrorMap(em);
  EXPECT_EQ(map.width, 352);
  EXPECT_EQ(map.height, 288);
  EXPECT_NEAR(map.fx, lens_.fx, 0.002 * lens_.fx);
  EXPECT_EQ(map.grid.rows, 8);
  EXPECT_EQ(map.grid.cols, 12);
  EXPECT_GT(map.grid.nodes_used, 150);
  const CameraModel cam = loadCameraYaml(pb);
  EXPECT_NEAR(cam.k1, lens_.k1, 0.02);
  EXPECT_DOUBLE_EQ(cam.pfx, map.fx);
  EXPECT_DOUBLE_EQ(cam.pcx, map.cx);
  const std::string x = slurp(xml);
  EXPECT_NE(x.find("perspectiveProjWithDistortion"), std::string::npos);
  EXPECT_NE(x.find("<kud>"), std::string::npos);
  EXPECT_EQ(r.out.find("Found camera"), std::string::npos) << "ViSP's chatter on standard output";
  // a second run over the same outputs rewrites them (ViSP's writer would refuse a camera twice)
  const ToolRun again = run(gridArgs() + " -o " + shellQuote(em) + " --visp-xml " + shellQuote(xml) + " " + shellQuote(a));
  EXPECT_EQ(again.status, 0) << again.err;
  const cv::Mat picture = cv::imread(dbg, cv::IMREAD_COLOR);
  EXPECT_EQ(picture.cols, 352);
  EXPECT_EQ(picture.rows, 288);
}

// --line-backend visp_me: the same calibration with ViSP's moving edges following the lines; an
// unknown back end is a usage error naming it.
TEST_F(CalibrateGridTool, LineBackendVispMe)
{
  const std::string a = gridImage("a.png", 1);
  const std::string em = dir_ + "/em_me.yaml";
  const ToolRun r = run(gridArgs() + " --line-backend visp_me -o " + shellQuote(em) + " " + shellQuote(a));
  ASSERT_EQ(r.status, 0) << r.err;
  const ErrorMap map = loadErrorMap(em);
  EXPECT_NEAR(map.fx, lens_.fx, 0.002 * lens_.fx);
  EXPECT_GT(map.grid.nodes_used, 80);
  const ToolRun bad = run(gridArgs() + " --line-backend nurbs -o " + shellQuote(em) + " " + shellQuote(a));
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--line-backend nurbs: line_backend \"nurbs\""), std::string::npos) << bad.err;
}

TEST_F(CalibrateGridTool, HelpAndUsage)
{
  const ToolRun h = run("--help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("usage: calibrate_grid"), std::string::npos);
  EXPECT_NE(h.out.find("--line-backend NAME"), std::string::npos);
  const ToolRun none = run("");
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("--rows and --cols are required"), std::string::npos) << none.err;
  const ToolRun no_out = run(gridArgs() + " x.png");
  EXPECT_EQ(no_out.status, 2);
  EXPECT_NE(no_out.err.find("-o ERROR_MAP.yaml is required"), std::string::npos) << no_out.err;
  const ToolRun bad = run("--rows 8 --cols 12 --spacing -1 --distance 0.45 -o e.yaml x.png");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--spacing -1: must be a positive length"), std::string::npos) << bad.err;
}

TEST_F(CalibrateGridTool, BadInputIsNamed)
{
  const std::string em = shellQuote(dir_ + "/em.yaml");
  const std::string missing = dir_ + "/missing.png";
  const ToolRun m = run(gridArgs() + " -o " + em + " " + shellQuote(missing));
  EXPECT_EQ(m.status, 1);
  EXPECT_NE(m.err.find(missing + ": cannot read the image"), std::string::npos) << m.err;

  const std::string blank = writeImage("blank.png", cv::Mat(288, 352, CV_8UC1, cv::Scalar(190)));
  const ToolRun g = run(gridArgs() + " -o " + em + " " + shellQuote(blank));
  EXPECT_EQ(g.status, 1);
  EXPECT_NE(g.err.find(blank + ": grid not found"), std::string::npos) << g.err;

  const std::string a = gridImage("a.png", 1);
  const ToolRun wrong = run(gridArgs(8, 10) + " -o " + em + " " + shellQuote(a));
  EXPECT_EQ(wrong.status, 1);
  EXPECT_NE(wrong.err.find("expected 8 x 10"), std::string::npos) << wrong.err;

  GridSpec small = grid_;
  small.rows = 3;
  small.cols = 3;
  GridImageOptions o;
  o.hidden_nodes = 0;
  const std::string few = writeImage("few.png", renderGridImage(small, lens_, o));
  const ToolRun f = run(gridArgs(3, 3) + " -o " + em + " " + shellQuote(few));
  EXPECT_EQ(f.status, 1);
  EXPECT_NE(f.err.find(few + ": too few nodes: 9 found, at least 12 needed"), std::string::npos) << f.err;

  CameraModel low = lens_.scaled(0.5);
  low.width = 176;
  low.height = 144;
  const std::string s = writeImage("small.png", renderGridImage(grid_, low, GridImageOptions{}));
  const ToolRun sizes = run(gridArgs() + " -o " + em + " " + shellQuote(a) + " " + shellQuote(s));
  EXPECT_EQ(sizes.status, 1);
  EXPECT_NE(sizes.err.find(s + ": size 176x144 differs from the first image's 352x288"), std::string::npos)
      << sizes.err;

  const ToolRun unwritable = run(gridArgs() + " -o /nonexistent_dir/em.yaml " + shellQuote(a));
  EXPECT_EQ(unwritable.status, 1);
  EXPECT_NE(unwritable.err.find("/nonexistent_dir/em.yaml"), std::string::npos) << unwritable.err;
}
