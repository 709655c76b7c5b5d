#pragma once
//! @file vision_params.h
//! @brief Every parameter of the vision nodelet, in one table (config/param_table.h): the nodelet
//! reads them from its private namespace (the detector tunables through dynamic_reconfigure,
//! whose ranges in cfg/Vision.cfg a test keeps equal to these), the offline pipeline from
//! config/vision.yaml, and doc/parameters.md is generated from it.

#include "ceiling_lamp_nav/config/param_table.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/lamp_tracker.h"

#include <string>

namespace ceiling_lamp_nav
{

//! @brief What config/vision.yaml sets.
struct VisionNodeParams
{
  LampDetectorParams detector;   //!< live-tunable (dynamic_reconfigure)
  LampTrackerParams tracker;
  TrackerBackend tracker_backend = TrackerBackend::LampTracker;  //!< LampPipeline::setTrackerBackend
  double lamp_length = 1.2;      //!< (m) used when no map gives lamp sizes; <= 0 disables recovery
  double lamp_width = 0.3;       //!< (m)
  double lamp_distance = 0.0;    //!< (m) camera to lamp plane without a map (0 = unknown: no recovery)
  PlausibleLamps plausible;      //!< ranges for what is not known (detector bounds)
  // read by the ROS node only
  std::string map_file;          //!< map for the lamp sizes and heights
  //! Grid error map(s); the nodelet reads this key itself (a URL or a list of URLs, one map per
  //! resolution), the row documents it.
  std::string error_map_url;
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";  //!< odometry frame of the tracker's prediction ("" = off)
  int queue_size = 5;
  //! (s) test only: extra time spent on every frame, a stand-in for a slow computer (0 = none)
  double test_processing_delay = 0.0;
  double diagnostic_period = 1.0;
  double expected_rate_min = 5.0;
  double expected_rate_max = 60.0;
  bool debug_report_image_address = false;
};

//! @brief The table of every vision parameter. Rows of the detector tunables are marked `clamp`:
//! out-of-range values are clamped into the range of cfg/Vision.cfg, as dynamic_reconfigure does.
const ParamTable<VisionNodeParams>& visionParamTable();

//! @brief The min/max pairs of the detector put in order (adaptive_max >= adaptive_min,
//! max_area >= min_area), as the nodelet applies live values.
LampDetectorParams orderedDetectorParams(LampDetectorParams p);

//! @brief Reads a vision parameter file over the defaults (then orderedDetectorParams); every
//! problem goes to `problems`. An empty file sets nothing.
VisionNodeParams loadVisionParams(const std::string& path, YamlProblems& problems);

//! @brief Sets what config/vision.yaml gives a pipeline as the offline runs use it: detector and
//! tracker parameters, tracker back end, plausible ranges and the fallback lamp shape (the map's
//! lamp sizes, when there is a map, are the caller's: setMapLampSizes).
void configurePipeline(const VisionNodeParams& p, LampPipeline& pipeline);

}  // namespace ceiling_lamp_nav
