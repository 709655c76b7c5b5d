#pragma once
//! @file offline_run.h
//! @brief A scenario run in-process, without ROS: simulator -> wheel odometry -> LampPipeline
//! (the vision nodelet's per-frame path) -> LocalizationFrontEnd + LampLocalizer (the
//! localization nodelet's), collected into a RunData that the eval library scores. It does what
//! the regression rostests (test/regression/*.test: scenario bag replayed through stack.launch) do,
//! with the same core code, in a fraction of the time, so that many seeds can be run
//! (Monte-Carlo NEES); a parity test checks that both give the same poses.
//!
//! What it stands in for, of the ROS path:
//!  - the bag's odom topic: WheelOdometry with the scenario's nominal wheel geometry and a jump
//!    check above the fastest scripted wheel speed (as the scenario recorder writes it); truth at
//!    each encoder sample (ground_truth/pose);
//!  - each frame at its capture stamp through LampPipeline with the frame's camera model, the
//!    map's lamp sizes and the camera mount's height (tf base_link -> camera in the bag);
//!  - its lamps reach LocalizationFrontEnd at the frame's publication time (capture + the
//!    scenario's camera delay, as the bag plays it), in the order of the bag's messages, with the
//!    time of that message as `now`; the rest is flushed at the end;
//!  - initialization as the regression harness does it: the scenario's start pose at its start
//!    time, sigma max(start_sigma, initial_sigma of localization.yaml).
//! Stamps are rounded to nanoseconds as ros::Time does. Units: m, rad, s, px.

#include "ceiling_lamp_nav/control/wheel_odometry.h"
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/localization/localization_params.h"
#include "ceiling_lamp_nav/sim/scenario.h"
#include "ceiling_lamp_nav/vision/vision_params.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

struct OfflineRunOptions
{
  //! Loaded with loadScenario(); its map is used by vision and localization.
  const Scenario* scenario = nullptr;
  //! >= 0: replaces the scenario's seed (the simulator's noise, slip and lamp events).
  int64_t seed = -1;
  double duration = 0.0;  //!< (s) > 0 overrides the scenario's duration (as record_scenario's)
  LocalizationNodeParams localization;  //!< config/localization.yaml (ROS-only keys unused)
  VisionNodeParams vision;              //!< config/vision.yaml (ROS-only keys unused)
  //! Odometry parameters other than the wheel geometry and the jump check, which come from the
  //! scenario as the scenario recorder sets them.
  WheelOdometryParams odometry;
  //! true: each image reaches localization at its capture time instead of its publication time
  //! and does not wait for the odometry at its stamp, so it is processed with odometry
  //! extrapolated up to odom_max_extrapolation (the worst case of a ROS run whose odometry
  //! messages lag the lamps messages).
  bool arrive_at_capture = false;
  double start_sigma_xy = 0.01;   //!< (m) the regression harness' initialpose sigma
  double start_sigma_yaw = 0.01;  //!< (rad)
};

//! @brief Counts of one offline run.
struct OfflineRunCounts
{
  std::size_t frames = 0;            //!< images captured and published
  std::size_t dropped_frames = 0;    //!< captured but lost on the camera link (not in `frames`)
  std::size_t encoder_samples = 0;
  std::size_t processed = 0;         //!< images the localizer processed (one estimate each)
  std::size_t forced = 0;            //!< of which newer than the odometry (end of the run)
  std::size_t unprocessed = 0;       //!< processImage refused (no odometry): current estimate used
  std::size_t lamps_detected = 0;    //!< detections over all frames
  std::size_t lamps_labelled = 0;    //!< detections given a map id
  std::size_t truth_lamps = 0;       //!< lit map lamps in view over all frames
  std::size_t lost_frames = 0;       //!< estimates in state LOST
  double sim_seconds = 0.0;          //!< (s) simulated
  double distance = 0.0;             //!< (m) driven (truth)
  bool path_done = false;
  double wall_seconds = 0.0;         //!< (s) spent
  LocalizerStats localizer;          //!< the localizer's counters at the end
};

struct OfflineRunResult
{
  RunData data;  //!< truth, estimate (with covariance), labelled lamps, truth lamps, states
  //! vision output without ids (what vision/lamps carries), for the detection score
  std::vector<ImageLamps> vision_lamps;
  OfflineRunCounts counts;
  //! @brief Every change of the localization state between consecutive estimates (what
  //! scoreStates() counts), in order: "t=S s: FROM -> TO: reason" (t from the scenario's start;
  //! the reason of the new state, none for OK), as localization/status would show it.
  std::vector<std::string> state_changes;
};

//! @brief Runs the scenario. @throws std::invalid_argument (no scenario, invalid parameters,
//! start node without a pose) or what the simulator / detector throw.
OfflineRunResult runOffline(const OfflineRunOptions& options);

}  // namespace ceiling_lamp_nav
