#pragma once
//! @file localization_params.h
//! @brief Every parameter of the localization nodelet, in one table (config/param_table.h): the
//! nodelet reads them from its private namespace, the offline pipeline and localize_scenario from
//! config/localization.yaml, and doc/parameters.md is generated from it.

#include "ceiling_lamp_nav/config/param_table.h"
#include "ceiling_lamp_nav/localization/lamp_localizer.h"
#include "ceiling_lamp_nav/localization/localization_front_end.h"

#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief What config/localization.yaml sets.
struct LocalizationNodeParams
{
  LocalizerParams filter;                  //!< the estimator
  LocalizationFrontEndParams front_end;    //!< waiting for odometry, start sigma
  // read by the ROS node only
  std::string map_file;                    //!< the topological map (maps/*.yaml)
  std::string start_node = "home";         //!< node whose pose the robot starts at
  std::vector<double> start_pose;          //!< [x, y, yaw] instead of start_node (empty: not given)
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string odom_source = "topic";       //!< "topic" (nav_msgs/Odometry on odom) or "tf"
  double transform_tolerance = 0.1;        //!< (s) map->odom stamped image time + this
  bool publish_tf = true;
  double node_radius = 0.5;                //!< (m) graph_position names a node within this
  double markers_min_period = 0.5;         //!< (s) markers republished at most this often
  // input faults (read by the ROS node only; localization/input_checks.h)
  int max_lamps = 64;                      //!< a lamps message with more entries is dropped whole
  double time_jump_back = 1.0;             //!< (s) a stamp or clock this much older than the newest: time went backwards
  double odom_max_speed = 5.0;             //!< (m/s) an odometry step faster than this (and > odom_jump_min) is a jump
  double odom_max_turn_rate = 10.0;        //!< (rad/s) same for rotation
  double odom_jump_min = 0.2;              //!< (m, rad) steps shorter than this are never jumps
  double odom_stall = 1.0;                 //!< (wall s) no odom this long while images come: a stall (logged, counted)
};

//! @brief The table of every localization parameter (rows in the order of config/localization.yaml).
const ParamTable<LocalizationNodeParams>& localizationParamTable();

//! @brief Reads a localization parameter file (a flat `key: value` mapping) over the defaults;
//! every problem goes to `problems` ("FILE: key: what (line N)"). An empty file sets nothing.
LocalizationNodeParams loadLocalizationParams(const std::string& path, YamlProblems& problems);

}  // namespace ceiling_lamp_nav
