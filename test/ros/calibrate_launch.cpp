// Runs the real calibrate.launch (in a child roslaunch on this test's master) with capture:=false
// on grid images this test renders through a known plumb_bob lens (renderGridImage), as the
// image-sequence nodelet publishes them: waits until the grid's nodes are seen
// (calibration/nodes) and views are kept (calibration/status), then calls calibrate/save:
//  - to a path whose parent is a regular file: success=false, the message names the path;
//  - after `rosparam set` of a good {size} path: success=true, the error map loads
//    (loadErrorMap) with the images' size and the ideal focal length within `focal_tolerance`
//    of the lens's, the plumb_bob YAML loads with the same size, the ViSP XML is there, and a
//    second save replaces them;
// and on blank images: success=false, the message says no view of the grid was kept.
// Parameters: timeout (wall s per wait), focal_tolerance (relative).
#include "ceiling_lamp_nav/calibration/grid_synth.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/error_map.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <visualization_msgs/MarkerArray.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace cln = ceiling_lamp_nav;

namespace
{

constexpr int kRows = 6, kCols = 8;
constexpr double kSpacing = 0.05, kDistance = 0.5;

cln::CameraModel trueLens()
{
  cln::CameraModel lens;
  lens.width = 320;
  lens.height = 240;
  lens.fx = lens.pfx = 250.0;
  lens.fy = lens.pfy = 250.0;
  lens.cx = lens.pcx = 163.2;
  lens.cy = lens.pcy = 118.4;
  lens.k1 = -0.22;
  lens.k2 = 0.05;
  lens.p1 = 0.001;
  lens.p2 = -0.0008;
  return lens;
}

cln::GridSpec gridSpec()
{
  cln::GridSpec spec;
  spec.rows = kRows;
  spec.cols = kCols;
  spec.spacing = kSpacing;
  spec.distance = kDistance;
  return spec;
}

//! A child roslaunch of calibrate.launch in its own process group, interrupted on destruction.
class Launch
{
public:
  Launch(const std::vector<std::string>& args, const std::string& log) : log_(log)
  {
    pid_ = fork();
    if (pid_ == 0)
    {
      setpgid(0, 0);
      if (!std::freopen(log.c_str(), "w", stdout))
        _exit(126);
      dup2(fileno(stdout), fileno(stderr));
      std::vector<std::string> all{ "roslaunch", "ceiling_lamp_nav", "calibrate.launch" };
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (std::string& a : all)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      execvp("roslaunch", argv.data());
      _exit(127);
    }
  }
  ~Launch()
  {
    if (pid_ <= 0)
      return;
    kill(-pid_, SIGINT);
    for (int i = 0; i < 150; ++i)
    {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_)
        return;
      usleep(100000);
    }
    kill(-pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  bool started() const { return pid_ > 0; }
  std::string output() const
  {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    const std::string text = s.str();
    return text.substr(text.size() > 4000 ? text.size() - 4000 : 0);
  }

private:
  std::string log_;
  pid_t pid_ = -1;
};

//! Spins until `done` or `timeout` wall seconds pass.
bool spinUntil(const std::function<bool()>& done, double timeout)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    ros::spinOnce();
    if (done())
      return true;
    ros::WallDuration(0.02).sleep();
  }
  return done();
}

std::vector<std::string> launchArgs(const std::string& images)
{
  return { "capture:=false", "images:=" + images, "rows:=" + std::to_string(kRows), "cols:=" + std::to_string(kCols),
           "spacing:=" + std::to_string(kSpacing), "distance:=" + std::to_string(kDistance), "rate:=10",
           "detect_rate:=5", "max_images:=4", "output:=screen" };
}

bool callSave(std_srvs::Trigger& call, double timeout)
{
  if (!ros::service::waitForService("calibrate/save", ros::Duration(timeout)))
    return false;
  return ros::service::call("calibrate/save", call);
}

//! Two views of the grid through `lens`, the board a little rotated and off-centre, differently
//! each time, as PNG files in `dir`.
bool writeGridImages(const std::filesystem::path& dir, const cln::CameraModel& lens)
{
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 2; ++i)
  {
    cln::GridImageOptions o;
    o.board_yaw = i == 0 ? 0.015 : -0.01;
    o.board_x = i == 0 ? 0.012 : -0.008;
    o.board_y = i == 0 ? -0.006 : 0.01;
    o.seed = static_cast<uint32_t>(i + 1);
    const cv::Mat image = cln::renderGridImage(gridSpec(), lens, o);
    if (image.cols != lens.width || image.rows != lens.height ||
        !cv::imwrite((dir / ("grid_" + std::to_string(i) + ".png")).string(), image))
      return false;
  }
  return true;
}

//! What the nodelet shows: the most measured nodes in one marker set, the views kept, the last
//! status line.
struct CalibrationWatch
{
  int nodes_seen = 0;
  int views_kept = 0;
  std::string status;
  ros::Subscriber markers, status_sub;
  CalibrationWatch(const CalibrationWatch&) = delete;  // the callbacks hold `this`
  CalibrationWatch& operator=(const CalibrationWatch&) = delete;
  CalibrationWatch()
  {
    ros::NodeHandle nh;
    markers = nh.subscribe<visualization_msgs::MarkerArray>(
        "calibration/nodes", 5, [this](const visualization_msgs::MarkerArrayConstPtr& m) {
          for (const auto& marker : m->markers)
            if (marker.ns == "measured")
              nodes_seen = std::max(nodes_seen, static_cast<int>(marker.points.size()));
        });
    status_sub = nh.subscribe<std_msgs::String>("calibration/status", 5, [this](const std_msgs::StringConstPtr& s) {
      status = s->data;
      std::smatch m;
      if (std::regex_search(status, m, std::regex(R"((\d+)/\d+ views kept)")))
        views_kept = std::stoi(m[1]);
    });
  }
};

class CalibrateLaunch : public testing::Test
{
protected:
  void SetUp() override
  {
    char tmpl[] = "/tmp/cln_calibrate_launch_XXXXXX";
    const char* d = mkdtemp(tmpl);
    ASSERT_NE(d, nullptr);
    dir_ = d;
    timeout_ = ros::NodeHandle("~").param("timeout", 25.0);
  }
  void TearDown() override
  {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string dir_;
  double timeout_ = 25.0;
};

TEST_F(CalibrateLaunch, SavesErrorMapOfTheTrueFocalAndRefusesABadPath)
{
  const cln::CameraModel lens = trueLens();
  const std::filesystem::path grid_dir = std::filesystem::path(dir_) / "grid";
  ASSERT_TRUE(writeGridImages(grid_dir, lens));
  // Parent of the bad path is a regular file: unwritable even for root.
  const std::string blocker = dir_ + "/not_a_directory";
  std::ofstream(blocker) << "x";
  const std::string bad_path = blocker + "/error_map_{size}.yaml";
  std::vector<std::string> args = launchArgs((grid_dir / "*.png").string());
  args.push_back("error_map_path:=" + bad_path);
  args.push_back("plumb_bob_path:=" + dir_ + "/camera_{size}.yaml");
  args.push_back("visp_camera_path:=" + dir_ + "/camera_visp_{size}.xml");
  args.push_back("encoding:=yuv422_yuy2");  // luminance from a 4:2:2 camera, as webcams deliver

  ros::NodeHandle nh;
  CalibrationWatch watch;
  Launch launch(args, dir_ + "/roslaunch.log");
  ASSERT_TRUE(launch.started());
  const bool seen =
      spinUntil([&] { return watch.nodes_seen >= kRows * kCols * 3 / 4 && watch.views_kept >= 2; }, 2 * timeout_);
  ASSERT_TRUE(seen) << "nodes seen " << watch.nodes_seen << ", views kept " << watch.views_kept
                    << ", last status '" << watch.status << "'\n" << launch.output();
  std::printf("[calibrate_launch] status: %s\n", watch.status.c_str());

  std_srvs::Trigger bad;
  ASSERT_TRUE(callSave(bad, timeout_)) << launch.output();
  EXPECT_FALSE(bad.response.success) << bad.response.message;
  EXPECT_NE(bad.response.message.find(blocker), std::string::npos)
      << "the message names the path: " << bad.response.message;

  const std::string good_pattern = dir_ + "/out/error_map_{size}.yaml";
  std::filesystem::create_directories(dir_ + "/out");
  nh.setParam("calibration/error_map_path", good_pattern);
  std_srvs::Trigger good;
  ASSERT_TRUE(callSave(good, timeout_)) << launch.output();
  ASSERT_TRUE(good.response.success) << good.response.message << "\n" << launch.output();
  std::printf("[calibrate_launch] save: %s\n", good.response.message.c_str());
  const std::string size = std::to_string(lens.width) + "x" + std::to_string(lens.height);
  const std::string map_path = dir_ + "/out/error_map_" + size + ".yaml";
  EXPECT_NE(good.response.message.find(map_path), std::string::npos) << good.response.message;
  // The two images, each kept once however often the sequence loops.
  EXPECT_NE(good.response.message.find("from 2 views"), std::string::npos) << good.response.message;

  const cln::ErrorMap map = cln::loadErrorMap(map_path);
  EXPECT_EQ(map.width, lens.width);
  EXPECT_EQ(map.height, lens.height);
  const double tolerance = ros::NodeHandle("~").param("focal_tolerance", 0.01);
  EXPECT_NEAR(map.fx, lens.fx, tolerance * lens.fx);
  EXPECT_NEAR(map.fy, lens.fy, tolerance * lens.fy);
  std::printf("[calibrate_launch] ideal fx %.3f fy %.3f cx %.3f cy %.3f (lens fx %.1f fy %.1f cx %.1f cy %.1f)\n",
              map.fx, map.fy, map.cx, map.cy, lens.fx, lens.fy, lens.cx, lens.cy);
  const cln::CameraModel plumb_bob = cln::loadCameraYaml(dir_ + "/camera_" + size + ".yaml");
  EXPECT_EQ(plumb_bob.width, lens.width);
  EXPECT_EQ(plumb_bob.height, lens.height);
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/camera_visp_" + size + ".xml"));

  // A second save replaces the files (the same views: the same calibration).
  std_srvs::Trigger again;
  ASSERT_TRUE(callSave(again, timeout_));
  EXPECT_TRUE(again.response.success) << again.response.message;
}

TEST_F(CalibrateLaunch, BlankImagesGiveNoViewAndSaveFails)
{
  const std::filesystem::path blank_dir = std::filesystem::path(dir_) / "blank";
  std::filesystem::create_directories(blank_dir);
  ASSERT_TRUE(cv::imwrite((blank_dir / "blank.png").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(180))));
  CalibrationWatch watch;
  std::vector<std::string> args = launchArgs(blank_dir.string());
  args.push_back("error_map_path:=" + dir_ + "/e_{size}.yaml");
  args.push_back("plumb_bob_path:=" + dir_ + "/p_{size}.yaml");
  args.push_back("visp_camera_path:=" + dir_ + "/v_{size}.xml");
  Launch launch(args, dir_ + "/roslaunch.log");
  ASSERT_TRUE(launch.started());
  ASSERT_TRUE(spinUntil([&] { return !watch.status.empty(); }, 2 * timeout_)) << launch.output();
  std_srvs::Trigger call;
  ASSERT_TRUE(callSave(call, timeout_)) << launch.output();
  EXPECT_FALSE(call.response.success);
  EXPECT_NE(call.response.message.find("no view of the grid"), std::string::npos) << call.response.message;
  std::printf("[calibrate_launch] blank: %s\n", call.response.message.c_str());
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/e_320x240.yaml"));
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "calibrate_launch_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
