#pragma once
//! @file offline_run.h
//! @brief A scenario run in-process, without ROS: simulator -> wheel odometry -> lamp detector
//! and tracker -> LampLocalizer, collected into a RunData that the eval library scores. It does
//! what the regression rostests (test/regression/*.test: scenario bag replayed through
//! stack.launch) do, in a fraction of the time, so that many seeds can be run (Monte-Carlo NEES).
//!
//! What it reproduces of the ROS path (src/ros/*; see the README, "Offline runs"):
//!  - odometry as the scenario recorder writes it to the bag's odom topic: WheelOdometry with the
//!    scenario's nominal wheel geometry and a jump check above the fastest scripted wheel speed;
//!    truth at each encoder sample (ground_truth/pose);
//!  - each frame at its capture stamp: luminance (VisionRos::imageCb), LampDetector with the
//!    frame's camera model and the lamp shapes of VisionRos::lampShape (most common map lamp
//!    size first, then the others, camera height = ceiling height - camera mount z), LampTracker
//!    reset on a resolution change;
//!  - LocalizationRos: LampImage with the frame's intrinsics and the camera mount
//!    (base_T_camera, /tf_static), handed to localization at the frame's publication time
//!    (capture + the scenario's camera delay, as the bag plays it: the odometry up to then is
//!    in), processed as processPending does (when canProcess, or when a later image waits), the
//!    rest forced at the end; one estimate and one labelled-lamp image per frame. The arrival
//!    time matters: canProcess allows odom_max_extrapolation, so an image processed at its
//!    capture time would use extrapolated odometry where the ROS path interpolates;
//!  - initialization as the regression harness' initialpose: the scenario's start pose at its
//!    start time, sigma max(start_sigma, initial_sigma floor of localization.yaml).
//! Stamps are rounded to nanoseconds as ros::Time does. Units: m, rad, s, px.

#include "ceiling_lamp_nav/control/wheel_odometry.h"
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/localization/lamp_localizer.h"
#include "ceiling_lamp_nav/sim/scenario.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/lamp_tracker.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Thrown by the config readers: what() names the file (or "--set") and the key.
class ConfigError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

//! @brief What config/localization.yaml sets: the estimator's parameters and the start sigma
//! floor the nodelet applies (initial_sigma_xy, initial_sigma_yaw).
struct LocalizationConfig
{
  LocalizerParams params;
  double initial_sigma_xy = 0.02;   //!< (m) 1-sigma of the start pose, floor of an initialpose's
  double initial_sigma_yaw = 0.01;  //!< (rad)
};

//! @brief What config/vision.yaml sets, as VisionRos reads it (detector tunables clamped to the
//! ranges of cfg/Vision.cfg as dynamic_reconfigure does, then paramsFromConfig's min/max fixes).
struct VisionOfflineConfig
{
  LampDetectorParams detector;
  LampTrackerParams tracker;
  double lamp_length = 1.2;    //!< (m) used only when the map has no lamp with a size
  double lamp_width = 0.3;     //!< (m)
  double lamp_distance = 0.0;  //!< (m) camera to lamp plane, same fallback (0 = unknown)
};

//! @brief Reads a localization.yaml (a flat map of key: value). ROS-only keys (frames, topics,
//! tf options) are accepted and ignored. @throws ConfigError "FILE: key 'K': ..." for an unknown
//! key, a wrong type or an unreadable file; the parameters are then also validated
//! (LampLocalizer::validate).
LocalizationConfig loadLocalizationConfig(const std::string& path);
//! @brief Sets one localization.yaml key from YAML text ("0.004", "true", "filter"), e.g. from a
//! command line; `where` names the source in errors. @throws ConfigError.
void setLocalizationKey(LocalizationConfig& config, const std::string& key, const std::string& yaml_value,
                        const std::string& where = "--set");
//! @brief The keys loadLocalizationConfig() accepts (mapped and ignored ones).
std::vector<std::string> localizationKeys();

//! @brief Reads a vision.yaml. @throws ConfigError as loadLocalizationConfig().
VisionOfflineConfig loadVisionConfig(const std::string& path);
void setVisionKey(VisionOfflineConfig& config, const std::string& key, const std::string& yaml_value,
                  const std::string& where = "--set");
std::vector<std::string> visionKeys();

struct OfflineRunOptions
{
  //! Loaded with loadScenario(); its map is used by vision and localization.
  const Scenario* scenario = nullptr;
  //! >= 0: replaces the scenario's seed (the simulator's noise, slip and lamp events).
  int64_t seed = -1;
  double duration = 0.0;  //!< (s) > 0 overrides the scenario's duration (as record_scenario's)
  LocalizationConfig localization;
  VisionOfflineConfig vision;
  //! Odometry parameters other than the wheel geometry and the jump check, which come from the
  //! scenario as the scenario recorder sets them.
  WheelOdometryParams odometry;
  //! true: each image reaches localization at its capture time instead of its publication
  //! time, so it is processed with odometry extrapolated up to odom_max_extrapolation (the worst
  //! case of a ROS run whose odometry messages lag the lamps messages).
  bool arrive_at_capture = false;
  double start_sigma_xy = 0.01;   //!< (m) the regression harness' initialpose sigma
  double start_sigma_yaw = 0.01;  //!< (rad)
};

//! @brief Counts of one offline run.
struct OfflineRunCounts
{
  std::size_t frames = 0;            //!< images captured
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
  RunData data;  //!< truth, estimate (with covariance), labelled lamps, truth lamps
  //! vision output without ids (what vision/lamps carries), for the detection score
  std::vector<ImageLamps> vision_lamps;
  OfflineRunCounts counts;
};

//! @brief Runs the scenario. @throws std::invalid_argument (no scenario, invalid parameters,
//! start node without a pose) or what the simulator / detector throw.
OfflineRunResult runOffline(const OfflineRunOptions& options);

}  // namespace ceiling_lamp_nav
