#pragma once
//! @file navigation_params.h
//! @brief Every parameter of the navigator and base controller nodelets, in one table
//! (config/param_table.h): both nodelets read config/navigation.yaml into their private
//! namespaces, tests and tools read the file directly, doc/parameters.md is generated from it.

#include "ceiling_lamp_nav/config/param_table.h"
#include "ceiling_lamp_nav/control/base_supervisor.h"
#include "ceiling_lamp_nav/control/unicycle_control.h"
#include "ceiling_lamp_nav/navigation/mission.h"
#include "ceiling_lamp_nav/navigation/trajectory.h"

#include <string>

namespace ceiling_lamp_nav
{

//! @brief What config/navigation.yaml sets.
struct NavigationParams
{
  MissionParams mission;
  HopParams hop;
  VelocityLimits limits;
  TrackingGains tracking;
  PostureGains posture;
  SupervisorParams supervisor;

  // goal and arrival (the contract: defaults 5 mm and 0.5 deg)
  double position_tolerance = 0.005;     //!< (m) arrived when the estimate is this close ...
  double yaw_tolerance = 0.0087;         //!< (rad) ... and this well aligned ...
  double stopped_speed = 0.005;          //!< (m/s) ... and the base slower than this (and 0.01 rad/s)
  double fine_approach_distance = 0.3;   //!< (m) posture stabilisation instead of path tracking
  double replan_distance = 1.0;          //!< (m) off the planned path by more: plan again
  double lost_abort_time = 60.0;         //!< (s) LOST (or not localized) longer during a goal: abort
  double goal_timeout = 600.0;           //!< (s) a goal taking longer is aborted
  std::string low_resolution = "low";    //!< camera/set_resolution mode while travelling
  std::string high_resolution = "high";  //!< ... within hop.approach_distance of the goal
  double resolution_timeout = 2.0;       //!< (s) waiting for camera/set_resolution, then warn and go on
  double default_frame_rate = 10.0;      //!< (Hz) speed limit before the image rate is measured
  double default_processing_delay = 0.05;//!< (s) ... and the delay
  double goal_node_max_distance = 3.0;   //!< (m) a 2D Nav Goal farther from every node with a yaw is refused

  // rates (read by the ROS nodes only)
  double controller_rate = 20.0;         //!< (Hz) cmd_vel while a goal is active (contract: >= 10)
  double navigator_rate = 10.0;          //!< (Hz) progress, feedback, reference re-sent
  double feedback_rate = 2.0;            //!< (Hz) action feedback
  std::string map_file;                  //!< the topological map (the localization's)
  std::string map_frame = "map";
  std::string base_frame = "base_link";
};

//! @brief The table of every navigation parameter (rows in the order of config/navigation.yaml).
const ParamTable<NavigationParams>& navigationParamTable();

//! @brief Reads a navigation parameter file (flat `key: value`) over the defaults; every
//! problem goes to `problems` ("FILE: key: what (line N)").
NavigationParams loadNavigationParams(const std::string& path, YamlProblems& problems);

}  // namespace ceiling_lamp_nav
