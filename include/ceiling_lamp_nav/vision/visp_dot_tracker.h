#pragma once
//! @file visp_dot_tracker.h
//! @brief A ViSP tracking back end for the lamps: one vpDot2 per lamp, followed frame to frame on
//! the raw luminance image, with the same outputs as LampTracker (track ids in the detections,
//! appear / disappear events, tracks()).
//!
//! Per frame: every track's dot is moved to its predicted position (the odometric prediction of
//! setPrediction(), else the track's own image velocity; rectified px mapped back to raw px with
//! the lens tables' Jacobian) and tracked there by vpDot2 on the raw image (wrapped, not copied).
//! A dot that was found is mapped through the lens tables to the rectified frame (its border,
//! point by point) and claims the nearest detection within the gate; with
//! VispDotParams::dot_centre the detection's centre is then the dot's for whole lamps (a partial
//! lamp keeps the detector's completed centre). A dot that was lost
//! falls back to the nearest detection to the prediction and is re-seeded on it; detections left
//! over start new tracks (seeded on their raw component). Tracks coast and end as LampTracker's.

#include "ceiling_lamp_nav/vision/error_map.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/lamp_tracker.h"
#include "ceiling_lamp_nav/vision/lens_tables.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief vpDot2 settings of the back end (not exposed as node parameters).
struct VispDotParams
{
  //! vpDot2::setSizePrecision (0..1): how far a dot's size may drift between frames before
  //! vpDot2 rejects it (0 = any size; lamps change size as they cross the lens).
  double size_precision = 0.3;
  //! A found dot whose area changed by more than this ratio since the last frame is taken as
  //! lost (it grew into a neighbour or shrank onto a reflection).
  double max_area_change = 2.0;
  //! Whole lamps followed by their dot take the dot's centre (the centroid of the thresholded
  //! blob's border mapped through the lens tables) instead of the detector's rectangle centre.
  //! Off by default: the blob includes the part of the glare above the threshold, which
  //! vignetting makes larger on the side toward the image centre, and its centroid lies 2-3 px
  //! from the lamp's centre where the detector's is within 0.1 px (doc/vision.md).
  bool dot_centre = false;
};

class VispDotTracker
{
public:
  explicit VispDotTracker(const LampTrackerParams& params = LampTrackerParams());
  ~VispDotTracker();
  VispDotTracker(const VispDotTracker&) = delete;
  VispDotTracker& operator=(const VispDotTracker&) = delete;

  void setParams(const LampTrackerParams& params) { params_ = params; }
  const LampTrackerParams& params() const { return params_; }
  void setDotParams(const VispDotParams& params) { dot_params_ = params; }

  //! @brief The lens of the raw frames (tables rebuilt only when the model changes); the tracks
  //! end. @throws std::invalid_argument when camera.validate() fails.
  void setCamera(const CameraModel& camera);
  //! @brief Same for a grid error map (rebuilt only when a different map object is given).
  void setErrorMap(const std::shared_ptr<const ErrorMap>& map);
  bool hasLens() const { return tables_.width > 0; }
  //! @brief Rectified image size (px); tracks predicted outside it end. 0 x 0 = unknown.
  void setImageSize(int width, int height);
  //! @brief Buffers for up to `max_lamps` detections/tracks per frame (allocates).
  void reserve(size_t max_lamps);
  //! @brief Drops every track (ids keep increasing).
  void reset();

  //! @brief As LampTracker::setPrediction (rectified px, previous frame -> next one).
  void setPrediction(const Eigen::Isometry2d& prev_to_current);

  //! @brief Tracks the dots on `raw` (the frame the detector read; size of the lens), associates
  //! `lamps` (detections of that frame) with the tracks, sets their track_id, refines whole
  //! lamps' centres and appends appear/disappear events to `events` (cleared first) when given.
  //! `threshold` is the grey level the detector used (lowest lamp grey level).
  //! @throws std::invalid_argument without a lens or when raw's size differs from it.
  void update(const GrayView& raw, int threshold, std::vector<LampDetection>& lamps, double stamp,
              std::vector<TrackEvent>* events = nullptr);

  const std::vector<LampTrack>& tracks() const { return tracks_; }
  //! @brief The track with this id, or nullptr.
  const LampTrack* find(uint32_t id) const;
  //! @brief Dots found by vpDot2 in the last update() (the rest fell back to the detector).
  size_t dotsTracked() const { return dots_tracked_; }

private:
  struct Impl;  // the ViSP objects: the wrapped image, one vpDot2 per track
  struct Pair
  {
    double d2;
    int track;
    int lamp;
  };
  void wrap(const GrayView& raw);
  void predictTracks();
  void trackDots(int threshold);
  void associate(const std::vector<LampDetection>& lamps);
  void updateMatched(std::vector<LampDetection>& lamps, int threshold, double stamp);
  void endLost(double stamp, std::vector<TrackEvent>* events);
  void startNew(std::vector<LampDetection>& lamps, int threshold, double stamp, std::vector<TrackEvent>* events);
  //! Rectified point -> raw pixel, Newton steps on the tables from `raw_guess`.
  Point2d rectifiedToRaw(const Point2d& raw_guess, const Point2d& rect) const;

  LampTrackerParams params_;
  VispDotParams dot_params_;
  LensTables tables_;
  bool has_camera_ = false;
  CameraModel camera_;
  std::shared_ptr<const ErrorMap> map_;
  int width_ = 0, height_ = 0;
  bool has_prediction_ = false;
  Eigen::Isometry2d prediction_ = Eigen::Isometry2d::Identity();
  std::vector<LampTrack> tracks_;
  std::unique_ptr<Impl> impl_;  //!< dots in the order of tracks_
  std::vector<Pair> pairs_;
  std::vector<int> lamp_track_;
  std::vector<uint8_t> track_matched_;
  size_t dots_tracked_ = 0;
  uint32_t next_id_ = 1;
};

}  // namespace ceiling_lamp_nav
