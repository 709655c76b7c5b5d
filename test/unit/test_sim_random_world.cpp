// Randomized worlds (sim/random_world.h): reproducible from the seed, every drawn world loads
// through the scenario and map loaders within the documented ranges, the classes, the lamp-free
// stretch; and the simulator features they use: two tubes, diffuser edges, per-lamp styles and
// dropped frames.
#include "ceiling_lamp_nav/sim/camera_sim.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/sim/random_world.h"
#include "ceiling_lamp_nav/sim/scenario.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

std::string tempDir(const std::string& name)
{
  const std::string d = (std::filesystem::temp_directory_path() / ("cln_random_world_" + name)).string();
  std::filesystem::remove_all(d);
  return d;
}

//! Grey level at the image centre of a lamp straight above a pinhole camera looking up.
std::vector<uint8_t> renderLamp(const CeilingLamp& lamp, CameraModel& cam)
{
  cam = referenceWideLens();
  cam.k1 = cam.k2 = 0.0;
  CeilingRenderer r(cam);
  CeilingScene scene;
  scene.lamps.push_back(lamp);
  scene.tile_size = 0.0;
  RenderOptions o;
  o.exposure = 0.8;
  o.vignetting = 0.0;
  o.noise_sigma = 0.0;
  o.halo_strength = 0.0;
  std::mt19937 rng(1);
  std::vector<uint8_t> img(static_cast<size_t>(cam.width * cam.height));
  r.render(scene, upwardCameraPose(0.0, 0.0, 0.0, 0.4), o, rng, img.data(), static_cast<size_t>(cam.width));
  return img;
}

}  // namespace

TEST(RandomWorld, SameSeedSameWorldOtherSeedOtherWorld)
{
  const RandomWorld a = generateRandomWorld(7), b = generateRandomWorld(7), c = generateRandomWorld(8);
  EXPECT_EQ(a.map_yaml, b.map_yaml);
  EXPECT_EQ(a.scenario_yaml, b.scenario_yaml);
  EXPECT_NE(a.scenario_yaml, c.scenario_yaml);
}

TEST(RandomWorld, EveryWorldLoadsWithinItsRanges)
{
  const std::string dir = tempDir("ranges");
  int classes[2] = { 0, 0 };
  for (uint32_t seed = 1; seed <= 40; ++seed)
  {
    const RandomWorld w = generateRandomWorld(seed);
    double stretch = -1.0;
    Scenario sc;
    ASSERT_NO_THROW(sc = writeRandomWorld(w, dir + "/" + std::to_string(seed), {}, &stretch)) << "seed " << seed;
    const bool fast = w.world_class == WorldClass::Res176;
    ++classes[fast ? 1 : 0];
    ASSERT_EQ(sc.camera.modes.size(), 1u);
    const CameraMode& m = sc.camera.modes[0];
    if (fast)
      EXPECT_EQ(m.width, 176);
    else
      EXPECT_TRUE(m.width >= 320 && m.width <= 640) << m.width;
    EXPECT_NEAR(w.speed, fast ? 1.2 : 0.5, fast ? 1e-9 : 0.1);
    EXPECT_GE(sc.map.ceiling_height, 2.4);
    EXPECT_LE(sc.map.ceiling_height, 3.5);
    EXPECT_LE(sc.camera.model.k1, -0.1);
    EXPECT_GE(sc.camera.model.k1, -0.4);
    EXPECT_LE(std::abs(sc.base.radius_error_left), 0.02);
    EXPECT_LE(std::abs(sc.base.radius_error_right), 0.02);
    EXPECT_LE(std::abs(sc.base.wheel_base_error), 0.02);
    EXPECT_GE(sc.base.slip_sigma, 0.0005);
    EXPECT_LE(sc.base.slip_sigma, 0.003);
    EXPECT_LE(sc.camera.delay_max, 0.2 + 1e-9);
    EXPECT_LT(sc.camera.drop_probability, 0.05 + 1e-9);
    size_t dark = 0;
    for (const LampSchedule& s : sc.camera.schedules)
      dark += s.out_of_order ? 1 : 0;
    EXPECT_LE(dark, sc.map.lamps.size() / 10);
    EXPECT_GE(stretch, 0.0);
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + std::to_string(seed) + "/world.txt"));
  }
  EXPECT_GT(classes[0], 5);
  EXPECT_GT(classes[1], 5);
  std::filesystem::remove_all(dir);
}

TEST(RandomWorld, ForcedClass)
{
  EXPECT_EQ(generateRandomWorld(3, WorldClass::Res176).world_class, WorldClass::Res176);
  EXPECT_EQ(generateRandomWorld(3, WorldClass::Res352).world_class, WorldClass::Res352);
  EXPECT_NE(generateRandomWorld(3, WorldClass::Res176).scenario_yaml.find("width: 176"), std::string::npos);
}

TEST(RandomWorld, LampFreeStretchOfDarkCorridorIsThePath)
{
  // every lamp of a world dark: the whole driven distance is lamp-free
  const std::string dir = tempDir("dark");
  const RandomWorld w = generateRandomWorld(11);
  Scenario sc = writeRandomWorld(w, dir);
  const double lit = longestLampFreeStretch(sc);
  for (LampSchedule& s : sc.camera.schedules)
    s.out_of_order = true;
  double path = 0.0, x = sc.start.x, y = sc.start.y;
  for (const PathSegment& s : sc.path)
    if (s.kind == PathSegment::Kind::Waypoint)
    {
      path += std::hypot(s.x - x, s.y - y);
      x = s.x;
      y = s.y;
    }
  EXPECT_NEAR(longestLampFreeStretch(sc, 0.01), path, 0.05);
  EXPECT_LT(lit, path);
  std::filesystem::remove_all(dir);
}

TEST(RandomWorldRenderer, TwoTubesHaveADimmerGapAndDiffusersSoftEdges)
{
  CeilingLamp one;
  one.z = 2.9;
  one.yaw = 0.0;  // long axis along world x = image up
  one.louvre_bars = 0;
  one.halo = false;
  CameraModel cam;
  const std::vector<uint8_t> a = renderLamp(one, cam);
  CeilingLamp two = one;
  two.tubes = 2;
  two.tube_gap = 0.4;
  const std::vector<uint8_t> b = renderLamp(two, cam);
  const int cu = static_cast<int>(std::lround(cam.cx)), cv = static_cast<int>(std::lround(cam.cy));
  const auto at = [&](const std::vector<uint8_t>& img, int u, int v) { return img[static_cast<size_t>(v * cam.width + u)]; };
  EXPECT_LT(at(b, cu, cv), at(a, cu, cv) - 60);  // the gap in the middle
  // a tube 0.3 * (0.6 / 2) * 0.3 m off the axis (image u = robot left): lit in both
  const int off = static_cast<int>(std::lround(0.3 * 0.5 * (1.0 + 0.4) / 2.0 / 2.5 * cam.fx));
  EXPECT_NEAR(at(b, cu + off, cv), at(a, cu + off, cv), 2);
  CeilingLamp soft = one;
  soft.soft_edge = 0.05;
  const std::vector<uint8_t> c = renderLamp(soft, cam);
  EXPECT_EQ(at(c, cu, cv), at(a, cu, cv));  // the middle as bright
  const int edge = static_cast<int>(std::lround(0.5 * (0.3 - 0.02) / 2.5 * cam.fx));  // 1 cm inside the edge
  EXPECT_LT(at(c, cu + edge, cv), at(a, cu + edge, cv) - 30);
}

TEST(RandomWorldScenario, LampStylesAndDroppedFrames)
{
  const std::string root = CLN_SOURCE_DIR;
  const std::string text = "map: maps/l_corridor.yaml\nstart: {node: start}\nduration: 4\n"
                           "camera: {drop_probability: 0.5}\n"
                           "ceiling: {tubes: 2, soft_edge: 0.01}\n"
                           "lamp_styles: [{lamp: L02, radiance: 0.7, tubes: 1, louvre_bars: 0}]\n";
  const Scenario sc = loadScenarioFromString(text, "styles.yaml", root, { root });
  EXPECT_DOUBLE_EQ(sc.camera.drop_probability, 0.5);
  EXPECT_EQ(sc.camera.scene.lamps[0].tubes, 2);
  EXPECT_DOUBLE_EQ(sc.camera.scene.lamps[0].soft_edge, 0.01);
  EXPECT_EQ(sc.camera.scene.lamps[1].tubes, 1);
  EXPECT_EQ(sc.camera.scene.lamps[1].louvre_bars, 0);
  EXPECT_DOUBLE_EQ(sc.camera.scene.lamps[1].radiance, 0.7);
  EXPECT_THROW(loadScenarioFromString("map: maps/l_corridor.yaml\nstart: {node: start}\nduration: 4\n"
                                      "lamp_styles: [{lamp: NOPE}]\n",
                                      "bad.yaml", root, { root }),
               ScenarioError);
  CameraSim cam(sc.camera, 3);
  std::vector<uint8_t> img(cam.step() * static_cast<size_t>(cam.mode().height));
  int dropped = 0;
  double last_publish = -1.0;
  for (int i = 0; i < 200; ++i)
  {
    const FrameInfo f = cam.capture({ 2.4, 0.0, 0.0 }, 0.0, 0.0, img.data(), cam.step());
    dropped += f.dropped ? 1 : 0;
    if (!f.dropped)
    {
      EXPECT_GT(f.publish_time, last_publish);
      last_publish = f.publish_time;
    }
  }
  EXPECT_GT(dropped, 70);
  EXPECT_LT(dropped, 130);
}
