#pragma once
//! @file scenario.h
//! @brief Simulation scenario files (YAML), ROS-free. The schema is documented at the top of
//! test/regression/faculty_corridor.yaml and in the README ("Simulator"). Units: m, rad, s;
//! keys ending in `_deg` take degrees.

#include "ceiling_lamp_nav/map/topological_map.h"
#include "ceiling_lamp_nav/sim/base_model.h"
#include "ceiling_lamp_nav/sim/camera_sim.h"
#include "ceiling_lamp_nav/sim/path_follower.h"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Switch the camera to `mode` at a time or when a path segment begins.
struct ModeSwitch
{
  double at_time = -1.0;  //!< (s from the start), < 0 = not time-triggered
  int at_segment = -1;    //!< path index, < 0 = not segment-triggered
  std::string mode;
};

//! @brief A loaded, validated scenario.
struct Scenario
{
  std::string name;         //!< `name`, default the file's stem
  std::string file;         //!< the scenario file (as given)
  std::string map_file;     //!< resolved map path
  TopologicalMap map;
  uint32_t seed = 1;
  double duration = 0.0;      //!< sim time (s); 0 = until the path is done (+ tail)
  double tail = 1.0;          //!< (s) recorded after the path is done
  double max_duration = 300.0;  //!< (s) bound for "until path done"
  double start_time = 100.0;  //!< stamp of the first sample (s); bags cannot hold time 0
  double encoder_rate = 50.0;   //!< joint_states / odom / ground truth rate (Hz)
  double physics_dt = 0.005;    //!< physics and control step (s)
  std::string start_node;       //!< empty when the start is a pose
  Pose2d start;
  std::vector<PathSegment> path;
  FollowerParams follower;
  BaseModelParams base;
  CameraSimConfig camera;
  std::vector<ModeSwitch> switches;
};

//! @brief Thrown by loadScenario(); what() lists every problem, one per line, each as
//! "FILE: <entry>: <key>: <what is wrong> (line N)" (config/yaml_reader.h).
class ScenarioError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

//! @brief Loads a scenario and the map it names. Relative paths (`map`, `camera.lens`) are tried
//! against each of `roots` (e.g. the package directory), then against the scenario's directory
//! and its parents. `seed_override` >= 0 replaces the file's seed.
Scenario loadScenario(const std::string& path, const std::vector<std::string>& roots = {},
                      int64_t seed_override = -1);
//! @brief Same from YAML text; `name` stands for the file in messages, `base_dir` for its folder.
Scenario loadScenarioFromString(const std::string& yaml_text, const std::string& name, const std::string& base_dir,
                                const std::vector<std::string>& roots = {}, int64_t seed_override = -1);

//! @brief The wheel odometry of the scenario's robot as its bags carry it: `base` with the
//! nominal wheel radius and wheel base of the scenario, and a jump check that does not reject the
//! fastest motion the scenario allows.
WheelOdometryParams scenarioOdometryParams(const Scenario& scenario, const WheelOdometryParams& base = {});

}  // namespace ceiling_lamp_nav
