#pragma once
//! @file random_world.h
//! @brief Randomized worlds for the simulator, ROS-free: from a seed, a corridor layout with its
//! map (the map file format of the README / interface) and a scenario (the schema at the top of
//! test/regression/faculty_corridor.yaml) with a random lens, resolution, ceiling, camera mount,
//! lamp styles, sensor, odometry errors, image latency and dropped frames. The world is produced
//! as YAML text and loaded through the ordinary loaders, so the validators check it and the files
//! can be written out, replayed (sim nodelet, record_scenario, localize_scenario) and reproduced.
//! doc/simulator.md ("Randomized worlds") lists the ranges. Units: m, rad, s.

#include "ceiling_lamp_nav/sim/scenario.h"

#include <cstdint>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Speed / resolution classes of the robustness bounds.
enum class WorldClass
{
  Any = 0,         //!< drawn from the seed (either of the two)
  Res352 = 352,    //!< 320x240 .. 640x480, about 0.5 m/s, about 10 fps
  Res176 = 176,    //!< 176x144 at 1.2 m/s
};

//! @brief A generated world: the two files' text and the figures drawn.
struct RandomWorld
{
  uint32_t seed = 0;
  WorldClass world_class = WorldClass::Res352;
  std::string map_yaml;       //!< map file text
  std::string scenario_yaml;  //!< scenario file text; its `map:` is `map_file` (relative to its folder)
  std::string map_file = "map.yaml";
  //! What was drawn, one "key: value" per entry (class, layout, lens, mount, odometry errors, slip,
  //! ...), in the order written to the description file.
  std::vector<std::pair<std::string, std::string>> facts;
  double slip_sigma = 0.0;  //!< (m per sqrt(m))
  double speed = 0.0;       //!< (m/s) along the corridors
};

//! @brief Draws the world of `seed` (the same seed gives the same world on every platform that
//! has the same std::mt19937; only integer draws and their scaling are used).
RandomWorld generateRandomWorld(uint32_t seed, WorldClass world_class = WorldClass::Any);

//! @brief Longest distance (m) the scenario's path drives with no lit map lamp whose centre is in
//! the image (initial camera mode): the path's waypoints joined by straight lines from the start,
//! sampled every `step` m, camera from the scenario's mount. Turns in place add no distance.
double longestLampFreeStretch(const Scenario& scenario, double step = 0.05);

//! @brief Writes DIR/map.yaml, DIR/scenario.yaml and DIR/world.txt (the facts plus the lamp-free
//! stretch) and loads the scenario from there (`roots` as for loadScenario). Creates DIR.
//! @throws std::runtime_error when DIR cannot be written, ScenarioError when the world does not
//! load (a generator bug: the message says what the validators found).
Scenario writeRandomWorld(const RandomWorld& world, const std::string& dir, const std::vector<std::string>& roots = {},
                          double* lamp_free_stretch = nullptr);

}  // namespace ceiling_lamp_nav
