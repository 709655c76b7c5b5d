#pragma once
//! @file scenario_recorder.h
//! @brief Writes a scenario's bag in-process, without a ROS master: steps the Simulator and the
//! WheelOdometry and writes every message with rosbag::Bag at its publication time, so the same
//! scenario and seed give the same bag byte for byte. Used by record_scenario and by the
//! regression tests (which generate their bags at test time).
//!
//! Bag topics: /camera/image_raw, /camera/camera_info (same stamps, bag time = capture + delay),
//! /joint_states, /odom, /tf (odom -> base_link), /tf_static (base_link -> camera optical frame),
//! /ground_truth/pose (base_link in map, at the encoder rate), /ground_truth/lamps (LampArray
//! with the image's header: lit map lamps in view, true id, u, v, theta, partial).

#include "ceiling_lamp_nav/ros/sim_conversions.h"
#include "ceiling_lamp_nav/sim/scenario.h"

#include <cstddef>
#include <string>

namespace ceiling_lamp_nav
{

struct RecordOptions
{
  double duration = 0.0;  //!< (s) overrides the scenario's when > 0
  SimNames names;
  //! Odometry parameters other than the nominal wheel geometry (taken from the scenario).
  WheelOdometryParams odometry;
};

struct RecordResult
{
  size_t frames = 0;
  size_t encoder_samples = 0;
  double sim_seconds = 0.0;   //!< simulated time recorded (s)
  double wall_seconds = 0.0;  //!< time spent (s)
  double distance = 0.0;      //!< path length driven (m)
  bool path_done = false;     //!< the scripted path was completed
  Pose2d final_truth;         //!< true pose at the end
  Pose2d final_odometry;      //!< dead-reckoned pose at the end (odom frame)
};

//! @brief Records `scenario` into `bag_path` (overwritten).
//! @throws std::runtime_error naming the bag when it cannot be written.
RecordResult recordScenario(const Scenario& scenario, const std::string& bag_path, const RecordOptions& options = {});

}  // namespace ceiling_lamp_nav
