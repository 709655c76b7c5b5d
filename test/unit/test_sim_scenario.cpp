// Scenario loader: a full scenario is read with its units and references resolved; every error
// names the file and the key path, and all errors come in one pass. Files are written by the test.

#include "ceiling_lamp_nav/sim/scenario.h"
#include "ceiling_lamp_nav/sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

using namespace ceiling_lamp_nav;

namespace
{
const char* kMap = R"(
ceiling_height: 2.9
lamp_size: {length: 1.2, width: 0.3}
lamps:
  - {id: A, x: 2.4, y: 0.0, yaw: 1.5707963}
  - {id: B, x: 4.8, y: 0.0, yaw: 1.5707963}
  - {id: C, x: 7.2, y: 0.0, yaw: 1.5707963}
nodes:
  - {id: home, type: end_corridor, x: 0.0, y: 0.0, yaw: 0.0}
  - {id: end, type: door, x: 9.6, y: 0.0}
edges:
  - {from: home, to: end, lamps: [A, B, C]}
)";

class SimScenario : public ::testing::Test
{
protected:
  void SetUp() override
  {
    char tmpl[] = "/tmp/test_sim_scenario_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    ASSERT_EQ(system(("mkdir -p " + dir_ + "/maps " + dir_ + "/test/regression").c_str()), 0);
    write(dir_ + "/maps/line.yaml", kMap);
  }
  void TearDown() override { (void)!system(("rm -rf " + dir_).c_str()); }
  static void write(const std::string& p, const std::string& text) { std::ofstream(p) << text; }
  std::string scenario(const std::string& text)
  {
    const std::string p = dir_ + "/test/regression/s.yaml";
    write(p, text);
    return p;
  }
  //! The error text of loading `text` ("" when it loads).
  std::string errorOf(const std::string& text)
  {
    try
    {
      loadScenario(scenario(text));
    }
    catch (const ScenarioError& e)
    {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

const char* kGood = R"(
name: demo
map: maps/line.yaml
seed: 9
start: {node: home}
speed: 0.7
odometry_errors: {yaw_drift_deg_per_m: 1.0, slip_sigma: 0.001, ticks_per_rev: 1024}
lamps_out_of_order: [B]
flicker: [{lamp: C, period: 0.5, duty: 0.25}]
extras: [{label: skylight, x: 3.6, y: 0.0, length: 1.0, width: 1.0, radiance: 1.5}]
camera:
  modes: {low: {width: 176, height: 144, fps: 6}, high: {width: 352, height: 288, fps: 10}}
  mode: low
  encoding: yuv422_yuy2
  delay: {min: 0.3, max: 0.5}
  exposure: {auto: true, time: 0.02}
  mount: {x: 0.1, y: 0.0, z: 0.4, yaw_deg: 0}
  switch: [{time: 3.0, mode: high}]
path:
  - {lamp: A}
  - {turn_deg: 90, rate_deg: 30}
  - {pause: 1.5, mode: high}
  - {node: end, speed: 0.3}
)";
}  // namespace

TEST_F(SimScenario, LoadsEverySection)
{
  const Scenario s = loadScenario(scenario(kGood));
  EXPECT_EQ(s.name, "demo");
  EXPECT_EQ(s.seed, 9u);
  EXPECT_EQ(s.map.lamps.size(), 3u);
  EXPECT_NE(s.map_file.find("maps/line.yaml"), std::string::npos);
  EXPECT_EQ(s.start_node, "home");
  ASSERT_EQ(s.path.size(), 4u);
  EXPECT_EQ(s.path[0].kind, PathSegment::Kind::Waypoint);
  EXPECT_DOUBLE_EQ(s.path[0].x, 2.4);
  EXPECT_DOUBLE_EQ(s.path[0].speed, 0.7);  // the default speed
  EXPECT_EQ(s.path[1].kind, PathSegment::Kind::Turn);
  EXPECT_TRUE(s.path[1].relative);
  EXPECT_NEAR(s.path[1].yaw, M_PI / 2, 1e-12);
  EXPECT_NEAR(s.path[1].rate, M_PI / 6, 1e-12);
  EXPECT_EQ(s.path[2].kind, PathSegment::Kind::Pause);
  EXPECT_DOUBLE_EQ(s.path[3].x, 9.6);
  EXPECT_DOUBLE_EQ(s.path[3].speed, 0.3);
  ASSERT_EQ(s.switches.size(), 2u);
  const ModeSwitch& by_segment = s.switches[0].at_segment >= 0 ? s.switches[0] : s.switches[1];
  const ModeSwitch& by_time = s.switches[0].at_segment >= 0 ? s.switches[1] : s.switches[0];
  EXPECT_DOUBLE_EQ(by_time.at_time, 3.0);
  EXPECT_EQ(by_time.mode, "high");
  EXPECT_EQ(by_segment.at_segment, 2);
  EXPECT_LT(by_segment.at_time, 0.0);
  EXPECT_EQ(s.camera.modes.size(), 2u);
  EXPECT_EQ(s.camera.initial_mode, "low");
  EXPECT_EQ(s.camera.encoding, PixelFormat::Yuyv);
  EXPECT_DOUBLE_EQ(s.camera.delay_min, 0.3);
  EXPECT_DOUBLE_EQ(s.camera.delay_max, 0.5);
  EXPECT_TRUE(s.camera.exposure.automatic);
  EXPECT_TRUE(s.camera.schedules[1].out_of_order);
  EXPECT_DOUBLE_EQ(s.camera.schedules[2].period, 0.5);
  ASSERT_EQ(s.camera.scene.extras.size(), 1u);
  EXPECT_DOUBLE_EQ(s.camera.scene.extras[0].radiance, 1.5);
  EXPECT_EQ(s.base.ticks_per_rev, 1024);
  // 1 deg per metre: eL - eR = drift * wheel_base
  EXPECT_NEAR(s.base.radius_error_left - s.base.radius_error_right, M_PI / 180 * 0.4, 1e-12);
  // Mount convention: optical z up, optical y = base -x (image top = forward)
  const Eigen::Matrix3d R = s.camera.base_T_camera.linear();
  EXPECT_NEAR((R * Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-12);
  EXPECT_NEAR((R * Eigen::Vector3d::UnitY()).x(), -1.0, 1e-12);
  EXPECT_NEAR((R * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-12);
  EXPECT_NEAR(s.camera.base_T_camera.translation().z(), 0.4, 1e-12);
}

TEST_F(SimScenario, SeedOverride)
{
  EXPECT_EQ(loadScenario(scenario(kGood), {}, 42).seed, 42u);
}

TEST_F(SimScenario, ErrorsNameFileKeyAndLineAllInOnePass)
{
  const std::string e = errorOf(R"(
map: maps/line.yaml
start: {node: home}
camera:
  modes: {low: {width: 176, height: 144, fps: fast}}
  encoding: nv12
path:
  - {node: nowhere}
  - {x: 1.0}
  - {turn_deg: 10, pause: 1}
flicker: [{lamp: Z, period: 1}]
colour: red
)");
  const std::string f = dir_ + "/test/regression/s.yaml";
  EXPECT_NE(e.find(f + ": camera.modes.low: fps: expected a number, got \"fast\" (line 5)"), std::string::npos) << e;
  EXPECT_NE(e.find(f + ": camera: encoding: 'nv12'"), std::string::npos) << e;
  EXPECT_NE(e.find(f + ": path[0]: node: 'nowhere' is not a node"), std::string::npos) << e;
  EXPECT_NE(e.find(f + ": path[1]: a waypoint needs both x and y"), std::string::npos) << e;
  EXPECT_NE(e.find(f + ": path[2]: needs exactly one of"), std::string::npos) << e;
  EXPECT_NE(e.find(f + ": flicker[0]: lamp: 'Z' is not a lamp"), std::string::npos) << e;
  EXPECT_NE(e.find(f + ": colour: unknown key"), std::string::npos) << e;
}

TEST_F(SimScenario, MissingAndBrokenFiles)
{
  EXPECT_NE(errorOf("start: {node: home}\npath: [{x: 1, y: 0}]\n").find(": map: missing"), std::string::npos);
  EXPECT_NE(errorOf("map: maps/none.yaml\nstart: {x: 0, y: 0, yaw: 0}\nduration: 1\n")
                .find("map: file 'maps/none.yaml' not found"),
            std::string::npos);
  EXPECT_NE(errorOf("map: [unclosed\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(errorOf("").find("file is empty"), std::string::npos);
  EXPECT_NE(errorOf(std::string("map: x\n\0\0", 9)).find("s.yaml: not valid YAML text: the file is binary (NUL byte at offset 7)"),
            std::string::npos);
  try
  {
    loadScenario(dir_ + "/does_not_exist.yaml");
    FAIL() << "no error";
  }
  catch (const ScenarioError& e)
  {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml: cannot open"), std::string::npos);
  }
  // A start node without a yaw needs one given
  EXPECT_NE(errorOf("map: maps/line.yaml\nstart: {node: end}\nduration: 1\n").find("start: node: node 'end' has no yaw"),
            std::string::npos);
  // A switch to an unknown mode
  EXPECT_NE(errorOf("map: maps/line.yaml\nstart: {node: home}\nduration: 1\ncamera: {switch: [{time: 1, mode: ultra}]}\n")
                .find("camera: switch: 'ultra' is not one of camera.modes"),
            std::string::npos);
}

TEST_F(SimScenario, SimulatorRunsTheScenarioUntilThePathIsDone)
{
  Scenario s = loadScenario(scenario(R"(
map: maps/line.yaml
start: {node: home}
tail: 0.5
camera: {modes: {low: {width: 88, height: 72, fps: 5}}, supersample: 1}
path:
  - {x: 1.0, y: 0.0, speed: 0.5}
  - {turn_deg: 45}
)"));
  Simulator sim(s);
  int samples = 0, frames = 0;
  std::vector<uint8_t> buf(88 * 72);
  double last_sample = -1.0;
  while (true)
  {
    const Simulator::NextEvents next = sim.nextEvents();
    EXPECT_EQ(next.t, std::min(sim.nextEncoderTime(), sim.camera().nextCaptureTime()));
    EXPECT_TRUE(next.encoder || next.frame);
    if (next.t > sim.endTime() + 1e-9)
      break;
    sim.advanceTo(next.t);
    if (next.encoder)
    {
      const EncoderSample e = sim.sampleEncoders();
      if (last_sample > 0)
      {
        EXPECT_NEAR(e.t - last_sample, 1.0 / s.encoder_rate, 1e-9);
      }
      last_sample = e.t;
      ++samples;
    }
    if (next.frame)
    {
      const FrameInfo f = sim.captureFrame(buf.data(), 88);
      EXPECT_NEAR(f.capture_time, s.start_time + frames / 5.0, 1e-9);
      ++frames;
    }
    ASSERT_LT(sim.time(), s.start_time + 60.0) << "never finished";
  }
  EXPECT_TRUE(sim.pathDone());
  EXPECT_NEAR(sim.base().pose().x, 1.0, 0.03);
  EXPECT_NEAR(sim.base().pose().yaw, M_PI / 4, 0.01);
  EXPECT_GT(samples, 50 * 2);
  EXPECT_GT(frames, 5 * 2);
}

#include <glob.h>

TEST(SimScenarioFiles, EveryShippedScenarioLoads)
{
  glob_t g;
  const std::string pattern = std::string(CLN_SOURCE_DIR) + "/test/regression/*.yaml";
  ASSERT_EQ(glob(pattern.c_str(), 0, nullptr, &g), 0) << "no scenario under " << pattern;
  size_t n = 0;
  for (size_t i = 0; i < g.gl_pathc; ++i)
  {
    const std::string p = g.gl_pathv[i];
    try
    {
      const Scenario s = loadScenario(p, { CLN_SOURCE_DIR });
      EXPECT_FALSE(s.map.lamps.empty()) << p;
      EXPECT_FALSE(s.path.empty()) << p;
      ++n;
    }
    catch (const ScenarioError& e)
    {
      ADD_FAILURE() << e.what();
    }
  }
  globfree(&g);
  EXPECT_GE(n, 9u);
}
